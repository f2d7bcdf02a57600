#pragma once
// dcalnet-plant — the simulated SCARA as a service (PlantCore on DDS).
//
// @system PlantService
//   control domain
//     out dcalnet/joint_state     JointStateMsg     QoS `control_state`, one per step k: the
//                                 measured (disturbed) q, q̇ at plant time k·period.
//     in  dcalnet/torque_command  TorqueCommandMsg  QoS `control_command`; realtime: through the
//                                 command-link impairment (ImpairedReader, delays in seconds);
//                                 lockstep: the link's per-seq fate applied here (plant_core.hpp).
//     in  dcalnet/experiment_control (ServiceNode)
//   telemetry domain
//     out dcalnet/plant_truth     PlantTruthMsg     QoS `truth` (reliable, keep-last 1000), per step:
//                                 true q, q̇, Θ(t), payload.
//     out dcalnet/applied_torque  TorqueCommandMsg  QoS `truth`, per step: seq = k, state_seq = the
//                                 state the applied command answered, τ after the drives'
//                                 saturation (scenario arm.torque_limit),
//                                 law = "cmd" | "hold" | "safe_hold".
//         Both go through an Outbox (svc/outbox.hpp: its own thread writes) after the step's
//         joint_state: off the loop's critical path.
//     in  dcalnet/adaptation_status AdaptationStatusMsg QoS `status`: lockstep flow control (below).
//     out dcalnet/link_stats      LinkStatsMsg      QoS `telemetry`, every second and at the end:
//                                 "command" (what arrived of the controller's commands, one-way
//                                 latency) and "loop" (state k sent → command answering k arrived:
//                                 delivered = states answered, lost = never answered within
//                                 max_command_age_steps, reordered = late: arrived after step k+1).
//     out dcalnet/heartbeat (ServiceNode): t = plant time; at the end Stopped "done" (after
//                                 the final ServiceStats), then waits for Stop.
//     out dcalnet/service_stats (ServiceNode) QoS `status`: the `plant` section (steps, applied/
//                                 hold/safe-hold steps, rejected commands, loop latency, ...)
//                                 every second and after the stop (final_sample: steps_done is
//                                 what the monitor records up to).
//   parameters: scenario (arm, payload, disturbances, q0, control_period, plant_substep,
//     duration), plant policy (max_command_age_steps, safe_hold_after,
//     safe_hold_damping, lockstep_timeout_s), links.command (+ links.state for lockstep delays), seed.
// Modes:
//   realtime — ticks on CLOCK_MONOTONIC absolute deadlines (clock_nanosleep) at the control rate;
//     step k: measure → publish state k and truth k → take the commands that arrived → apply the
//     newest valid one (zero-order hold) → publish applied k → advance. A command answering k thus
//     applies from tick k+1 (one period of transport + computation delay).
//   lockstep — virtual time: publish state k, wait for the command answering k (or
//     lockstep_timeout_s → declared lost, previous command held), offer it with its emulated fate,
//     apply, advance. Unimpaired, this is the in-process loop's exact call sequence (bit-identical
//     to `dcalnet sim`). Loop path (--loop-path): `callback` (default) completes step k and
//     publishes state k+1 inside the command reader's callback (no thread hand-off; the service
//     thread only watches the timeout); `thread` queues the command for the service thread.
//     Nothing lost at any speed: a step begins only while the plant is less than
//     (truth history depth − 2 × monitor status_every) steps ahead of the rows the monitor
//     reports recorded (its adaptation_status), so the telemetry writers' keep-last histories
//     never overwrite a sample the monitor has not received (the controller's estimates follow
//     the plant's steps). Without a monitor, or after lockstep_timeout_s without progress
//     (warned), the plant goes on.
// Ends after the scenario's steps (or when the state leaves analysis::DivergenceBound).
#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "analysis/sample.hpp"
#include "dds/link.hpp"
#include "linkemu/link_emulator.hpp"
#include "linkemu/link_stats.hpp"
#include "loop/plant_core.hpp"
#include "svc/lifecycle.hpp"
#include "svc/mailbox.hpp"
#include "svc/outbox.hpp"

