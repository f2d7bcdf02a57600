#include "linkemu/link_stats.hpp"

#include <algorithm>
#include <cmath>

namespace dcalnet::linkemu {

void LatencyHistogram::add(std::int64_t ns) {
  ++count_;
  sum_ns_ += static_cast<double>(ns);
  min_ = std::min(min_, ns);
  max_ = std::max(max_, ns);
  const double v = static_cast<double>(ns);
  if (v < kMinNs) {
    ++underflow_;
    return;
  }
  const auto bin = static_cast<long>(std::floor(std::log10(v / kMinNs) * kBinsPerDecade));
  if (bin >= kBins) {
    ++overflow_;
    return;
  }
  ++bins_[static_cast<std::size_t>(std::max(bin, 0L))];
}

double LatencyHistogram::quantile_ns(double q) const {
  if (count_ == 0) return 0.0;
  const double lo = static_cast<double>(min_), hi = static_cast<double>(max_);
  if (q >= 1.0) return hi;
  // Nearest rank: the smallest recorded value with at least ceil(q·N) values at or below it.
  const auto rank = std::max<std::uint64_t>(
      1, static_cast<std::uint64_t>(std::ceil(std::max(q, 0.0) * static_cast<double>(count_))));
  std::uint64_t cum = underflow_;
  if (cum >= rank) return std::clamp(0.5 * kMinNs, lo, hi);
  for (int b = 0; b < kBins; ++b) {
    cum += bins_[static_cast<std::size_t>(b)];
    if (cum >= rank) {
      const double centre = kMinNs * std::pow(10.0, (b + 0.5) / kBinsPerDecade);
      return std::clamp(centre, lo, hi);
    }
  }
  return hi;  // in the overflow bin
}

void LatencyHistogram::reset() { *this = LatencyHistogram{}; }

LinkStatsCollector::LinkStatsCollector(std::size_t window, std::uint64_t max_jump)
    : bits_((std::max<std::size_t>(window, 64) + 63) / 64),
      window_(bits_.size() * 64),
      max_jump_(std::max<std::uint64_t>(max_jump, 1)) {}

void LinkStatsCollector::expect_first(std::uint64_t seq) { first_expected_ = seq; }

bool LinkStatsCollector::seen(std::uint64_t seq) const {
  const auto i = seq % window_;
  return (bits_[i / 64] >> (i % 64)) & 1U;
}
void LinkStatsCollector::mark(std::uint64_t seq) {
  const auto i = seq % window_;
  bits_[i / 64] |= std::uint64_t{1} << (i % 64);
}
void LinkStatsCollector::clear_bit(std::uint64_t seq) {
  const auto i = seq % window_;
  bits_[i / 64] &= ~(std::uint64_t{1} << (i % 64));
}

bool LinkStatsCollector::far_from_stream(std::uint64_t seq) const {
  if (!any_) return first_expected_ && seq > *first_expected_ && seq - *first_expected_ > max_jump_;
  return (seq > highest_ && seq - highest_ > max_jump_) || (seq < lowest_ && lowest_ - seq > max_jump_);
}

void LinkStatsCollector::add_latency(std::optional<std::int64_t> send_stamp_ns, std::int64_t recv_ns) {
  if (!send_stamp_ns) return;
  // A forged stamp must not overflow the subtraction either (__builtin_sub_overflow: GCC/Clang).
  std::int64_t d = 0;
  if (__builtin_sub_overflow(recv_ns, *send_stamp_ns, &d) || d > kMaxLatencyNs || d < -kMaxLatencyNs) {
    ++bad_stamps_;
    return;
  }
  latency_.add(d);
}

LinkStatsCollector::Arrival LinkStatsCollector::record(std::uint64_t seq,
                                                       std::optional<std::int64_t> send_stamp_ns,
                                                       std::int64_t recv_ns) {
  if (far_from_stream(seq)) return suspect(seq, send_stamp_ns, recv_ns);
  // An arrival that fits the stream: whatever was waiting for confirmation was a stray.
  foreign_ += pending_count_;
  pending_count_ = 0;
  return accept(seq, send_stamp_ns, recv_ns);
}

LinkStatsCollector::Arrival LinkStatsCollector::suspect(std::uint64_t seq,
                                                        std::optional<std::int64_t> send_stamp_ns,
                                                        std::int64_t recv_ns) {
  // It confirms the pending ones if it continues them (ahead of the last, within the window).
  const bool continues = pending_count_ > 0 && seq > pending_[pending_count_ - 1].seq &&
                         seq - pending_[0].seq < window_;
  if (!continues) {
    foreign_ += pending_count_;
    pending_count_ = 0;
  }
  pending_[pending_count_++] = {seq, send_stamp_ns, recv_ns};
  if (pending_count_ < kConfirm) return Arrival::Foreign;
  // Confirmed: the sender really is there now. Keep what the old stream counted, start anew.
  base_delivered_ += delivered_;
  base_lost_ = lost();  // lost() already includes the earlier streams
  ++resyncs_;
  std::fill(bits_.begin(), bits_.end(), 0);
  any_ = false;
  first_expected_.reset();
  delivered_ = 0;
  const auto confirmed = pending_;
  pending_count_ = 0;
  Arrival last = Arrival::New;
  for (const auto& p : confirmed) last = accept(p.seq, p.stamp, p.recv);
  return last;
}

LinkStatsCollector::Arrival LinkStatsCollector::accept(std::uint64_t seq,
                                                       std::optional<std::int64_t> send_stamp_ns,
                                                       std::int64_t recv_ns) {
  Arrival kind = Arrival::New;
  if (!any_) {
    any_ = true;
    lowest_ = first_expected_ ? std::min(*first_expected_, seq) : seq;
    highest_ = seq;
  } else if (seq > highest_) {
    // Slide the window: the bit positions of seqs entering it belonged to seqs leaving it.
    if (seq - highest_ >= window_) std::fill(bits_.begin(), bits_.end(), 0);
    else for (std::uint64_t s = highest_ + 1; s <= seq; ++s) clear_bit(s);
    highest_ = seq;
  } else if (highest_ - seq >= window_) {
    ++stale_;
    return Arrival::Stale;
  } else if (seen(seq)) {
    ++duplicated_;
    return Arrival::Duplicate;
  } else {
    kind = Arrival::Late;
    ++reordered_;
    lowest_ = std::min(lowest_, seq);
  }
  mark(seq);
  ++delivered_;
  add_latency(send_stamp_ns, recv_ns);
  return kind;
}

std::uint64_t LinkStatsCollector::lost() const {
  if (!any_) return base_lost_;
  const std::uint64_t span = highest_ - lowest_ + 1;
  return base_lost_ + (span > delivered_ ? span - delivered_ : 0);
}

std::optional<std::uint64_t> LinkStatsCollector::highest_seq() const {
  return any_ ? std::optional<std::uint64_t>(highest_) : std::nullopt;
}

void LinkStatsCollector::reset() {
  std::fill(bits_.begin(), bits_.end(), 0);
  any_ = false;
  lowest_ = highest_ = 0;
  delivered_ = duplicated_ = reordered_ = stale_ = 0;
  foreign_ = resyncs_ = bad_stamps_ = base_delivered_ = base_lost_ = 0;
  pending_count_ = 0;
  latency_.reset();
}

}  // namespace dcalnet::linkemu
