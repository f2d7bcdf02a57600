// ImpairedReader<T> over a fake in-memory dds::Reader<T> (no DDS): delays by an injected clock,
// loss pattern equal to the emulator's, duplicates, lockstep steps, handler mode, stats message.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <set>
#include <vector>

#include "dds/link.hpp"

namespace dcalnet::dds {
namespace {

using linkemu::LinkConfig;
using linkemu::LinkEmulator;
using linkemu::TimeBase;

/// An in-memory Reader: deliver() plays the backend's listener thread.
template <class T>
class FakeReader final : public Reader<T> {
 public:
  bool take(T&) override { return false; }  // the wrapper must use the listener, not polling
  void on_data(std::function<void(const T&)> h) override { handler_ = std::move(h); }
  int matched_writers() const override { return 1; }
  bool wait_for_writers(int, std::chrono::milliseconds) const override { return true; }
  void on_event(EventHandler) override {}
  QosProfile effective_qos() const override { return QosProfile{}; }
  void deliver(const T& s) { handler_(s); }

 private:
  std::function<void(const T&)> handler_;
};

/// The test owns the fake through a raw pointer; the ImpairedReader owns it for real.
template <class T>
std::pair<std::unique_ptr<Reader<T>>, FakeReader<T>*> make_fake() {
  auto f = std::make_unique<FakeReader<T>>();
  auto* raw = f.get();
  return {std::move(f), raw};
}

JointStateMsg state(std::uint64_t seq, std::int64_t stamp_ns) {
  JointStateMsg m;
  m.seq = seq;
  m.send_stamp_ns = stamp_ns;
  m.q = Vec::Constant(2, static_cast<double>(seq));
  return m;
}

LinkConfig link(const char* name) {
  LinkConfig c;
  c.name = name;
  return c;
}

/// One injected clock for both the release ticks and the receive stamps (ns).
struct FakeClock {
  std::int64_t t = 0;
  ImpairedReaderOptions<JointStateMsg> options() {
    ImpairedReaderOptions<JointStateMsg> o;
    o.now = [this] { return t; };
    o.wall_now = [this] { return t; };
    return o;
  }
};

TEST(ImpairedReader, FixedDelayReleasesExactlyWhenDue) {
  FakeClock clk;
  auto c = link("state");
  c.delay_s = 0.002;
  auto [inner, fake] = make_fake<JointStateMsg>();
  ImpairedReader<JointStateMsg> r(std::move(inner), LinkEmulator(c, 1), clk.options());
  fake->deliver(state(0, 0));
  JointStateMsg out;
  clk.t = 1'999'999;
  EXPECT_FALSE(r.take(out));
  EXPECT_EQ(r.next_release_tick(), 2'000'000);
  clk.t = 2'000'000;
  ASSERT_TRUE(r.take(out));
  EXPECT_EQ(out.seq, 0U);
  EXPECT_EQ(out.q(1), 0.0);
  EXPECT_FALSE(r.take(out));
  EXPECT_EQ(r.stats().latency().max_ns(), 2'000'000);  // stamp 0 → received at 2 ms
}

TEST(ImpairedReader, PassThroughDeliversImmediately) {
  FakeClock clk;
  auto [inner, fake] = make_fake<JointStateMsg>();
  ImpairedReader<JointStateMsg> r(std::move(inner), LinkEmulator(link("state"), 1), clk.options());
  JointStateMsg out;
  for (std::uint64_t s = 0; s < 100; ++s) {
    fake->deliver(state(s, clk.t));
    ASSERT_TRUE(r.take(out));
    EXPECT_EQ(out.seq, s);
  }
  EXPECT_EQ(r.link_stats().delivered, 100U);
  EXPECT_EQ(r.link_stats().lost, 0U);
}

TEST(ImpairedReader, LossPatternIsTheEmulatorsAndStatsSeeIt) {
  FakeClock clk;
  auto c = link("state");
  c.delay_s = 0.0015;
  c.jitter = {linkemu::JitterConfig::Distribution::Uniform, 0.0005};
  c.loss.model = linkemu::LossConfig::Model::Bernoulli;
  c.loss.p = 0.2;
  constexpr std::uint64_t kN = 5000;
  auto [inner, fake] = make_fake<JointStateMsg>();
  auto opts = clk.options();
  opts.expect_first_seq = 0;
  ImpairedReader<JointStateMsg> r(std::move(inner), LinkEmulator(c, 99), opts);

  LinkEmulator oracle(c, 99);  // same seed and link: the same decisions, independently
  std::set<std::uint64_t> expected;
  for (std::uint64_t s = 0; s < kN; ++s)
    if (oracle.decide(s).copies > 0) expected.insert(s);

  std::set<std::uint64_t> got;
  JointStateMsg out;
  std::uint64_t prev = 0;
  for (std::uint64_t s = 0; s < kN + 5; ++s) {  // 1 kHz; 5 ms more to drain
    clk.t = static_cast<std::int64_t>(s) * 1'000'000;
    if (s < kN) fake->deliver(state(s, clk.t));
    while (r.take(out)) {
      if (!got.empty()) {
        EXPECT_GT(out.seq, prev);  // in order: no reordering configured
      }
      prev = out.seq;
      got.insert(out.seq);
    }
  }
  EXPECT_EQ(got, expected);
  const auto cnt = r.counters();
  EXPECT_EQ(cnt.arrivals, kN);
  EXPECT_EQ(cnt.dropped, kN - expected.size());
  EXPECT_EQ(cnt.queued, 0U);
  const auto m = r.link_stats();
  EXPECT_EQ(m.link, "state");
  EXPECT_EQ(m.delivered, expected.size());
  // Lost = every dropped seq up to the highest delivered (drops after it are not yet visible).
  const auto highest = *expected.rbegin();
  EXPECT_EQ(m.lost, highest + 1 - expected.size());
  EXPECT_EQ(m.duplicated, 0U);
  EXPECT_EQ(m.reordered, 0U);
  // Delays are 1.5 ms ± 0.5 ms, but the release clock ticks in 1 ms steps here and in-order
  // clamping can only add: every latency lies in [1 ms, 3 ms].
  EXPECT_GE(m.latency_p50_us, 1000.0 * (1.0 - linkemu::LatencyHistogram::kRelativeError));
  EXPECT_LE(m.latency_max_us, 3000.0);
}

// Issue #10 §4: another experiment's samples (same domains, another robot_id) are dropped before
// the emulator and every statistic: the emulator's decisions for our stream are those of a run
// without them (the oracle), nothing of theirs is delivered, counted, or moves the link stats.
TEST(ImpairedReader, SamplesTheFilterRefusesNeverReachTheEmulatorOrTheStatistics) {
  FakeClock clk;
  auto c = link("state");
  c.loss.model = linkemu::LossConfig::Model::Bernoulli;
  c.loss.p = 0.3;
  auto [inner, fake] = make_fake<JointStateMsg>();
  auto opts = clk.options();
  opts.expect_first_seq = 0;
  opts.accept = [](const JointStateMsg& m) { return m.robot_id == 1; };
  ImpairedReader<JointStateMsg> r(std::move(inner), LinkEmulator(c, 5), opts);
  LinkEmulator oracle(c, 5);
  std::uint64_t expected = 0;
  JointStateMsg out;
  constexpr std::uint64_t kN = 1000;
  for (std::uint64_t s = 0; s < kN; ++s) {
    auto ours = state(s, clk.t);
    ours.robot_id = 1;
    auto theirs = state(s + 500'000, clk.t);  // another run's stream, far from ours
    theirs.robot_id = 2;
    fake->deliver(theirs);
    fake->deliver(ours);
    if (oracle.decide(s).copies > 0) ++expected;
    while (r.take(out)) EXPECT_EQ(out.robot_id, 1U);
  }
  const auto cnt = r.counters();
  EXPECT_EQ(cnt.not_accepted, kN);  // every foreign sample, counted
  EXPECT_EQ(cnt.arrivals, kN);      // only ours reached the emulator
  EXPECT_EQ(cnt.released, expected);  // and its decisions are the oracle's, seq for seq
  const auto m = r.link_stats();
  EXPECT_EQ(m.delivered, expected);
  EXPECT_EQ(m.duplicated, 0U);
  EXPECT_EQ(m.reordered, 0U);
}

TEST(ImpairedReader, DuplicatesReachTheReaderAndAreCounted) {
  FakeClock clk;
  auto c = link("command");
  c.duplicate_p = 1.0;  // every sample twice
  auto [inner, fake] = make_fake<TorqueCommandMsg>();
  ImpairedReaderOptions<TorqueCommandMsg> o;
  o.now = [&] { return clk.t; };
  o.wall_now = [&] { return clk.t; };
  ImpairedReader<TorqueCommandMsg> r(std::move(inner), LinkEmulator(c, 3), o);
  TorqueCommandMsg m;
  m.law = "dcal";
  int copies = 0;
  for (std::uint64_t s = 0; s < 10; ++s) {
    m.seq = s;
    fake->deliver(m);
    TorqueCommandMsg out;
    while (r.take(out)) {
      EXPECT_EQ(out.seq, s);
      EXPECT_EQ(out.law, "dcal");
      ++copies;
    }
  }
  EXPECT_EQ(copies, 20);
  EXPECT_EQ(r.link_stats().delivered, 10U);
  EXPECT_EQ(r.link_stats().duplicated, 10U);
  EXPECT_EQ(r.counters().duplicated, 10U);
}

TEST(ImpairedReader, LockstepCountsDelayInSteps) {
  // 2.5 ms at a 1 ms step = 3 steps; seq k is "sent" at step k, so it is readable from step k + 3
  // whenever the listener happened to run.
  std::int64_t step = 0;
  auto c = link("state");
  c.delay_s = 0.0025;
  auto [inner, fake] = make_fake<JointStateMsg>();
  ImpairedReaderOptions<JointStateMsg> o;
  o.time_base = TimeBase::lockstep(1e-3);
  o.now = [&] { return step; };
  ImpairedReader<JointStateMsg> r(std::move(inner), LinkEmulator(c, 1), o);
  for (std::uint64_t s = 0; s < 10; ++s) fake->deliver(state(s, 0));  // all arrive early
  EXPECT_TRUE(r.wait_for_arrival(9, std::chrono::milliseconds(0)));
  EXPECT_EQ(r.last_arrival_seq(), 9U);
  JointStateMsg out;
  for (step = 0; step < 13; ++step) {
    std::vector<std::uint64_t> now_ready;
    while (r.take(out)) now_ready.push_back(out.seq);
    if (step < 3) {
      EXPECT_TRUE(now_ready.empty()) << step;
    } else {
      EXPECT_EQ(now_ready, std::vector<std::uint64_t>{static_cast<std::uint64_t>(step - 3)}) << step;
    }
  }
}

TEST(ImpairedReader, LockstepLossMeansNeverArrives) {
  std::int64_t step = 0;
  auto c = link("state");
  c.loss.model = linkemu::LossConfig::Model::Bernoulli;
  c.loss.p = 0.3;
  auto [inner, fake] = make_fake<JointStateMsg>();
  ImpairedReaderOptions<JointStateMsg> o;
  o.time_base = TimeBase::lockstep(1e-3);
  o.now = [&] { return step; };
  ImpairedReader<JointStateMsg> r(std::move(inner), LinkEmulator(c, 8), o);
  LinkEmulator oracle(c, 8);
  JointStateMsg out;
  for (std::uint64_t s = 0; s < 1000; ++s, ++step) {
    fake->deliver(state(s, 0));
    const bool arrives = oracle.decide(s).copies > 0;
    ASSERT_EQ(r.take(out), arrives) << s;
    ASSERT_FALSE(r.take(out));
  }
}

TEST(ImpairedReader, HandlerModeDeliversOnArrivalAndOnDispatch) {
  FakeClock clk;
  auto c = link("state");
  c.delay_s = 0.001;
  auto [inner, fake] = make_fake<JointStateMsg>();
  ImpairedReader<JointStateMsg> r(std::move(inner), LinkEmulator(c, 1), clk.options());
  std::vector<std::uint64_t> got;
  r.on_data([&](const JointStateMsg& m) { got.push_back(m.seq); });
  fake->deliver(state(0, 0));
  EXPECT_TRUE(got.empty());  // not due yet
  clk.t = 1'000'000;
  fake->deliver(state(1, clk.t));  // an arrival releases what is due (seq 0)
  EXPECT_EQ(got, std::vector<std::uint64_t>{0});
  clk.t = 2'000'000;
  EXPECT_EQ(r.dispatch(), 1U);
  EXPECT_EQ(got, (std::vector<std::uint64_t>{0, 1}));
  EXPECT_EQ(r.dispatch(), 0U);
}

TEST(ImpairedReader, ReleaseThreadDeliversWithoutPolling) {
  // Real steady clock; asserts only that everything arrives in order, never how fast.
  auto c = link("state");
  c.delay_s = 0.002;
  c.jitter = {linkemu::JitterConfig::Distribution::Uniform, 0.001};
  auto [inner, fake] = make_fake<JointStateMsg>();
  ImpairedReaderOptions<JointStateMsg> o;
  o.release_thread = true;
  ImpairedReader<JointStateMsg> r(std::move(inner), LinkEmulator(c, 1), o);
  std::mutex m;
  std::condition_variable cv;
  std::vector<std::uint64_t> got;
  r.on_data([&](const JointStateMsg& s) {
    std::lock_guard lk(m);
    got.push_back(s.seq);
    cv.notify_all();
  });
  constexpr std::uint64_t kN = 50;
  for (std::uint64_t s = 0; s < kN; ++s) fake->deliver(state(s, wall_now_ns()));
  std::unique_lock lk(m);
  // Generous: only a hang fails this (e.g. a missed wake-up), not a slow machine.
  ASSERT_TRUE(cv.wait_for(lk, std::chrono::seconds(30), [&] { return got.size() == kN; }));
  for (std::uint64_t s = 0; s < kN; ++s) EXPECT_EQ(got[s], s);
}

TEST(ImpairedReader, UnsequencedTypeUsesArrivalOrder) {
  FakeClock clk;
  auto [inner, fake] = make_fake<AdaptationStatusMsg>();
  ImpairedReaderOptions<AdaptationStatusMsg> o;
  o.now = [&] { return clk.t; };
  ImpairedReader<AdaptationStatusMsg> r(std::move(inner), LinkEmulator(link("status"), 1), o);
  AdaptationStatusMsg m;
  for (int i = 0; i < 5; ++i) {
    m.t = i;
    fake->deliver(m);
  }
  AdaptationStatusMsg out;
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(r.take(out));
    EXPECT_EQ(out.t, i);
  }
  EXPECT_EQ(r.link_stats().delivered, 5U);
  EXPECT_EQ(r.stats().latency().count(), 0U);  // no send stamp on this type
}

TEST(ImpairedReader, BadOptionsAreRejected) {
  auto [inner, fake] = make_fake<JointStateMsg>();
  (void)fake;
  ImpairedReaderOptions<JointStateMsg> o;
  o.time_base = TimeBase::lockstep(1e-3);  // but no step clock
  EXPECT_THROW(ImpairedReader<JointStateMsg>(std::move(inner), LinkEmulator(link("state"), 1), o),
               std::invalid_argument);
}

TEST(LinkStatsMsg, FilledFromCollector) {
  linkemu::LinkStatsCollector c;
  for (std::uint64_t s = 0; s < 100; ++s)
    if (s != 50) c.record(s, 0, static_cast<std::int64_t>(s + 1) * 1000);  // latency (s+1) µs
  c.record(7, 0, 1);  // duplicate
  const auto m = make_link_stats("state", c);
  EXPECT_EQ(m.link, "state");
  EXPECT_EQ(m.delivered, 99U);
  EXPECT_EQ(m.lost, 1U);
  EXPECT_EQ(m.duplicated, 1U);
  EXPECT_EQ(m.reordered, 0U);
  const double tol = linkemu::LatencyHistogram::kRelativeError;
  // Latencies 1..100 µs without 51: nearest-rank p50 = 50 µs, p90 = 91 µs, p99 = 99 µs.
  EXPECT_NEAR(m.latency_p50_us, 50.0, 50.0 * tol);
  EXPECT_NEAR(m.latency_p90_us, 91.0, 91.0 * tol);
  EXPECT_NEAR(m.latency_p99_us, 99.0, 99.0 * tol);
  EXPECT_DOUBLE_EQ(m.latency_max_us, 100.0);
}

TEST(LinkTraits, SeqAndStampPerMessageType) {
  JointStateMsg j;
  j.seq = 4;
  j.send_stamp_ns = 77;
  EXPECT_EQ(link_seq(j), 4U);
  EXPECT_EQ(link_send_stamp_ns(j), 77);
  TorqueCommandMsg t;
  t.seq = 5;
  t.send_stamp_ns = 88;
  EXPECT_EQ(link_seq(t), 5U);
  EXPECT_EQ(link_send_stamp_ns(t), 88);
  HeartbeatMsg h;
  h.counter = 6;
  EXPECT_EQ(link_seq(h), 6U);
  EXPECT_FALSE(link_send_stamp_ns(h));
  static_assert(LinkTraits<ParamEstimateMsg>::has_seq && !LinkTraits<ParamEstimateMsg>::has_stamp);
  static_assert(!LinkTraits<TableChunkMsg>::has_seq);
}

}  // namespace
}  // namespace dcalnet::dds
