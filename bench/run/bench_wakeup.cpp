// bench_wakeup — the machine's own wake-up jitter: a bare clock_nanosleep loop at a fixed rate
// (absolute deadlines, as the plant ticks), optionally with the realtime knobs (SCHED_FIFO,
// affinity, mlockall). Prints the lateness percentiles and the ticks woken a whole period late
// (what the plant counts as overruns), so that a run's deadline misses can be told apart: those
// the machine causes show up here too. Reported, never asserted.
//
//   bench_wakeup [--seconds 60] [--rate 1000] [--fifo PRIO] [--cpu N] [--lock]
#include <sched.h>
#include <sys/mman.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {
long long now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<long long>(ts.tv_sec) * 1'000'000'000LL + ts.tv_nsec;
}
}  // namespace

int main(int argc, char** argv) {
  double seconds = 60.0, rate = 1000.0;
  int fifo = 0, cpu = -1;
  bool lock = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] {
      if (i + 1 >= argc) { std::fprintf(stderr, "bench_wakeup: %s needs a value\n", a.c_str()); std::exit(2); }
      return std::string(argv[++i]);
    };
    if (a == "--seconds") seconds = std::atof(next().c_str());
    else if (a == "--rate") rate = std::atof(next().c_str());
    else if (a == "--fifo") fifo = std::atoi(next().c_str());
    else if (a == "--cpu") cpu = std::atoi(next().c_str());
    else if (a == "--lock") lock = true;
    else { std::fprintf(stderr, "bench_wakeup: unknown argument %s\n", a.c_str()); return 2; }
  }
  if (!(seconds > 0) || !(rate > 0)) { std::fprintf(stderr, "bench_wakeup: --seconds and --rate must be > 0\n"); return 2; }
  std::string knobs;
  if (cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    knobs += sched_setaffinity(0, sizeof set, &set) == 0 ? ",cpu" + std::to_string(cpu) : ",cpu-refused";
  }
  if (fifo > 0) {
    sched_param p{};
    p.sched_priority = fifo;
    if (sched_setscheduler(0, SCHED_FIFO, &p) == 0) knobs += ",fifo" + std::to_string(fifo);
    else { knobs += ",fifo-refused"; std::fprintf(stderr, "bench_wakeup: SCHED_FIFO: %s\n", std::strerror(errno)); }
  }
  if (lock) knobs += mlockall(MCL_CURRENT | MCL_FUTURE) == 0 ? ",mlockall" : ",mlockall-refused";
  const long long period = static_cast<long long>(1e9 / rate);
  const auto ticks = static_cast<std::size_t>(seconds * rate);
  std::vector<long long> late(ticks);
  long long due = now_ns() + period;
  std::size_t whole_period_late = 0;
  for (std::size_t k = 0; k < ticks; ++k, due += period) {
    timespec ts{static_cast<time_t>(due / 1'000'000'000LL), static_cast<long>(due % 1'000'000'000LL)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
    late[k] = now_ns() - due;
    if (late[k] > period) ++whole_period_late;
  }
  std::vector<long long> s = late;
  std::sort(s.begin(), s.end());
  auto q = [&](double p) { return static_cast<double>(s[std::min(s.size() - 1, static_cast<std::size_t>(p * static_cast<double>(s.size())))]) * 1e-3; };
  std::printf("RESULT wakeup knobs=%s ticks=%zu rate_hz=%.0f p50_us=%.1f p99_us=%.1f p999_us=%.1f max_us=%.1f "
              "late_over_period=%zu\n",
              knobs.empty() ? "none" : knobs.substr(1).c_str(), ticks, rate, q(0.5), q(0.99), q(0.999),
              static_cast<double>(s.back()) * 1e-3, whole_period_late);
  return 0;
}
