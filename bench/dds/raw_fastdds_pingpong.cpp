// raw_fastdds_pingpong — the Fast DDS 2.9 round trip without dcalnet: the vendor API alone, the
// reference the adapter's Fast DDS figures are compared with (bench/dds/run_pingpong.sh).
//
//   raw_fastdds_pingpong -n 5000 --rate 1000 --domain 117
//
// Same set-up as bench_pingpong's Fast DDS pairs, so that the ratio isolates the adapter: the
// JointState type of idl/dcalnet.idl (fastddsgen), 84 B with n = 2; reliable keep-last-1,
// volatile, DataSharing off, 100 ms writer heartbeat; one UDPv4 transport whitelisted to
// 127.0.0.1 with unicast discovery to it (loopback only). The ponger (a child process) echoes
// each ping from its listener; the pinger stamps the echo in its listener (steady clock), one
// ping in flight, sent on a 1/rate schedule; pings before the first echo are not timed.
// Prints one "RESULT pair=fastdds-raw ..." line.
#include <signal.h>
#include <spawn.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include "dcalnetPubSubTypes.h"  // fastddsgen output of idl/dcalnet.idl (this target only)

#include "raw_pingpong_util.hpp"

namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;
using Msg = dcalnet::msg::JointState;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

constexpr unsigned long long kStop = ~0ULL;
constexpr unsigned long long kProbe = 1ULL << 62;

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

// A participant on loopback only, with a writer on `out` and a reader on `in`.
struct Node {
  fdds::DomainParticipant* p = nullptr;
  fdds::DataWriter* w = nullptr;
  fdds::DataReader* r = nullptr;

  Node(int domain, const std::string& out, const std::string& in, fdds::DataReaderListener* l) {
    fdds::DomainParticipantQos pq;
    pq.transport().use_builtin_transports = false;
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList = {"127.0.0.1"};
    pq.transport().user_transports.push_back(udp);
    Locator_t loc;
    IPLocator::setIPv4(loc, "127.0.0.1");
    pq.wire_protocol().builtin.initialPeersList.push_back(loc);
    pq.wire_protocol().builtin.metatrafficUnicastLocatorList.push_back(loc);
    pq.wire_protocol().default_unicast_locator_list.push_back(loc);
    p = fdds::DomainParticipantFactory::get_instance()->create_participant(domain, pq);
    if (p == nullptr) throw std::runtime_error("create_participant failed");
    fdds::TypeSupport type(new dcalnet::msg::JointStatePubSubType());
    type.register_type(p);
    fdds::Topic* to = p->create_topic(out, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    fdds::Topic* ti = p->create_topic(in, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    fdds::DataWriterQos wq = fdds::DATAWRITER_QOS_DEFAULT;
    wq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    wq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    wq.history().depth = 1;
    wq.data_sharing().off();
    wq.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 100'000'000);
    fdds::DataReaderQos rq = fdds::DATAREADER_QOS_DEFAULT;
    rq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    rq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    rq.history().depth = 1;
    rq.data_sharing().off();
    w = p->create_publisher(fdds::PUBLISHER_QOS_DEFAULT)->create_datawriter(to, wq);
    r = p->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT)->create_datareader(ti, rq, l);
    if (w == nullptr || r == nullptr) throw std::runtime_error("create_datawriter/reader failed");
  }
  ~Node() {
    p->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(p);
  }
};

struct Pong final : fdds::DataReaderListener {
  fdds::DataWriter* w = nullptr;
  Msg m;
  std::atomic<bool> stop{false};
  void on_data_available(fdds::DataReader* r) override {
    fdds::SampleInfo si;
    while (r->take_next_sample(&m, &si) == ReturnCode_t::RETCODE_OK) {
      if (!si.valid_data) continue;
      if (m.seq() == kStop) stop = true;
      else w->write(&m);
    }
  }
};

