#pragma once
// PlantCore: the plant service without DDS — the simulated arm plus the hardware side's command
// handling (validation, zero-order hold, safe hold) and the lockstep apply schedule. Torque
// saturation is the plant library's (plant::Plant, the scenario's arm.torque_limit), not here.
// Unit-testable; the service (plant_service.hpp) only moves messages in and out of it.
//
// Commands (CommandArbiter):
//   offer(cmd, now_step k, applicable_from a) — a command answering state s = cmd.state_seq,
//     usable from step a on (realtime: a = k, the tick that drained it; lockstep: a = s + d_state(s)
//     + d_cmd(s), the emulated delays in steps). Rejected (counted, never applied):
//       future     — s > k: answers a state the plant never published (forged or foreign);
//       empty τ    — "the state was lost" (lockstep answer to a state the link dropped);
//       wrong size, non-finite τ;
//       stale      — k − s > max_command_age_steps;
//       seq jump   — seq more than 2·(k − s_applied) + kSeqSlack beyond the applied command's;
//       older      — (s, seq) not newer than the command already applied (never regress).
//     A rejected command changes nothing but its counter: it can never lock out the genuine one.
//     Of several commands due at one step the newest wins; the others are superseded (counted
//     apart: in realtime two answers often arrive within one period).
//   select(k, q̇_measured) — the torque of step k:
//       the newest pending command whose step has come (and is still fresh) → "cmd";
//       else the last applied one (zero-order hold; zero torque before the first) → "hold";
//       after safe_hold_after consecutive periods without a new valid command →
//       "safe_hold": τ = −safe_hold_damping·q̇ (the plant's own sensor, what hardware would use),
//       until a valid command arrives.
//   The outage is counted: periods in hold, periods in safe hold, episodes, the longest run.
//
// Step (PlantCore, both modes; the exact library-call order of the in-process loop):
//   m = plant.measure()  → JointState k, PlantTruth k
//   … commands offered …
//   τ = select(k, m.xv)
//   plant.advance(τ, period)  → applied torque k = τ saturated by the drives (Plant::applied_torque)
// With no impairment and commands answering k applicable at k, τ_k is bit-for-bit what the
// in-process loop computes, so a lockstep run reproduces `dcalnet sim` exactly.
#include <array>
#include <cstdint>
#include <memory>
#include <string_view>

#include <vector>

#include "dds/messages.hpp"
#include "experiment/experiment.hpp"
#include "linkemu/link_stats.hpp"
#include "plant/plant.hpp"

namespace dcalnet::loop {

enum class AppliedKind : std::uint8_t { Command, Hold, SafeHold };
std::string_view to_string(AppliedKind k);  ///< "cmd" | "hold" | "safe_hold"

struct AppliedTorque {
  Vec tau;                       ///< selected; after apply_and_advance, as saturated by the plant [N·m]
  AppliedKind kind = AppliedKind::Hold;
  std::uint64_t state_seq = 0;   ///< state the applied command answered (0 before the first)
  bool have_command = false;     ///< false: no valid command yet (zero torque or safe hold)
  bool saturated = false;        ///< the plant's drives saturated τ (apply_and_advance only)
};

struct ArbiterCounters {
  std::uint64_t offered = 0;
  std::uint64_t empty = 0;             ///< empty-τ answers (state lost upstream)
  std::uint64_t rejected_size = 0;
  std::uint64_t rejected_nonfinite = 0;
  std::uint64_t rejected_stale = 0;
  std::uint64_t rejected_older = 0;    ///< superseded: older than what was applied
  std::uint64_t rejected_overflow = 0; ///< pending queue full (delays too long for it)
  std::uint64_t rejected_future = 0;   ///< answered a state never published (state_seq > k)
  std::uint64_t rejected_seq_jump = 0; ///< seq far ahead of the command stream
  std::uint64_t superseded = 0;        ///< due at the same step as a newer one (not an error)
  std::uint64_t steps_command = 0;     ///< steps that applied a new command
  std::uint64_t steps_hold = 0;        ///< steps holding the previous one (or zero before the first)
  std::uint64_t steps_safe_hold = 0;
  std::uint64_t safe_hold_episodes = 0;
  std::uint64_t longest_outage = 0;    ///< most consecutive steps without a new valid command
  std::uint64_t rejected() const {
    return rejected_size + rejected_nonfinite + rejected_stale + rejected_older + rejected_overflow +
           rejected_future + rejected_seq_jump;
  }
};

class CommandArbiter {
 public:
  /// Pending commands waiting for their step (lockstep delays); more are rejected (overflow).
  static constexpr std::size_t kMaxPending = 64;
  /// Slack of the seq-jump rule: a restarted controller's catch-up, holds sent while the plant
  /// heard nothing (1000 periods = 1 s at 1 kHz beyond the 2·steps already allowed).
  static constexpr std::uint64_t kSeqSlack = 1000;

  enum class Offer { Accepted, Empty, BadSize, NonFinite, Stale, Older, Overflow, Future, SeqJump };

  /// Checks the policy's ranges; std::invalid_argument naming the key.
  CommandArbiter(const experiment::PlantPolicy& policy, int n);

  Offer offer(const dds::TorqueCommandMsg& cmd, std::uint64_t now_step, std::uint64_t applicable_from);
  /// The torque for step k (call once per step, k increasing). Allocates nothing.
  const AppliedTorque& select(std::uint64_t k, const Vec& qd_measured);

