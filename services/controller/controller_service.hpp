#pragma once
// dcalnet-controller — the adaptive controller as a service (ControllerCore on DDS).
//
// @system ControllerService
//   control domain
//     in  dcalnet/dcal_table      TableChunkMsg     QoS `table_window` (reliable, transient-local,
//                                 keep-last H chunks): the planner's streamed table, id = hash of
//                                 the scenario, held in a TableWindow of H chunks (rows at their
//                                 real size, released as the run moves on: loop/table_stream.hpp).
//                                 Ready once it holds 2 chunks and 2 s of rows (or the table) from
//                                 its first row. A lockstep state whose row has not arrived waits for it (the
//                                 controller's ServiceStats then names that row at once in
//                                 progress_row: the planner's cue);
//                                 in realtime the nearest row is used and counted (missing_rows).
//     in  dcalnet/joint_state     JointStateMsg     QoS `control_state` (deadline 5 ms), 1 kHz;
//                                 the experiment's state link is emulated here (realtime: delays,
//                                 losses, duplicates through ImpairedReader; lockstep: losses and
//                                 duplicates only — the plant applies the delays in steps).
//     out dcalnet/torque_command  TorqueCommandMsg  QoS `control_command`, one per state
//                                 (state_seq = its seq; empty τ = "state dropped", lockstep) plus
//                                 hold/damping commands of the missing-state policy (realtime).
//     in  dcalnet/experiment_control (ServiceNode)
//   telemetry domain
//     out dcalnet/param_estimate  ParamEstimateMsg  QoS `estimate` (reliable, keep-last 1000),
//                                 one per answered state, posted after its command to an Outbox
//                                 (svc/outbox.hpp: its own thread writes, and in lockstep waits
//                                 for acknowledgments every 500): the Θ̂ that state's τ used.
//     in  dcalnet/param_estimate_latest  QoS `status` (transient-local): the monitor's copy of
//                                 the newest Θ̂, read once at start — a restarted controller
//                                 resumes from it (else Θ̂(0)).
//     out dcalnet/link_stats      LinkStatsMsg      QoS `telemetry`, link "state", every second
//                                 and after the last state.
//     out dcalnet/heartbeat (ServiceNode); t = plant time of the last state answered.
//     out dcalnet/service_stats (ServiceNode) QoS `status`: the `controller` section (answered,
//                                 dropped, deadline misses, ...; progress_row = the planner's
//                                 measure of progress), every second, when a lockstep state
//                                 waits for its row, after the last state and after the stop.
//   parameters: experiment law, scenario gains/Θ̂(0)/control_period, controller policy
//     (hold_periods, damping, state_deadline_s: see controller_core.hpp), links.state, seed.
// Loop path (--loop-path): `callback` (default) answers each state in the reader's callback —
//   no thread hand-off between the state's arrival and its command; `thread` queues the state
//   for the service thread, which answers it (one hand-off more; kept to measure the difference).
// Modes: realtime — each state is answered as the link releases it (on arrival when the link
//   delays nothing, else from the link's release thread); the service thread runs the
//   missing-state policy once a period. Lockstep — each state is answered at once, a state the
//   emulator dropped with an empty command (the plant then does not wait for a timeout).
// Restart: a controller that finds the run already started (Start is transient-local) resumes
//   Θ̂ from the monitor's latest estimate and watches --resume-warmup seconds (default 0.1) of
//   states before its first torque, so that its reference model does not start from a disturbed
//   measurement (controller_core.hpp); meanwhile it answers with empty commands.
// Fault injection (tests): --fail-after-states N exits abnormally (code 1, no cleanup) after N answers.
#include <cstdint>
#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "dds/link.hpp"
#include "linkemu/link_emulator.hpp"
#include "linkemu/link_stats.hpp"
#include "loop/controller_core.hpp"
#include "loop/table_stream.hpp"
#include "svc/lifecycle.hpp"
#include "svc/mailbox.hpp"
#include "svc/outbox.hpp"

namespace dcalnet::svc {

struct ControllerFaults {
  std::uint64_t fail_after_states = 0;  ///< 0 = never
  double resume_warmup_s = 0.1;         ///< restart warm-up (see above); 0 = none
};

/// Where a state is answered (see above).
enum class LoopPath { Callback, Thread };

class ControllerService final : public Lifecycle {
 public:
  ControllerService(ServiceNode& node, ControllerFaults faults, LoopPath path);
  ~ControllerService() override;

