#include "loop/table_stream.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "model/scara_model.hpp"

namespace dcalnet::loop {

TableStreamPlan TableStreamPlan::make(std::uint64_t total_rows, std::uint32_t chunk_rows,
                                      const dds::QosProfile& q) {
  if (chunk_rows == 0) throw std::invalid_argument("table_chunk_rows = 0: must be >= 1");
  TableStreamPlan p;
  p.total_rows = total_rows;
  p.chunk_rows = chunk_rows;
  p.total_chunks = (total_rows + chunk_rows - 1) / chunk_rows;
  if (q.history == dds::QosProfile::History::KeepAll) {
    p.history_chunks = p.look_ahead_chunks = p.total_chunks;
    return p;
  }
  // One chunk being read and one behind it besides the look-ahead: see table_stream.hpp.
  if (q.history_depth < 3)
    throw std::invalid_argument("QoS profile 'table': history_depth = " + std::to_string(q.history_depth) +
                                ": a streamed table needs keep_last >= 3 (or keep_all)");
  const auto depth = static_cast<std::uint64_t>(q.history_depth);
  p.history_chunks = std::min(depth, p.total_chunks);
  p.look_ahead_chunks = std::min(depth - 2, p.total_chunks);
  return p;
}

std::uint64_t TableStreamPlan::ready_rows(double period_s) const {
  const auto two_seconds = static_cast<std::uint64_t>(std::ceil(2.0 / period_s));
  return std::min(look_ahead_rows(), std::max<std::uint64_t>(2ull * chunk_rows, two_seconds));
}

TableSource::TableSource(const scenario::Scenario& s, std::uint32_t chunk_rows)
    : arm_(std::make_shared<const model::ScaraModel>(s.arm)),
      traj_(trajectory::make_trajectory(s.trajectory, arm_->dof())),
      period_(s.control_period),
      rows_(static_cast<std::uint64_t>(s.steps())),
      chunk_rows_(chunk_rows),
      id_(table_id_for(s)) {
  if (chunk_rows_ == 0) throw std::invalid_argument("table_chunk_rows = 0: must be >= 1");
}

void TableSource::row(std::uint64_t k, TableRow& out) const {
  // As build_dcal_table: t = k·period (not an accumulated sum), the exact sample the loop asks for.
  trajectory::DesiredSample s;
  out.t = static_cast<double>(k) * period_;
  traj_->sample(out.t, s);
  out.xd = s.xd;
  out.vd = s.vd;
  out.ad = s.ad;
  arm_->desired_regressor(out.xd, out.vd, out.ad, out.Wd);
}

void TableSource::chunk(std::uint64_t i, dds::TableChunkMsg& out) const {
  const std::uint64_t first = i * chunk_rows_;
  if (first >= rows_) throw std::out_of_range("table chunk " + std::to_string(i) + " beyond the table");
  const std::uint64_t count = std::min<std::uint64_t>(chunk_rows_, rows_ - first);
  out.table_id = id_;
  out.version = kTableFormatVersion;
  out.first_row = static_cast<std::uint32_t>(first);
  out.total_rows = static_cast<std::uint32_t>(rows_);
  out.row_period = period_;
  out.n = static_cast<std::uint16_t>(n());
  out.r = static_cast<std::uint16_t>(r());
  out.rows.resize(count);
  for (std::uint64_t j = 0; j < count; ++j) row(first + j, out.rows[j]);
}

// --- TableWindow -----------------------------------------------------------------------------

TableWindow::TableWindow(std::uint32_t expected_id, std::uint64_t capacity_rows)
    : expected_id_(expected_id), capacity_rows_(capacity_rows) {}

TableWindow::Result TableWindow::reject(std::string why) {
  last_error_ = std::move(why);
  return Result::Invalid;
}

TableWindow::Result TableWindow::add(const dds::TableChunkMsg& c) {
  if (c.table_id != 0 && expected_id_ != 0 && c.table_id != expected_id_) return Result::OtherTable;
  if (c.table_id != 0 && shaped() && c.table_id != id_) return Result::OtherTable;
  if (std::string why = check_chunk(c); !why.empty()) return reject(std::move(why));
  if (!shaped()) {  // the first accepted chunk fixes the shape
    id_ = c.table_id;
    total_rows_ = c.total_rows;
    n_ = c.n;
    r_ = c.r;
    period_ = c.row_period;
    stride_ = static_cast<std::size_t>(3 * n_ + n_ * r_);
    cap_ = capacity_rows_ == 0 ? total_rows_ : std::min(capacity_rows_, total_rows_);
    data_.assign(cap_ * stride_, 0.0);
  } else if (c.total_rows != total_rows_ || c.n != n_ || c.r != r_ || c.row_period != period_) {
    return reject("table " + std::to_string(c.table_id) + " chunk at row " + std::to_string(c.first_row) +
                  ": shape (total_rows, n, r, row_period) differs from the first chunk");
  }
  const std::uint64_t a = c.first_row, b = a + c.rows.size();
  if (b <= end_ && a >= begin_) return Result::Duplicate;
  if (empty() || a > end_) {
    if (!empty()) {
      ++gaps_;
      last_error_ = "rows " + std::to_string(end_) + ".." + std::to_string(a - 1) + " never arrived";
    }
    begin_ = end_ = a;
  }
  if (b <= end_) return Result::Duplicate;  // older than the window: already released
  for (std::uint64_t k = std::max(a, end_); k < b; ++k) {
    if (k - begin_ >= cap_) {  // full: the oldest row goes
      ++begin_;
      ++evicted_;
    }
    const TableRow& row = c.rows[k - a];
    double* d = slot(k);
    for (int i = 0; i < n_; ++i) {
      d[i] = row.xd(i);
      d[n_ + i] = row.vd(i);
      d[2 * n_ + i] = row.ad(i);
    }
    for (int i = 0; i < n_; ++i)
      for (int j = 0; j < r_; ++j) d[3 * n_ + i * r_ + j] = row.Wd(i, j);
  }
  end_ = b;
  ++chunks_added_;
  return Result::Added;
}

void TableWindow::row(std::uint64_t k, TableRow& out) const {
  if (!has(k)) throw std::out_of_range("table row " + std::to_string(k) + " is not in the window");
  const double* d = slot(k);
  out.t = static_cast<double>(k) * period_;  // as the wire restores it (dds/table_chunk.hpp)
  out.xd.resize(n_);
  out.vd.resize(n_);
  out.ad.resize(n_);
  out.Wd.resize(n_, r_);
  for (int i = 0; i < n_; ++i) {
    out.xd(i) = d[i];
    out.vd(i) = d[n_ + i];
    out.ad(i) = d[2 * n_ + i];
  }
  for (int i = 0; i < n_; ++i)
    for (int j = 0; j < r_; ++j) out.Wd(i, j) = d[3 * n_ + i * r_ + j];
}

bool TableWindow::row_or_nearest(std::uint64_t k, TableRow& out) const {
  if (empty()) throw std::out_of_range("table row " + std::to_string(k) + ": the window holds no row");
  const bool held = has(k);
  row(held ? k : (k < begin_ ? begin_ : end_ - 1), out);
  return held;
}

void TableWindow::release_before(std::uint64_t k) {
  if (empty()) return;
  begin_ = std::max(begin_, std::min(k, end_ - 1));
}

}  // namespace dcalnet::loop
