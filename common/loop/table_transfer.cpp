#include "loop/table_transfer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "scenario/scenario.hpp"

namespace dcalnet::loop {

std::uint32_t table_id_of_text(std::string_view text) {
  std::uint32_t h = 2166136261u;  // FNV-1a offset basis
  for (const char ch : text) {
    h ^= static_cast<std::uint8_t>(ch);
    h *= 16777619u;  // FNV prime
  }
  return h == 0 ? 1u : h;
}

std::uint32_t table_id_for(const scenario::Scenario& s) { return table_id_of_text(scenario::to_yaml(s)); }

std::vector<dds::TableChunkMsg> make_chunks(const trajectory::DcalTable& table,
                                            std::uint32_t chunk_rows) {
  if (chunk_rows == 0) throw std::invalid_argument("table_chunk_rows = 0: must be >= 1");
  const auto total = static_cast<std::uint32_t>(table.rows.size());
  std::vector<dds::TableChunkMsg> chunks;
  chunks.reserve((total + chunk_rows - 1) / chunk_rows);
  for (std::uint32_t first = 0; first < total; first += chunk_rows) {
    const std::uint32_t count = std::min(chunk_rows, total - first);
    dds::TableChunkMsg c;
    c.table_id = table.id;
    c.version = kTableFormatVersion;
    c.first_row = first;
    c.total_rows = total;
    c.row_period = table.period;
    c.n = static_cast<std::uint16_t>(table.n);
    c.r = static_cast<std::uint16_t>(table.r);
    c.rows.assign(table.rows.begin() + first, table.rows.begin() + first + count);
    chunks.push_back(std::move(c));
  }
  return chunks;
}

TableAssembler::Result TableAssembler::reject(std::string why) {
  ++chunks_rejected_;
  last_error_ = std::move(why);
  return Result::Invalid;
}

std::string check_chunk(const dds::TableChunkMsg& c) {
  const std::string where = "table " + std::to_string(c.table_id) + " chunk at row " +
                            std::to_string(c.first_row) + ": ";
  if (c.table_id == 0) return where + "table_id 0 is reserved";
  if (c.version != kTableFormatVersion)
    return where + "version " + std::to_string(c.version) + ", expected " + std::to_string(kTableFormatVersion);
  if (c.n == 0 || c.n > kMaxJoints || c.r == 0 || c.r > kMaxParams)
    return where + "n = " + std::to_string(c.n) + ", r = " + std::to_string(c.r) + " out of range";
  if (c.total_rows == 0) return where + "total_rows = 0";
  if (!(c.row_period > 0.0) || !std::isfinite(c.row_period)) return where + "row_period = " + std::to_string(c.row_period);
  if (c.rows.empty()) return where + "no rows";
  if (static_cast<std::uint64_t>(c.first_row) + c.rows.size() > c.total_rows)
    return where + std::to_string(c.rows.size()) + " rows overrun total_rows " + std::to_string(c.total_rows);
  for (std::size_t i = 0; i < c.rows.size(); ++i) {
    const TableRow& row = c.rows[i];
    if (row.xd.size() != c.n || row.vd.size() != c.n || row.ad.size() != c.n || row.Wd.rows() != c.n ||
        row.Wd.cols() != c.r)
      return where + "row " + std::to_string(c.first_row + i) + " has the wrong size";
    if (!row.xd.allFinite() || !row.vd.allFinite() || !row.ad.allFinite() || !row.Wd.allFinite() ||
        !std::isfinite(row.t))
      return where + "row " + std::to_string(c.first_row + i) + " is not finite";
  }
  return {};
}

TableAssembler::Result TableAssembler::add(const dds::TableChunkMsg& c) {
  const std::string where = "table " + std::to_string(c.table_id) + " chunk at row " +
                            std::to_string(c.first_row) + ": ";
  if (c.table_id == 0) return reject(where + "table_id 0 is reserved");
  if (expected_id_ != 0 && c.table_id != expected_id_) return Result::OtherTable;
  if (total_rows_ != 0 && c.table_id != table_.id) return Result::OtherTable;
  if (std::string why = check_chunk(c); !why.empty()) return reject(std::move(why));
  if (total_rows_ == 0) {  // first accepted chunk fixes the table's shape
    total_rows_ = c.total_rows;
    table_.id = c.table_id;
    table_.period = c.row_period;
    table_.n = c.n;
    table_.r = c.r;
    table_.rows.assign(total_rows_, TableRow{});
    have_.assign(total_rows_, false);
  } else if (c.total_rows != total_rows_ || c.n != table_.n || c.r != table_.r ||
             c.row_period != table_.period) {
    return reject(where + "shape (total_rows, n, r, row_period) differs from the first chunk");
  }
  std::uint32_t added = 0;
  for (std::size_t i = 0; i < c.rows.size(); ++i) {
    const std::size_t k = c.first_row + i;
    if (have_[k]) continue;
    table_.rows[k] = c.rows[i];
    have_[k] = true;
    ++added;
  }
  if (added == 0) return Result::Duplicate;
  rows_received_ += added;
  ++chunks_added_;
  return Result::Added;
}

std::string_view to_string(TableAssembler::Result r) {
  switch (r) {
    case TableAssembler::Result::Added: return "added";
    case TableAssembler::Result::Duplicate: return "duplicate";
    case TableAssembler::Result::OtherTable: return "other_table";
    case TableAssembler::Result::Invalid: return "invalid";
  }
  return "unknown";
}

}  // namespace dcalnet::loop
