#include "loop/plant_core.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace dcalnet::loop {
namespace {
[[noreturn]] void bad_policy(const std::string& key, const std::string& value, const std::string& rule) {
  throw std::invalid_argument("plant." + key + " = " + value + ": " + rule);
}
}  // namespace

std::string_view to_string(AppliedKind k) {
  switch (k) {
    case AppliedKind::Command: return "cmd";
    case AppliedKind::Hold: return "hold";
    case AppliedKind::SafeHold: return "safe_hold";
  }
  return "unknown";
}

std::string_view to_string(CommandArbiter::Offer o) {
  switch (o) {
    case CommandArbiter::Offer::Accepted: return "accepted";
    case CommandArbiter::Offer::Empty: return "empty";
    case CommandArbiter::Offer::BadSize: return "bad_size";
    case CommandArbiter::Offer::NonFinite: return "non_finite";
    case CommandArbiter::Offer::Stale: return "stale";
    case CommandArbiter::Offer::Older: return "older";
    case CommandArbiter::Offer::Overflow: return "overflow";
    case CommandArbiter::Offer::Future: return "future";
    case CommandArbiter::Offer::SeqJump: return "seq_jump";
  }
  return "unknown";
}

CommandArbiter::CommandArbiter(const experiment::PlantPolicy& policy, int n) : policy_(policy), n_(n) {
  if (n_ < 1 || n_ > kMaxJoints) throw std::invalid_argument("CommandArbiter: n = " + std::to_string(n_));
  if (policy_.max_command_age_steps < 0)
    bad_policy("max_command_age_steps", std::to_string(policy_.max_command_age_steps), "must be >= 0");
  if (policy_.safe_hold_after < 0)
    bad_policy("safe_hold_after", std::to_string(policy_.safe_hold_after), "must be >= 0");
  if (!(policy_.safe_hold_damping >= 0.0))
    bad_policy("safe_hold_damping", std::to_string(policy_.safe_hold_damping), "must be >= 0");
  for (auto& p : pending_) p.tau.setZero(n_);
  cur_tau_.setZero(n_);
  applied_.tau.setZero(n_);
}

bool CommandArbiter::newer_than_applied(std::uint64_t state_seq, std::uint64_t seq) const {
  if (!have_) return true;
  return state_seq > cur_state_seq_ || (state_seq == cur_state_seq_ && seq > cur_seq_);
}

CommandArbiter::Offer CommandArbiter::offer(const dds::TorqueCommandMsg& cmd, std::uint64_t now_step,
                                            std::uint64_t applicable_from) {
  ++counters_.offered;
  // No correct controller answers a state that was never sent: state k is published before any
  // command is offered at step k. Such a command must never become "the newest" either, or every
  // genuine answer after it would be "older".
  if (cmd.state_seq > now_step) {
    ++counters_.rejected_future;
    return Offer::Future;
  }
  if (cmd.tau.size() == 0) {
    ++counters_.empty;
    return Offer::Empty;
  }
  if (cmd.tau.size() != n_) {
    ++counters_.rejected_size;
    return Offer::BadSize;
  }
  if (!cmd.tau.allFinite()) {
    ++counters_.rejected_nonfinite;
    return Offer::NonFinite;
  }
  const auto max_age = static_cast<std::uint64_t>(policy_.max_command_age_steps);
  if (now_step > cmd.state_seq && now_step - cmd.state_seq > max_age) {
    ++counters_.rejected_stale;
    return Offer::Stale;
  }
  // A controller sends about one command per period (an answer, or a hold while states are
  // missing), so its seq cannot run ahead of the applied one by much more than twice the steps
  // since; a seq far beyond that is not its stream (a controller restarting starts again low,
  // which the state_seq order accepts).
  if (have_ && cmd.seq > cur_seq_ && cmd.seq - cur_seq_ > 2 * (now_step - std::min(now_step, cur_state_seq_)) + kSeqSlack) {
    ++counters_.rejected_seq_jump;
    return Offer::SeqJump;
  }
  if (!newer_than_applied(cmd.state_seq, cmd.seq)) {
    ++counters_.rejected_older;
    return Offer::Older;
  }
  if (pending_count_ == kMaxPending) {
    ++counters_.rejected_overflow;
    return Offer::Overflow;
  }
  Pending& p = pending_[pending_count_++];
  p.state_seq = cmd.state_seq;
  p.seq = cmd.seq;
  p.from = std::max(applicable_from, now_step);
  p.tau = cmd.tau;
  return Offer::Accepted;
}

