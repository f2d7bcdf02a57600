// raw_cyclone_pingpong — the Cyclone DDS 0.10 round trip without dcalnet: the C API alone, the
// like-for-like reference for the adapter's Cyclone figures (bench/dds/run_pingpong.sh prints it
// next to ddsperf's, which uses its own types, QoS and threads).
//
//   raw_cyclone_pingpong -n 5000 --rate 1000 --domain 117 [--path listener|waitset]
//
// Same set-up as bench_pingpong's Cyclone pair, so that the ratio isolates the adapter: idlc's
// JointState type of idl/dcalnet.idl (the same descriptor the driver uses), 84 B with n = 2; the
// QoS the driver makes of bench_pingpong's profile (reliable, 100 ms blocking, volatile,
// keep-last-1, durability service mirroring the history); a domain from the inline XML the driver
// generates for the default TransportConfig (loopback only). Two delivery paths, as in
// bench_pingpong:
//   listener  the ponger echoes every ping from its data-available listener (Cyclone's receive
//             thread); the pinger stamps the echo in its listener and wakes its main thread;
//   waitset   the ponger's main thread blocks on a waitset (read condition) and echoes; the
//             pinger's main thread writes, blocks on its waitset and stamps the echo on return.
// One ping in flight, sent on a 1/rate schedule; pings before the first echo are not timed.
// Prints one "RESULT pair=cyclone-raw/<path> ..." line.
#include <dds/dds.h>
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
#include <cstdint>
#include <cstdio>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "dcalnet.h"  // idlc output of idl/dcalnet.idl (the driver's own C types)

#include "raw_pingpong_util.hpp"

namespace {

using Msg = dcalnet_msg_JointState;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

constexpr std::uint64_t kStop = ~std::uint64_t{0};
constexpr std::uint64_t kProbe = std::uint64_t{1} << 62;

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

void check(dds_return_t rc, const char* what) {
  if (rc < 0) throw std::runtime_error(std::string(what) + ": " + dds_strretcode(rc));
}

// What the Cyclone driver generates for the default TransportConfig (cyclone_driver.cpp,
// cyclone_config()), so that both run on the same domain configuration.
const char* kConfig =
    R"(<CycloneDDS xmlns="https://cdds.io/config"><Domain Id="any"><General><Interfaces>)"
    R"(<NetworkInterface name="lo"/></Interfaces><AllowMulticast>false</AllowMulticast></General>)"
    R"(<Discovery><Peers><Peer address="127.0.0.1"/></Peers><ParticipantIndex>auto</ParticipantIndex>)"
    R"(<MaxAutoParticipantIndex>32</MaxAutoParticipantIndex></Discovery>)"
    R"(<Internal><MaxQueuedRexmitBytes>8MB</MaxQueuedRexmitBytes>)"
    R"(<MaxQueuedRexmitMessages>5000</MaxQueuedRexmitMessages></Internal></Domain></CycloneDDS>)";

// The QoS the driver's CQos makes of bench_pingpong's profile.
dds_qos_t* bench_qos() {
  dds_qos_t* q = dds_create_qos();
  dds_qset_entity_name(q, "bench_pingpong");
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_deadline(q, DDS_INFINITY);
  dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, DDS_INFINITY);
  dds_qset_latency_budget(q, 0);
  dds_qset_resource_limits(q, -1, -1, -1);
  dds_qset_durability_service(q, 0, DDS_HISTORY_KEEP_LAST, 1, -1, -1, -1);
  return q;
}

/// One end: a participant with a writer on `out` and a reader on `in` (listener optional).
struct Node {
  dds_entity_t domain = 0, pp = 0, w = 0, r = 0, ws = 0;

