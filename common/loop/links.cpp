#include "loop/links.hpp"

#include <algorithm>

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

bool delays_samples(const linkemu::LinkConfig& c) {
  return c.delay_s > 0.0 || c.jitter.distribution != linkemu::JitterConfig::Distribution::None ||
         c.reorder.p > 0.0;
}

}  // namespace dcalnet::loop