const AppliedTorque& CommandArbiter::select(std::uint64_t k, const Vec& qd) {
  // The newest due command wins; the other due ones are superseded or stale.
  const auto max_age = static_cast<std::uint64_t>(policy_.max_command_age_steps);
  std::size_t best = kMaxPending;
  for (std::size_t i = 0; i < pending_count_; ++i) {
    const Pending& p = pending_[i];
    if (p.from > k) continue;
    if (best == kMaxPending || p.state_seq > pending_[best].state_seq ||
        (p.state_seq == pending_[best].state_seq && p.seq > pending_[best].seq))
      best = i;
  }
  bool fresh = false;
  if (best != kMaxPending) {
    const Pending& b = pending_[best];
    if (k > b.state_seq && k - b.state_seq > max_age) {
      ++counters_.rejected_stale;
    } else if (!newer_than_applied(b.state_seq, b.seq)) {
      ++counters_.rejected_older;
    } else {
      have_ = true;
      cur_state_seq_ = b.state_seq;
      cur_seq_ = b.seq;
      cur_tau_ = b.tau;
      fresh = true;
    }
  }
  // Drop every due entry (the winner is now applied; the rest can never be applied: the newer
  // one wins), keep the others in order.
  std::size_t w = 0;
  for (std::size_t i = 0; i < pending_count_; ++i) {
    if (pending_[i].from <= k) {
      if (i != best) ++counters_.superseded;
      continue;
    }
    if (w != i) std::swap(pending_[w], pending_[i]);
    ++w;
  }
  pending_count_ = w;

  if (fresh) {
    since_valid_ = 0;
    in_safe_hold_ = false;
    applied_.kind = AppliedKind::Command;
    applied_.tau = cur_tau_;
    ++counters_.steps_command;
  } else {
    ++since_valid_;
    counters_.longest_outage = std::max(counters_.longest_outage, since_valid_);
    if (since_valid_ > static_cast<std::uint64_t>(policy_.safe_hold_after)) {
      if (!in_safe_hold_) ++counters_.safe_hold_episodes;
      in_safe_hold_ = true;
      applied_.kind = AppliedKind::SafeHold;
      applied_.tau = -policy_.safe_hold_damping * qd;
      ++counters_.steps_safe_hold;
    } else {
      applied_.kind = AppliedKind::Hold;
      applied_.tau = cur_tau_;  // zero before the first command
      ++counters_.steps_hold;
    }
  }
  applied_.state_seq = cur_state_seq_;
  applied_.have_command = have_;
  applied_.saturated = false;  // the plant's drives saturate (PlantCore), not the arbiter
  return applied_;
}

PlantCore::PlantCore(std::shared_ptr<const model::ArmModel> arm, const plant::PlantConfig& cfg,
                     const experiment::PlantPolicy& policy, double period)
    : plant_(arm, cfg), arbiter_(policy, arm->dof()), period_(period) {
  if (!(period_ > 0.0)) throw std::invalid_argument("PlantCore: period must be > 0");
  m_.xp.setZero(arm->dof());
  m_.xv.setZero(arm->dof());
}

const Measurement& PlantCore::measure() {
  m_ = plant_.measure();
  return m_;
}

CommandArbiter::Offer PlantCore::offer_now(const dds::TorqueCommandMsg& cmd) {
  return arbiter_.offer(cmd, k_, k_);
}

bool PlantCore::offer_lockstep(const dds::TorqueCommandMsg& cmd, StepDecision state, StepDecision command,
                               CommandArbiter::Offer* verdict) {
  if (cmd.tau.size() != 0 && command.lost) {  // an empty answer carries no torque to lose
    ++lost_;
    return false;
  }
  const std::uint64_t from = cmd.state_seq + state.delay_steps + command.delay_steps;
  const auto v = arbiter_.offer(cmd, k_, from);
  if (verdict) *verdict = v;
  return true;
}

