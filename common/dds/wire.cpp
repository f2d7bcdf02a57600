#include "dds/wire.hpp"

#include <array>

namespace dcalnet::dds::wire {

std::string_view policy_name(int id) {
  // DDS 1.4 §2.2.3 QosPolicyId_t numbering (identical in Cyclone's dds_qos_policy_id_t and Fast
  // DDS's QosPolicyId_t for 1..22).
  static constexpr std::array<std::string_view, 23> kNames{
      "",                   "USER_DATA",          "DURABILITY",
      "PRESENTATION",       "DEADLINE",           "LATENCY_BUDGET",
      "OWNERSHIP",          "OWNERSHIP_STRENGTH", "LIVELINESS",
      "TIME_BASED_FILTER",  "PARTITION",          "RELIABILITY",
      "DESTINATION_ORDER",  "HISTORY",            "RESOURCE_LIMITS",
      "ENTITY_FACTORY",     "WRITER_DATA_LIFECYCLE", "READER_DATA_LIFECYCLE",
      "TOPIC_DATA",         "GROUP_DATA",         "TRANSPORT_PRIORITY",
      "LIFESPAN",           "DURABILITY_SERVICE"};
  if (id < 0 || id >= static_cast<int>(kNames.size())) return "";
  return kNames[static_cast<std::size_t>(id)];
}

const char* flatten(const TableChunkMsg& msg, FlatRows& flat) {
  const std::size_t rows = msg.rows.size();
  const Eigen::Index n = msg.n, r = msg.r;
  flat.xd.clear();
  flat.vd.clear();
  flat.ad.clear();
  flat.wd.clear();
  flat.xd.reserve(rows * msg.n);
  flat.vd.reserve(rows * msg.n);
  flat.ad.reserve(rows * msg.n);
  flat.wd.reserve(rows * msg.n * msg.r);
  for (const TableRow& row : msg.rows) {
    if (row.xd.size() != n || row.vd.size() != n || row.ad.size() != n)
      return "a row's xd/vd/ad length differs from n";
    if (row.Wd.rows() != n || row.Wd.cols() != r) return "a row's Wd is not n x r";
    for (Eigen::Index i = 0; i < n; ++i) {
      flat.xd.push_back(row.xd[i]);
      flat.vd.push_back(row.vd[i]);
      flat.ad.push_back(row.ad[i]);
    }
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < r; ++j) flat.wd.push_back(row.Wd(i, j));  // row-major
  }
  return nullptr;
}

const char* unflatten(std::uint32_t row_count, const double* xd, std::size_t xd_len,
                      const double* vd, std::size_t vd_len, const double* ad, std::size_t ad_len,
                      const double* wd, std::size_t wd_len, TableChunkMsg& out) {
  const std::size_t n = out.n, r = out.r, rows = row_count;
  if (n > static_cast<std::size_t>(kMaxJoints)) return "n exceeds kMaxJoints";
  if (r > static_cast<std::size_t>(kMaxParams)) return "r exceeds kMaxParams";
  if (xd_len != rows * n || vd_len != rows * n || ad_len != rows * n)
    return "xd/vd/ad length is not row_count*n";
  if (wd_len != rows * n * r) return "wd length is not row_count*n*r";
  if (rows > 0 && (n == 0 || r == 0)) return "rows with n = 0 or r = 0";
  out.rows.resize(rows);
  const auto ni = static_cast<Eigen::Index>(n), ri = static_cast<Eigen::Index>(r);
  for (std::size_t k = 0; k < rows; ++k) {
    TableRow& row = out.rows[k];
    row.t = static_cast<double>(out.first_row + k) * out.row_period;
    row.xd.resize(ni);
    row.vd.resize(ni);
    row.ad.resize(ni);
    row.Wd.resize(ni, ri);
    for (std::size_t i = 0; i < n; ++i) {
      const auto ii = static_cast<Eigen::Index>(i);
      row.xd[ii] = xd[k * n + i];
      row.vd[ii] = vd[k * n + i];
      row.ad[ii] = ad[k * n + i];
      for (std::size_t j = 0; j < r; ++j)
        row.Wd(ii, static_cast<Eigen::Index>(j)) = wd[(k * n + i) * r + j];
    }
  }
  return nullptr;
}

}  // namespace dcalnet::dds::wire
