#pragma once
// dcalnet-controller — the adaptive controller as a service (ControllerCore on DDS).
//
// @system ControllerService
//   control domain
//     in  dcalnet/dcal_table      TableChunkMsg     QoS `table` (reliable, transient-local,
//                                 keep-all): the planner's table, id = hash of the scenario; the
//                                 controller is Ready only once every row of that id arrived.
//     in  dcalnet/joint_state     JointStateMsg     QoS `control_state` (deadline 5 ms), 1 kHz,
//                                 through the experiment's state-link impairment (ImpairedReader).
//     out dcalnet/torque_command  TorqueCommandMsg  QoS `control_command`, one per state
//                                 (state_seq = its seq; empty τ = "state dropped", lockstep) plus
//                                 hold/damping commands of the missing-state policy (realtime).
//     in  dcalnet/experiment_control (ServiceNode)
//   telemetry domain
//     out dcalnet/param_estimate  ParamEstimateMsg  QoS `estimate` (reliable, keep-last 1000),
//                                 one per answered state: the Θ̂ that state's τ used.
//     in  dcalnet/param_estimate_latest  QoS `status` (transient-local): the monitor's copy of
//                                 the newest Θ̂, read once at start — a restarted controller
//                                 resumes from it (else Θ̂(0)).
//     out dcalnet/link_stats      LinkStatsMsg      QoS `telemetry`, link "state", every second
//                                 and after the last state.
//     out dcalnet/heartbeat (ServiceNode); detail = counters as JSON while running.
//   parameters: experiment law, scenario gains/Θ̂(0)/control_period, controller policy
//     (hold_periods, damping, state_deadline_s: see controller_core.hpp), links.state, seed.
// Modes: realtime — each state is answered as the link releases it (release thread), and the
//   main loop runs the missing-state policy once a period; lockstep — the main loop waits for
//   each state, answers it at once (delays in steps are the plant's to apply) and answers a state
//   the emulator dropped with an empty command.
// Restart: a controller that finds the run already started (Start is transient-local) resumes
//   Θ̂ from the monitor's latest estimate and watches --resume-warmup seconds (default 0.1) of
//   states before its first torque, so that its reference model does not start from a disturbed
//   measurement (controller_core.hpp); meanwhile it answers with empty commands.
// Fault injection (tests): --fail-after-states N exits abnormally (code 3) after N answers.
#include <cstdint>

#include "experiment/experiment.hpp"
#include "svc/options.hpp"

namespace dcalnet::svc {

struct ControllerFaults {
  std::uint64_t fail_after_states = 0;  ///< 0 = never
  double resume_warmup_s = 0.1;         ///< restart warm-up (see above); 0 = none
};

class ControllerService {
 public:
  ControllerService(const ServiceOptions& o, const experiment::Experiment& e, ControllerFaults faults = {});
  /// Runs until Stop/Abort/signal; returns the exit code.
  int run();

 private:
  ServiceOptions o_;
  experiment::Experiment e_;
  ControllerFaults faults_;
};

}  // namespace dcalnet::svc