struct Ping final : fdds::DataReaderListener {
  Msg m;
  std::mutex mu;
  std::condition_variable cv;
  unsigned long long want = kStop;
  bool got = false;
  std::int64_t t1 = 0;
  std::atomic<bool> probe_echo{false};
  void on_data_available(fdds::DataReader* r) override {
    fdds::SampleInfo si;
    while (r->take_next_sample(&m, &si) == ReturnCode_t::RETCODE_OK) {
      const std::int64_t t = now_ns();
      if (!si.valid_data) continue;
      if (m.seq() >= kProbe) {
        probe_echo = true;
        continue;
      }
      std::lock_guard lk(mu);
      if (m.seq() == want && !got) {
        got = true;
        t1 = t;
        cv.notify_one();
      }
    }
  }
};

int run_pong(int domain, const std::string& tag) {
  prctl(PR_SET_PDEATHSIG, SIGTERM);
  Pong pong;
  Node n(domain, "raw/pong/" + tag, "raw/ping/" + tag, &pong);
  pong.w = n.w;
  const auto deadline = Clock::now() + 600s;
  while (!pong.stop && Clock::now() < deadline && getppid() != 1) std::this_thread::sleep_for(20ms);
  return pong.stop ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Fast DDS ping-pong on the vendor API alone (reference for the adapter)"};
  raw_pingpong::Options o;
  raw_pingpong::add_options(app, o);
  std::string& role = o.role;
  std::string& tag = o.tag;
  int &n = o.n, &warmup = o.warmup, &domain = o.domain, &timeout_ms = o.timeout_ms;
  double& rate = o.rate;
  CLI11_PARSE(app, argc, argv);
  try {
    if (domain < 0) domain = 100 + static_cast<int>(getpid() % 100);
    if (role == "pong") return run_pong(domain, tag);
    tag = std::to_string(getpid());
    Ping ping;
    Node node(domain, "raw/ping/" + tag, "raw/pong/" + tag, &ping);
    std::vector<std::string> args{"raw_fastdds_pingpong", "--role", "pong", "--domain", std::to_string(domain),
                                  "--tag", tag};
    const pid_t child = raw_pingpong::spawn_self(std::move(args));
    const auto reap = [child] { raw_pingpong::reap(child); };
    Msg m;
    m.robot_id(1);
    m.q({0.0, 0.0});
    m.qd({0.0, 0.0});
    const auto probe_deadline = Clock::now() + 20s;
    for (unsigned long long k = 0; !ping.probe_echo && Clock::now() < probe_deadline; ++k) {
      m.seq(kProbe + k);
      node.w->write(&m);
      std::this_thread::sleep_for(20ms);
    }
    if (!ping.probe_echo) {
      reap();
      std::fprintf(stderr, "raw_fastdds_pingpong: no echo within 20 s\n");
      return 1;
    }
    std::vector<double> rtt;
    int lost = 0;
    const auto period = static_cast<std::int64_t>(std::llround(1e9 / rate));
    std::int64_t next = now_ns();
    for (int i = 0; i < warmup + n; ++i) {
      timespec ts{static_cast<time_t>(next / 1'000'000'000), static_cast<long>(next % 1'000'000'000)};
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
      }
      {
        std::lock_guard lk(ping.mu);
        ping.want = static_cast<unsigned long long>(i);
        ping.got = false;
      }
      m.seq(static_cast<unsigned long long>(i));
      const std::int64_t t0 = now_ns();
      node.w->write(&m);
      std::unique_lock lk(ping.mu);
      const bool echoed = ping.cv.wait_for(lk, std::chrono::milliseconds(timeout_ms), [&] { return ping.got; });
      if (i >= warmup) {
        if (echoed) rtt.push_back(static_cast<double>(ping.t1 - t0) * 1e-3);
        else ++lost;
      }
      lk.unlock();
      next = std::max(next + period, now_ns());
    }
    m.seq(kStop);
    for (int k = 0; k < 3; ++k) node.w->write(&m);
    node.w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
    reap();
    return raw_pingpong::print_result("fastdds-raw", std::move(rtt), lost);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "raw_fastdds_pingpong: %s\n", e.what());
    return 2;
  }
}
