// The probe samples of the one hand-written message type, TableChunkMsg (the IDL's @hook): the
// generated probes (probe_samples_gen.cpp) cover every other type.
#include <algorithm>

#include "probe_samples.hpp"
#include "probe_support.hpp"

namespace dcalnet::dds::probe {
namespace {
using probe_support::value;

template <class V>
V vec(std::uint64_t i, std::uint64_t salt, Eigen::Index len) {
  V v(len);
  for (Eigen::Index k = 0; k < len; ++k) v[k] = value(i * 31 + salt, static_cast<std::uint64_t>(k));
  return v;
}
}  // namespace

std::uint64_t chunk_count(const TableShape& s) {
  return s.rows_per_chunk == 0 ? 0 : (s.total_rows + s.rows_per_chunk - 1) / s.rows_per_chunk;
}

template <>
TableChunkMsg make_sample(std::uint64_t i, const TableShape& s) {
  TableChunkMsg m;
  m.table_id = 7 + static_cast<std::uint32_t>(s.rows_per_chunk == 0 ? i % 2 : 0);
  m.version = 3;
  m.row_period = 1e-3;
  std::uint32_t rows = 0;
  if (s.rows_per_chunk == 0) {  // varying chunks: rows 0..400, every n, r
    m.n = static_cast<std::uint16_t>(1 + i % kMaxJoints);
    m.r = static_cast<std::uint16_t>(1 + (i * 5) % kMaxParams);
    rows = static_cast<std::uint32_t>((i * 53) % 401);
    m.first_row = static_cast<std::uint32_t>(i * 1000);
    m.total_rows = 1000 * 64;
  } else {
    m.n = s.n;
    m.r = s.r;
    m.first_row = static_cast<std::uint32_t>(i * s.rows_per_chunk);
    rows = std::min(s.rows_per_chunk, s.total_rows - m.first_row);
    m.total_rows = s.total_rows;
  }
  m.rows.resize(rows);
  for (std::uint32_t k = 0; k < rows; ++k) {
    const std::uint64_t row = m.first_row + k;
    TableRow& tr = m.rows[k];
    tr.t = static_cast<double>(row) * m.row_period;  // what the receiver restores
    tr.xd = vec<Vec>(row, 10, m.n);
    tr.vd = vec<Vec>(row, 11, m.n);
    tr.ad = vec<Vec>(row, 12, m.n);
    tr.Wd.resize(m.n, m.r);
    for (Eigen::Index a = 0; a < m.n; ++a)
      for (Eigen::Index b = 0; b < m.r; ++b)
        tr.Wd(a, b) = value(row, static_cast<std::uint64_t>(100 + a * m.r + b));
  }
  return m;
}

template <>
std::uint64_t index_of(const TableChunkMsg& s) {
  // Round-trip chunks start at i·1000; fixed chunks at i·rows_per_chunk (recovered by the caller).
  return s.first_row;
}

template <>
std::string key_of(const TableChunkMsg& s) { return std::to_string(s.table_id); }

template <>
std::optional<std::string> diff(const TableChunkMsg& a, const TableChunkMsg& b) {
  probe_support::Cmp c;
  c.field("table_id", a.table_id, b.table_id);
  c.field("version", a.version, b.version);
  c.field("first_row", a.first_row, b.first_row);
  c.field("total_rows", a.total_rows, b.total_rows);
  c.field("row_period", a.row_period, b.row_period);
  c.field("n", a.n, b.n);
  c.field("r", a.r, b.r);
  c.field("row count", a.rows.size(), b.rows.size());
  for (std::size_t k = 0; k < a.rows.size() && !c.d; ++k) {
    c.field("rows[].t", a.rows[k].t, b.rows[k].t);
    c.field("rows[].xd", a.rows[k].xd, b.rows[k].xd);
    c.field("rows[].vd", a.rows[k].vd, b.rows[k].vd);
    c.field("rows[].ad", a.rows[k].ad, b.rows[k].ad);
    c.field("rows[].Wd rows", a.rows[k].Wd.rows(), b.rows[k].Wd.rows());
    c.field("rows[].Wd cols", a.rows[k].Wd.cols(), b.rows[k].Wd.cols());
    if (!c.d)
      for (Eigen::Index e = 0; e < a.rows[k].Wd.size() && !c.d; ++e)
        c.field("rows[].Wd", a.rows[k].Wd.data()[e], b.rows[k].Wd.data()[e]);
    if (c.d) *c.d += " at row " + std::to_string(a.first_row + k);
  }
  return c.d;
}

}  // namespace dcalnet::dds::probe
