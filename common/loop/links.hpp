#pragma once
// The experiment's two emulated links, as the services that receive on them see them.
//   state link   plant → controller (dcalnet/joint_state): impaired at the controller
//   command link controller → plant (dcalnet/torque_command): impaired at the plant
// links.file "" or a link named "none" is a pass-through (no impairment, statistics still kept).
// Both ends build the same LinkEmulator (same config, name and seed), so in lockstep the plant
// knows the state link's per-seq delay in steps that the controller does not apply.
#include <cstdint>
#include <functional>
#include <vector>

#include "experiment/experiment.hpp"
#include "linkemu/link_config.hpp"
#include "linkemu/link_emulator.hpp"

namespace dcalnet::loop {

enum class LinkRole { State, Command };
const char* to_string(LinkRole r);  ///< "state" | "command": the LinkStatsMsg key

/// The impairment of a link (pass-through if not configured); LinkConfigError names the file.
linkemu::LinkConfig link_config(const experiment::Experiment& e, LinkRole role);

/// True if the link delays samples (delay, jitter or reordering): a realtime receiver then needs
/// a thread that releases each copy when due; otherwise every copy is due on arrival.
bool delays_samples(const linkemu::LinkConfig& c);

/// Lockstep fate of one sample: lost, or delayed by whole steps (copy 0; duplicates are the
/// receiver's repeats and do not move the schedule).
struct LockstepFate {
  bool lost = false;
  std::uint64_t delay_steps = 0;
};
LockstepFate lockstep_fate(linkemu::LinkEmulator& emu, const linkemu::TimeBase& steps, std::uint64_t seq);

/// Where the experiment's services run, for its `faults:` (linkemu/faults.hpp): a service's host is
/// processes.<svc>.host, or the service itself when "local" (every service a host of its own);
/// "" if it does not run.
linkemu::Placement experiment_placement(const experiment::Experiment& e);

/// Lockstep: the windows of the experiment's network faults on one emulated link (state: plant's
/// host → controller's host; command: the reverse), in steps of the control period. The plant,
/// the controller and `sim --experiment` install the same windows on their copies of the link, so
/// a fault drops the same steps everywhere. Throws std::invalid_argument naming the file and
/// faults[i] for a fault that does not fit the experiment.
std::vector<linkemu::FaultWindow> lockstep_fault_windows(const experiment::Experiment& e, LinkRole role);

/// Lockstep: whether state k is lost on the state link (its own impairment and the fault
/// windows: the decision the controller's twin makes), as a self-contained predicate for the
/// monitor (MonitorConfig::state_lost). Not thread-safe: one caller at a time.
std::function<bool(std::uint64_t)> lockstep_state_lost(const experiment::Experiment& e);

}  // namespace dcalnet::loop