const AppliedTorque& PlantCore::apply_and_advance() {
  applied_ = arbiter_.select(k_, m_.xv);
  plant_.advance(applied_.tau, period_);
  // What reached the arm: the drives saturate at the scenario's arm.torque_limit.
  applied_.tau = plant_.applied_torque();
  applied_.saturated = plant_.saturated();
  ++k_;
  return applied_;
}

LoopMonitor::LoopMonitor(std::uint64_t max_age_steps, std::uint64_t late_after, std::size_t window)
    : max_age_(max_age_steps), late_after_(late_after), ring_(std::max<std::size_t>(window, max_age_steps + 2)) {}

void LoopMonitor::state_sent(std::uint64_t k, std::int64_t send_ns) {
  // A ring slot is reused only after its state was settled (tick() keeps the window short).
  if (k >= settled_ + ring_.size()) settle(k + 1 - ring_.size());
  Slot& s = ring_[k % ring_.size()];
  s.seq = k;
  s.send_ns = send_ns;
  s.used = true;
  s.answered = false;
  sent_end_ = std::max(sent_end_, k + 1);
}

void LoopMonitor::answer(std::uint64_t seq, std::int64_t arrival_ns, std::uint64_t now) {
  Slot& s = ring_[seq % ring_.size()];
  if (!s.used || s.seq != seq || seq < settled_) {
    ++repeats_;  // too old to tell (already settled), or never sent by this incarnation
    return;
  }
  if (s.answered) {
    ++repeats_;
    return;
  }
  s.answered = true;
  ++answered_;
  hist_.add(arrival_ns - s.send_ns);
  if (now > seq + late_after_) ++late_;
}

void LoopMonitor::settle(std::uint64_t k) {
  for (; settled_ < k && settled_ < sent_end_; ++settled_) {
    Slot& s = ring_[settled_ % ring_.size()];
    if (s.used && s.seq == settled_ && !s.answered) ++lost_;
    s.used = false;
  }
  settled_ = std::max(settled_, std::min(k, sent_end_));
}

void LoopMonitor::tick(std::uint64_t k) {
  if (k > max_age_ + 1) settle(k - max_age_ - 1);
}

void LoopMonitor::finish(std::uint64_t k_end) { settle(k_end > late_after_ ? k_end - late_after_ : 0); }

void LoopMonitor::fill(dds::LinkStatsMsg& out) const {
  out.delivered = answered_;
  out.lost = lost_;
  out.duplicated = repeats_;
  out.reordered = late_;
  out.latency_p50_us = hist_.quantile_ns(0.50) * 1e-3;
  out.latency_p90_us = hist_.quantile_ns(0.90) * 1e-3;
  out.latency_p99_us = hist_.quantile_ns(0.99) * 1e-3;
  out.latency_max_us = static_cast<double>(hist_.max_ns()) * 1e-3;
}


void PlantCore::fill_stats(dds::PlantStats& p) const {
  const auto& a = arbiter_.counters();
  p.steps_done = k_;
  p.applied_commands = a.steps_command;
  p.hold_steps = a.steps_hold;
  p.safe_hold_steps = a.steps_safe_hold;
  p.safe_hold_episodes = a.safe_hold_episodes;
  p.longest_outage_steps = a.longest_outage;
  p.saturated_steps = plant_.saturated_steps();
  p.empty_answers = a.empty;
  p.rejected.total = a.rejected();
  p.rejected.non_finite = a.rejected_nonfinite;
  p.rejected.stale = a.rejected_stale;
  p.rejected.older = a.rejected_older;
  p.rejected.bad_size = a.rejected_size;
  p.rejected.overflow = a.rejected_overflow;
  p.rejected.future = a.rejected_future;
  p.rejected.seq_jump = a.rejected_seq_jump;
  p.superseded = a.superseded;
  p.commands_lost_emulated = lost_;
  p.lockstep_timeouts = timeouts_;
}

}  // namespace dcalnet::loop
