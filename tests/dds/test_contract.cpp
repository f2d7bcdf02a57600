// The adapter's contract (participant.hpp), one suite run against every driver (kDrivers in
// dds_test_util.hpp: a new driver is one more entry there). In process, loopback only.
//  - events raised before on_event() are replayed in order, up to the queue bound; the rest are
//    counted, not silently lost;
//  - on_data() hands over what came before it, then each new sample, in order, never two handler
//    calls at once — also while samples keep arriving during the hand-over;
//  - a handler that throws is counted and delivery goes on;
//  - malformed samples are skipped and counted, on take() and on the listener path;
//  - wait_take() delivers on the caller's thread; wait_for_readers() wakes on the match;
//  - SampleInfo names the writer (one GUID per writer) and its source timestamp;
//  - the generic reader delivers every topic's samples as the JSON of its type.
// Domain ids 170 + 3 * test + driver index (170..199).
#include <gtest/gtest.h>

#include <atomic>
#include <condition_variable>
#include <map>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "dds/json.hpp"
#include "dds_test_util.hpp"
#include "probe_samples.hpp"

namespace dds = dcalnet::dds;
using K = dds::Event::Kind;
using namespace std::chrono_literals;

namespace {

class Contract : public ::testing::TestWithParam<dds::Backend> {
 protected:
  int domain(int test) const { return 170 + 3 * test + dcalnet::test::driver_index(GetParam()); }
};

dds::QosProfile reliable_keep_all() {
  dds::QosProfile q;
  q.name = "contract_keep_all";
  q.history = dds::QosProfile::History::KeepAll;
  q.max_blocking_time_s = 1.0;
  return q;
}

std::int64_t wall_ns() {  // CLOCK_REALTIME, what source timestamps are stamped with
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

dds::JointStateMsg state(std::uint64_t seq) {
  dds::JointStateMsg m;
  m.robot_id = 1;
  m.seq = seq;
  m.q = dcalnet::Vec::Constant(2, static_cast<double>(seq));
  m.qd = dcalnet::Vec::Zero(2);
  return m;
}

/// Collects a handler's calls; wait() blocks until n have come (or 10 s).
template <class T>
struct Collector {
  std::mutex m;
  std::condition_variable cv;
  std::vector<T> got;
  void add(const T& v) {
    std::lock_guard lk(m);
    got.push_back(v);
    cv.notify_all();
  }
  bool wait(std::size_t n, std::chrono::milliseconds t = 10s) {  // 10 s: loopback delivers in ms
    std::unique_lock lk(m);
    return cv.wait_for(lk, t, [&] { return got.size() >= n; });
  }
  std::vector<T> snapshot() {
    std::lock_guard lk(m);
    return got;
  }
};

TEST_P(Contract, EventsBeforeTheHandlerAreReplayedInOrderUpToTheBound) {
  DCALNET_SKIP_UNLESS_BUILT(GetParam());
  Collector<dds::Event> log;  // outlives the entities whose handlers use it
  auto p = dds::Participant::create(GetParam(), domain(0));
  dds::QosProfile q;
  q.name = "contract_deadline";
  q.deadline_s = 0.002;  // 2 ms: one missed deadline every 2 ms once the writer goes quiet
  const auto topic = dcalnet::test::unique_topic("replay_bound");
  auto r = p->create_reader<dds::JointStateMsg>(topic, q);
  auto w = p->create_writer<dds::JointStateMsg>(topic, q);
  ASSERT_TRUE(r->wait_for_writers(1, 10s));
  ASSERT_TRUE(w->write(state(0)));
  // Without a handler for 600 ms: ~300 deadline events, more than the queue keeps.
  std::this_thread::sleep_for(600ms);
  r->on_event([&](const dds::Event& e) { log.add(e); });
  ASSERT_TRUE(log.wait(dds::detail::EntityCore::kMaxPendingEvents));
  const auto events = log.snapshot();
  const auto stats = r->reader_stats();
  EXPECT_GT(stats.events_dropped, 0U) << "more events than the queue holds came before the handler";
  // The replayed events are the first ones, in order: the matched event, then deadline counts
  // that only grow.
  EXPECT_EQ(events.front().kind, K::SubscriptionMatched);
  int last = 0;
  for (std::size_t i = 1; i < dds::detail::EntityCore::kMaxPendingEvents; ++i) {
    if (events[i].kind != K::RequestedDeadlineMissed) continue;
    EXPECT_GT(events[i].count, last) << "event " << i;
    last = events[i].count;
  }
}

TEST_P(Contract, OnDataHandsOverEarlierSamplesThenNewOnesInOrderWhileSamplesKeepComing) {
  DCALNET_SKIP_UNLESS_BUILT(GetParam());
  std::atomic<int> inside{0};
  std::atomic<bool> overlapped{false};
  Collector<std::uint64_t> seqs;  // outlives the entities whose handlers use it
  auto p = dds::Participant::create(GetParam(), domain(1));
  const auto topic = dcalnet::test::unique_topic("handover");
  auto r = p->create_reader<dds::JointStateMsg>(topic, reliable_keep_all());
  auto w = p->create_writer<dds::JointStateMsg>(topic, reliable_keep_all());
  ASSERT_TRUE(w->wait_for_readers(1, 10s));
  ASSERT_TRUE(r->wait_for_writers(1, 10s));
  constexpr std::uint64_t kCount = 2000;
  std::thread writer([&] {
    for (std::uint64_t k = 0; k < kCount; ++k) w->write(state(k));
  });
  std::this_thread::sleep_for(2ms);  // some samples are there before the handler
  r->on_data([&](const dds::JointStateMsg& s) {
    if (inside.fetch_add(1) != 0) overlapped = true;
    seqs.add(s.seq);
    inside.fetch_sub(1);
  });
  writer.join();
  ASSERT_TRUE(seqs.wait(kCount)) << seqs.snapshot().size() << " of " << kCount;
  const auto got = seqs.snapshot();
  for (std::uint64_t k = 0; k < kCount; ++k) ASSERT_EQ(got[k], k) << "in order, none lost";
  EXPECT_FALSE(overlapped) << "two handler calls ran at once";
  EXPECT_EQ(r->reader_stats().delivered, kCount);
}

TEST_P(Contract, AThrowingHandlerIsCountedAndDeliveryGoesOn) {
  DCALNET_SKIP_UNLESS_BUILT(GetParam());
  Collector<std::uint64_t> seqs;  // outlives the entities whose handlers use it
  std::atomic<int> events{0};
  auto p = dds::Participant::create(GetParam(), domain(2));
  const auto topic = dcalnet::test::unique_topic("throwing");
  auto r = p->create_reader<dds::JointStateMsg>(topic, reliable_keep_all());
  auto w = p->create_writer<dds::JointStateMsg>(topic, reliable_keep_all());
  r->on_data([&](const dds::JointStateMsg& s) {
    seqs.add(s.seq);
    if (s.seq % 2 == 0) throw std::runtime_error("even sample");
  });
  w->on_event([&](const dds::Event&) {
    ++events;
    throw 42;  // not even a std::exception
  });
  ASSERT_TRUE(w->wait_for_readers(1, 10s));
  for (std::uint64_t k = 0; k < 10; ++k) ASSERT_TRUE(w->write(state(k)));
  ASSERT_TRUE(seqs.wait(10));
  EXPECT_EQ(seqs.snapshot(), (std::vector<std::uint64_t>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}));
  EXPECT_EQ(r->reader_stats().handler_errors, 5U);
  EXPECT_GE(events.load(), 1);  // the matched event reached the handler (which threw)
}

TEST_P(Contract, MalformedSamplesAreSkippedAndCountedOnBothPaths) {
  DCALNET_SKIP_UNLESS_BUILT(GetParam());
  Collector<std::uint64_t> got;  // outlives the entities whose handlers use it
  auto p = dds::Participant::create(GetParam(), domain(3));
  const auto topic = dcalnet::test::unique_topic("malformed");
  auto polled = p->create_reader<dds::HeartbeatMsg>(topic, reliable_keep_all());
  auto listened = p->create_reader<dds::HeartbeatMsg>(topic, reliable_keep_all());
  listened->on_data([&](const dds::HeartbeatMsg& m) { got.add(m.counter); });
  auto w = p->create_writer<dds::HeartbeatMsg>(topic, reliable_keep_all());
  ASSERT_TRUE(w->wait_for_readers(2, 10s));
  for (std::uint64_t k = 0; k < 6; ++k) {
    dds::HeartbeatMsg hb;
    hb.service = "svc";
    hb.counter = k;
    // Samples 2 and 4 carry a state octet outside ServiceState: no reader may deliver them.
    hb.state = k == 2 || k == 4 ? static_cast<dds::ServiceState>(42) : dds::ServiceState::Running;
    ASSERT_TRUE(w->write(hb));
  }
  ASSERT_TRUE(w->wait_for_acknowledgments(10s));
  ASSERT_TRUE(got.wait(4));
  EXPECT_EQ(got.snapshot(), (std::vector<std::uint64_t>{0, 1, 3, 5}));
  std::vector<std::uint64_t> taken;
  dds::HeartbeatMsg m;
  while (polled->take(m)) taken.push_back(m.counter);
  EXPECT_EQ(taken, (std::vector<std::uint64_t>{0, 1, 3, 5}));
  EXPECT_EQ(polled->reader_stats().malformed, 2U);
  EXPECT_EQ(listened->reader_stats().malformed, 2U);
}

TEST_P(Contract, WaitTakeDeliversOnTheCallersThreadAndTimesOut) {
  DCALNET_SKIP_UNLESS_BUILT(GetParam());
  auto p = dds::Participant::create(GetParam(), domain(4));
  const auto topic = dcalnet::test::unique_topic("wait_take");
  auto r = p->create_reader<dds::JointStateMsg>(topic, reliable_keep_all());
  dds::JointStateMsg s;
  EXPECT_FALSE(r->wait_take(s, 50ms)) << "nothing written yet";
  auto w = p->create_writer<dds::JointStateMsg>(topic, reliable_keep_all());
  ASSERT_TRUE(w->wait_for_readers(1, 10s));
  std::thread writer([&] {
    for (std::uint64_t k = 0; k < 100; ++k) {
      w->write(state(k));
      std::this_thread::sleep_for(200us);
    }
  });
  std::vector<std::uint64_t> got;
  while (got.size() < 100 && r->wait_take(s, 10s)) got.push_back(s.seq);
  writer.join();
  ASSERT_EQ(got.size(), 100U);
  for (std::uint64_t k = 0; k < 100; ++k) EXPECT_EQ(got[k], k);
  EXPECT_FALSE(r->wait_take(s, 20ms));
}

TEST_P(Contract, WaitForReadersWakesOnTheMatch) {
  DCALNET_SKIP_UNLESS_BUILT(GetParam());
  auto p = dds::Participant::create(GetParam(), domain(5));
  const auto topic = dcalnet::test::unique_topic("matched_wait");
  auto w = p->create_writer<dds::JointStateMsg>(topic, reliable_keep_all());
  EXPECT_FALSE(w->wait_for_readers(1, 100ms)) << "no reader exists";
  std::unique_ptr<dds::Reader<dds::JointStateMsg>> r;
  std::thread late([&] {
    std::this_thread::sleep_for(100ms);
    r = p->create_reader<dds::JointStateMsg>(topic, reliable_keep_all());
  });
  EXPECT_TRUE(w->wait_for_readers(1, 30s));
  late.join();
  EXPECT_EQ(w->matched_readers(), 1);
  EXPECT_TRUE(r->wait_for_writers(1, 10s));
}

TEST_P(Contract, SampleInfoNamesTheWriterAndItsTimestamp) {
  DCALNET_SKIP_UNLESS_BUILT(GetParam());
  auto p = dds::Participant::create(GetParam(), domain(6));
  const auto topic = dcalnet::test::unique_topic("sample_info");
  auto r = p->create_reader<dds::JointStateMsg>(topic, reliable_keep_all());
  auto w1 = p->create_writer<dds::JointStateMsg>(topic, reliable_keep_all());
  auto w2 = p->create_writer<dds::JointStateMsg>(topic, reliable_keep_all());
  ASSERT_TRUE(r->wait_for_writers(2, 10s));
  ASSERT_TRUE(w1->wait_for_readers(1, 10s));
  ASSERT_TRUE(w2->wait_for_readers(1, 10s));
  const auto before = wall_ns();
  ASSERT_TRUE(w1->write(state(1)));
  ASSERT_TRUE(w2->write(state(2)));
  ASSERT_TRUE(w1->write(state(3)));
  std::map<std::uint64_t, dds::SampleInfo> info;
  dds::JointStateMsg s;
  dds::SampleInfo i;
  for (int tries = 0; info.size() < 3 && tries < 1000; ++tries) {
    if (r->take_with_info(s, i)) info[s.seq] = i;
    else std::this_thread::sleep_for(1ms);
  }
  const auto after = wall_ns();
  ASSERT_EQ(info.size(), 3U);
  EXPECT_EQ(info[1].writer, info[3].writer) << "one writer, one GUID";
  EXPECT_NE(info[1].writer, info[2].writer) << "two writers, two GUIDs";
  EXPECT_NE(info[1].writer, dds::Guid{}) << dds::to_string(info[1].writer);
  for (const auto& [seq, si] : info) {
    EXPECT_GE(si.source_timestamp_ns, before) << seq;  // stamped by the writer at write()
    EXPECT_LE(si.source_timestamp_ns, after) << seq;
  }
}

TEST_P(Contract, TheGenericReaderDeliversEveryTopicTypeAsItsJson) {
  DCALNET_SKIP_UNLESS_BUILT(GetParam());
  Collector<nlohmann::json> got;  // outlive the entities whose handlers use them
  std::vector<dds::SampleInfo> infos;
  auto p = dds::Participant::create(GetParam(), domain(7));
  // One type through the typed writer and the generic reader, checked against to_json.
  const auto topic = dcalnet::test::unique_topic("any_reader");
  auto any = p->create_any_reader(dds::type_info<dds::ServiceStatsMsg>(), topic, reliable_keep_all());
  any->on_json([&](const nlohmann::json& j, const dds::SampleInfo& i) {
    infos.push_back(i);
    got.add(j);
  });
  auto w = p->create_writer<dds::ServiceStatsMsg>(topic, reliable_keep_all());
  ASSERT_TRUE(w->wait_for_readers(1, 10s));
  std::vector<nlohmann::json> want;
  for (std::uint64_t k = 0; k < 12; ++k) {
    const auto s = dds::probe::make_sample<dds::ServiceStatsMsg>(k);
    want.push_back(s);
    ASSERT_TRUE(w->write(s));
  }
  ASSERT_TRUE(got.wait(want.size()));
  // Per key (service) the order is the write order; compare as sets of documents.
  auto sorted = [](std::vector<nlohmann::json> v) {
    std::multiset<std::string> s;
    for (const auto& j : v) s.insert(j.dump());
    return s;
  };
  EXPECT_EQ(sorted(got.snapshot()), sorted(want));
  EXPECT_NE(infos.front().writer, dds::Guid{});
  // Every topic of the table can be read generically.
  for (const dds::TopicInfo& t : dds::all_topics()) EXPECT_NO_THROW(p->create_any_reader(t, reliable_keep_all())) << t.name;
}

INSTANTIATE_TEST_SUITE_P(Drivers, Contract, ::testing::ValuesIn(dcalnet::test::kDrivers), dcalnet::test::driver_name);

}  // namespace
