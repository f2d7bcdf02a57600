// DelayLine: release times, in-order clamping, reordering only for marked copies, growth.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "linkemu/delay_line.hpp"
#include "linkemu/link_emulator.hpp"
#include "linkemu/link_stats.hpp"

namespace dcalnet::linkemu {
namespace {

TEST(DelayLine, ReleasesAtDueTick) {
  DelayLine<int> d(4);
  d.push(1, 100);
  int out = 0;
  EXPECT_FALSE(d.pop(99, out));
  EXPECT_EQ(d.next_release(), 100);
  ASSERT_TRUE(d.pop(100, out));
  EXPECT_EQ(out, 1);
  EXPECT_TRUE(d.empty());
  EXPECT_FALSE(d.next_release());
}

TEST(DelayLine, InOrderCopiesNeverOvertake) {
  // Sample 2 is due before sample 1, but without reordering it waits: release = max(own, previous).
  DelayLine<int> d(4);
  EXPECT_EQ(d.push(1, 500), 500);
  EXPECT_EQ(d.push(2, 200), 500);
  EXPECT_EQ(d.push(3, 600), 600);
  int out = 0;
  EXPECT_FALSE(d.pop(499, out));
  ASSERT_TRUE(d.pop(500, out));
  EXPECT_EQ(out, 1);
  ASSERT_TRUE(d.pop(500, out));
  EXPECT_EQ(out, 2);
  EXPECT_FALSE(d.pop(599, out));
}

TEST(DelayLine, ReorderedCopiesBypassTheQueue) {
  DelayLine<int> d(4);
  d.push(1, 900, /*reordered=*/true);
  d.push(2, 300);
  d.push(3, 400);
  d.push(4, 350, /*reordered=*/true);
  std::vector<int> got;
  int out = 0;
  for (std::int64_t t = 0; t <= 1000; t += 50)
    while (d.pop(t, out)) got.push_back(out);
  EXPECT_EQ(got, (std::vector<int>{2, 4, 3, 1}));
  // The reordered copy 1 did not hold back 2 and 3.
}

TEST(DelayLine, GrowsInsteadOfDropping) {
  DelayLine<std::string> d(2);
  for (int i = 0; i < 100; ++i) d.push(std::to_string(i), 1000 + i);
  EXPECT_EQ(d.size(), 100U);
  EXPECT_GT(d.growths(), 0U);
  std::string out;
  for (int i = 0; i < 100; ++i) {
    ASSERT_TRUE(d.pop(5000, out));
    EXPECT_EQ(out, std::to_string(i));
  }
}

TEST(DelayLine, HeavyJitterAt1kHzStaysInOrder) {
  // 1 kHz arrivals with σ = 3 ms normal jitter: most samples would overtake; none may.
  LinkConfig c;
  c.name = "state";
  c.delay_s = 0.010;
  c.jitter = {JitterConfig::Distribution::Normal, 0.003};
  LinkEmulator e(c, 21);
  const auto tb = TimeBase::realtime();
  DelayLine<std::uint64_t> d;
  LinkStatsCollector stats;
  std::uint64_t out = 0, expected = 0;
  std::int64_t prev_release = 0;
  int clamped = 0;
  for (std::uint64_t s = 0; s < 20'000; ++s) {
    const std::int64_t now = static_cast<std::int64_t>(s) * 1'000'000;
    const auto dec = e.decide(s);
    const std::int64_t due = now + tb.ticks(dec.copy[0].delay_s);
    const std::int64_t rel = d.push(s, due, dec.copy[0].reordered);
    EXPECT_GE(rel, prev_release);
    clamped += rel > due;
    prev_release = rel;
    while (d.pop(now, out)) {
      EXPECT_EQ(out, expected++);
      stats.record(out, std::nullopt, now);
    }
  }
  EXPECT_EQ(stats.reordered(), 0U);
  EXPECT_GT(clamped, 1000);  // the clamp was exercised, not vacuous
}

TEST(DelayLine, ReorderedFractionMatchesConfig) {
  // 1 kHz, no jitter, 2 % of copies held 5 ms extra: each of them arrives after ~5 later seqs, so
  // the receiver's reordered count equals the emulator's marked copies exactly.
  LinkConfig c;
  c.name = "state";
  c.delay_s = 0.001;
  c.reorder = {0.02, 0.005};
  LinkEmulator e(c, 4);
  const auto tb = TimeBase::realtime();
  DelayLine<std::uint64_t> d;
  LinkStatsCollector stats;
  constexpr int kN = 100'000;
  int marked = 0, marked_tail = 0;
  std::uint64_t out = 0;
  for (std::uint64_t s = 0; s < kN + 10; ++s) {
    const std::int64_t now = static_cast<std::int64_t>(s) * 1'000'000;
    if (s < kN) {
      const auto dec = e.decide(s);
      marked += dec.copy[0].reordered;
      if (s + 6 >= kN) marked_tail += dec.copy[0].reordered;
      d.push(s, now + tb.ticks(dec.copy[0].delay_s), dec.copy[0].reordered);
    }
    while (d.pop(now, out)) stats.record(out, std::nullopt, now);
  }
  EXPECT_EQ(stats.delivered(), static_cast<std::uint64_t>(kN));
  EXPECT_EQ(stats.lost(), 0U);
  // A marked seq s is released at s + 6 ms, after the unmarked s+1 … s+5: one late arrival each
  // (back-to-back marked seqs are both overtaken by the next unmarked one). Only marked seqs among
  // the last 6 may have no later seq to overtake them.
  EXPECT_LE(stats.reordered(), static_cast<std::uint64_t>(marked));
  EXPECT_GE(stats.reordered() + static_cast<std::uint64_t>(marked_tail), static_cast<std::uint64_t>(marked));
  EXPECT_NEAR(static_cast<double>(marked) / kN, 0.02, 5.0 * std::sqrt(0.02 * 0.98 / kN));
}

}  // namespace
}  // namespace dcalnet::linkemu
