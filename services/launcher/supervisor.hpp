#pragma once
// Supervision of a set of named children: the restart policy (abnormal exit → restart, at most
// max_restarts times), an ordered stop (SIGTERM to every group, wait, SIGKILL what remains) and a
// record of every start and exit for launcher.json. Pure POSIX: testable with /bin/sleep.
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "launcher/process.hpp"

namespace dcalnet::launcher {

struct SupervisedSpec {
  SpawnSpec spawn;
  bool restart = false;
  int max_restarts = 0;
};

/// One life of one process.
struct ProcessRun {
  pid_t pid = -1;
  double started_s = 0.0;  ///< since the supervisor's creation
  double ended_s = -1.0;   ///< -1 while running
  std::optional<ExitStatus> status;
  bool stopped_by_launcher = false;  ///< exited after our SIGTERM (a requested stop)
  bool killed_by_launcher = false;   ///< needed SIGKILL: did not stop within the grace period
};

struct ProcessRecord {
  std::string name;
  bool restart = false;
  int max_restarts = 0;
  std::vector<ProcessRun> runs;  ///< the first start and every restart
  int restarts() const { return runs.empty() ? 0 : static_cast<int>(runs.size()) - 1; }
  /// Ended abnormally and was not (or could not be) restarted; a stop we asked for is not one.
  bool failed() const;
};

/// What poll() saw.
struct SupervisionEvent {
  enum class Kind { Exited, Restarted, GaveUp, RestartFailed };
  Kind kind;
  std::string name;
  pid_t pid = -1;       ///< the process that exited
  pid_t new_pid = -1;   ///< Restarted: the new process
  ExitStatus status;
  std::string message;  ///< human-readable
};

class Supervisor {
 public:
  Supervisor();
  ~Supervisor();  ///< SIGKILLs and reaps whatever still runs
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;

  /// Starts a process now; throws ProcessError if it cannot be spawned.
  pid_t start(const SupervisedSpec& spec);

  /// Reaps exited children and applies the restart policy (no restarts once stopping()).
  std::vector<SupervisionEvent> poll();

  bool running(const std::string& name) const;
  pid_t pid(const std::string& name) const;  ///< the current (or last) pid, -1 if never started
  bool all_exited() const;
  std::vector<pid_t> live_pids() const;

  /// No more restarts from now on (the run is ending).
  void begin_stop() { stopping_ = true; }
  bool stopping() const { return stopping_; }

  /// Waits up to `timeout` for every child to exit by itself (polling; no restarts).
  bool wait_all(std::chrono::milliseconds timeout);
  /// The ordered stop: SIGTERM to every live group, wait up to `grace`, then SIGKILL and reap.
  /// Returns the names that needed SIGKILL.
  std::vector<std::string> stop_all(std::chrono::milliseconds grace);
  /// SIGKILL every group at once and reap (second Ctrl-C, destructor).
  void kill_all();

  /// Sends a signal to one service's group (tests: fault injection).
  void signal(const std::string& name, int sig);
  /// Kills one service and starts it again now, whatever its restart policy (a `restart` fault).
  /// The killed life counts as stopped by the launcher; the next poll() reports Restarted (or
  /// RestartFailed). False with `why` if it was never started or cannot be spawned.
  bool restart_now(const std::string& name, std::string& why);

  const std::vector<ProcessRecord>& records() const { return records_; }
  double elapsed_s() const;

 private:
  struct Entry {
    SupervisedSpec spec;
    std::unique_ptr<Child> child;
    std::size_t record = 0;
    bool term_sent = false;
  };
  Entry* find(const std::string& name);
  const Entry* find(const std::string& name) const;
  void reap(Entry& e, std::vector<SupervisionEvent>* events);

  std::chrono::steady_clock::time_point t0_;
  std::vector<Entry> entries_;
  std::vector<SupervisionEvent> queued_;  ///< from restart_now(), returned by the next poll()
  std::vector<ProcessRecord> records_;
  bool stopping_ = false;
};

}  // namespace dcalnet::launcher
