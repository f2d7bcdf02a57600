// bench_pingpong — DDS round-trip time through the dcalnet adapter, 1 kHz, JointStateMsg payload.
//
//   bench_pingpong                          all four pairs (pinger->ponger): cyclone->cyclone,
//                                           fastdds->fastdds, cyclone->fastdds, fastdds->cyclone
//   bench_pingpong --pair fastdds:cyclone -n 5000 --rate 1000
//   bench_pingpong --pair fastdds:fastdds --fast-shm     Fast DDS with its SHM transport added
//   bench_pingpong --path waitset                        both ends take on their own thread
//   bench_pingpong --secure PKI_DIR         each pair twice, plain then with DDS Security (PKI of
//                                           deploy/security/make-pki.sh), and the secured/plain ratios
//
// The pinger (this process) spawns itself as the ponger (--role pong) with posix_spawn and reaps it
// whatever happens. Two delivery paths, neither with a thread hand-off inside the adapter:
//   listener  the ponger echoes every ping from the driver's listener thread (on_data); the
//             pinger stamps the echo in its listener (steady clock);
//   waitset   the ponger's main thread blocks in wait_take() and echoes; the pinger's main thread
//             writes, blocks in wait_take() and stamps the echo when it returns (so its own
//             wake-up is in the RTT, as in a service loop).
// The pinger keeps one ping in flight, sending on a 1/rate schedule. Before
// timing, it probes until a first echo returns: a Fast DDS writer's "matched" can precede the
// remote reader's match (ENVIRONMENT.md pitfall 7), so matching alone does not prove the path.
// Prints one "RESULT ..." line per pair and a table (medians and p99 in µs).
// --secure: the pinger is the PKI's plant and the ponger its controller (their own vendor's
// certificates); the pings go on dcalnet/joint_state and the echoes on dcalnet/torque_command, the
// topics those identities may publish (the payload stays JointStateMsg: only the bench is on its
// domain). The secured run uses domain + 1, so the two never meet.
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
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "dds/participant.hpp"

extern char** environ;

namespace {

using namespace dcalnet;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr std::uint64_t kStopSeq = ~std::uint64_t{0};
constexpr std::uint64_t kProbeBase = std::uint64_t{1} << 62;  // probe pings never collide with timed ones

std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}
std::int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

dds::Backend parse_backend(const std::string& s) {
  if (auto b = dds::backend_from_string(s)) return *b;
  throw std::invalid_argument("not a DDS backend: '" + s + "' (cyclone | fastdds)");
}

// ddsperf's ping/pong is reliable keep-last-1; so is this.
dds::QosProfile bench_qos() {
  dds::QosProfile q;
  q.name = "bench_pingpong";
  q.reliability = dds::QosProfile::Reliability::Reliable;
  q.max_blocking_time_s = 0.1;
  q.durability = dds::QosProfile::Durability::Volatile;
  q.history = dds::QosProfile::History::KeepLast;
  q.history_depth = 1;
  return q;
}

/// "" = plain; else the PKI folder of a secured run.
struct Security {
  std::string dir;
  bool on() const { return !dir.empty(); }
};

std::string ping_topic(const std::string& tag, const Security& sec) {
  return sec.on() ? "dcalnet/joint_state" : "dcalnet_bench/ping/" + tag;
}
std::string pong_topic(const std::string& tag, const Security& sec) {
  return sec.on() ? "dcalnet/torque_command" : "dcalnet_bench/pong/" + tag;
}

/// The participant of one end: identity `who` of the PKI on its own vendor when secured.
std::unique_ptr<dds::Participant> participant(dds::Backend b, int domain, const dds::TransportConfig& transport,
                                              const Security& sec, const std::string& who) {
  dds::ParticipantConfig c;
  c.transport = transport;
  if (sec.on()) {
    const std::string id = sec.dir + "/" + who + "." + std::string(dds::to_string(b));
    c.security.identity_ca = c.security.permissions_ca = sec.dir + "/ca.pem";
    c.security.identity_certificate = id + ".pem";
    c.security.private_key = id + ".key.pem";
    c.security.governance = sec.dir + "/governance.p7s";
    c.security.permissions = sec.dir + "/permissions.p7s";
    for (const auto* f : {&c.security.identity_ca, &c.security.identity_certificate, &c.security.private_key,
                          &c.security.governance, &c.security.permissions})
      if (::access(f->c_str(), R_OK) != 0)
        throw std::invalid_argument("--secure " + sec.dir + ": " + *f + " is missing (make the PKI with "
                                    "deploy/security/make-pki.sh " + sec.dir + ")");
  }
  return dds::Participant::create_with(b, domain, c);
}

