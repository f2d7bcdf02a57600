#pragma once
// dcalnet-monitor — records and watches the run (MonitorCore on DDS).
//
// @system MonitorService
//   telemetry domain
//     in  dcalnet/plant_truth      PlantTruthMsg        QoS `truth` (reliable, keep-last 1000)
//     in  dcalnet/param_estimate   ParamEstimateMsg     QoS `estimate` (reliable, keep-last 1000)
//     in  dcalnet/applied_torque   TorqueCommandMsg     QoS `truth` (reliable, keep-last 1000)
//         Loses nothing at 1 kHz: the listeners only queue (Mailbox of 16384 per topic, drained
//         every 2 ms); in lockstep the plant and the controller wait for acknowledgments every
//         500 samples, so a 1000-deep writer history never overwrites an undelivered sample;
//         in realtime the depth is 1 s. Any gap is still counted (network.json "monitor").
//     in  dcalnet/link_stats       LinkStatsMsg         QoS `telemetry` (the latest per link)
//     in  dcalnet/heartbeat        HeartbeatMsg         QoS `heartbeat`: states, gaps, restarts,
//                                                       and the services' counters (JSON detail)
//     out dcalnet/adaptation_status AdaptationStatusMsg QoS `status`, every 100 rows (0.1 s of plant
//                                                       time) and on each new alarm
//     out dcalnet/param_estimate_latest ParamEstimateMsg QoS `status` (transient-local): every 10th
//                                                       estimate and the last — where a restarted
//                                                       controller resumes Θ̂
//     out dcalnet/heartbeat (ServiceNode)
//   control domain: in dcalnet/experiment_control (ServiceNode)
//   parameters: scenario, law, monitor thresholds (monitor_core.hpp), --out (the run folder).
// Writes into --out: timeseries.csv, analysis.csv, summary.json, scenario.yaml (sim::Recorder,
// the layout of `dcalnet sim`) and network.json. Ready at once (the launcher starts it first);
// finishes when the plant reports done and every row up to its last step is recorded (or 3 s
// after, with what it has), or on Stop — then it writes what it has, marked incomplete.
#include "experiment/experiment.hpp"
#include "svc/options.hpp"

namespace dcalnet::svc {

class MonitorService {
 public:
  MonitorService(const ServiceOptions& o, const experiment::Experiment& e) : o_(o), e_(e) {}
  int run();

 private:
  ServiceOptions o_;
  experiment::Experiment e_;
};

}  // namespace dcalnet::svc
