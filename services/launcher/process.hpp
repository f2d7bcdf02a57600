#pragma once
// Child processes of the launcher: spawned with fork+exec, each in its own process group (so a
// terminal's Ctrl-C reaches only the launcher, which then stops them in order) and with
// PR_SET_PDEATHSIG = SIGKILL (so they die with the launcher even if it is SIGKILLed).
//
// PR_SET_PDEATHSIG fires when the *thread* that forked exits, not the process: spawn only from a
// thread that lives as long as the launcher (its main thread).
#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace dcalnet::launcher {

/// How a process ended.
struct ExitStatus {
  bool signaled = false;
  int code = 0;    ///< exit code (if !signaled)
  int signal = 0;  ///< terminating signal (if signaled)

  /// What the kernel accounted for the process (wait4's rusage; -1 / 0 when reaped elsewhere).
  long max_rss_kb = -1;       ///< peak resident set size [KiB]
  double user_s = 0.0, system_s = 0.0;  ///< CPU time [s]

  bool ok() const { return !signaled && code == 0; }
  std::string text() const;  ///< "exit 0", "exit 3", "signal 9 (Killed)"
  static ExitStatus from_wait_status(int status);
};

struct SpawnSpec {
  std::string name;                ///< for messages
  std::vector<std::string> argv;   ///< argv[0]: a path, or a name looked up in $PATH
  std::filesystem::path log_file;  ///< stdout+stderr appended here ("" = inherit the launcher's)
  std::vector<std::string> env;    ///< extra "KEY=VALUE" entries over the launcher's environment
};

class ProcessError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One child. Not copyable; the destructor SIGKILLs the group and reaps if still running, so a
/// failing test never leaves a process behind.
class Child {
 public:
  /// Spawns; throws ProcessError if the program cannot be found or exec fails (errno reported).
  explicit Child(const SpawnSpec& spec);
  ~Child();
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  pid_t pid() const { return pid_; }
  const std::string& name() const { return name_; }
  bool running() const { return !status_; }
  const std::optional<ExitStatus>& status() const { return status_; }

  /// Reaps without blocking; returns the status once it has exited.
  std::optional<ExitStatus> poll();
  /// Waits up to `timeout` for it to exit.
  std::optional<ExitStatus> wait_for(std::chrono::milliseconds timeout);
  /// Sends `sig` to its whole process group (children it may have made included).
  void signal_group(int sig) const;
  /// SIGKILLs the group and reaps (blocking). Idempotent.
  ExitStatus kill_and_reap();

 private:
  std::string name_;
  pid_t pid_ = -1;
  std::optional<ExitStatus> status_;
};

/// Resolves a program name against $PATH (a name with a '/' is returned as is); "" if not found.
std::filesystem::path find_program(const std::string& name);

/// true if `pid` names a live process (a zombie counts as dead).
bool process_alive(pid_t pid);

}  // namespace dcalnet::launcher