// ---------------------------------------------------------------------------------------------
// Ponger: echo every ping until the stop ping, the parent's death or a hard timeout.
int run_pong(dds::Backend backend, int domain, const std::string& tag, int max_seconds,
             const dds::TransportConfig& transport, bool waitset, const Security& sec) {
  prctl(PR_SET_PDEATHSIG, SIGTERM);  // never outlive the pinger
  auto p = participant(backend, domain, transport, sec, "controller");
  auto w = p->create_writer<dds::JointStateMsg>(pong_topic(tag, sec), bench_qos());
  auto r = p->create_reader<dds::JointStateMsg>(ping_topic(tag, sec), bench_qos());
  if (waitset) {
    const auto deadline = Clock::now() + std::chrono::seconds(max_seconds);
    dds::JointStateMsg s;
    while (Clock::now() < deadline && getppid() != 1) {
      if (!r->wait_take(s, 200ms)) continue;
      if (s.seq == kStopSeq) return 0;
      w->write(s);
    }
    return 1;
  }
  std::mutex m;
  std::condition_variable cv;
  bool stop = false;
  r->on_data([&](const dds::JointStateMsg& s) {
    if (s.seq == kStopSeq) {
      std::lock_guard lk(m);
      stop = true;
      cv.notify_all();
      return;
    }
    w->write(s);
  });
  std::unique_lock lk(m);
  const auto deadline = Clock::now() + std::chrono::seconds(max_seconds);
  while (!stop && Clock::now() < deadline && getppid() != 1) cv.wait_for(lk, 200ms);
  return stop ? 0 : 1;
}

// ---------------------------------------------------------------------------------------------
// A spawned child that is always reaped: on scope exit it gets a grace period, then SIGKILL.
class Child {
 public:
  explicit Child(const std::vector<std::string>& args) {
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, "/proc/self/exe", nullptr, nullptr, argv.data(), environ) != 0) {
      pid_ = -1;
      throw std::runtime_error("posix_spawn of the ponger failed");
    }
  }
  ~Child() { reap(3s); }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  /// Waits up to `grace` for a normal exit, then kills; returns the exit status (-1 if killed).
  int reap(std::chrono::milliseconds grace) {
    if (pid_ <= 0) return status_;
    const auto deadline = Clock::now() + grace;
    int st = 0;
    for (;;) {
      const pid_t r = waitpid(pid_, &st, WNOHANG);
      if (r == pid_) break;
      if (r < 0) {
        pid_ = -1;
        return status_;
      }
      if (Clock::now() >= deadline) {
        kill(pid_, SIGKILL);
        waitpid(pid_, &st, 0);
        pid_ = -1;
        return status_ = -1;
      }
      std::this_thread::sleep_for(10ms);
    }
    pid_ = -1;
    return status_ = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  }

 private:
  pid_t pid_ = -1;
  int status_ = -1;
};

struct Result {
  std::string pair;
  int samples = 0;  ///< round trips measured
  int lost = 0;     ///< pings without an echo within the timeout
  double median_us = NAN, p99_us = NAN, mean_us = NAN, min_us = NAN, max_us = NAN;
  bool ok = false;
  std::string error;
};

double quantile(const std::vector<double>& sorted, double q) {  // nearest rank
  if (sorted.empty()) return NAN;
  const auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(sorted.size())));
  return sorted[std::min(sorted.size() - 1, k == 0 ? 0 : k - 1)];
}