namespace dcalnet::svc {

class PlantService final : public Lifecycle {
 public:
  /// callback_path: lockstep steps in the command callback (see above); false: on the service thread.
  PlantService(ServiceNode& node, bool callback_path);
  ~PlantService() override;

  void on_configure() override;
  std::string waiting_for() override;
  void on_activate(bool late_join) override;
  Update on_update() override;
  void publish_stats() override;
  std::string on_deactivate(bool finished) override;
  bool lingers() const override { return true; }
  void on_shutdown() override;

 private:
  // All with m_ held.
  void begin_step();                                   ///< measure, publish state k (+ truth k)
  void offer(const dds::TorqueCommandMsg& c, std::int64_t arrival_ns);
  void complete_step();                                ///< apply, publish applied k, advance, next
  void on_command(const dds::TorqueCommandMsg& c, std::int64_t arrival_ns);  ///< lockstep
  void realtime_tick();
  bool done() const { return k_ >= steps_ || diverged_.has_value(); }
  /// Lockstep flow control: step k_ may begin (the monitor is close enough behind, or absent).
  bool may_begin() const;
  void next_step();  ///< lockstep: begin step k_ now, or mark it gated
  dds::ServiceStatsMsg stats_msg() const;  ///< with m_ held: the plant's section

  ServiceNode& node_;
  const experiment::Experiment& e_;
  bool callback_path_;
  bool lockstep_;
  std::uint64_t steps_;
  std::int64_t period_ns_;
  std::chrono::nanoseconds timeout_;

  mutable std::mutex m_;  ///< the step (command callback) vs. the service thread: all below
  std::condition_variable cv_;  ///< a step completed
  std::shared_ptr<const model::ArmModel> arm_;
  std::unique_ptr<loop::PlantCore> core_;
  std::unique_ptr<loop::LoopMonitor> loop_;
  linkemu::LinkStatsCollector lockstep_cmd_stats_;
  std::optional<linkemu::LinkEmulator> state_fate_, cmd_fate_;
  linkemu::TimeBase step_base_;
  Mailbox<dds::TorqueCommandMsg> inbox_{1024};

  std::unique_ptr<dds::Writer<dds::JointStateMsg>> state_writer_;
  std::unique_ptr<dds::Writer<dds::PlantTruthMsg>> truth_writer_;
  std::unique_ptr<dds::Writer<dds::TorqueCommandMsg>> applied_writer_;
  std::unique_ptr<dds::Writer<dds::LinkStatsMsg>> stats_writer_;
  std::unique_ptr<dds::Reader<dds::TorqueCommandMsg>> plain_cmds_;              ///< lockstep
  std::unique_ptr<dds::ImpairedReader<dds::TorqueCommandMsg>> impaired_cmds_;  ///< realtime
  std::unique_ptr<dds::Reader<dds::AdaptationStatusMsg>> status_r_;           ///< lockstep
  std::unique_ptr<Outbox<dds::PlantTruthMsg>> truth_out_;         ///< after the writers: goes first
  std::unique_ptr<Outbox<dds::TorqueCommandMsg>> applied_out_;

  dds::JointStateMsg st_;
  dds::PlantTruthMsg truth_;
  dds::TorqueCommandMsg applied_, c_;
  analysis::Sample smp_;
  std::uint64_t k_ = 0;            ///< the step in progress (state k published, awaiting its answer)
  bool answered_ = false;          ///< lockstep: the answer to state k arrived
  bool closed_ = false;            ///< deactivated: commands are no longer taken
  std::int64_t step_start_ns_ = 0; ///< lockstep: when state k was published (steady)
  bool gated_ = false;             ///< lockstep: step k_ waits for the monitor
  std::int64_t gated_since_ns_ = 0;
  std::uint64_t gate_waits_ = 0, gate_timeouts_ = 0;
  std::atomic<std::uint64_t> recorded_{0};  ///< rows the monitor reported recorded (its callback)
  std::atomic<std::uint64_t> foreign_experiment_{0};  ///< samples of another experiment (robot_id), dropped
  std::uint64_t lead_ = 0;         ///< steps the plant may run ahead of them
  std::int64_t t0_ns_ = 0;         ///< realtime: tick 0
  std::uint64_t overruns_ = 0;
  std::optional<std::string> diverged_;
};

}  // namespace dcalnet::svc
