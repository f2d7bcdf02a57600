#pragma once
// The lifecycle every dcalnet service runs, in the manner of ros2_control's controllers: the
// service writes its policy as hooks, run_lifecycle() owns the order and the plumbing (the
// ServiceNode's participants, heartbeat and experiment control, the Ready/Start/Stop handshake,
// stats publication, signals, the realtime knobs).
//
//   Starting ─ on_configure ─▶ (waiting_for() == "") ─▶ Ready ─ Start ─▶ on_activate ─▶ Running
//     Running: on_update() repeatedly; publish_stats() about every second
//     ─ Stop / Abort / SIGINT / SIGTERM, or on_update() == Finished ─▶ on_deactivate ─▶ Stopped
//     (a finished service that lingers() waits for Stop, still Stopped) ─▶ on_shutdown ─▶ exit
//   Any hook that throws: Failed (the heartbeat says why), on_shutdown, and the exception goes on
//   to service_main (bad input → 2, anything else → 1).
//
// Threads: every hook runs on the service's main thread, one at a time, so a service's own state
// needs no lock unless it also answers samples in a DDS callback (the controller does: its lock is
// its own). Hooks block briefly (on_update: about one period, at most ~20 ms) so that a stop is
// noticed.
// Exit code (common/core/exit_codes.hpp): 0 finished or stopped by Stop/Abort, 130 stopped by a
// signal before its work was done, 1 failed (an exception or fail()), 2 bad input.
#include <chrono>
#include <string>

#include "svc/node.hpp"
#include "svc/realtime.hpp"

namespace dcalnet::svc {

class Lifecycle {
 public:
  enum class Update { Continue, Finished };

  virtual ~Lifecycle() = default;

  /// Creates the service's DDS entities and whatever the run needs before Ready.
  virtual void on_configure() = 0;
  /// What Ready still waits for ("" = nothing: Ready). Polled every few ms until "", shown in
  /// the heartbeat detail; after the experiment's discovery_timeout_s a warning, and waiting goes on.
  virtual std::string waiting_for() { return {}; }
  /// Ready and idle: called every few ms until Start (a late joiner's restart state, say).
  virtual void on_ready_poll() {}
  /// How long after its ready condition holds the service watches for a Start already present
  /// (transient-local): one found is a late join (a restarted service). 0 = not asked.
  virtual std::chrono::milliseconds late_join_window() const { return std::chrono::milliseconds(0); }
  /// The run is on. `late_join`: it was on before this service was Ready (a restart).
  virtual void on_activate(bool /*late_join*/) {}
  /// One cycle of the run; Finished when the service's part is done.
  virtual Update on_update() = 0;
  /// Publishes the service's counters — node.publish_stats(ServiceStatsMsg with its section) —
  /// about every second while running, and once at the end (then marked final_sample).
  virtual void publish_stats() {}
  /// The run ended (`finished`: on_update said so; else a stop). Returns the final heartbeat
  /// detail ("" keeps the last).
  virtual std::string on_deactivate(bool /*finished*/) { return {}; }
  /// After finishing: keep serving until Stop (the plant, whose "done" the launcher waits for).
  virtual bool lingers() const { return false; }
  /// Destroys the entities (before the participants go).
  virtual void on_shutdown() {}
};

struct LifecycleOptions {
  std::chrono::milliseconds stats_period{1000};
  RealtimeSettings realtime;  ///< applied on the service thread between on_configure and Ready
};

/// The lifecycle options of `service` in an experiment (its process's realtime knobs).
LifecycleOptions lifecycle_options(const experiment::Experiment& e, const std::string& service);

/// Runs `s` on `node` through the lifecycle above; returns the exit code.
int run_lifecycle(ServiceNode& node, Lifecycle& s, const LifecycleOptions& opts = {});

}  // namespace dcalnet::svc