// Sleeps until an absolute steady-clock time (CLOCK_MONOTONIC is steady_clock on Linux).
void sleep_until_ns(std::int64_t t_ns) {
  timespec ts{static_cast<time_t>(t_ns / 1'000'000'000), static_cast<long>(t_ns % 1'000'000'000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

// ---------------------------------------------------------------------------------------------
// Pinger: spawns the ponger, probes, then N timed round trips at `rate_hz`.
Result run_ping(dds::Backend ping_b, dds::Backend pong_b, int domain, const std::string& tag, int n,
                int warmup, double rate_hz, std::chrono::milliseconds timeout,
                const dds::TransportConfig& transport, bool waitset, const Security& sec) {
  Result res;
  res.pair = std::string(dds::to_string(ping_b)) + "->" + std::string(dds::to_string(pong_b));
  if (transport.shared_memory) res.pair += "+shm";  // no spaces: RESULT is key=value
  if (sec.on()) res.pair += "+secure";
  res.pair += waitset ? "/waitset" : "/listener";

  auto p = participant(ping_b, domain, transport, sec, "plant");
  auto w = p->create_writer<dds::JointStateMsg>(ping_topic(tag, sec), bench_qos());
  auto r = p->create_reader<dds::JointStateMsg>(pong_topic(tag, sec), bench_qos());

  std::mutex m;
  std::condition_variable cv;
  std::uint64_t want = kStopSeq;  // the seq whose echo we wait for
  bool got = false;
  std::int64_t recv_ns = 0;
  std::atomic<bool> probe_echo{false};
  auto on_echo = [&](const dds::JointStateMsg& s) {
    const std::int64_t t = steady_ns();  // stamped first
    if (s.seq >= kProbeBase) {
      probe_echo = true;
      return;
    }
    std::lock_guard lk(m);
    if (s.seq == want && !got) {
      got = true;
      recv_ns = t;
      cv.notify_one();
    }
  };
  if (!waitset) r->on_data(on_echo);

  std::vector<std::string> child_args{"bench_pingpong", "--role", "pong", "--backend",
                                     std::string(dds::to_string(pong_b)), "--domain",
                                     std::to_string(domain), "--tag", tag};
  if (transport.shared_memory) child_args.emplace_back("--fast-shm");
  if (waitset) child_args.insert(child_args.end(), {"--path", "waitset"});
  if (sec.on()) child_args.insert(child_args.end(), {"--secure", sec.dir});
  Child child(child_args);
  // Waitset path: this thread takes the echoes itself.
  dds::JointStateMsg echo;
  auto take_echoes = [&](std::chrono::nanoseconds for_at_most) {
    const auto until = Clock::now() + for_at_most;
    while (r->wait_take(echo, until - Clock::now())) {
      on_echo(echo);
      if (got || probe_echo) break;
    }
  };

  dds::JointStateMsg ping;
  ping.robot_id = 1;
  ping.q = Vec::Zero(2);
  ping.qd = Vec::Zero(2);

  if (!w->wait_for_readers(1, 20s) || !r->wait_for_writers(1, 20s)) {
    res.error = "no match within 20 s";
    return res;
  }
  // Probe until the whole path works (both directions matched on both sides).
  const auto probe_deadline = Clock::now() + 20s;
  for (std::uint64_t k = 0; !probe_echo && Clock::now() < probe_deadline; ++k) {
    ping.seq = kProbeBase + k;
    w->write(ping);
    if (waitset) take_echoes(20ms);
    else std::this_thread::sleep_for(20ms);
  }
  if (!probe_echo) {
    res.error = "no echo within 20 s of matching";
    return res;
  }

  std::vector<double> rtt_us;
  rtt_us.reserve(static_cast<std::size_t>(n));
  const auto period_ns = static_cast<std::int64_t>(std::llround(1e9 / rate_hz));
  std::int64_t next = steady_ns();
  for (int i = 0; i < warmup + n; ++i) {
    sleep_until_ns(next);
    {
      std::lock_guard lk(m);
      want = static_cast<std::uint64_t>(i);
      got = false;
    }
    ping.seq = static_cast<std::uint64_t>(i);
    ping.plant_time = static_cast<double>(i) / rate_hz;
    ping.send_stamp_ns = wall_ns();
    const std::int64_t t0 = steady_ns();
    const bool sent = w->write(ping);
    bool echoed = false;
    std::int64_t t1 = 0;
    if (sent && waitset) {
      const auto until = Clock::now() + timeout;
      while (!got && Clock::now() < until) take_echoes(until - Clock::now());
      echoed = got;
      t1 = recv_ns;
    } else if (sent) {
      std::unique_lock lk(m);
      echoed = cv.wait_for(lk, timeout, [&] { return got; });
      t1 = recv_ns;
    }
    if (i >= warmup) {
      if (echoed) {
        rtt_us.push_back(static_cast<double>(t1 - t0) * 1e-3);
      } else {
        ++res.lost;
      }
    }
    next = std::max(next + period_ns, steady_ns());  // one in flight: a late echo delays the next
  }

  ping.seq = kStopSeq;
  for (int k = 0; k < 3; ++k) w->write(ping);
  w->wait_for_acknowledgments(2s);
  const int pong_status = child.reap(5s);

  std::sort(rtt_us.begin(), rtt_us.end());
  res.samples = static_cast<int>(rtt_us.size());
  if (!rtt_us.empty()) {
    double sum = 0.0;
    for (double v : rtt_us) sum += v;
    res.mean_us = sum / static_cast<double>(rtt_us.size());
    res.median_us = quantile(rtt_us, 0.5);
    res.p99_us = quantile(rtt_us, 0.99);
    res.min_us = rtt_us.front();
    res.max_us = rtt_us.back();
  }
  res.ok = res.samples > 0;
  if (pong_status != 0) res.error = "ponger exit status " + std::to_string(pong_status);
  return res;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"DDS ping-pong round-trip benchmark (dcalnet adapter)"};
  std::string role = "ping", backend = "cyclone", tag;
  std::vector<std::string> pairs;
  int n = 5000, warmup = 200, domain = -1, timeout_ms = 200, max_seconds = 600;
  double rate = 1000.0;
  bool fast_shm = false;
  std::string path = "listener", secure;
  app.add_option("--role", role, "ping (default) or pong (internal: spawned by the pinger)")
      ->check(CLI::IsMember({"ping", "pong"}));
  app.add_option("--pair", pairs,
                 "pinger:ponger backends, repeatable (default: all four combinations)");
  app.add_option("-n,--samples", n, "timed round trips per pair")->check(CLI::PositiveNumber);
  app.add_option("--warmup", warmup, "untimed round trips before timing")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--rate", rate, "ping rate [Hz]")->check(CLI::PositiveNumber);
  app.add_option("--timeout-ms", timeout_ms, "an echo later than this counts as lost")
      ->check(CLI::PositiveNumber);
  app.add_option("--domain", domain, "DDS domain (default: 100 + pid % 100)");
  app.add_option("--backend", backend, "pong role: its backend");
  app.add_option("--tag", tag, "pong role: topic suffix");
  app.add_option("--max-seconds", max_seconds, "pong role: exit after this long");
  app.add_flag("--fast-shm", fast_shm, "Fast DDS participants add the shared-memory transport");
  app.add_option("--path", path, "delivery path: listener (the driver's listener thread) or waitset (the "
                                 "caller's thread blocks in wait_take)")
      ->check(CLI::IsMember({"listener", "waitset"}));
  app.add_option("--secure", secure, "PKI folder (deploy/security/make-pki.sh): each pair also with DDS Security, "
                                     "on domain + 1, and the secured/plain ratios");
  CLI11_PARSE(app, argc, argv);

  try {
    if (domain < 0) domain = 100 + static_cast<int>(getpid() % 100);
    dds::TransportConfig transport;  // loopback only
    transport.shared_memory = fast_shm;  // Cyclone ignores it
    if (!secure.empty() && domain + 1 > 230)
      throw std::invalid_argument("--secure: the secured run's domain " + std::to_string(domain + 1) +
                                  " is beyond the governance's 0..230");
    if (role == "pong") {
      return run_pong(parse_backend(backend), domain, tag, max_seconds, transport, path == "waitset", {secure});
    }

    if (pairs.empty()) {
      pairs = {"cyclone:cyclone", "fastdds:fastdds", "cyclone:fastdds", "fastdds:cyclone"};
    }
    std::vector<Result> results;
    int index = 0;
    for (const auto& pr : pairs) {
      const auto colon = pr.find(':');
      if (colon == std::string::npos) throw std::invalid_argument("--pair wants A:B, got " + pr);
      const auto a = parse_backend(pr.substr(0, colon)), b = parse_backend(pr.substr(colon + 1));
      const std::string t = std::to_string(getpid()) + "_" + std::to_string(index++);
      const auto print = [](const Result& res) {
        std::printf("RESULT pair=%s samples=%d lost=%d median_us=%.1f p99_us=%.1f mean_us=%.1f "
                    "min_us=%.1f max_us=%.1f%s%s\n",
                    res.pair.c_str(), res.samples, res.lost, res.median_us, res.p99_us, res.mean_us,
                    res.min_us, res.max_us, res.error.empty() ? "" : " error=",
                    res.error.empty() ? "" : res.error.c_str());
        std::fflush(stdout);
      };
      Result res = run_ping(a, b, domain, t, n, warmup, rate, std::chrono::milliseconds(timeout_ms),
                            transport, path == "waitset", {});
      print(res);
      results.push_back(res);
      if (!secure.empty()) {  // the same pair at once, secured: the same machine load
        Result sec = run_ping(a, b, domain + 1, t + "s", n, warmup, rate, std::chrono::milliseconds(timeout_ms),
                              transport, path == "waitset", {secure});
        print(sec);
        std::printf("RATIO pair=%s secure/plain median=%.2f p99=%.2f\n", res.pair.c_str(),
                    sec.median_us / res.median_us, sec.p99_us / res.p99_us);
        std::fflush(stdout);
        results.push_back(sec);
      }
    }
    std::printf("\n| pair (ping->pong) | samples | lost | RTT median [us] | RTT p99 [us] |\n"
                "| --- | --- | --- | --- | --- |\n");
    bool all_ok = true;
    for (const auto& res : results) {
      std::printf("| %s | %d | %d | %.1f | %.1f |\n", res.pair.c_str(), res.samples, res.lost,
                  res.median_us, res.p99_us);
      all_ok = all_ok && res.ok && res.error.empty();
    }
    return all_ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_pingpong: %s\n", e.what());
    return 2;
  }
}
