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
//     out dcalnet/link_stats      LinkStatsMsg      QoS `telemetry`, every second and at the end:
//                                 "command" (what arrived of the controller's commands, one-way
//                                 latency) and "loop" (state k sent → command answering k arrived:
//                                 delivered = states answered, lost = never answered within
//                                 max_command_age_steps, reordered = late: arrived after step k+1).
//     out dcalnet/heartbeat (ServiceNode): t = plant time; detail = counters as JSON while
//                                 running; at the end Stopped "done", then waits for Stop.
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
//     to `dcalnet sim`). Every 500 steps the telemetry writers wait for the readers' acknowledgments
//     so that their 1000-deep histories never overwrite a sample the monitor has not received.
// Ends after the scenario's steps (or when the state leaves analysis::DivergenceBound).
#include "experiment/experiment.hpp"
#include "svc/options.hpp"

namespace dcalnet::svc {

class PlantService {
 public:
  PlantService(const ServiceOptions& o, const experiment::Experiment& e) : o_(o), e_(e) {}
  int run();

 private:
  ServiceOptions o_;
  experiment::Experiment e_;
};

}  // namespace dcalnet::svc
