#include "live/seq_tracker.hpp"

namespace dcalnet::live {

namespace {
// Holes remembered per stream to recognise late arrivals; beyond this the oldest are given up on
// (they stay counted as missing). 65 536 is a minute of a 1 kHz stream losing everything.
constexpr std::size_t kMaxHoles = 65536;
}  // namespace

void SeqTracker::add(const std::string& stream, std::uint64_t seq) {
  Stream& s = streams_[stream];
  ++c_.received;
  if (!s.any) {
    s.any = true;
    s.next = seq + 1;
    return;
  }
  if (seq >= s.next) {
    for (std::uint64_t k = s.next; k < seq && s.holes.size() < kMaxHoles; ++k) s.holes.insert(k);
    if (seq - s.next > kMaxHoles) s.holes_dropped += seq - s.next - kMaxHoles;
    s.next = seq + 1;
    while (s.holes.size() > kMaxHoles) {
      s.holes.erase(s.holes.begin());
      ++s.holes_dropped;
    }
    return;
  }
  if (const auto it = s.holes.find(seq); it != s.holes.end()) {
    s.holes.erase(it);
    ++c_.late;
  } else {
    ++c_.duplicates;
  }
}

SeqCounts SeqTracker::counts() const {
  SeqCounts c = c_;
  c.streams = streams_.size();
  c.missing = 0;
  for (const auto& [k, s] : streams_) c.missing += s.holes.size() + s.holes_dropped;
  return c;
}

}  // namespace dcalnet::live
