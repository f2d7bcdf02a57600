// A foreign or forged sample never corrupts a link statistic (label `unit`): a seq far from the
// stream is counted apart and moves nothing; a sender that really jumped is followed after
// LinkStatsCollector::kConfirm arrivals in a row; an absurd send stamp is not a latency.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>

#include "linkemu/link_stats.hpp"

using namespace dcalnet::linkemu;
using A = LinkStatsCollector::Arrival;

namespace {

TEST(ForeignSamples, OneForeignSeqCannotMakeAGiantLoss) {
  // The symptom this guards against: "lost 999994548 of 1000000003" after one sample of another
  // sender with seq 1e9 reached a 1 kHz link's receiver.
  LinkStatsCollector c;
  for (std::uint64_t s = 0; s < 5000; ++s) c.record(s, std::nullopt, 0);
  EXPECT_EQ(c.record(1'000'000'000, std::nullopt, 0), A::Foreign);
  for (std::uint64_t s = 5000; s < 10000; ++s) ASSERT_EQ(c.record(s, std::nullopt, 0), A::New) << s;
  EXPECT_EQ(c.delivered(), 10000u);
  EXPECT_EQ(c.lost(), 0u);
  EXPECT_EQ(c.foreign(), 1u);
  EXPECT_EQ(c.highest_seq(), 9999u);
  EXPECT_EQ(c.resyncs(), 0u);
}

TEST(ForeignSamples, StraysBelowTheStreamAndAtTheStartAreForeignToo) {
  LinkStatsCollector c;
  c.expect_first(0);
  // The very first arrival is a stray: the stream has not begun, yet it must not anchor it.
  EXPECT_EQ(c.record(std::numeric_limits<std::uint64_t>::max(), std::nullopt, 0), A::Foreign);
  for (std::uint64_t s = 0; s < 100; ++s) ASSERT_EQ(c.record(s, std::nullopt, 0), A::New) << s;
  EXPECT_EQ(c.lost(), 0u);
  EXPECT_EQ(c.foreign(), 1u);
  // Far below a stream that runs high (lowest − seq > max_jump).
  LinkStatsCollector hi(1 << 16, 1000);
  for (std::uint64_t s = 50'000; s < 50'100; ++s) hi.record(s, std::nullopt, 0);
  EXPECT_EQ(hi.record(3, std::nullopt, 0), A::Foreign);
  EXPECT_EQ(hi.lost(), 0u);
  EXPECT_EQ(hi.delivered(), 100u);
}

TEST(ForeignSamples, ASenderThatReallyJumpedIsFollowedAfterConfirmation) {
  LinkStatsCollector c(1 << 16, 1000);
  for (std::uint64_t s = 0; s < 100; ++s) c.record(s, std::nullopt, 0);  // 90..99 of them lost below
  // An outage longer than max_jump: the first kConfirm - 1 arrivals wait, the kConfirm-th confirms.
  EXPECT_EQ(c.record(10'000, std::nullopt, 0), A::Foreign);
  EXPECT_EQ(c.record(10'001, std::nullopt, 0), A::Foreign);
  EXPECT_EQ(c.record(10'003, std::nullopt, 0), A::New);
  EXPECT_EQ(c.resyncs(), 1u);
  EXPECT_EQ(c.foreign(), 0u) << "the confirmed arrivals are delivered, not foreign";
  EXPECT_EQ(c.delivered(), 103u);
  EXPECT_EQ(c.lost(), 1u) << "10002 within the new stream; the jump itself is not counted as loss";
  EXPECT_EQ(c.record(10'002, std::nullopt, 0), A::Late);
  EXPECT_EQ(c.lost(), 0u);
  // Strays that do not continue one another never confirm anything.
  EXPECT_EQ(c.record(900'000, std::nullopt, 0), A::Foreign);
  EXPECT_EQ(c.record(5'000'000, std::nullopt, 0), A::Foreign);
  EXPECT_EQ(c.record(10'004, std::nullopt, 0), A::New);
  EXPECT_EQ(c.foreign(), 2u);
  EXPECT_EQ(c.resyncs(), 1u);
}

TEST(ForeignSamples, AnAbsurdSendStampIsCountedNotAveraged) {
  LinkStatsCollector c;
  c.record(0, 1'000, 3'000);                                      // 2 µs
  c.record(1, 0, 1'700'000'000'000'000'000);                      // stamp of another clock (or 0)
  c.record(2, std::numeric_limits<std::int64_t>::min(), 5'000);   // forged: would overflow
  c.record(3, 4'000, 6'000);                                      // 2 µs
  EXPECT_EQ(c.delivered(), 4u) << "the samples themselves count";
  EXPECT_EQ(c.bad_stamps(), 2u);
  EXPECT_EQ(c.latency().count(), 2u);
  EXPECT_DOUBLE_EQ(c.latency().mean_ns(), 2'000.0);
  EXPECT_EQ(c.latency().max_ns(), 2'000);
}

}  // namespace
