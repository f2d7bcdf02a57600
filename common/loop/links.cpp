#include "loop/links.hpp"

#include <algorithm>
#include <memory>
#include <stdexcept>

namespace dcalnet::loop {

const char* to_string(LinkRole r) { return r == LinkRole::State ? "state" : "command"; }

linkemu::LinkConfig link_config(const experiment::Experiment& e, LinkRole role) {
  const std::string& name = role == LinkRole::State ? e.state_link : e.command_link;
  if (e.links_file.empty() || name == "none") {
    linkemu::LinkConfig pass;
    pass.name = to_string(role);
    return pass;
  }
  return linkemu::load_link(e.links_file, name);
}

LockstepFate lockstep_fate(linkemu::LinkEmulator& emu, const linkemu::TimeBase& steps, std::uint64_t seq) {
  const linkemu::Decision d = emu.decide(seq);
  if (d.copies == 0) return {true, 0};
  return {false, static_cast<std::uint64_t>(std::max<std::int64_t>(0, steps.ticks(d.copy[0].delay_s)))};
}

linkemu::Placement experiment_placement(const experiment::Experiment& e) {
  auto procs = std::make_shared<std::vector<experiment::ProcessSpec>>(e.processes);
  const auto host = [](const experiment::ProcessSpec& p) { return p.host == "local" ? p.name : p.host; };
  linkemu::Placement where;
  where.host_of = [procs, host](const std::string& svc) -> std::string {
    for (const auto& p : *procs)
      if (p.name == svc) return p.enabled ? host(p) : std::string();
    return "";
  };
  where.host_exists = [procs, host](const std::string& h) {
    for (const auto& p : *procs)
      if (p.enabled && host(p) == h) return true;
    return false;
  };
  return where;
}

std::vector<linkemu::FaultWindow> lockstep_fault_windows(const experiment::Experiment& e, LinkRole role) {
  if (e.faults.empty()) return {};
  const linkemu::Placement where = experiment_placement(e);
  try {
    linkemu::validate_faults(e.faults, where, e.scenario.duration);
  } catch (const linkemu::FaultError& err) {
    throw std::invalid_argument(e.source_file + ": " + err.what());
  }
  const std::string plant = where.host_of("plant"), controller = where.host_of("controller");
  if (plant.empty() || controller.empty()) return {};
  return role == LinkRole::State
             ? linkemu::lockstep_windows(e.faults, plant, controller, where, e.scenario.control_period)
             : linkemu::lockstep_windows(e.faults, controller, plant, where, e.scenario.control_period);
}

std::function<bool(std::uint64_t)> lockstep_state_lost(const experiment::Experiment& e) {
  auto emu = std::make_shared<linkemu::LinkEmulator>(link_config(e, LinkRole::State), e.seed);
  emu->set_fault_windows(lockstep_fault_windows(e, LinkRole::State));
  return [emu](std::uint64_t k) { return emu->decide(k).copies == 0; };
}

bool delays_samples(const linkemu::LinkConfig& c) {
  return c.delay_s > 0.0 || c.jitter.distribution != linkemu::JitterConfig::Distribution::None ||
         c.reorder.p > 0.0;
}

}  // namespace dcalnet::loop
