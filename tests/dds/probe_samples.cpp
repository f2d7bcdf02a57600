#include "probe_samples.hpp"

#include <array>
#include <bit>
#include <cmath>
#include <limits>

namespace dcalnet::dds::probe {
namespace {

using Lim = std::numeric_limits<double>;

// Value k of sample i: mostly smooth, every 7th a special value.
double value(std::uint64_t i, std::uint64_t k) {
  static const std::array<double, 9> kSpecial{Lim::quiet_NaN(), Lim::infinity(), -Lim::infinity(),
                                              -0.0, Lim::denorm_min(), Lim::max(), Lim::lowest(),
                                              Lim::min(), 1.0 / 3.0};
  if ((i + k) % 7 == 0) return kSpecial[(i + k) / 7 % kSpecial.size()];
  return std::sin(0.37 * static_cast<double>(i) + 1.3 * static_cast<double>(k)) *
         std::pow(10.0, static_cast<double>((i + 3 * k) % 9) - 4.0);
}

template <class V>
V vec(std::uint64_t i, std::uint64_t salt, Eigen::Index len) {
  V v(len);
  for (Eigen::Index k = 0; k < len; ++k) v[k] = value(i * 31 + salt, static_cast<std::uint64_t>(k));
  return v;
}

Eigen::Index len_mod(std::uint64_t i, std::uint64_t salt, int max_len) {
  return static_cast<Eigen::Index>((i * 7 + salt) % static_cast<std::uint64_t>(max_len + 1));
}

// A string of about (i * step) % max_len bytes of ASCII and multi-byte UTF-8; never a NUL.
std::string text(std::uint64_t i, std::uint64_t step, std::size_t max_len, std::string_view prefix) {
  static const std::array<std::string_view, 12> kTokens{
      "abc", "XYZ", "0123456789", " ", ".,;:!?", "-_/\\", "\"'<>&", "{}[]()",
      "\u0398\u0302", "\u03c3\u2081", "\u00e9\u00e8", "\u2713"};  // Θ̂ σ₁ éè ✓
  std::string s(prefix);
  const std::size_t len = (i * step) % max_len;
  for (std::size_t k = 0; s.size() < len; ++k) s += kTokens[(i + k * 5) % kTokens.size()];
  return s;
}

std::string law(std::uint64_t i) {
  static const std::array<std::string_view, 4> kLaws{"eccl", "ecal", "dccl", "dcal"};
  return std::string(kLaws[i % 4]) + (i % 3 == 0 ? text(i, 17, 300, "/") : "");
}

// --- comparison ----------------------------------------------------------------------------------
struct Cmp {
  std::optional<std::string> d;
  template <class A>
  void eq(const char* field, const A& a, const A& b) {
    if (d || a == b) return;
    d = std::string(field) + " differs";
  }
  void bits(const char* field, double a, double b) {
    if (d || std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b)) return;
    d = std::string(field) + " differs: " + std::to_string(a) + " vs " + std::to_string(b);
  }
  template <class V>
  void vec(const char* field, const V& a, const V& b) {
    if (d) return;
    if (a.size() != b.size()) {
      d = std::string(field) + " length " + std::to_string(a.size()) + " vs " + std::to_string(b.size());
      return;
    }
    for (Eigen::Index k = 0; k < a.size() && !d; ++k) bits(field, a.data()[k], b.data()[k]);
  }
};

}  // namespace

std::uint64_t chunk_count(const TableShape& s) {
  return s.rows_per_chunk == 0 ? 0 : (s.total_rows + s.rows_per_chunk - 1) / s.rows_per_chunk;
}

