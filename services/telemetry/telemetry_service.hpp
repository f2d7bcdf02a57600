#pragma once
// dcalnet-telemetry — a live view of a running experiment.
//
// @system TelemetryService
//   telemetry domain (all in, read-only)
//     dcalnet/plant_truth       QoS `truth`      dcalnet/param_estimate  QoS `estimate`
//     dcalnet/applied_torque    QoS `truth`      dcalnet/adaptation_status QoS `status`
//     dcalnet/link_stats        QoS `telemetry`  dcalnet/heartbeat       QoS `heartbeat`
//   control domain: in dcalnet/experiment_control (ServiceNode)
//   out dcalnet/heartbeat (ServiceNode)
//   parameters: scenario (for |e|), --record FILE (every telemetry sample as one JSON line).
// Prints a status line to stdout about once a second (telemetry_core.hpp); runs until Stop or
// SIGINT/SIGTERM.
#include <filesystem>

#include "experiment/experiment.hpp"
#include "svc/options.hpp"

namespace dcalnet::svc {

class TelemetryService {
 public:
  TelemetryService(const ServiceOptions& o, const experiment::Experiment& e, std::filesystem::path record)
      : o_(o), e_(e), record_(std::move(record)) {}
  int run();

 private:
  ServiceOptions o_;
  experiment::Experiment e_;
  std::filesystem::path record_;
};

}  // namespace dcalnet::svc
