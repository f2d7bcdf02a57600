#pragma once
// TelemetryView: the telemetry service without DDS — keeps the newest sample of every telemetry
// topic, formats the one-line live status, and turns samples into JSON lines for --record.
//   status line: t, |e| (true position error against the trajectory at that step), |Θ̃|, V, PE,
//   alarms, loop latency p50/p99, lost (states the plant saw unanswered), the plant's hold /
//   safe-hold steps and rejected commands and the controller's deadline misses (their
//   ServiceStats), services' states.
#include <map>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "dds/messages.hpp"
#include "scenario/scenario.hpp"
#include "trajectory/trajectory.hpp"

namespace dcalnet::loop {

class TelemetryView {
 public:
  explicit TelemetryView(const scenario::Scenario& s);

  void on_truth(const dds::PlantTruthMsg& m);
  void on_estimate(const dds::ParamEstimateMsg& m);
  void on_status(const dds::AdaptationStatusMsg& m) { status_ = m; }
  void on_link_stats(const dds::LinkStatsMsg& m) { links_[m.link] = m; }
  void on_heartbeat(const dds::HeartbeatMsg& m) { states_[m.service] = m.state; }
  void on_stats(const dds::ServiceStatsMsg& m) {
    if (m.plant) plant_ = *m.plant;
    if (m.controller) controller_ = *m.controller;
  }

  /// e.g. "t=   3.214 s  |e|=0.0123 rad  |Θ~|=1.234  V=0.0123  PE=0.00120  alarms=0x0  loop p50/p99=250/1055 us
  ///       lost=0  hold/safe=3/0  rejected=0  misses=0
  ///       [controller:Running monitor:Running plant:Running planner:Running]"
  std::string status_line() const;
  double e_norm() const { return e_norm_; }
  std::optional<double> theta_error() const;

 private:
  scenario::Scenario s_;
  std::unique_ptr<trajectory::Trajectory> traj_;
  trajectory::DesiredSample des_;
  std::optional<dds::PlantTruthMsg> truth_;
  std::optional<dds::ParamEstimateMsg> est_;
  std::optional<dds::AdaptationStatusMsg> status_;
  std::map<std::string, dds::LinkStatsMsg> links_;
  std::map<std::string, dds::ServiceState> states_;
  std::optional<dds::PlantStats> plant_;
  std::optional<dds::ControllerStats> controller_;
  double e_norm_ = 0.0;
};

/// One JSON object per sample, {"topic": "...", ...fields}; what --record writes one per line.
nlohmann::json to_json(const dds::PlantTruthMsg& m);
nlohmann::json to_json(const dds::ParamEstimateMsg& m);
nlohmann::json to_json(const dds::TorqueCommandMsg& m, const char* topic);
nlohmann::json to_json(const dds::AdaptationStatusMsg& m);
nlohmann::json to_json(const dds::LinkStatsMsg& m);
nlohmann::json to_json(const dds::HeartbeatMsg& m);
/// {"topic": "service_stats", ...the sample's fields (dds/json.hpp)}.
nlohmann::json to_json(const dds::ServiceStatsMsg& m);
const char* to_string(dds::ServiceState s);

}  // namespace dcalnet::loop
