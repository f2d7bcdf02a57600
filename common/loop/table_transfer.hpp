#pragma once
// The DCAL table on the wire: how the planner cuts it into TableChunkMsg and how the controller
// puts it back together. Pure (no DDS): the message structs are plain data.
//
// A table is identified by table_id = a 32-bit FNV-1a hash of the resolved scenario (its YAML with
// every key explicit), so a changed scenario gives a new id, and a restarted planner or controller
// agrees on the id without talking. Chunks are keyed by (table_id, first_row). The services stream
// them with the `table_window` QoS (reliable, transient-local, keep-last 32: a late joiner gets the
// window, loop/table_stream.hpp); with the `table` QoS (keep-all; tools, tests) a late-joining
// reader receives every chunk.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "dds/messages.hpp"
#include "trajectory/trajectory.hpp"

namespace dcalnet::scenario {
struct Scenario;
}

namespace dcalnet::loop {

/// Layout version of the chunks (TableChunkMsg.version): bump if their meaning changes.
inline constexpr std::uint32_t kTableFormatVersion = 1;

/// FNV-1a (32 bit) of a text, never 0 (0 means "no table").
std::uint32_t table_id_of_text(std::string_view resolved_scenario_yaml);
/// The table id of a scenario: table_id_of_text(scenario::to_yaml(s)).
std::uint32_t table_id_for(const scenario::Scenario& s);

/// Cuts a table into ceil(rows / chunk_rows) chunks (the last may be shorter). chunk_rows ≥ 1.
std::vector<dds::TableChunkMsg> make_chunks(const trajectory::DcalTable& table,
                                            std::uint32_t chunk_rows);

/// "" if the chunk is well-formed on its own (id, version, n and r in range, rows within
/// total_rows, sizes n / n×r, finite values), else why not (naming table, row).
std::string check_chunk(const dds::TableChunkMsg& chunk);

/// Reassembles one table from chunks that may arrive in any order, repeated, or mixed with
/// chunks of other tables. Validates every chunk against the first one accepted.
class TableAssembler {
 public:
  enum class Result {
    Added,       ///< new rows stored
    Duplicate,   ///< every row of it was already stored (a repeat: ignored)
    OtherTable,  ///< a table id other than the expected one (ignored)
    Invalid,     ///< inconsistent with the table so far, or malformed (ignored; see last_error())
  };

  /// expected_id = 0 accepts the first id seen and then only that one.
  explicit TableAssembler(std::uint32_t expected_id = 0) : expected_id_(expected_id) {}

  Result add(const dds::TableChunkMsg& chunk);

  bool complete() const { return total_rows_ > 0 && rows_received_ == total_rows_; }
  std::uint32_t table_id() const { return table_.id; }
  std::uint32_t rows_received() const { return rows_received_; }
  std::uint32_t total_rows() const { return total_rows_; }
  std::uint64_t chunks_added() const { return chunks_added_; }
  std::uint64_t chunks_rejected() const { return chunks_rejected_; }
  const std::string& last_error() const { return last_error_; }

  /// The assembled table; only valid once complete().
  const trajectory::DcalTable& table() const { return table_; }
  trajectory::DcalTable take() { return std::move(table_); }

 private:
  Result reject(std::string why);

  std::uint32_t expected_id_ = 0;
  std::uint32_t total_rows_ = 0;
  std::uint32_t rows_received_ = 0;
  std::uint64_t chunks_added_ = 0, chunks_rejected_ = 0;
  std::vector<bool> have_;  ///< per row
  trajectory::DcalTable table_;
  std::string last_error_;
};

std::string_view to_string(TableAssembler::Result r);

}  // namespace dcalnet::loop
