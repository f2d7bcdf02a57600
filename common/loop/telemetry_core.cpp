#include "loop/telemetry_core.hpp"

#include <cstdio>

#include "dds/json.hpp"

namespace dcalnet::loop {
namespace {
template <class V>
std::vector<double> as_vec(const V& v) {
  std::vector<double> out(static_cast<std::size_t>(v.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i) out[static_cast<std::size_t>(i)] = v[i];
  return out;
}
}  // namespace

const char* to_string(dds::ServiceState s) {
  switch (s) {
    case dds::ServiceState::Starting: return "Starting";
    case dds::ServiceState::Ready: return "Ready";
    case dds::ServiceState::Running: return "Running";
    case dds::ServiceState::Stopping: return "Stopping";
    case dds::ServiceState::Stopped: return "Stopped";
    case dds::ServiceState::Failed: return "Failed";
  }
  return "?";
}

TelemetryView::TelemetryView(const scenario::Scenario& s)
    : s_(s), traj_(trajectory::make_trajectory(s.trajectory, scenario::kScaraJoints)) {}

void TelemetryView::on_truth(const dds::PlantTruthMsg& m) {
  truth_ = m;
  traj_->sample(static_cast<double>(m.seq) * s_.control_period, des_);
  if (des_.xd.size() == m.q.size()) e_norm_ = (m.q - des_.xd).norm();
}

void TelemetryView::on_estimate(const dds::ParamEstimateMsg& m) { est_ = m; }

std::optional<double> TelemetryView::theta_error() const {
  if (!truth_ || !est_ || truth_->theta.size() != est_->theta_hat.size()) return std::nullopt;
  return (est_->theta_hat - truth_->theta).norm();
}

std::string TelemetryView::status_line() const {
  char buf[512];
  std::string line;
  const double t = truth_ ? truth_->t : 0.0;
  const auto te = theta_error();
  std::snprintf(buf, sizeof buf, "t=%8.3f s  |e|=%.4f rad  |Θ~|=%s", t, e_norm_,
                te ? std::to_string(*te).substr(0, 6).c_str() : "-");
  line += buf;
  if (status_) {
    std::snprintf(buf, sizeof buf, "  V=%.4g  PE=%.3g  alarms=0x%x", status_->lyapunov_v, status_->pe_index,
                  status_->alarms);
    line += buf;
  } else {
    line += "  V=-  PE=-  alarms=-";
  }
  if (const auto it = links_.find("loop"); it != links_.end()) {
    std::snprintf(buf, sizeof buf, "  loop p50/p99=%.0f/%.0f us  lost=%llu", it->second.latency_p50_us,
                  it->second.latency_p99_us, static_cast<unsigned long long>(it->second.lost));
    line += buf;
  } else {
    line += "  loop -";
  }
  if (plant_) {
    std::snprintf(buf, sizeof buf, "  hold/safe=%llu/%llu  rejected=%llu",
                  static_cast<unsigned long long>(plant_->hold_steps),
                  static_cast<unsigned long long>(plant_->safe_hold_steps),
                  static_cast<unsigned long long>(plant_->rejected.total));
    line += buf;
  }
  if (controller_) {
    std::snprintf(buf, sizeof buf, "  misses=%llu",
                  static_cast<unsigned long long>(controller_->deadline_misses + controller_->dds_deadline_missed));
    line += buf;
  }
  if (!states_.empty()) {
    line += "  [";
    bool first = true;
    for (const auto& [name, st] : states_) {
      if (!first) line += ' ';
      first = false;
      line += name + ":" + to_string(st);
    }
    line += "]";
  }
  if (status_ && !status_->alarm_text.empty()) line += "  ! " + status_->alarm_text;
  return line;
}

nlohmann::json to_json(const dds::PlantTruthMsg& m) {
  return {{"topic", "plant_truth"}, {"robot_id", m.robot_id}, {"seq", m.seq}, {"t", m.t},
          {"theta", as_vec(m.theta)}, {"payload_mass", m.payload_mass}, {"q", as_vec(m.q)},
          {"qd", as_vec(m.qd)}};
}
nlohmann::json to_json(const dds::ParamEstimateMsg& m) {
  return {{"topic", "param_estimate"}, {"robot_id", m.robot_id}, {"seq", m.seq}, {"t", m.t},
          {"theta_hat", as_vec(m.theta_hat)}, {"law", m.law}};
}
nlohmann::json to_json(const dds::TorqueCommandMsg& m, const char* topic) {
  return {{"topic", topic}, {"robot_id", m.robot_id}, {"seq", m.seq}, {"state_seq", m.state_seq},
          {"send_stamp_ns", m.send_stamp_ns}, {"tau", as_vec(m.tau)}, {"law", m.law}};
}
nlohmann::json to_json(const dds::AdaptationStatusMsg& m) {
  return {{"topic", "adaptation_status"}, {"robot_id", m.robot_id}, {"t", m.t},
          {"lyapunov_v", m.lyapunov_v}, {"theta_error_norm", m.theta_error_norm}, {"pe_index", m.pe_index},
          {"drift", m.drift}, {"alarms", m.alarms}, {"alarm_text", m.alarm_text}};
}
nlohmann::json to_json(const dds::LinkStatsMsg& m) {
  return {{"topic", "link_stats"}, {"link", m.link}, {"delivered", m.delivered}, {"lost", m.lost},
          {"duplicated", m.duplicated}, {"reordered", m.reordered}, {"latency_p50_us", m.latency_p50_us},
          {"latency_p90_us", m.latency_p90_us}, {"latency_p99_us", m.latency_p99_us},
          {"latency_max_us", m.latency_max_us}};
}
nlohmann::json to_json(const dds::HeartbeatMsg& m) {
  return {{"topic", "heartbeat"}, {"service", m.service}, {"pid", m.pid}, {"state", to_string(m.state)},
          {"t", m.t}, {"counter", m.counter}, {"detail", m.detail},
          {"experiment_id", m.experiment_id}, {"experiment", m.experiment}};
}
nlohmann::json to_json(const dds::ServiceStatsMsg& m) {
  nlohmann::json j = m;  // the generated JSON (dds/json.hpp)
  j["topic"] = "service_stats";
  return j;
}

}  // namespace dcalnet::loop