  Node(int domain_id, const std::string& out, const std::string& in, dds_listener_t* l) {
    domain = dds_create_domain(static_cast<dds_domainid_t>(domain_id), kConfig);
    check(domain, "dds_create_domain");
    pp = dds_create_participant(static_cast<dds_domainid_t>(domain_id), nullptr, nullptr);
    check(pp, "dds_create_participant");
    const dds_entity_t to = dds_create_topic(pp, &dcalnet_msg_JointState_desc, out.c_str(), nullptr, nullptr);
    check(to, "dds_create_topic");
    const dds_entity_t ti = dds_create_topic(pp, &dcalnet_msg_JointState_desc, in.c_str(), nullptr, nullptr);
    check(ti, "dds_create_topic");
    dds_qos_t* q = bench_qos();
    w = dds_create_writer(pp, to, q, nullptr);
    r = dds_create_reader(pp, ti, q, l);
    dds_delete_qos(q);
    check(w, "dds_create_writer");
    check(r, "dds_create_reader");
    if (l == nullptr) {
      const dds_entity_t rc = dds_create_readcondition(r, DDS_ANY_STATE);
      check(rc, "dds_create_readcondition");
      ws = dds_create_waitset(pp);
      check(ws, "dds_create_waitset");
      check(dds_waitset_attach(ws, rc, rc), "dds_waitset_attach");
    }
  }
  ~Node() { dds_delete(domain); }
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  /// Takes one sample into `m` (its buffers reused, as the driver does); false: none or no data.
  bool take(Msg& m) {
    void* buf[1] = {&m};
    dds_sample_info_t si{};
    return dds_take(r, buf, &si, 1, 1) == 1 && si.valid_data;
  }
};

// --- ponger -------------------------------------------------------------------------------------
struct Pong {  // declared before its Node: freed after the domain (and its listener) is gone
  dds_entity_t w = 0;
  Msg m{};
  std::atomic<bool> stop{false};
  ~Pong() { dds_sample_free(&m, &dcalnet_msg_JointState_desc, DDS_FREE_CONTENTS); }
};

void pong_on_data(dds_entity_t r, void* arg) {
  auto* p = static_cast<Pong*>(arg);
  void* buf[1] = {&p->m};
  dds_sample_info_t si{};
  while (dds_take(r, buf, &si, 1, 1) == 1) {
    if (!si.valid_data) continue;
    if (p->m.seq == kStop) p->stop = true;
    else dds_write(p->w, &p->m);
  }
}

int run_pong(int domain, const std::string& tag, bool waitset) {
  prctl(PR_SET_PDEATHSIG, SIGTERM);  // never outlive the pinger
  Pong pong;
  dds_listener_t* l = waitset ? nullptr : dds_create_listener(&pong);
  if (l) dds_lset_data_available(l, pong_on_data);
  Node n(domain, "raw/pong/" + tag, "raw/ping/" + tag, l);
  if (l) dds_delete_listener(l);
  pong.w = n.w;
  const auto deadline = Clock::now() + 600s;
  if (waitset) {
    while (Clock::now() < deadline && getppid() != 1) {
      if (dds_waitset_wait(n.ws, nullptr, 0, DDS_MSECS(200)) <= 0) continue;
      while (n.take(pong.m)) {
        if (pong.m.seq == kStop) pong.stop = true;
        else dds_write(n.w, &pong.m);
      }
      if (pong.stop) break;
    }
  } else {
    while (!pong.stop && Clock::now() < deadline && getppid() != 1) std::this_thread::sleep_for(20ms);
  }
  return pong.stop ? 0 : 1;
}

// --- pinger -------------------------------------------------------------------------------------
struct Ping {  // as Pong
  Msg m{};
  std::mutex mu;
  std::condition_variable cv;
  std::uint64_t want = kStop;
  bool got = false;
  std::int64_t t1 = 0;
  std::atomic<bool> probe_echo{false};
  ~Ping() { dds_sample_free(&m, &dcalnet_msg_JointState_desc, DDS_FREE_CONTENTS); }

  void echo(std::int64_t t) {  // m holds an echo stamped at t
    if (m.seq >= kProbe) {
      probe_echo = true;
      return;
    }
    std::lock_guard lk(mu);
    if (m.seq == want && !got) {
      got = true;
      t1 = t;
      cv.notify_one();
    }
  }
};

