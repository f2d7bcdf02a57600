#pragma once
// ReceivePacer: the rule by which a receive thread of web::DdsTap reads in bursts (the why and the
// guarantees: services/web/dds_tap.hpp), apart from the clock so that it can be tested. after() is
// called once a sample was handled; it says how long to sleep before the next read.
#include <cstdint>

namespace dcalnet::live {

class ReceivePacer {
 public:
  /// A sample older than this [ns] (receive time − source timestamp) waited in the buffer.
  static constexpr std::int64_t kBacklogAge = 2'000'000;
  /// A gap longer than this [ns] between two samples' handling: the thread was blocked in between.
  static constexpr std::int64_t kIdleGap = 100'000;
  /// Samples per pace period below which a thread is not busy and never sleeps: once the 1 kHz
  /// streams stopped (the end of a run) samples are read at once.
  static constexpr std::uint64_t kBusy = 5;
  explicit ReceivePacer(std::int64_t pace_ns) : pace_ns_(pace_ns) {}
  /// `start_ns`: when this sample's handling began (steady clock); `age_ns`: receive time − its
  /// source timestamp (system clock; a value beyond ±1 s means the clocks differ: ignored).
  /// Returns the sleep [ns] (0 = none); `end_ns` is when the handling ended.
  std::int64_t after(std::int64_t start_ns, std::int64_t end_ns, std::int64_t age_ns);
  std::uint64_t sleeps() const { return sleeps_; }

 private:
  std::int64_t pace_ns_;
  std::int64_t last_end_ns_ = -1;
  std::uint64_t sleeps_ = 0;
  std::int64_t recent_[kBusy] = {};  ///< start times of the last kBusy samples (a ring)
  std::uint64_t n_ = 0;              ///< samples seen
  bool slept_ = false;               ///< the last fresh sample started a sleep
  std::uint64_t since_sleep_ = 0;    ///< samples read from the buffer since that sleep
};

inline std::int64_t ReceivePacer::after(std::int64_t start_ns, std::int64_t end_ns, std::int64_t age_ns) {
  const bool was_idle = last_end_ns_ < 0 || start_ns - last_end_ns_ > kIdleGap;
  last_end_ns_ = end_ns;
  if (pace_ns_ <= 0) return 0;
  recent_[n_ % kBusy] = start_ns;
  ++n_;
  if (!was_idle) {  // read from the buffer: no decision
    ++since_sleep_;
    return 0;
  }
  // a fresh sample (the thread had been blocked): busy = kBusy samples per pace period, measured
  // by what queued during the last sleep, or else by the start times of the last kBusy samples
  const bool busy = slept_ ? since_sleep_ + 1 >= kBusy : n_ >= kBusy && start_ns - recent_[n_ % kBusy] < pace_ns_;
  slept_ = false;
  since_sleep_ = 0;
  if (!busy) return 0;
  // waited in the buffer (same host's clock): the thread is behind, catch up first
  if (age_ns > kBacklogAge && age_ns < 1'000'000'000) return 0;
  ++sleeps_;
  slept_ = true;
  last_end_ns_ = end_ns + pace_ns_;  // the sleep itself is no idle gap
  return pace_ns_;
}

}  // namespace dcalnet::live
