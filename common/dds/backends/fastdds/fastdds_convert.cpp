#include "fastdds_convert.hpp"

#include <utility>

#include "dds/wire.hpp"

namespace dcalnet::dds::fastdds {
namespace {

constexpr const char* kTooLong = "a vector is longer than its bound (kMaxJoints/kMaxParams)";

template <class V>
void put(const V& v, std::vector<double>& out) {
  out.assign(v.data(), v.data() + v.size());
}

template <class V>
bool get(const std::vector<double>& in, V& out) {
  return wire::assign(out, in.data(), in.size());
}

}  // namespace

const char* to_fast(const JointStateMsg& in, FastType<JointStateMsg>::type& out) {
  out.robot_id(in.robot_id);
  out.seq(in.seq);
  out.plant_time(in.plant_time);
  out.send_stamp_ns(in.send_stamp_ns);
  put(in.q, out.q());
  put(in.qd, out.qd());
  return nullptr;
}

const char* from_fast(const FastType<JointStateMsg>::type& in, JointStateMsg& out) {
  out.robot_id = in.robot_id();
  out.seq = in.seq();
  out.plant_time = in.plant_time();
  out.send_stamp_ns = in.send_stamp_ns();
  return get(in.q(), out.q) && get(in.qd(), out.qd) ? nullptr : kTooLong;
}

const char* to_fast(const TorqueCommandMsg& in, FastType<TorqueCommandMsg>::type& out) {
  out.robot_id(in.robot_id);
  out.seq(in.seq);
  out.state_seq(in.state_seq);
  out.send_stamp_ns(in.send_stamp_ns);
  put(in.tau, out.tau());
  out.law() = in.law;
  return nullptr;
}

const char* from_fast(const FastType<TorqueCommandMsg>::type& in, TorqueCommandMsg& out) {
  out.robot_id = in.robot_id();
  out.seq = in.seq();
  out.state_seq = in.state_seq();
  out.send_stamp_ns = in.send_stamp_ns();
  out.law = in.law();
  return get(in.tau(), out.tau) ? nullptr : kTooLong;
}

const char* to_fast(const TableChunkMsg& in, FastType<TableChunkMsg>::type& out) {
  out.table_id(in.table_id);
  out.version(in.version);
  out.first_row(in.first_row);
  out.total_rows(in.total_rows);
  out.row_period(in.row_period);
  out.n(in.n);
  out.r(in.r);
  out.row_count(static_cast<std::uint32_t>(in.rows.size()));
  // Flatten straight into the generated sequences (moved out and back: capacity is kept).
  wire::FlatRows flat{std::move(out.xd()), std::move(out.vd()), std::move(out.ad()),
                      std::move(out.wd())};
  const char* err = wire::flatten(in, flat);
  out.xd() = std::move(flat.xd);
  out.vd() = std::move(flat.vd);
  out.ad() = std::move(flat.ad);
  out.wd() = std::move(flat.wd);
  return err;
}

const char* from_fast(const FastType<TableChunkMsg>::type& in, TableChunkMsg& out) {
  out.table_id = in.table_id();
  out.version = in.version();
  out.first_row = in.first_row();
  out.total_rows = in.total_rows();
  out.row_period = in.row_period();
  out.n = in.n();
  out.r = in.r();
  return wire::unflatten(in.row_count(), in.xd().data(), in.xd().size(), in.vd().data(),
                         in.vd().size(), in.ad().data(), in.ad().size(), in.wd().data(),
                         in.wd().size(), out);
}

const char* to_fast(const ParamEstimateMsg& in, FastType<ParamEstimateMsg>::type& out) {
  out.robot_id(in.robot_id);
  out.seq(in.seq);
  out.t(in.t);
  put(in.theta_hat, out.theta_hat());
  out.law() = in.law;
  return nullptr;
}

const char* from_fast(const FastType<ParamEstimateMsg>::type& in, ParamEstimateMsg& out) {
  out.robot_id = in.robot_id();
  out.seq = in.seq();
  out.t = in.t();
  out.law = in.law();
  return get(in.theta_hat(), out.theta_hat) ? nullptr : kTooLong;
}

const char* to_fast(const PlantTruthMsg& in, FastType<PlantTruthMsg>::type& out) {
  out.robot_id(in.robot_id);
  out.seq(in.seq);
  out.t(in.t);
  put(in.theta, out.theta());
  out.payload_mass(in.payload_mass);
  put(in.q, out.q());
  put(in.qd, out.qd());
  return nullptr;
}

const char* from_fast(const FastType<PlantTruthMsg>::type& in, PlantTruthMsg& out) {
  out.robot_id = in.robot_id();
  out.seq = in.seq();
  out.t = in.t();
  out.payload_mass = in.payload_mass();
  return get(in.theta(), out.theta) && get(in.q(), out.q) && get(in.qd(), out.qd) ? nullptr
                                                                                  : kTooLong;
}

const char* to_fast(const AdaptationStatusMsg& in, FastType<AdaptationStatusMsg>::type& out) {
  out.robot_id(in.robot_id);
  out.t(in.t);
  out.lyapunov_v(in.lyapunov_v);
  out.theta_error_norm(in.theta_error_norm);
  out.pe_index(in.pe_index);
  out.drift(in.drift);
  out.alarms(in.alarms);
  out.alarm_text() = in.alarm_text;
  return nullptr;
}

const char* from_fast(const FastType<AdaptationStatusMsg>::type& in, AdaptationStatusMsg& out) {
  out.robot_id = in.robot_id();
  out.t = in.t();
  out.lyapunov_v = in.lyapunov_v();
  out.theta_error_norm = in.theta_error_norm();
  out.pe_index = in.pe_index();
  out.drift = in.drift();
  out.alarms = in.alarms();
  out.alarm_text = in.alarm_text();
  return nullptr;
}

const char* to_fast(const LinkStatsMsg& in, FastType<LinkStatsMsg>::type& out) {
  out.link() = in.link;
  out.delivered(in.delivered);
  out.lost(in.lost);
  out.duplicated(in.duplicated);
  out.reordered(in.reordered);
  out.latency_p50_us(in.latency_p50_us);
  out.latency_p90_us(in.latency_p90_us);
  out.latency_p99_us(in.latency_p99_us);
  out.latency_max_us(in.latency_max_us);
  return nullptr;
}

const char* from_fast(const FastType<LinkStatsMsg>::type& in, LinkStatsMsg& out) {
  out.link = in.link();
  out.delivered = in.delivered();
  out.lost = in.lost();
  out.duplicated = in.duplicated();
  out.reordered = in.reordered();
  out.latency_p50_us = in.latency_p50_us();
  out.latency_p90_us = in.latency_p90_us();
  out.latency_p99_us = in.latency_p99_us();
  out.latency_max_us = in.latency_max_us();
  return nullptr;
}

const char* to_fast(const HeartbeatMsg& in, FastType<HeartbeatMsg>::type& out) {
  out.service() = in.service;
  out.pid(in.pid);
  out.state(wire::to_octet(in.state));
  out.t(in.t);
  out.counter(in.counter);
  out.detail() = in.detail;
  return nullptr;
}

const char* from_fast(const FastType<HeartbeatMsg>::type& in, HeartbeatMsg& out) {
  const auto state = wire::service_state_from_octet(in.state());
  if (!state) return "Heartbeat.state is not a ServiceState";
  out.service = in.service();
  out.pid = in.pid();
  out.state = *state;
  out.t = in.t();
  out.counter = in.counter();
  out.detail = in.detail();
  return nullptr;
}

const char* to_fast(const ExperimentControlMsg& in, FastType<ExperimentControlMsg>::type& out) {
  out.experiment_id(in.experiment_id);
  out.command(wire::to_octet(in.command));
  out.scenario() = in.scenario;
  out.law() = in.law;
  out.seed(in.seed);
  return nullptr;
}

const char* from_fast(const FastType<ExperimentControlMsg>::type& in, ExperimentControlMsg& out) {
  const auto command = wire::experiment_command_from_octet(in.command());
  if (!command) return "ExperimentControl.command is not an ExperimentCommand";
  out.experiment_id = in.experiment_id();
  out.command = *command;
  out.scenario = in.scenario();
  out.law = in.law();
  out.seed = in.seed();
  return nullptr;
}

}  // namespace dcalnet::dds::fastdds