// --- generators ----------------------------------------------------------------------------------
template <>
JointStateMsg make_sample(std::uint64_t i, const TableShape&) {
  JointStateMsg m;
  m.robot_id = static_cast<std::uint32_t>(i % 3);
  m.seq = i;
  m.plant_time = static_cast<double>(i) * 1e-3 + value(i, 99);
  m.send_stamp_ns = (i % 2 == 0 ? -1 : 1) * static_cast<std::int64_t>(i * 1'234'567'891ULL) +
                    (i == 1 ? std::numeric_limits<std::int64_t>::max() - 1'234'567'891 : 0);
  m.q = vec<Vec>(i, 1, len_mod(i, 0, kMaxJoints));
  m.qd = vec<Vec>(i, 2, len_mod(i, 3, kMaxJoints));
  return m;
}

template <>
TorqueCommandMsg make_sample(std::uint64_t i, const TableShape&) {
  TorqueCommandMsg m;
  m.robot_id = i % 4 == 3 ? std::numeric_limits<std::uint32_t>::max() : static_cast<std::uint32_t>(i % 4);
  m.seq = i;
  m.state_seq = std::numeric_limits<std::uint64_t>::max() - i;
  m.send_stamp_ns = static_cast<std::int64_t>(i) * 1'000'003;
  m.tau = vec<Vec>(i, 3, len_mod(i, 1, kMaxJoints));
  m.law = law(i);
  return m;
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
ParamEstimateMsg make_sample(std::uint64_t i, const TableShape&) {
  ParamEstimateMsg m;
  m.robot_id = static_cast<std::uint32_t>(i % 2);
  m.seq = i;
  m.t = static_cast<double>(i) * 1e-3;
  m.theta_hat = vec<ParamVec>(i, 4, len_mod(i, 2, kMaxParams));
  m.law = law(i + 1);
  return m;
}

template <>
PlantTruthMsg make_sample(std::uint64_t i, const TableShape&) {
  PlantTruthMsg m;
  m.robot_id = static_cast<std::uint32_t>(i % 3);
  m.seq = i;
  m.t = value(i, 5);
  m.theta = vec<ParamVec>(i, 5, len_mod(i, 5, kMaxParams));
  m.payload_mass = value(i, 6);
  m.q = vec<Vec>(i, 6, len_mod(i, 4, kMaxJoints));
  m.qd = vec<Vec>(i, 7, len_mod(i, 2, kMaxJoints));
  return m;
}

template <>
AdaptationStatusMsg make_sample(std::uint64_t i, const TableShape&) {
  AdaptationStatusMsg m;
  m.robot_id = static_cast<std::uint32_t>(i % 2);
  m.t = value(i, 8);
  m.lyapunov_v = value(i, 9);
  m.theta_error_norm = value(i, 10);
  m.pe_index = value(i, 11);
  m.drift = value(i, 12);
  m.alarms = static_cast<std::uint32_t>(i);  // carries the index (the type has no seq)
  m.alarm_text = text(i, 613, 6000, i % 5 == 0 ? "" : "ALARM ");
  return m;
}

template <>
LinkStatsMsg make_sample(std::uint64_t i, const TableShape&) {
  LinkStatsMsg m;
  m.link = i % 4 == 0 ? "state" : i % 4 == 1 ? "command" : text(i, 41, 120, "link-\u00e9-" + std::to_string(i % 4));
  m.delivered = i;  // carries the index
  m.lost = std::numeric_limits<std::uint64_t>::max() - i;
  m.duplicated = i * i;
  m.reordered = i % 5;
  m.latency_p50_us = value(i, 13);
  m.latency_p90_us = value(i, 14);
  m.latency_p99_us = value(i, 15);
  m.latency_max_us = value(i, 16);
  return m;
}

template <>
HeartbeatMsg make_sample(std::uint64_t i, const TableShape&) {
  HeartbeatMsg m;
  m.service = "svc-" + std::to_string(i % 5);
  m.pid = i % 2 == 0 ? static_cast<std::int32_t>(100000 + i) : std::numeric_limits<std::int32_t>::min();
  m.state = static_cast<ServiceState>(i % 6);
  m.t = value(i, 17);
  m.counter = i;  // carries the index
  m.detail = text(i, 97, 2000, "");
  return m;
}

template <>
ExperimentControlMsg make_sample(std::uint64_t i, const TableShape&) {
  ExperimentControlMsg m;
  m.experiment_id = static_cast<std::uint32_t>(i % 2);
  m.command = static_cast<ExperimentCommand>(i % 3);
  m.scenario = text(i, 211, 600, "deploy/scenarios/case_");
  m.law = law(i + 2);
  m.seed = i;  // carries the index
  return m;
}

// --- index_of / key_of ---------------------------------------------------------------------------
template <> std::uint64_t index_of(const JointStateMsg& s) { return s.seq; }
template <> std::uint64_t index_of(const TorqueCommandMsg& s) { return s.seq; }
template <> std::uint64_t index_of(const ParamEstimateMsg& s) { return s.seq; }
template <> std::uint64_t index_of(const PlantTruthMsg& s) { return s.seq; }
template <> std::uint64_t index_of(const AdaptationStatusMsg& s) { return s.alarms; }
template <> std::uint64_t index_of(const LinkStatsMsg& s) { return s.delivered; }
template <> std::uint64_t index_of(const HeartbeatMsg& s) { return s.counter; }
template <> std::uint64_t index_of(const ExperimentControlMsg& s) { return s.seed; }
template <>
std::uint64_t index_of(const TableChunkMsg& s) {
  // Round-trip chunks start at i·1000; fixed chunks at i·rows_per_chunk (recovered by the caller).
  return s.first_row;
}

template <> std::string key_of(const JointStateMsg& s) { return std::to_string(s.robot_id); }
template <> std::string key_of(const TorqueCommandMsg& s) { return std::to_string(s.robot_id); }
template <> std::string key_of(const ParamEstimateMsg& s) { return std::to_string(s.robot_id); }
template <> std::string key_of(const PlantTruthMsg& s) { return std::to_string(s.robot_id); }
template <> std::string key_of(const AdaptationStatusMsg& s) { return std::to_string(s.robot_id); }
template <> std::string key_of(const LinkStatsMsg& s) { return s.link; }
template <> std::string key_of(const HeartbeatMsg& s) { return s.service; }
template <> std::string key_of(const ExperimentControlMsg& s) { return std::to_string(s.experiment_id); }
template <> std::string key_of(const TableChunkMsg& s) { return std::to_string(s.table_id); }

// --- diff ----------------------------------------------------------------------------------------
template <>
std::optional<std::string> diff(const JointStateMsg& a, const JointStateMsg& b) {
  Cmp c;
  c.eq("robot_id", a.robot_id, b.robot_id);
  c.eq("seq", a.seq, b.seq);
  c.bits("plant_time", a.plant_time, b.plant_time);
  c.eq("send_stamp_ns", a.send_stamp_ns, b.send_stamp_ns);
  c.vec("q", a.q, b.q);
  c.vec("qd", a.qd, b.qd);
  return c.d;
}

template <>
std::optional<std::string> diff(const TorqueCommandMsg& a, const TorqueCommandMsg& b) {
  Cmp c;
  c.eq("robot_id", a.robot_id, b.robot_id);
  c.eq("seq", a.seq, b.seq);
  c.eq("state_seq", a.state_seq, b.state_seq);
  c.eq("send_stamp_ns", a.send_stamp_ns, b.send_stamp_ns);
  c.vec("tau", a.tau, b.tau);
  c.eq("law", a.law, b.law);
  return c.d;
}

template <>
std::optional<std::string> diff(const TableChunkMsg& a, const TableChunkMsg& b) {
  Cmp c;
  c.eq("table_id", a.table_id, b.table_id);
  c.eq("version", a.version, b.version);
  c.eq("first_row", a.first_row, b.first_row);
  c.eq("total_rows", a.total_rows, b.total_rows);
  c.bits("row_period", a.row_period, b.row_period);
  c.eq("n", a.n, b.n);
  c.eq("r", a.r, b.r);
  c.eq("row count", a.rows.size(), b.rows.size());
  for (std::size_t k = 0; k < a.rows.size() && !c.d; ++k) {
    c.bits("rows[].t", a.rows[k].t, b.rows[k].t);
    c.vec("rows[].xd", a.rows[k].xd, b.rows[k].xd);
    c.vec("rows[].vd", a.rows[k].vd, b.rows[k].vd);
    c.vec("rows[].ad", a.rows[k].ad, b.rows[k].ad);
    c.eq("rows[].Wd rows", a.rows[k].Wd.rows(), b.rows[k].Wd.rows());
    c.eq("rows[].Wd cols", a.rows[k].Wd.cols(), b.rows[k].Wd.cols());
    if (!c.d)
      for (Eigen::Index e = 0; e < a.rows[k].Wd.size() && !c.d; ++e)
        c.bits("rows[].Wd", a.rows[k].Wd.data()[e], b.rows[k].Wd.data()[e]);
    if (c.d) *c.d += " at row " + std::to_string(a.first_row + k);
  }
  return c.d;
}

template <>
std::optional<std::string> diff(const ParamEstimateMsg& a, const ParamEstimateMsg& b) {
  Cmp c;
  c.eq("robot_id", a.robot_id, b.robot_id);
  c.eq("seq", a.seq, b.seq);
  c.bits("t", a.t, b.t);
  c.vec("theta_hat", a.theta_hat, b.theta_hat);
  c.eq("law", a.law, b.law);
  return c.d;
}

template <>
std::optional<std::string> diff(const PlantTruthMsg& a, const PlantTruthMsg& b) {
  Cmp c;
  c.eq("robot_id", a.robot_id, b.robot_id);
  c.eq("seq", a.seq, b.seq);
  c.bits("t", a.t, b.t);
  c.vec("theta", a.theta, b.theta);
  c.bits("payload_mass", a.payload_mass, b.payload_mass);
  c.vec("q", a.q, b.q);
  c.vec("qd", a.qd, b.qd);
  return c.d;
}

template <>
std::optional<std::string> diff(const AdaptationStatusMsg& a, const AdaptationStatusMsg& b) {
  Cmp c;
  c.eq("robot_id", a.robot_id, b.robot_id);
  c.bits("t", a.t, b.t);
  c.bits("lyapunov_v", a.lyapunov_v, b.lyapunov_v);
  c.bits("theta_error_norm", a.theta_error_norm, b.theta_error_norm);
  c.bits("pe_index", a.pe_index, b.pe_index);
  c.bits("drift", a.drift, b.drift);
  c.eq("alarms", a.alarms, b.alarms);
  c.eq("alarm_text", a.alarm_text, b.alarm_text);
  return c.d;
}

template <>
std::optional<std::string> diff(const LinkStatsMsg& a, const LinkStatsMsg& b) {
  Cmp c;
  c.eq("link", a.link, b.link);
  c.eq("delivered", a.delivered, b.delivered);
  c.eq("lost", a.lost, b.lost);
  c.eq("duplicated", a.duplicated, b.duplicated);
  c.eq("reordered", a.reordered, b.reordered);
  c.bits("latency_p50_us", a.latency_p50_us, b.latency_p50_us);
  c.bits("latency_p90_us", a.latency_p90_us, b.latency_p90_us);
  c.bits("latency_p99_us", a.latency_p99_us, b.latency_p99_us);
  c.bits("latency_max_us", a.latency_max_us, b.latency_max_us);
  return c.d;
}

template <>
std::optional<std::string> diff(const HeartbeatMsg& a, const HeartbeatMsg& b) {
  Cmp c;
  c.eq("service", a.service, b.service);
  c.eq("pid", a.pid, b.pid);
  c.eq("state", a.state, b.state);
  c.bits("t", a.t, b.t);
  c.eq("counter", a.counter, b.counter);
  c.eq("detail", a.detail, b.detail);
  return c.d;
}

template <>
std::optional<std::string> diff(const ExperimentControlMsg& a, const ExperimentControlMsg& b) {
  Cmp c;
  c.eq("experiment_id", a.experiment_id, b.experiment_id);
  c.eq("command", a.command, b.command);
  c.eq("scenario", a.scenario, b.scenario);
  c.eq("law", a.law, b.law);
  c.eq("seed", a.seed, b.seed);
  return c.d;
}

}  // namespace dcalnet::dds::probe
