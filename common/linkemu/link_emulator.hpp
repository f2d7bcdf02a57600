#pragma once
// The per-link impairment decision: LinkEmulator::decide(seq) says how many copies of sample `seq`
// arrive (0 = lost, 2 = duplicated) and with which delay each. Every decision is a pure function of
// (seed, link name, seq) — counter-based draws, see rng.hpp — except Gilbert–Elliott's state, a
// Markov chain advanced in sequence order from seq 0 (so it too depends only on seed, link, seq).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "linkemu/faults.hpp"
#include "linkemu/link_config.hpp"
#include "linkemu/rng.hpp"

namespace dcalnet::linkemu {

/// How delays are counted. Realtime: ticks are nanoseconds of some monotonic clock. Lockstep: ticks
/// are control steps, delay_steps = ceil(delay / step_period).
struct TimeBase {
  enum class Kind { Realtime, Lockstep };
  Kind kind = Kind::Realtime;
  double step_period_s = 0.0;  ///< lockstep only, > 0

  static TimeBase realtime() { return {}; }
  static TimeBase lockstep(double step_period_s);  ///< throws std::invalid_argument if <= 0

  /// A delay [s] in ticks of this base. Lockstep rounds up, with a 1e-9 relative allowance so that
  /// 1.1 / 0.1 = 11.000000000000002 is 11 steps, not 12.
  std::int64_t ticks(double delay_s) const {
    if (kind == Kind::Realtime) return std::llround(delay_s * 1e9);
    const double x = delay_s / step_period_s;
    return static_cast<std::int64_t>(std::ceil(x - 1e-9 * std::max(1.0, x)));
  }
};

struct Decision {
  struct Copy {
    double delay_s = 0.0;    ///< total delay of this copy (fixed + jitter [+ reorder extra]), >= 0
    bool reordered = false;  ///< taken out of the in-order queue (only when reorder.p > 0)
  };
  int copies = 1;            ///< 0 = lost, 1, or 2 = duplicated
  std::array<Copy, 2> copy{};
  bool bad_state = false;    ///< Gilbert–Elliott state at this seq (false for other models)
  bool fault = false;        ///< lost to a fault window (faults.hpp), not to the link's own loss
};

class LinkEmulator {
 public:
  /// Validates `config` (LinkConfigError on a bad field). The link name is part of the RNG key.
  LinkEmulator(LinkConfig config, std::uint64_t seed);

  /// The fate of sample `seq`. Not const: it advances the Gilbert–Elliott chain (amortised O(1) in
  /// increasing seq; a seq more than kGeHistory behind the newest replays the chain from 0).
  Decision decide(std::uint64_t seq);

  /// Fault windows on top of the link's own impairment: a seq inside a window that drops it is lost
  /// whatever the link would have done (its own draws are independent streams, so the pattern
  /// outside the windows does not change).
  void set_fault_windows(std::vector<FaultWindow> windows);
  const std::vector<FaultWindow>& fault_windows() const { return windows_; }
  /// Whether a fault window drops `seq` (a pure function of seed, link name, seq and windows).
  bool fault_drops(std::uint64_t seq);

  const LinkConfig& config() const { return config_; }
  std::uint64_t seed() const { return seed_; }

  /// Gilbert–Elliott: how far behind the newest decided seq a lookup is still O(1).
  static constexpr std::uint64_t kGeHistory = 1024;

 private:
  bool ge_state(std::uint64_t seq);  ///< true = bad
  double copy_delay(std::uint64_t seq, int copy, bool& reordered);

  LinkConfig config_;
  std::vector<FaultWindow> windows_;
  std::uint64_t seed_;
  CounterRng rng_;
  // Gilbert–Elliott chain: state of seqs (ge_next_ - kGeHistory, ge_next_), one bit each.
  std::uint64_t ge_next_ = 0;  ///< first seq whose state is not yet computed
  std::array<std::uint64_t, kGeHistory / 64> ge_bits_{};
};

}  // namespace dcalnet::linkemu
