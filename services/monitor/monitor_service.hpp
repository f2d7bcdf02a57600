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
//     in  dcalnet/heartbeat        HeartbeatMsg         QoS `heartbeat`: states, gaps, restarts
//     in  dcalnet/service_stats    ServiceStatsMsg      QoS `status`: the services' counters (into
//                                                       network.json); the plant's final ones say
//                                                       how many steps it did (this experiment's only)
//     out dcalnet/adaptation_status AdaptationStatusMsg QoS `status`, every 100 rows (0.1 s of plant
//                                                       time) and on each new alarm
//     out dcalnet/param_estimate_latest ParamEstimateMsg QoS `status` (transient-local): every 10th
//                                                       estimate and the last — where a restarted
//                                                       controller resumes Θ̂
//     out dcalnet/heartbeat (ServiceNode)
//     out dcalnet/service_stats (ServiceNode): the `monitor` section (rows, estimates, carried /
//                                                       missing / late samples, alarms) every second
//                                                       and after the stop
//   control domain: in dcalnet/experiment_control (ServiceNode)
//   parameters: scenario, law, monitor thresholds (monitor_core.hpp), --out (the run folder).
// Writes into --out: timeseries.csv, analysis.csv, summary.json, scenario.yaml (sim::Recorder,
// the layout of `dcalnet sim`) and network.json. The CSVs are written as the rows come (as
// .partial until the end) and flushed every 0.5 s, so a SIGKILLed monitor or launcher loses at
// most the last second; memory does not grow with the run (no in-memory trace). Ready at once (the launcher starts it first)
// and records from then on; finishes when the plant reports done (heartbeat Stopped "done" and its
// final ServiceStats: steps_done) and every row up to its last step is recorded (or 3 s after the
// "done", with what it has), or on Stop — then it writes what it has, marked incomplete.
// Restarted (a record of this run already in --out): it continues that record, never truncates
// it — the previous life's rows are recorded again from the file (MonitorCore), then it joins the
// running loop at the first step all its topics gave it (volatile topics: from the current step);
// the steps in between are the record's gap, reported exactly (network.json monitor.gaps,
// summary.json / launcher.json "record": [from, to) plant steps; rows + gap rows = steps done).
// A resumed life creates its adaptation_status writer only once joined (the lockstep plant waits
// only for a matched one).
#include <atomic>
#include <chrono>
#include <filesystem>
#include <memory>
#include <string>

#include "loop/monitor_core.hpp"
#include "svc/lifecycle.hpp"
#include "svc/mailbox.hpp"

namespace dcalnet::svc {

class MonitorService final : public Lifecycle {
 public:
  MonitorService(ServiceNode& node, std::filesystem::path out);
  ~MonitorService() override { on_shutdown(); }

  void on_configure() override;
  void on_ready_poll() override { watch(); }
  Update on_update() override;
  void publish_stats() override;
  std::string on_deactivate(bool finished) override;
  void on_shutdown() override;

 private:
  static constexpr std::size_t kQueue = 16384;
  /// The record reaches the files at least this often (≤ 1 s lost when SIGKILLed, with margin
  /// for a late wake-up of the service thread).
  static constexpr double kFlushPeriodS = 0.5;
  void drain();  ///< every queued sample into the core
  void watch();  ///< drain, rows, status, heartbeat gaps
  void write_status();  ///< a due status (a resumed life: once joined, its writer created then)
  double wall() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }

  ServiceNode& node_;
  const experiment::Experiment& e_;
  std::filesystem::path out_;
  std::unique_ptr<loop::MonitorCore> core_;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();

  Mailbox<dds::PlantTruthMsg> truths_{kQueue};
  Mailbox<dds::ParamEstimateMsg> estimates_{kQueue};
  Mailbox<dds::TorqueCommandMsg> applied_{kQueue};
  Mailbox<dds::LinkStatsMsg> links_{256};
  Mailbox<dds::HeartbeatMsg> beats_{1024};
  Mailbox<dds::ServiceStatsMsg> stats_{1024};
  std::unique_ptr<dds::Reader<dds::PlantTruthMsg>> truth_r_;
  std::unique_ptr<dds::Reader<dds::ParamEstimateMsg>> est_r_;
  std::unique_ptr<dds::Reader<dds::TorqueCommandMsg>> applied_r_;
  std::unique_ptr<dds::Reader<dds::LinkStatsMsg>> links_r_;
  std::unique_ptr<dds::Reader<dds::HeartbeatMsg>> hb_r_;
  std::unique_ptr<dds::Reader<dds::ServiceStatsMsg>> stats_r_;
  std::unique_ptr<dds::Writer<dds::AdaptationStatusMsg>> status_w_;
  std::unique_ptr<dds::Writer<dds::ParamEstimateMsg>> latest_w_;
  std::atomic<std::uint64_t> lost_events_{0};  ///< DDS SampleLost on the truth reader
  std::atomic<std::uint64_t> foreign_experiment_{0};  ///< samples of another experiment (robot_id), dropped

  dds::PlantTruthMsg tm_;
  dds::ParamEstimateMsg em_, last_em_;
  dds::TorqueCommandMsg am_;
  dds::LinkStatsMsg lm_;
  dds::HeartbeatMsg hm_;
  dds::ServiceStatsMsg sm_;
  bool done_beat_ = false;  ///< the plant's heartbeat said Stopped "done"
  bool plant_done_ = false, have_est_ = false, complete_ = false;
  double plant_done_at_ = 0.0, next_hb_check_ = 0.0, next_flush_ = 0.0;
  std::uint64_t est_count_ = 0;
  std::uint64_t target_ = 0;  ///< rows to record: the plant's steps
  std::string reason_;        ///< why the record is incomplete ("" = it is not)
};

}  // namespace dcalnet::svc
