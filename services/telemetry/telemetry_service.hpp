#pragma once
// dcalnet-telemetry — a live view of a running experiment.
//
// @system TelemetryService
//   telemetry domain (all in, read-only)
//     dcalnet/plant_truth       QoS `truth`      dcalnet/param_estimate  QoS `estimate`
//     dcalnet/applied_torque    QoS `truth`      dcalnet/adaptation_status QoS `status`
//     dcalnet/link_stats        QoS `telemetry`  dcalnet/heartbeat       QoS `heartbeat`
//     dcalnet/service_stats     QoS `status` (the services' counters: plant hold/rejected,
//                               controller deadline misses in the status line)
//   control domain: in dcalnet/experiment_control (ServiceNode)
//   out dcalnet/heartbeat, dcalnet/service_stats (no section: its pid, rss) (ServiceNode)
//   parameters: scenario (for |e|), --record FILE (every telemetry sample as one JSON line).
// Prints a status line to stdout about once a second (telemetry_core.hpp); runs until Stop or
// SIGINT/SIGTERM.
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "loop/telemetry_core.hpp"
#include "svc/lifecycle.hpp"

namespace dcalnet::svc {

class TelemetryService final : public Lifecycle {
 public:
  TelemetryService(ServiceNode& node, std::filesystem::path record)
      : node_(node), record_(std::move(record)) {}
  ~TelemetryService() override { on_shutdown(); }

  void on_configure() override;
  Update on_update() override;
  /// No counters of its own: the sample carries its pid and memory.
  void publish_stats() override {
    dds::ServiceStatsMsg m;
    node_.publish_stats(m);
  }
  std::string on_deactivate(bool finished) override;
  void on_shutdown() override;

 private:
  void write(const nlohmann::json& j);  ///< with m_ held

  ServiceNode& node_;
  std::filesystem::path record_;
  std::mutex m_;  ///< the listeners vs. the service thread: view_, rec_, samples_
  std::optional<loop::TelemetryView> view_;
  std::ofstream rec_;
  std::uint64_t samples_ = 0;
  std::unique_ptr<dds::Reader<dds::PlantTruthMsg>> truth_r_;
  std::unique_ptr<dds::Reader<dds::ParamEstimateMsg>> est_r_;
  std::unique_ptr<dds::Reader<dds::TorqueCommandMsg>> applied_r_;
  std::unique_ptr<dds::Reader<dds::AdaptationStatusMsg>> status_r_;
  std::unique_ptr<dds::Reader<dds::LinkStatsMsg>> links_r_;
  std::unique_ptr<dds::Reader<dds::HeartbeatMsg>> hb_r_;
  std::unique_ptr<dds::Reader<dds::ServiceStatsMsg>> stats_r_;
};

}  // namespace dcalnet::svc
