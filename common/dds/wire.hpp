#pragma once
// Vendor-free helpers of the generated converters (both drivers) and of the table chunk's hook, so
// that both vendors map every field the same way:
//   - bounded Eigen vectors from a sequence<double>, refusing lengths above the bound (Eigen's
//     inline storage would otherwise be overrun);
//   - the DCAL table chunk, whose rows travel flattened row by row (xd, vd, ad: row_count·n values;
//     wd: row_count·n·r, each W_d row-major) and whose TableRow::t is not on the wire but is
//     (first_row + i)·row_period;
//   - QoS policy ids (numbered as in the DDS spec, 1..22) to names.
// No function here allocates except through the caller's containers (reused capacity).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "dds/messages.hpp"

namespace dcalnet::dds::wire {

/// Name of a DDS-spec QoS policy id ("RELIABILITY", "DURABILITY", ...); "" if not a spec id.
/// Ids above 22 are vendor-specific (e.g. DATA_REPRESENTATION): each backend names those itself.
std::string_view policy_name(int spec_policy_id);

/// out = p[0..len); false (out untouched) if len exceeds V's compile-time bound.
template <class V>
bool assign(V& out, const double* p, std::size_t len) {
  if (len > static_cast<std::size_t>(V::MaxRowsAtCompileTime)) return false;
  out.resize(static_cast<Eigen::Index>(len));
  for (std::size_t i = 0; i < len; ++i) out[static_cast<Eigen::Index>(i)] = p[i];
  return true;
}

/// The four flattened arrays of a table chunk; keep one per writer so capacity is reused.
struct FlatRows {
  std::vector<double> xd, vd, ad, wd;
};

/// Flattens msg.rows into `flat`. Returns nullptr on success, else a static reason (a row whose
/// sizes differ from msg.n, msg.r).
const char* flatten(const TableChunkMsg& msg, FlatRows& flat);

/// Fills out.rows from flattened arrays; out's header fields (first_row, row_period, n, r) must be
/// set first. Returns nullptr on success, else a static reason (sizes inconsistent with row_count,
/// n, r, or n, r above kMaxJoints, kMaxParams).
const char* unflatten(std::uint32_t row_count, const double* xd, std::size_t xd_len,
                      const double* vd, std::size_t vd_len, const double* ad, std::size_t ad_len,
                      const double* wd, std::size_t wd_len, TableChunkMsg& out);

}  // namespace dcalnet::dds::wire