  void on_configure() override;
  std::string waiting_for() override;
  std::chrono::milliseconds late_join_window() const override { return std::chrono::milliseconds(200); }
  void on_activate(bool late_join) override;
  Update on_update() override;
  void publish_stats() override;
  std::string on_deactivate(bool finished) override;
  void on_shutdown() override;

 private:
  void on_state(const dds::JointStateMsg& st);        ///< with m_ held: the link, then answer()
  void answer(const dds::JointStateMsg& st);          ///< with m_ held
  void answer_dropped(std::uint64_t seq);             ///< with m_ held (lockstep)
  void send_command();                                ///< with m_ held
  void silence_tick();                                ///< with m_ held (realtime)
  void publish_stats_locked();
  void on_chunk(const dds::TableChunkMsg& c);   ///< with m_ held
  void fill_row(std::uint64_t k, TableRow& row); ///< the core's row source, with m_ held
  dds::ServiceStatsMsg stats_msg() const;      ///< with m_ held: the controller's section
  bool plant_matched() const;

  ServiceNode& node_;
  const experiment::Experiment& e_;
  ControllerFaults faults_;
  LoopPath path_;
  bool lockstep_;
  std::uint64_t steps_;
  std::uint32_t table_id_;
  std::int64_t period_ns_;
  std::uint64_t max_seq_jump_;  ///< 10 s of steps: beyond the newest state, a seq is foreign

  std::mutex m_;  ///< the answer path (a DDS callback) vs. the service thread: everything below
  std::shared_ptr<const model::ArmModel> arm_;
  std::unique_ptr<loop::ControllerCore> core_;
  loop::TableStreamPlan plan_;
  loop::TableWindow window_;
  bool window_ready_ = false;   ///< the first look-ahead arrived (then the core reads the window)
  std::string table_problem_;
  std::optional<dds::JointStateMsg> pending_;  ///< lockstep: a state waiting for its row
  std::uint64_t rows_missing_ = 0;             ///< realtime: states answered with a nearby row
  std::uint64_t progress_row_ = 0;             ///< the row answered last or waited for (planner's cue)
  std::optional<dds::ParamEstimateMsg> latest_;

  std::unique_ptr<dds::Reader<dds::TableChunkMsg>> table_reader_;
  std::unique_ptr<dds::Reader<dds::ParamEstimateMsg>> latest_reader_;
  std::unique_ptr<dds::Writer<dds::TorqueCommandMsg>> cmd_writer_;
  std::unique_ptr<dds::Writer<dds::ParamEstimateMsg>> est_writer_;
  std::unique_ptr<dds::Writer<dds::LinkStatsMsg>> stats_writer_;
  std::unique_ptr<dds::Reader<dds::JointStateMsg>> raw_states_;  ///< lockstep
  std::unique_ptr<dds::ImpairedReader<dds::JointStateMsg>> states_;  ///< realtime
  std::unique_ptr<Outbox<dds::ParamEstimateMsg>> est_out_;  ///< after its writer: goes first
  std::optional<linkemu::LinkEmulator> twin_;  ///< lockstep: the state link's per-seq fates
  linkemu::LinkStatsCollector lockstep_stats_;
  Mailbox<dds::JointStateMsg> inbox_{1024};    ///< LoopPath::Thread

  dds::TorqueCommandMsg cmd_;
  dds::ParamEstimateMsg est_;
  std::uint64_t answers_ = 0, network_lost_ = 0, dds_deadline_missed_ = 0, foreign_ = 0;
  std::atomic<std::uint64_t> foreign_experiment_{0};  ///< lockstep: another experiment's states, dropped
  std::uint64_t next_seq_ = 0;  ///< lockstep: the next state expected (gaps = lost on the wire)
  bool have_seq_ = false;
  bool active_ = false;         ///< between the first state and the last: deadline events count
  bool finished_ = false;       ///< answered the run's last state
  bool closed_ = false;         ///< deactivated: states are no longer answered
  std::int64_t last_arrival_ns_ = 0;
  std::int64_t next_tick_ns_ = 0;
};

}  // namespace dcalnet::svc
