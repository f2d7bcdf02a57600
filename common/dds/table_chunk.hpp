#pragma once
// TableChunkMsg: the one topic type whose C++ form is hand-written (the IDL's @hook on
// DcalTableChunk): services see the chunk's rows as TableRow objects, the wire carries them
// flattened (dds::wire::DcalTableChunk, generated). Included by the generated dds/messages.hpp.
#include <cstdint>
#include <vector>

#include "core/signals.hpp"

namespace dcalnet::dds {

namespace wire {
struct DcalTableChunk;
}

/// A chunk of a run's DCAL table; a whole table travels as many chunks, in row order. Keyed by
/// table_id only, and DDS delivers one instance's samples in write order: the services stream it
/// with the `table_window` QoS (reliable, transient-local, keep-last 32 chunks), so a late reader
/// gets the window around the current step in order (loop/table_stream.hpp); with the keep-all
/// `table` profile (tools, tests) the history keeps every chunk and a late reader gets the whole
/// table. On the wire the rows are flattened (idl/dcalnet.idl); TableRow::t
/// is not sent and is restored as (first_row + i) * row_period.
struct TableChunkMsg {
  std::uint32_t table_id = 0;    ///< key
  std::uint32_t version = 0;
  std::uint32_t first_row = 0;   ///< index of rows[0] in the table
  std::uint32_t total_rows = 0;  ///< rows in the whole table
  double row_period = 1e-3;      ///< [s]
  std::uint16_t n = 0, r = 0;
  std::vector<TableRow> rows;    ///< x_d, ẋ_d, ẍ_d, W_d (n×r row-major on the wire)
};

/// Flattens m into its wire form (reusing w's capacity). nullptr on success, else a static
/// reason (a row whose sizes differ from n, r; more than 2^32 rows).
const char* to_wire(const TableChunkMsg& m, wire::DcalTableChunk& w);
/// Restores the rows from the wire form. nullptr on success, else a static reason (lengths
/// inconsistent with row_count, n, r; n, r above kMaxJoints, kMaxParams).
const char* from_wire(const wire::DcalTableChunk& w, TableChunkMsg& m);

}  // namespace dcalnet::dds
