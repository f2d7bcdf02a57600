// LinkStatsCollector on hand-built arrival sequences, and the latency histogram's error bound.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "linkemu/link_stats.hpp"

namespace dcalnet::linkemu {
namespace {

using A = LinkStatsCollector::Arrival;

std::vector<A> feed(LinkStatsCollector& c, const std::vector<std::uint64_t>& seqs) {
  std::vector<A> kinds;
  for (const auto s : seqs) kinds.push_back(c.record(s, std::nullopt, 0));
  return kinds;
}

TEST(LinkStats, GapIsLossUntilTheLateSampleArrives) {
  LinkStatsCollector c;
  feed(c, {0, 1, 2, 4, 5});
  EXPECT_EQ(c.delivered(), 5U);
  EXPECT_EQ(c.lost(), 1U);  // seq 3
  EXPECT_EQ(c.reordered(), 0U);
  EXPECT_EQ(c.record(3, std::nullopt, 0), A::Late);
  EXPECT_EQ(c.delivered(), 6U);
  EXPECT_EQ(c.lost(), 0U);
  EXPECT_EQ(c.reordered(), 1U);
  EXPECT_EQ(c.highest_seq(), 5U);
}

TEST(LinkStats, DuplicatesAreCountedOnceAsDelivered) {
  LinkStatsCollector c;
  const auto k = feed(c, {10, 11, 11, 12, 10, 13, 13});
  EXPECT_EQ(k, (std::vector<A>{A::New, A::New, A::Duplicate, A::New, A::Duplicate, A::New, A::Duplicate}));
  EXPECT_EQ(c.delivered(), 4U);
  EXPECT_EQ(c.duplicated(), 3U);
  EXPECT_EQ(c.lost(), 0U);
  EXPECT_EQ(c.reordered(), 0U);  // a duplicate of an old seq is not a reordering
}

TEST(LinkStats, DuplicateOfALateSampleAndBursts) {
  LinkStatsCollector c;
  feed(c, {0, 1, 5, 6, 3, 3, 9});
  // Received 0 1 3 5 6 9 of 0..9: lost 2 4 7 8.
  EXPECT_EQ(c.delivered(), 6U);
  EXPECT_EQ(c.lost(), 4U);
  EXPECT_EQ(c.reordered(), 1U);
  EXPECT_EQ(c.duplicated(), 1U);
}

TEST(LinkStats, RunStartsAtFirstArrivalUnlessToldOtherwise) {
  LinkStatsCollector late_join;
  feed(late_join, {100, 101, 103});
  EXPECT_EQ(late_join.lost(), 1U);  // 0..99 were before this receiver existed

  LinkStatsCollector from_zero;
  from_zero.expect_first(0);
  feed(from_zero, {100, 101, 103});
  EXPECT_EQ(from_zero.lost(), 101U);  // 0..99 and 102
}

TEST(LinkStats, ArrivalBelowTheFirstExtendsTheRun) {
  LinkStatsCollector c;
  feed(c, {5, 6, 3});  // 3 was overtaken by 5 and 6: a reordering, and 4 is now a gap
  EXPECT_EQ(c.reordered(), 1U);
  EXPECT_EQ(c.lost(), 1U);
  EXPECT_EQ(c.record(4, std::nullopt, 0), A::Late);
  EXPECT_EQ(c.lost(), 0U);
}

TEST(LinkStats, WindowSlidesAndOldArrivalsAreStale) {
  LinkStatsCollector c(64);
  feed(c, {0, 1});
  EXPECT_EQ(c.record(200, std::nullopt, 0), A::New);  // jump beyond the window clears it
  EXPECT_EQ(c.lost(), 198U);
  EXPECT_EQ(c.record(1, std::nullopt, 0), A::Stale);  // 199 behind: can't tell dup from late
  EXPECT_EQ(c.stale(), 1U);
  EXPECT_EQ(c.record(150, std::nullopt, 0), A::Late);  // 50 behind: still tracked
  EXPECT_EQ(c.record(150, std::nullopt, 0), A::Duplicate);
  // Walking forward one by one reuses every bit position: no false duplicates.
  for (std::uint64_t s = 201; s < 1000; ++s) ASSERT_EQ(c.record(s, std::nullopt, 0), A::New) << s;
  EXPECT_EQ(c.record(999 - 63, std::nullopt, 0), A::Duplicate);
  EXPECT_EQ(c.duplicated(), 2U);
}

TEST(LinkStats, LatencyOnFirstReceptionsOnly) {
  LinkStatsCollector c;
  c.record(0, 1'000, 3'000);    // 2 µs
  c.record(0, 1'000, 90'000);   // duplicate: not a latency sample
  c.record(1, 2'000, 6'000);    // 4 µs
  c.record(2, std::nullopt, 9'000);  // unstamped type: counted, no latency
  EXPECT_EQ(c.latency().count(), 2U);
  EXPECT_EQ(c.latency().max_ns(), 4'000);
  EXPECT_EQ(c.latency().min_ns(), 2'000);
  EXPECT_DOUBLE_EQ(c.latency().mean_ns(), 3'000.0);
  c.reset();
  EXPECT_EQ(c.delivered(), 0U);
  EXPECT_EQ(c.latency().count(), 0U);
}

/// Exact nearest-rank quantile of sorted values.
double nearest_rank(const std::vector<std::int64_t>& sorted, double q) {
  const auto rank = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(q * static_cast<double>(sorted.size()))));
  return static_cast<double>(sorted[rank - 1]);
}

TEST(LatencyHistogram, QuantilesWithinStatedRelativeError) {
  // Log-normal latencies around 200 µs spanning ~3 decades, plus a long tail.
  std::mt19937_64 rng(123);
  std::lognormal_distribution<double> ln(std::log(200e3), 1.0);
  LatencyHistogram h;
  std::vector<std::int64_t> v;
  for (int i = 0; i < 100'000; ++i) {
    const auto ns = static_cast<std::int64_t>(ln(rng)) + 150;
    v.push_back(ns);
    h.add(ns);
  }
  std::sort(v.begin(), v.end());
  for (const double q : {0.0, 0.01, 0.1, 0.5, 0.9, 0.99, 0.999}) {
    const double exact = nearest_rank(v, q);
    // The stated bound (kRelativeError = 10^(1/128) − 1, half a log bin).
    EXPECT_LE(std::abs(h.quantile_ns(q) - exact) / exact, LatencyHistogram::kRelativeError)
        << "q " << q << " exact " << exact << " got " << h.quantile_ns(q);
  }
  EXPECT_DOUBLE_EQ(h.quantile_ns(1.0), static_cast<double>(v.back()));  // max is exact
}

TEST(LatencyHistogram, ConstantLatencyIsExact) {
  // All samples equal: the bin centre is clamped to [min, max], so the answer is exact.
  LatencyHistogram h;
  for (int i = 0; i < 1000; ++i) h.add(2'000'000);
  EXPECT_DOUBLE_EQ(h.quantile_ns(0.5), 2e6);
  EXPECT_DOUBLE_EQ(h.quantile_ns(0.99), 2e6);
}

TEST(LatencyHistogram, UnderflowAndOverflow) {
  LatencyHistogram h;
  h.add(-500);  // negative: clock offset between hosts
  h.add(50);
  h.add(500'000'000'000);  // 500 s: beyond the last bin
  EXPECT_EQ(h.count(), 3U);
  EXPECT_LE(std::abs(h.quantile_ns(0.5) - 50.0), LatencyHistogram::kMinNs);  // absolute bound below 100 ns
  EXPECT_DOUBLE_EQ(h.quantile_ns(0.99), 5e11);  // overflow reports the exact max
  EXPECT_EQ(h.min_ns(), -500);
}

}  // namespace
}  // namespace dcalnet::linkemu