  const AppliedTorque& applied() const { return applied_; }
  const ArbiterCounters& counters() const { return counters_; }
  std::size_t pending() const { return pending_count_; }
  std::uint64_t periods_without_command() const { return since_valid_; }

 private:
  struct Pending {
    std::uint64_t state_seq = 0, seq = 0, from = 0;
    Vec tau;
  };
  bool newer_than_applied(std::uint64_t state_seq, std::uint64_t seq) const;

  experiment::PlantPolicy policy_;
  int n_;
  std::array<Pending, kMaxPending> pending_{};
  std::size_t pending_count_ = 0;
  bool have_ = false;
  std::uint64_t cur_state_seq_ = 0, cur_seq_ = 0;
  Vec cur_tau_;
  std::uint64_t since_valid_ = 0;  ///< consecutive steps without a new valid command
  bool in_safe_hold_ = false;
  AppliedTorque applied_;
  ArbiterCounters counters_;
};

std::string_view to_string(CommandArbiter::Offer o);

/// Emulated fate of one sample on a link in lockstep (from linkemu::LinkEmulator::decide).
struct StepDecision {
  bool lost = false;
  std::uint64_t delay_steps = 0;
};

/// The simulated arm with its command handling, one step at a time.
class PlantCore {
 public:
  PlantCore(std::shared_ptr<const model::ArmModel> arm, const plant::PlantConfig& cfg,
            const experiment::PlantPolicy& policy, double period);

  /// m = plant.measure() for step k (call first in a step).
  const Measurement& measure();
  const Measurement& measurement() const { return m_; }
  std::uint64_t step() const { return k_; }

  /// Realtime: a command drained at the current step, applicable now.
  CommandArbiter::Offer offer_now(const dds::TorqueCommandMsg& cmd);
  /// Lockstep: a command answering state s with the emulated fates of state s and of the command;
  /// lost → dropped (counted in commands_lost); else applicable from s + d_state + d_cmd.
  /// Returns whether it was offered, and the verdict in `verdict`.
  bool offer_lockstep(const dds::TorqueCommandMsg& cmd, StepDecision state, StepDecision command,
                      CommandArbiter::Offer* verdict = nullptr);
  /// Lockstep: no answer to state k within lockstep_timeout (counted).
  void declare_timeout() { ++timeouts_; }

  /// τ = select(k, m.xv); plant.advance(τ, period); ++k. Returns the torque applied at step k
  /// (after the plant's saturation).
  const AppliedTorque& apply_and_advance();

  const plant::Plant& plant() const { return plant_; }
  const CommandArbiter& arbiter() const { return arbiter_; }
  std::uint64_t commands_lost() const { return lost_; }   ///< emulated command-link losses
  std::uint64_t timeouts() const { return timeouts_; }    ///< lockstep answers that never came
  double period() const { return period_; }
  /// The core's part of the plant's ServiceStats section: steps advanced, the arbiter's counters,
  /// saturated steps, emulated losses, timeouts (the service adds the loop's and its own).
  void fill_stats(dds::PlantStats& p) const;

 private:
  plant::Plant plant_;
  CommandArbiter arbiter_;
  double period_;
  std::uint64_t k_ = 0;
  Measurement m_;
  AppliedTorque applied_;
  std::uint64_t lost_ = 0, timeouts_ = 0;
};

/// The plant's view of the loop: for every state k it sent, did an answer come back, how fast
/// (arrival − send, both CLOCK_REALTIME), and in time? A state unanswered when it leaves the
/// window of max_command_age_steps (its command would be stale anyway) is lost; an answer that
/// arrives once the plant is past step k + late_after is late (realtime: 1 — it missed the tick
/// that would have applied it; lockstep: 0 — it came after the timeout).
class LoopMonitor {
 public:
  LoopMonitor(std::uint64_t max_age_steps, std::uint64_t late_after, std::size_t window = 4096);

  void state_sent(std::uint64_t k, std::int64_t send_ns);
  /// An answer to state s (non-empty or empty) arrived at arrival_ns while the plant is at step now.
  void answer(std::uint64_t s, std::int64_t arrival_ns, std::uint64_t now);
  /// The plant reached step k: states older than k − max_age are settled.
  void tick(std::uint64_t k);
  /// End of run at step k_end (exclusive): states whose answer could still have been applied
  /// (< k_end − late_after) are settled; the last late_after states' answers had no step left.
  /// (The service first waits max_command_age_steps periods for answers still in flight.)
  void finish(std::uint64_t k_end);

  std::uint64_t answered() const { return answered_; }
  std::uint64_t lost() const { return lost_; }
  std::uint64_t late() const { return late_; }
  std::uint64_t repeats() const { return repeats_; }
  const linkemu::LatencyHistogram& latency() const { return hist_; }
  /// As a LinkStatsMsg "loop": delivered = answered, lost, duplicated = repeats, reordered = late.
  void fill(dds::LinkStatsMsg& out) const;

 private:
  void settle(std::uint64_t k);
  struct Slot {
    std::uint64_t seq = 0;
    std::int64_t send_ns = 0;
    bool used = false, answered = false;
  };
  std::uint64_t max_age_, late_after_;
  std::vector<Slot> ring_;
  std::uint64_t settled_ = 0;  ///< states < settled_ are settled
  std::uint64_t sent_end_ = 0; ///< one past the newest state sent
  std::uint64_t answered_ = 0, lost_ = 0, late_ = 0, repeats_ = 0;
  linkemu::LatencyHistogram hist_;
};

}  // namespace dcalnet::loop
