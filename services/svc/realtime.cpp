#include "svc/realtime.hpp"

#include <dirent.h>
#include <malloc.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <string>

#include <spdlog/spdlog.h>

namespace dcalnet::svc {
namespace {

/// The process's thread ids (/proc/self/task); at least the caller's.
std::vector<pid_t> threads_of_self() {
  std::vector<pid_t> tids;
  if (DIR* d = ::opendir("/proc/self/task")) {
    while (const dirent* e = ::readdir(d)) {
      char* end = nullptr;
      const long tid = std::strtol(e->d_name, &end, 10);
      if (end != e->d_name && *end == '\0') tids.push_back(static_cast<pid_t>(tid));
    }
    ::closedir(d);
  }
  if (tids.empty()) tids.push_back(::gettid());
  return tids;
}

std::string cpus_text(const std::vector<int>& cpus) {
  std::string t = "[";
  for (std::size_t i = 0; i < cpus.size(); ++i) t += (i ? ", " : "") + std::to_string(cpus[i]);
  return t + "]";
}

void warn(RealtimeReport& r, const std::string& knob, int err) {
  r.warnings.push_back(knob + ": " + std::strerror(err) + " (the run goes on without it)");
  spdlog::warn("realtime: {}", r.warnings.back());
}

}  // namespace

RealtimeReport apply_realtime(const RealtimeSettings& s) {
  RealtimeReport r;
  if (!s.cpus.empty()) {
    cpu_set_t set;
    CPU_ZERO(&set);
    for (int c : s.cpus)
      if (c >= 0 && c < CPU_SETSIZE) CPU_SET(c, &set);
    int err = 0;
    for (pid_t tid : threads_of_self())
      if (::sched_setaffinity(tid, sizeof set, &set) != 0 && !err) err = errno;
    if (err) warn(r, "cpus " + cpus_text(s.cpus), err);
    else r.applied.cpus = s.cpus;
  }
  if (s.fifo_priority > 0) {
    sched_param p{};
    p.sched_priority = s.fifo_priority;
    int err = 0;
    for (pid_t tid : threads_of_self())
      if (::sched_setscheduler(tid, SCHED_FIFO, &p) != 0 && !err) err = errno;
    if (err) warn(r, "SCHED_FIFO priority " + std::to_string(s.fifo_priority), err);
    else r.applied.fifo_priority = s.fifo_priority;
  }
  if (s.prefault_mb > 0) {
    // Keep freed memory in the heap (no trim, no separate mmap chunks), then touch it once: the
    // run's allocations then reuse resident pages instead of faulting new ones in.
    const bool opts = ::mallopt(M_TRIM_THRESHOLD, -1) == 1 && ::mallopt(M_MMAP_MAX, 0) == 1;
    const std::size_t bytes = s.prefault_mb << 20;
    if (auto* p = static_cast<volatile char*>(std::malloc(bytes)); p && opts) {
      const long page = ::sysconf(_SC_PAGESIZE);
      for (std::size_t i = 0; i < bytes; i += static_cast<std::size_t>(page)) p[i] = 0;
      std::free(const_cast<char*>(p));
      r.applied.prefault_mb = s.prefault_mb;
    } else {
      if (p) std::free(const_cast<char*>(p));
      warn(r, "prefault " + std::to_string(s.prefault_mb) + " MiB", ENOMEM);
    }
  }
  if (s.lock_memory) {
    if (::mlockall(MCL_CURRENT | MCL_FUTURE) != 0) warn(r, "mlockall", errno);
    else r.applied.lock_memory = true;
  }
  if (s.any()) spdlog::info("realtime: {}", to_string(r.applied));
  return r;
}

std::string to_string(const RealtimeSettings& s) {
  if (!s.any()) return "default";
  std::string t;
  auto add = [&](const std::string& x) { t += (t.empty() ? "" : ", ") + x; };
  if (s.fifo_priority > 0) add("fifo " + std::to_string(s.fifo_priority));
  if (!s.cpus.empty()) add("cpus " + cpus_text(s.cpus));
  if (s.lock_memory) add("memory locked");
  if (s.prefault_mb > 0) add(std::to_string(s.prefault_mb) + " MiB prefaulted");
  return t;
}

}  // namespace dcalnet::svc
