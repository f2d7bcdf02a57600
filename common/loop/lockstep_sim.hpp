#pragma once
// An experiment run in process with the lockstep semantics of `dcalnet launch FILE --mode
// lockstep`, by driving the services' own cores (no DDS, no threads, no wall clock):
//
//   per step k (the plant service's order, services/plant/plant_service.cpp):
//     m = PlantCore::measure()                      → JointState k, PlantTruth k (monitor)
//     fate of state k on the state link (LinkEmulator::decide, seeded: the same draw the
//       controller's twin and the plant's state_fate make; the experiment's network faults
//       drop the steps of their windows there, loop::lockstep_fault_windows)
//       lost → ControllerCore::answer_dropped(k)    (empty command: "the state was lost")
//       else → ControllerCore::answer(state k)      → command, ParamEstimate k (monitor)
//     fate of the command answering k on the command link
//     PlantCore::offer_lockstep(cmd, fate_state, fate_cmd)  (applicable from k + d_s(k) + d_c(k))
//     PlantCore::apply_and_advance()                → applied torque k (monitor)
//     the plant's divergence check (true state, applied τ) ends the run as the service does
//     MonitorCore::process()                        → rows of the run folder
//
// Over DDS in lockstep the plant waits for the one answer to state k before publishing k + 1, the
// controller answers every state at once (its emulator applies only losses; delays are the
// plant's), and every message arrives (reliable QoS), so the services see exactly this sequence;
// the monitor rebuilds rows from the same three messages. Hence the in-process timeseries.csv is
// byte-identical to the distributed one (tests/study: every link preset, both vendors, mixed).
// Lockstep timeouts (a real message that never came) cannot happen in process.
//
// The DCAL table is not stored: the controller gets rows on demand (trajectory::dcal_row, the
// planner's arithmetic), so a long horizon costs no memory (a 300 s table would take ≈290 MB).
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "experiment/experiment.hpp"
#include "linkemu/link_config.hpp"

namespace dcalnet::loop {

struct LockstepSimOptions {
  std::filesystem::path out_dir;  ///< run folder; "" = in memory only (summary and network kept)
  /// Called every `progress_every` steps and once at the end with (steps done, steps planned).
  std::function<void(long, long)> progress;
  long progress_every = 1000;
  const std::atomic<bool>* cancel = nullptr;  ///< set → stop at the next step ("cancelled")
  /// Links given in code instead of the experiment's links file (a study's grid point); the
  /// names must be the ones the services would use ("state", "command": the RNG key).
  std::optional<linkemu::LinkConfig> state_link, command_link;
};

struct LockstepSimResult {
  long steps_planned = 0, steps_done = 0;
  bool bounded = true;
  bool complete = true;     ///< every planned step ran and every row was recorded
  std::string stop_reason;  ///< "" when complete
  nlohmann::json summary;   ///< summary.json (the monitor's Recorder)
  nlohmann::json network;   ///< network.json (counters of the plant and controller cores)
  double wall_s = 0.0;
};

/// Whether `e` can run in process: its `faults:` may hold network faults only (they act through
/// the link emulators on the steps of their windows, as in `launch --mode lockstep`); kill, hang
/// and restart act on processes, which an in-process run has none of. Throws std::invalid_argument
/// "<file>: faults[i] (<fault>): ..." for the first that does not fit.
void check_in_process(const experiment::Experiment& e);

/// Runs `e` (its scenario, law, links, seed, network faults and policies) in process. Throws
/// std::invalid_argument (bad policy, a fault check_in_process refuses) or linkemu::LinkConfigError
/// (bad links file) before the first step.
LockstepSimResult run_lockstep(const experiment::Experiment& e, const LockstepSimOptions& opt = {});

}  // namespace dcalnet::loop
