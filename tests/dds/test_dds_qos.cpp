// In-process DDS tests of QoS and status events, per backend and across backends:
//  - effective_qos() read back from the vendor entity equals the profile, field by field, for
//    every system profile and one profile with a non-default value in every field;
//  - a best-effort writer and a reliable reader are reported incompatible on both sides, naming
//    RELIABILITY, and do not match;
//  - deadline-missed and liveliness events fire;
//  - on_data() delivers samples that arrived before it was installed, on_event() replays events
//    raised before it was installed.
// Domain ids: readback 150/151, incompatible 152..155, deadline 156/157, liveliness 158/159,
// listener 160/161, bad transport 163.
#include <gtest/gtest.h>

#include <condition_variable>
#include <functional>
#include <mutex>
#include <vector>

#include "dds_test_util.hpp"

namespace dds = dcalnet::dds;
using B = dds::Backend;
using K = dds::Event::Kind;
using namespace std::chrono_literals;

namespace {

/// Events of one entity, collected from the backend's thread.
class EventLog {
 public:
  dds::EventHandler handler() {
    return [this](const dds::Event& e) {
      std::lock_guard lock(m_);
      events_.push_back(e);
      cv_.notify_all();
    };
  }
  /// The first event of kind k satisfying pred, waiting up to timeout.
  std::optional<dds::Event> wait_for(K k, std::chrono::milliseconds timeout,
                                     const std::function<bool(const dds::Event&)>& pred = {}) {
    std::unique_lock lock(m_);
    std::optional<dds::Event> found;
    cv_.wait_for(lock, timeout, [&] {
      for (const auto& e : events_)
        if (e.kind == k && (!pred || pred(e))) {
          found = e;
          return true;
        }
      return false;
    });
    return found;
  }
  std::string dump() {
    std::lock_guard lock(m_);
    std::string s;
    for (const auto& e : events_)
      s += std::string(dds::to_string(e.kind)) + "(" + std::to_string(e.count) + (e.policy.empty() ? "" : "," + e.policy) + ") ";
    return s;
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  std::vector<dds::Event> events_;
};

void expect_same_qos(const dds::QosProfile& want, const dds::QosProfile& got, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(got.name, want.name);
  EXPECT_EQ(got.reliability, want.reliability);
  EXPECT_EQ(got.max_blocking_time_s, want.max_blocking_time_s);
  EXPECT_EQ(got.durability, want.durability);
  EXPECT_EQ(got.history, want.history);
  EXPECT_EQ(got.history_depth, want.history_depth);
  EXPECT_EQ(got.deadline_s, want.deadline_s);
  EXPECT_EQ(got.liveliness, want.liveliness);
  EXPECT_EQ(got.liveliness_lease_s, want.liveliness_lease_s);
  EXPECT_EQ(got.latency_budget_s, want.latency_budget_s);
  EXPECT_EQ(got.max_samples, want.max_samples);
  EXPECT_EQ(got.max_instances, want.max_instances);
  EXPECT_EQ(got.max_samples_per_instance, want.max_samples_per_instance);
  EXPECT_EQ(got, want);  // and nothing else differs
}

std::string bname(const ::testing::TestParamInfo<B>& i) { return std::string(dds::to_string(i.param)); }
int offset(B b) { return dcalnet::test::driver_index(b); }

dds::JointStateMsg state(std::uint64_t seq) {
  dds::JointStateMsg m;
  m.robot_id = 1;
  m.seq = seq;
  m.q = dcalnet::Vec::Constant(2, 0.5);
  m.qd = dcalnet::Vec::Zero(2);
  return m;
}

// --- QoS read-back -------------------------------------------------------------------------------
class QosReadback : public ::testing::TestWithParam<B> {};

TEST_P(QosReadback, EffectiveQosEqualsProfileFieldByField) {
  DCALNET_SKIP_UNLESS_BUILT(GetParam());
  auto p = dds::Participant::create(GetParam(), 150 + offset(GetParam()));
  auto profiles = dds::load_qos_file(dcalnet::test::kSystemQos);
  profiles.emplace("odd_values", dds::load_qos_profile(dcalnet::test::kTestQos, "odd_values"));
  for (const auto& [name, qos] : profiles) {
    const std::string topic = dcalnet::test::unique_topic("readback_" + name);
    auto w = p->create_writer<dds::JointStateMsg>(topic, qos);
    auto r = p->create_reader<dds::JointStateMsg>(topic, qos);
    expect_same_qos(qos, w->effective_qos(), "writer, profile " + name);
    expect_same_qos(qos, r->effective_qos(), "reader, profile " + name);
  }
}

INSTANTIATE_TEST_SUITE_P(Dds, QosReadback, ::testing::ValuesIn(dcalnet::test::kDrivers), bname);

// --- incompatible QoS ----------------------------------------------------------------------------
struct Pair {
  B writer, reader;
  int domain;
};
void PrintTo(const Pair& c, std::ostream* os) {
  *os << dds::to_string(c.writer) << "->" << dds::to_string(c.reader) << " domain " << c.domain;
}
class IncompatibleQos : public ::testing::TestWithParam<Pair> {};

TEST_P(IncompatibleQos, BestEffortWriterAndReliableReaderAreReportedOnBothSides) {
  const Pair& c = GetParam();
  DCALNET_SKIP_UNLESS_BUILT(c.writer);
  DCALNET_SKIP_UNLESS_BUILT(c.reader);
  auto pw = dds::Participant::create(c.writer, c.domain);
  auto pr = dds::Participant::create(c.reader, c.domain);
  const std::string topic = dcalnet::test::unique_topic("incompatible");
  EventLog wlog, rlog;
  auto r = pr->create_reader<dds::JointStateMsg>(topic, dds::load_qos_profile(dcalnet::test::kTestQos, "reliable"));
  r->on_event(rlog.handler());
  auto w = pw->create_writer<dds::JointStateMsg>(topic, dds::load_qos_profile(dcalnet::test::kTestQos, "best_effort"));
  w->on_event(wlog.handler());
  // 10 s: discovery on loopback takes well under a second on both vendors; generous for a loaded
  // machine.
  const auto offered = wlog.wait_for(K::OfferedIncompatibleQos, 10s);
  const auto requested = rlog.wait_for(K::RequestedIncompatibleQos, 10s);
  ASSERT_TRUE(offered) << "writer events: " << wlog.dump();
  ASSERT_TRUE(requested) << "reader events: " << rlog.dump();
  EXPECT_EQ(offered->policy, "RELIABILITY");
  EXPECT_EQ(requested->policy, "RELIABILITY");
  EXPECT_GE(offered->count, 1);
  EXPECT_EQ(w->matched_readers(), 0);
  EXPECT_EQ(r->matched_writers(), 0);
  EXPECT_TRUE(w->write(state(1)));
  std::this_thread::sleep_for(100ms);
  dds::JointStateMsg got;
  EXPECT_FALSE(r->take(got)) << "no sample may flow between incompatible entities";
}

std::string pname(const ::testing::TestParamInfo<Pair>& i) {
  return std::string(dds::to_string(i.param.writer)) + "_to_" + std::string(dds::to_string(i.param.reader));
}
INSTANTIATE_TEST_SUITE_P(Dds, IncompatibleQos,
                         ::testing::Values(Pair{B::Cyclone, B::Cyclone, 152}, Pair{B::FastDds, B::FastDds, 153},
                                           Pair{B::Cyclone, B::FastDds, 154}, Pair{B::FastDds, B::Cyclone, 155}),
                         pname);

// --- status events -------------------------------------------------------------------------------
class StatusEvents : public ::testing::TestWithParam<B> {};

TEST_P(StatusEvents, DeadlineMissedOnBothSides) {
  DCALNET_SKIP_UNLESS_BUILT(GetParam());
  auto p = dds::Participant::create(GetParam(), 156 + offset(GetParam()));
  const auto qos = dds::load_qos_profile(dcalnet::test::kTestQos, "short_deadline");  // 20 ms
  const std::string topic = dcalnet::test::unique_topic("deadline");
  EventLog wlog, rlog;
  auto r = p->create_reader<dds::JointStateMsg>(topic, qos);
  r->on_event(rlog.handler());
  auto w = p->create_writer<dds::JointStateMsg>(topic, qos);
  w->on_event(wlog.handler());
  ASSERT_TRUE(w->wait_for_readers(1, 10s));
  ASSERT_TRUE(r->wait_for_writers(1, 10s));
  ASSERT_TRUE(w->write(state(1)));  // the instance exists; then nothing for ≫ 20 ms
  EXPECT_TRUE(wlog.wait_for(K::OfferedDeadlineMissed, 2s)) << wlog.dump();
  EXPECT_TRUE(rlog.wait_for(K::RequestedDeadlineMissed, 2s)) << rlog.dump();
  EXPECT_TRUE(wlog.wait_for(K::PublicationMatched, 0ms, [](const auto& e) { return e.count == 1; })) << wlog.dump();
  EXPECT_TRUE(rlog.wait_for(K::SubscriptionMatched, 0ms, [](const auto& e) { return e.count == 1; })) << rlog.dump();
}

TEST_P(StatusEvents, ManualLivelinessLapsesWhenTheWriterStopsWriting) {
  DCALNET_SKIP_UNLESS_BUILT(GetParam());
  auto pw = dds::Participant::create(GetParam(), 158 + offset(GetParam()));
  auto pr = dds::Participant::create(GetParam(), 158 + offset(GetParam()));
  const auto qos = dds::load_qos_profile(dcalnet::test::kTestQos, "short_lease");  // 200 ms, by topic
  const std::string topic = dcalnet::test::unique_topic("liveliness");
  EventLog wlog, rlog;
  auto r = pr->create_reader<dds::HeartbeatMsg>(topic, qos);
  r->on_event(rlog.handler());
  auto w = pw->create_writer<dds::HeartbeatMsg>(topic, qos);
  w->on_event(wlog.handler());
  ASSERT_TRUE(w->wait_for_readers(1, 10s));
  ASSERT_TRUE(r->wait_for_writers(1, 10s));
  dds::HeartbeatMsg hb;
  hb.service = "test";
  ASSERT_TRUE(w->write(hb));  // asserts liveliness (manual by topic)
  EXPECT_TRUE(rlog.wait_for(K::LivelinessChanged, 2s, [](const auto& e) { return e.count == 1; })) << rlog.dump();
  // No more writes: after the 200 ms lease the writer has lost liveliness and the reader sees
  // no alive writer. 3 s covers the lease plus both vendors' lease-check periods.
  EXPECT_TRUE(wlog.wait_for(K::LivelinessLost, 3s)) << wlog.dump();
  EXPECT_TRUE(rlog.wait_for(K::LivelinessChanged, 3s, [](const auto& e) { return e.count == 0; })) << rlog.dump();
}

TEST_P(StatusEvents, LateHandlersMissNothing) {
  DCALNET_SKIP_UNLESS_BUILT(GetParam());
  auto p = dds::Participant::create(GetParam(), 160 + offset(GetParam()));
  const auto qos = dds::load_qos_profile(dcalnet::test::kTestQos, "reliable");  // keep-last 10
  const std::string topic = dcalnet::test::unique_topic("late_handlers");
  auto r = p->create_reader<dds::JointStateMsg>(topic, qos);
  auto w = p->create_writer<dds::JointStateMsg>(topic, qos);
  ASSERT_TRUE(w->wait_for_readers(1, 10s));
  ASSERT_TRUE(r->wait_for_writers(1, 10s));
  for (std::uint64_t k = 0; k < 5; ++k) ASSERT_TRUE(w->write(state(k)));
  ASSERT_TRUE(w->wait_for_acknowledgments(5s));
  // The matched events happened before any handler existed: they are replayed.
  EventLog wlog;
  w->on_event(wlog.handler());
  EXPECT_TRUE(wlog.wait_for(K::PublicationMatched, 1s, [](const auto& e) { return e.count == 1; })) << wlog.dump();
  // The five samples arrived before on_data: it delivers them, in order, then new ones.
  std::mutex m;
  std::condition_variable cv;
  std::vector<std::uint64_t> seqs;
  r->on_data([&](const dds::JointStateMsg& s) {
    std::lock_guard lock(m);
    seqs.push_back(s.seq);
    cv.notify_all();
  });
  ASSERT_TRUE(w->write(state(5)));
  std::unique_lock lock(m);
  cv.wait_for(lock, 5s, [&] { return seqs.size() >= 6; });
  EXPECT_EQ(seqs, (std::vector<std::uint64_t>{0, 1, 2, 3, 4, 5}));
  lock.unlock();
  dds::JointStateMsg got;
  EXPECT_FALSE(r->take(got)) << "the listener took every sample";
  // Detach the handlers before what they capture goes (on_data/on_event wait for a running one).
  r->on_data(nullptr);
  w->on_event(nullptr);
}

// A TransportConfig that would inject XML into Cyclone's configuration, or a domain id outside
// the port mapping, is refused before any DDS entity exists.
TEST(CycloneTransport, BadSettingsAreRefused) {
  dds::TransportConfig t;
  t.interfaces = {"lo\"/><Peer address=\"10.0.0.1"};
  EXPECT_THROW(dds::Participant::create(B::Cyclone, 163, t), std::invalid_argument);
  t = {};
  t.peers = {};
  EXPECT_THROW(dds::Participant::create(B::Cyclone, 163, t), std::invalid_argument);
  EXPECT_THROW(dds::Participant::create(B::Cyclone, 233, {}), std::invalid_argument);
  EXPECT_NO_THROW(dds::Participant::create(B::Cyclone, 163, {}));
}

INSTANTIATE_TEST_SUITE_P(Dds, StatusEvents, ::testing::ValuesIn(dcalnet::test::kDrivers), bname);

}  // namespace
