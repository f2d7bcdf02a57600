#pragma once
// The realtime knobs of one service process, as ros2_control's realtime loop has them: SCHED_FIFO
// priority, CPU affinity, mlockall and memory preallocated (prefaulted) before the run.
//
// Applied to every thread the process has when the service is configured (its DDS threads
// included: in lockstep the loop runs in the readers' callbacks) and to the main thread, whose
// settings threads created later inherit. A knob the machine refuses (no CAP_SYS_NICE, an RT
// budget of 0, a CPU that does not exist, RLIMIT_MEMLOCK) is a warning, never a failure: the run
// goes on without it, and the report says what holds.
#include <cstddef>
#include <string>
#include <vector>

namespace dcalnet::svc {

struct RealtimeSettings {
  int fifo_priority = 0;       ///< 1..99: SCHED_FIFO at this priority; 0: the default scheduler
  std::vector<int> cpus;       ///< CPU affinity (empty: any CPU)
  bool lock_memory = false;    ///< mlockall(MCL_CURRENT | MCL_FUTURE)
  std::size_t prefault_mb = 0; ///< heap touched and kept (no trim) before the run [MiB]
  bool any() const { return fifo_priority > 0 || !cpus.empty() || lock_memory || prefault_mb > 0; }
};

/// What holds after apply_realtime (and why not, where refused).
struct RealtimeReport {
  RealtimeSettings applied;          ///< the knobs that took effect
  std::vector<std::string> warnings; ///< one per refused knob, naming it and errno's text
};

/// Applies `s` to the calling process (see above); logs each warning.
RealtimeReport apply_realtime(const RealtimeSettings& s);

/// "fifo 80, cpus [1], memory locked, 64 MiB prefaulted" ("default" when nothing is set).
std::string to_string(const RealtimeSettings& s);

}  // namespace dcalnet::svc
