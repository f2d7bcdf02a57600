#pragma once
// The DCAL table streamed: memory that does not grow with the run.
//
// The planner does not hold the table: TableSource computes row k when its chunk is written
// (exactly as build_dcal_table computes it, t = k·period), and the planner keeps at most
// `look_ahead_chunks` chunks written ahead of the controller's progress. The `table` QoS keeps
// the last `history_chunks` chunks (keep-last, transient-local), so a controller that joins late
// gets the window around the current step, and no chunk a controller still needs is ever
// overwritten (look-ahead + 2 = history: the window ahead, the chunk in use, one behind).
// The controller holds the rows in a TableWindow: a ring of history_chunks × chunk_rows rows
// stored at their real size (3n + n·r doubles, 96 B for the SCARA — not the 1 KB of a bounded
// TableRow), released as the run moves on.
// A keep-all `table` profile means "the whole table at once": everything is written before Ready
// and the window holds every row (the behaviour of short runs and of tests).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "dds/messages.hpp"
#include "dds/qos.hpp"
#include "loop/table_transfer.hpp"
#include "model/arm_model.hpp"
#include "scenario/scenario.hpp"
#include "trajectory/trajectory.hpp"

namespace dcalnet::loop {

/// The QoS profile the planner and the controller stream dds::topics::dcal_table with (keep-last,
/// transient-local: the window); the topic's own profile, `table` (keep-all), is for tools and
/// tests that want the whole table.
inline constexpr const char* kTableWindowProfile = "table_window";

/// How a table of `total_rows` travels, shared by the planner and the controller (both compute it
/// from the same experiment, so they agree without talking).
struct TableStreamPlan {
  std::uint64_t total_rows = 0;
  std::uint32_t chunk_rows = 1000;
  std::uint64_t total_chunks = 0;
  std::uint64_t history_chunks = 0;     ///< chunks the writer keeps (= total when keep-all)
  std::uint64_t look_ahead_chunks = 0;  ///< chunks the planner writes ahead of the controller
  bool streamed() const { return look_ahead_chunks < total_chunks; }
  std::uint64_t window_rows() const { return history_chunks * chunk_rows; }  ///< a reader's ring
  std::uint64_t look_ahead_rows() const { return look_ahead_chunks * chunk_rows; }
  /// Rows a controller must hold from its current step before it is Ready: two chunks and at
  /// least 2 s of control periods (the history's rest follows at tens of chunks a second, far
  /// faster than the run consumes one), at most the look-ahead.
  std::uint64_t ready_rows(double period_s) const;

  /// From the `table` QoS profile: keep-last depth H ≥ 3 streams with look-ahead H − 2; keep-all
  /// (or a table that fits) sends everything. std::invalid_argument for a depth below 3.
  static TableStreamPlan make(std::uint64_t total_rows, std::uint32_t chunk_rows, const dds::QosProfile& table_qos);
};

/// The planner's side: chunk i of the scenario's table, computed on demand.
class TableSource {
 public:
  TableSource(const scenario::Scenario& s, std::uint32_t chunk_rows);

  std::uint32_t table_id() const { return id_; }
  std::uint64_t total_rows() const { return rows_; }
  std::uint32_t chunk_rows() const { return chunk_rows_; }
  std::uint64_t total_chunks() const { return (rows_ + chunk_rows_ - 1) / chunk_rows_; }
  int n() const { return arm_->dof(); }
  int r() const { return arm_->param_count(); }

  /// Row k (t = k·period), bit-identical to build_dcal_table's row k.
  void row(std::uint64_t k, TableRow& out) const;
  /// Chunk i into `out` (its row storage reused).
  void chunk(std::uint64_t i, dds::TableChunkMsg& out) const;

 private:
  std::shared_ptr<const model::ArmModel> arm_;
  std::unique_ptr<trajectory::Trajectory> traj_;
  double period_;
  std::uint64_t rows_;
  std::uint32_t chunk_rows_;
  std::uint32_t id_;
};

/// The controller's side: the rows of one table in a ring of `capacity` rows, at their real size.
/// Chunks are expected in row order (one DDS instance delivers in write order); repeats are
/// ignored, a gap (rows that will never come: a reader that joined late, or rows overwritten
/// before delivery) restarts the window at the new chunk (counted). Validation as TableAssembler.
class TableWindow {
 public:
  using Result = TableAssembler::Result;

  /// expected_id 0: the first id seen. capacity_rows 0: the whole table (sized at the first chunk).
  TableWindow(std::uint32_t expected_id, std::uint64_t capacity_rows);

  Result add(const dds::TableChunkMsg& chunk);

  /// Rows [begin(), end()) are held, contiguous.
  std::uint64_t begin() const { return begin_; }
  std::uint64_t end() const { return end_; }
  bool has(std::uint64_t k) const { return k >= begin_ && k < end_; }
  bool empty() const { return begin_ == end_; }
  /// Row k into `out` (sized n, r; t = k·period). k must be held (has(k)).
  void row(std::uint64_t k, TableRow& out) const;
  /// Row k if held (true), else the nearest held row (false: the caller counts it) — the first
  /// for k < begin(), the newest for k >= end(). std::out_of_range only if no row was ever held.
  bool row_or_nearest(std::uint64_t k, TableRow& out) const;
  /// Rows before k are no longer needed (the run moved on). The newest row is kept even for
  /// k >= end(): a state that runs ahead of the chunks (a late joiner answering before the rest
  /// of the history arrived) gets the nearest row, never an empty window.
  void release_before(std::uint64_t k);

  bool shaped() const { return total_rows_ > 0; }  ///< a first chunk was accepted
  std::uint64_t total_rows() const { return total_rows_; }
  std::uint32_t table_id() const { return id_; }
  int n() const { return n_; }
  int r() const { return r_; }
  double period() const { return period_; }
  std::uint64_t capacity() const { return cap_; }
  std::uint64_t chunks_added() const { return chunks_added_; }
  std::uint64_t gaps() const { return gaps_; }
  std::uint64_t evicted() const { return evicted_; }  ///< rows dropped unreleased (ring full)
  const std::string& last_error() const { return last_error_; }
  /// Bytes of row storage (what the window costs).
  std::size_t bytes() const { return data_.size() * sizeof(double); }

 private:
  Result reject(std::string why);
  double* slot(std::uint64_t k) { return data_.data() + (k % cap_) * stride_; }
  const double* slot(std::uint64_t k) const { return data_.data() + (k % cap_) * stride_; }

  std::uint32_t expected_id_;
  std::uint64_t capacity_rows_;
  std::uint32_t id_ = 0;
  std::uint64_t total_rows_ = 0, cap_ = 0;
  int n_ = 0, r_ = 0;
  std::size_t stride_ = 0;
  double period_ = 0.0;
  std::vector<double> data_;
  std::uint64_t begin_ = 0, end_ = 0;
  std::uint64_t chunks_added_ = 0, gaps_ = 0, evicted_ = 0;
  std::string last_error_;
};

}  // namespace dcalnet::loop
