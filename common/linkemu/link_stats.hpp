#pragma once
// Receiving-side link statistics: what actually arrived, whatever impaired it (the emulator, the
// network, or the DDS vendor).
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

namespace dcalnet::linkemu {

/// Fixed-bin logarithmic latency histogram over [100 ns, 100 s): 64 bins per decade, no
/// allocation after construction. A quantile is reported as its bin's geometric centre (clamped to
/// the exact min/max), so for latencies in that range
///   |reported − true| / true <= 10^(1/128) − 1 ≈ 1.82 %  (kRelativeError),
/// where "true" is the exact nearest-rank quantile of the recorded values. Below 100 ns (including
/// negative latencies from clock offsets between hosts) the error is at most 100 ns (absolute);
/// above 100 s the quantile is reported as the exact max.
class LatencyHistogram {
 public:
  static constexpr int kBinsPerDecade = 64;
  static constexpr int kDecades = 9;
  static constexpr double kMinNs = 100.0;
  static constexpr int kBins = kBinsPerDecade * kDecades;
  static constexpr double kRelativeError = 0.018151;  ///< 10^(1/128) − 1, rounded up

  void add(std::int64_t latency_ns);
  std::uint64_t count() const { return count_; }
  /// Nearest-rank quantile, q in [0, 1] (q = 1 → exact max). 0 if empty.
  double quantile_ns(double q) const;
  double mean_ns() const { return count_ ? sum_ns_ / static_cast<double>(count_) : 0.0; }
  std::int64_t min_ns() const { return count_ ? min_ : 0; }
  std::int64_t max_ns() const { return count_ ? max_ : 0; }
  void reset();

 private:
  std::array<std::uint64_t, kBins> bins_{};
  std::uint64_t underflow_ = 0, overflow_ = 0, count_ = 0;
  double sum_ns_ = 0.0;
  std::int64_t min_ = std::numeric_limits<std::int64_t>::max();
  std::int64_t max_ = std::numeric_limits<std::int64_t>::min();
};

/// Counts what a receiver saw, by sequence number:
///   delivered  — distinct seqs received;
///   lost       — seqs in [lowest, highest] seen so far never received (a late arrival takes its
///                seq back out of "lost"; losses after the highest seq received are not knowable);
///   duplicated — receptions of a seq already received;
///   reordered  — first receptions of a seq lower than the highest already received;
///   stale      — receptions older than the window (can't tell late from duplicate; not counted
///                as delivered);
///   foreign    — receptions whose seq is more than `max_jump` away from the stream (ahead of the
///                highest, or behind the lowest): a stray sample of another sender, a corrupted
///                or forged seq. Not counted as delivered and moving nothing, so one such sample
///                cannot turn the link into "lost 999994548 of 1000000003". A sender that really
///                jumped is recognised once kConfirm arrivals in a row continue from the new
///                place: the collector then resyncs there (what was counted so far is kept).
/// Latency (receive − send stamp) is recorded for first receptions only, and only when it lies
/// within ±kMaxLatencyNs (a stamp from another clock or a forged one is counted, not averaged).
class LinkStatsCollector {
 public:
  enum class Arrival { New, Late, Duplicate, Stale, Foreign };
  /// Arrivals in a row that make a far jump the stream's new place.
  static constexpr std::size_t kConfirm = 3;
  /// Default max_jump: 2^20 seqs, 17 minutes of consecutive loss at 1 kHz.
  static constexpr std::uint64_t kDefaultMaxJump = std::uint64_t{1} << 20;
  /// |latency| beyond 1000 s is not a latency (clocks that disagree that much, or a forged stamp).
  static constexpr std::int64_t kMaxLatencyNs = 1'000'000'000'000;

  /// `window` seqs behind the highest are remembered (rounded up to a multiple of 64).
  explicit LinkStatsCollector(std::size_t window = std::size_t{1} << 16,
                              std::uint64_t max_jump = kDefaultMaxJump);

  /// Counts the run from `seq` (e.g. 0) instead of from the first reception, so that samples lost
  /// before the first arrival count as lost. Call before the first record().
  void expect_first(std::uint64_t seq);

  Arrival record(std::uint64_t seq, std::optional<std::int64_t> send_stamp_ns, std::int64_t recv_ns);

  std::uint64_t delivered() const { return base_delivered_ + delivered_; }
  std::uint64_t lost() const;
  std::uint64_t duplicated() const { return duplicated_; }
  std::uint64_t reordered() const { return reordered_; }
  std::uint64_t stale() const { return stale_; }
  /// Foreign receptions (see above), those still waiting for confirmation included.
  std::uint64_t foreign() const { return foreign_ + pending_count_; }
  std::uint64_t resyncs() const { return resyncs_; }
  std::uint64_t bad_stamps() const { return bad_stamps_; }
  std::optional<std::uint64_t> highest_seq() const;
  const LatencyHistogram& latency() const { return latency_; }

  void reset();

 private:
  bool seen(std::uint64_t seq) const;
  void mark(std::uint64_t seq);
  void clear_bit(std::uint64_t seq);
  bool far_from_stream(std::uint64_t seq) const;
  Arrival suspect(std::uint64_t seq, std::optional<std::int64_t> send_stamp_ns, std::int64_t recv_ns);
  Arrival accept(std::uint64_t seq, std::optional<std::int64_t> send_stamp_ns, std::int64_t recv_ns);
  void add_latency(std::optional<std::int64_t> send_stamp_ns, std::int64_t recv_ns);

  std::vector<std::uint64_t> bits_;  ///< seen flags of (highest − window, highest], by seq mod window
  std::uint64_t window_;
  std::uint64_t max_jump_;
  bool any_ = false;
  std::optional<std::uint64_t> first_expected_;
  std::uint64_t lowest_ = 0, highest_ = 0;
  std::uint64_t delivered_ = 0, duplicated_ = 0, reordered_ = 0, stale_ = 0;
  std::uint64_t foreign_ = 0, resyncs_ = 0, bad_stamps_ = 0;
  std::uint64_t base_delivered_ = 0, base_lost_ = 0;  ///< of the streams before the last resync
  /// Far arrivals waiting for confirmation (seq, stamp, receive time).
  struct Suspect {
    std::uint64_t seq = 0;
    std::optional<std::int64_t> stamp;
    std::int64_t recv = 0;
  };
  std::array<Suspect, kConfirm> pending_{};
  std::size_t pending_count_ = 0;
  LatencyHistogram latency_;
};

}  // namespace dcalnet::linkemu