void ping_on_data(dds_entity_t r, void* arg) {
  auto* p = static_cast<Ping*>(arg);
  void* buf[1] = {&p->m};
  dds_sample_info_t si{};
  while (dds_take(r, buf, &si, 1, 1) == 1) {
    const std::int64_t t = now_ns();
    if (si.valid_data) p->echo(t);
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Cyclone DDS ping-pong on the C API alone (reference for the adapter)"};
  std::string path = "listener";
  raw_pingpong::Options o;
  raw_pingpong::add_options(app, o);
  std::string& role = o.role;
  std::string& tag = o.tag;
  int &n = o.n, &warmup = o.warmup, &domain = o.domain, &timeout_ms = o.timeout_ms;
  double& rate = o.rate;
  app.add_option("--path", path, "delivery path: listener (Cyclone's receive thread) or waitset (the main thread)")
      ->check(CLI::IsMember({"listener", "waitset"}));
  CLI11_PARSE(app, argc, argv);
  const bool waitset = path == "waitset";
  try {
    if (domain < 0) domain = 100 + static_cast<int>(getpid() % 100);
    if (role == "pong") return run_pong(domain, tag, waitset);
    tag = std::to_string(getpid());
    Ping ping;
    dds_listener_t* l = waitset ? nullptr : dds_create_listener(&ping);
    if (l) dds_lset_data_available(l, ping_on_data);
    Node node(domain, "raw/ping/" + tag, "raw/pong/" + tag, l);
    if (l) dds_delete_listener(l);
    std::vector<std::string> args{"raw_cyclone_pingpong", "--role", "pong", "--domain", std::to_string(domain),
                                  "--tag", tag, "--path", path};
    const pid_t child = raw_pingpong::spawn_self(std::move(args));
    const auto reap = [child] { raw_pingpong::reap(child); };
    // Waitset path: this thread takes the echoes itself, until `done` or the time is up.
    auto take_echoes = [&](std::chrono::nanoseconds for_at_most, auto done) {
      const auto until = Clock::now() + for_at_most;
      while (!done()) {
        const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(until - Clock::now()).count();
        if (left <= 0 || dds_waitset_wait(node.ws, nullptr, 0, left) <= 0) return;
        while (node.take(ping.m)) ping.echo(now_ns());
      }
    };
    double q[2] = {0.0, 0.0}, qd[2] = {0.0, 0.0};
    Msg m{};
    m.robot_id = 1;
    m.q = {2, 2, q, false};
    m.qd = {2, 2, qd, false};
    const auto probe_deadline = Clock::now() + 20s;
    for (std::uint64_t k = 0; !ping.probe_echo && Clock::now() < probe_deadline; ++k) {
      m.seq = kProbe + k;
      dds_write(node.w, &m);
      if (waitset) take_echoes(20ms, [&] { return ping.probe_echo.load(); });
      else std::this_thread::sleep_for(20ms);
    }
    if (!ping.probe_echo) {
      reap();
      std::fprintf(stderr, "raw_cyclone_pingpong: no echo within 20 s\n");
      return 1;
    }
    std::vector<double> rtt;
    rtt.reserve(static_cast<std::size_t>(n));
    int lost = 0;
    const auto period = static_cast<std::int64_t>(std::llround(1e9 / rate));
    std::int64_t next = now_ns();
    for (int i = 0; i < warmup + n; ++i) {
      timespec ts{static_cast<time_t>(next / 1'000'000'000), static_cast<long>(next % 1'000'000'000)};
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
      }
      {
        std::lock_guard lk(ping.mu);
        ping.want = static_cast<std::uint64_t>(i);
        ping.got = false;
      }
      m.seq = static_cast<std::uint64_t>(i);
      m.plant_time = static_cast<double>(i) / rate;
      const std::int64_t t0 = now_ns();
      dds_write(node.w, &m);
      bool echoed = false;
      if (waitset) {
        take_echoes(std::chrono::milliseconds(timeout_ms), [&] { return ping.got; });
        echoed = ping.got;
      } else {
        std::unique_lock lk(ping.mu);
        echoed = ping.cv.wait_for(lk, std::chrono::milliseconds(timeout_ms), [&] { return ping.got; });
      }
      if (i >= warmup) {
        if (echoed) rtt.push_back(static_cast<double>(ping.t1 - t0) * 1e-3);
        else ++lost;
      }
      next = std::max(next + period, now_ns());
    }
    m.seq = kStop;
    for (int k = 0; k < 3; ++k) dds_write(node.w, &m);
    dds_wait_for_acks(node.w, DDS_SECS(2));
    reap();
    return raw_pingpong::print_result("cyclone-raw/" + path, std::move(rtt), lost);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "raw_cyclone_pingpong: %s\n", e.what());
    return 2;
  }
}
