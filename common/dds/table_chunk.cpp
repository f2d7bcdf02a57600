// The DCAL table chunk's hook: TableChunkMsg <-> its flattened wire form (wire.hpp does the rows).
#include <limits>
#include <utility>

#include "dds/messages.hpp"
#include "dds/wire.hpp"

namespace dcalnet::dds {

const char* to_wire(const TableChunkMsg& m, wire::DcalTableChunk& w) {
  if (m.rows.size() > std::numeric_limits<std::uint32_t>::max()) return "more than 2^32 rows";
  w.table_id = m.table_id;
  w.version = m.version;
  w.first_row = m.first_row;
  w.total_rows = m.total_rows;
  w.row_period = m.row_period;
  w.n = m.n;
  w.r = m.r;
  w.row_count = static_cast<std::uint32_t>(m.rows.size());
  // Flatten straight into the wire vectors (moved out and back: their capacity is kept).
  wire::FlatRows flat{std::move(w.xd), std::move(w.vd), std::move(w.ad), std::move(w.wd)};
  const char* why = wire::flatten(m, flat);
  w.xd = std::move(flat.xd);
  w.vd = std::move(flat.vd);
  w.ad = std::move(flat.ad);
  w.wd = std::move(flat.wd);
  return why;
}

const char* from_wire(const wire::DcalTableChunk& w, TableChunkMsg& m) {
  m.table_id = w.table_id;
  m.version = w.version;
  m.first_row = w.first_row;
  m.total_rows = w.total_rows;
  m.row_period = w.row_period;
  m.n = w.n;
  m.r = w.r;
  return wire::unflatten(w.row_count, w.xd.data(), w.xd.size(), w.vd.data(), w.vd.size(), w.ad.data(),
                         w.ad.size(), w.wd.data(), w.wd.size(), m);
}

}  // namespace dcalnet::dds
