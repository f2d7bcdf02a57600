#pragma once
// What the two raw ping-pong references (raw_cyclone_pingpong, raw_fastdds_pingpong) share and
// no vendor is in: spawning their ponger (this same program), reaping it, and the RESULT line in
// the format bench/dds/run_pingpong.sh parses. Each keeps only its vendor's API.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

extern char** environ;

namespace raw_pingpong {

/// The options both programs take (and their ponger gets back through --role pong --tag).
struct Options {
  std::string role = "ping", tag;
  int n = 5000, warmup = 200, domain = -1, timeout_ms = 200;
  double rate = 1000.0;
};
inline void add_options(CLI::App& app, Options& o) {
  app.add_option("--role", o.role, "ping (default) or pong (internal)")->check(CLI::IsMember({"ping", "pong"}));
  app.add_option("-n,--samples", o.n, "timed round trips")->check(CLI::PositiveNumber);
  app.add_option("--warmup", o.warmup, "untimed round trips first")->check(CLI::NonNegativeNumber);
  app.add_option("--rate", o.rate, "ping rate [Hz]")->check(CLI::PositiveNumber);
  app.add_option("--timeout-ms", o.timeout_ms, "an echo later than this counts as lost")->check(CLI::PositiveNumber);
  app.add_option("--domain", o.domain, "DDS domain (default: 100 + pid % 100)");
  app.add_option("--tag", o.tag, "pong role: topic suffix");
}

/// Starts this program again with `args` (args[0] = its name); throws when it cannot.
inline pid_t spawn_self(std::vector<std::string> args) {
  std::vector<char*> cargs;
  for (auto& a : args) cargs.push_back(a.data());
  cargs.push_back(nullptr);
  pid_t child = -1;
  if (posix_spawn(&child, "/proc/self/exe", nullptr, nullptr, cargs.data(), environ) != 0)
    throw std::runtime_error("posix_spawn of the ponger failed");
  return child;
}

/// Waits up to 3 s for the ponger to end by itself (it got the stop sample), then kills it.
inline void reap(pid_t child) {
  int st = 0;
  for (int k = 0; k < 300 && waitpid(child, &st, WNOHANG) == 0; ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (waitpid(child, &st, WNOHANG) == 0) {
    kill(child, SIGKILL);
    waitpid(child, &st, 0);
  }
}

inline double quantile(const std::vector<double>& v, double q) {  // nearest rank, v sorted
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, k == 0 ? 0 : k - 1)];
}

/// Prints "RESULT pair=<pair> samples= lost= median_us= p99_us= mean_us= min_us= max_us=";
/// returns the exit code (1 when no round trip completed).
inline int print_result(const std::string& pair, std::vector<double> rtt_us, int lost) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  std::sort(rtt_us.begin(), rtt_us.end());
  double sum = 0;
  for (double v : rtt_us) sum += v;
  std::printf("RESULT pair=%s samples=%zu lost=%d median_us=%.1f p99_us=%.1f mean_us=%.1f min_us=%.1f max_us=%.1f\n",
              pair.c_str(), rtt_us.size(), lost, quantile(rtt_us, 0.5), quantile(rtt_us, 0.99),
              rtt_us.empty() ? kNaN : sum / static_cast<double>(rtt_us.size()), rtt_us.empty() ? kNaN : rtt_us.front(),
              rtt_us.empty() ? kNaN : rtt_us.back());
  std::fflush(stdout);
  return rtt_us.empty() ? 1 : 0;
}

}  // namespace raw_pingpong
