#include "svc/lifecycle.hpp"

#include <exception>
#include <thread>

#include <spdlog/spdlog.h>

#include "core/exit_codes.hpp"

namespace dcalnet::svc {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

/// Why the service stopped: a Stop/Abort message ends it cleanly (0), a signal interrupts it.
int stop_code(const ServiceNode& node) {
  return node.stopped_by_message() ? kExitCompleted : kExitInterrupted;
}

/// Polls `s.waiting_for()` until "" (true) or a stop (false); the heartbeat shows what it waits for.
bool wait_ready(ServiceNode& node, Lifecycle& s) {
  const auto budget = std::chrono::duration<double>(node.experiment().discovery_timeout_s);
  const auto t0 = Clock::now();
  bool warned = false;
  std::string shown;
  while (!node.stop_requested()) {
    const std::string w = s.waiting_for();
    if (w.empty()) return true;
    if (w != shown) {
      shown = w;
      node.set_detail("waiting for " + w);
    }
    if (!warned && Clock::now() - t0 > budget) {
      warned = true;  // the launcher decides when to give up; the service keeps waiting
      spdlog::warn("still waiting after {} s for {}", node.experiment().discovery_timeout_s, w);
    }
    node.sleep_for(5ms);
  }
  node.set_detail("stopped while waiting for " + shown);
  return false;
}

/// Ready and idle until Start; `late_join` = a Start was there within the service's window.
bool wait_start(ServiceNode& node, Lifecycle& s, const std::string& detail, bool& late_join) {
  const auto window = s.late_join_window();
  if (window.count() > 0) {
    const auto until = Clock::now() + window;
    while (!node.started() && !node.stop_requested() && Clock::now() < until) node.sleep_for(5ms);
  }
  late_join = node.started();
  node.set_state(dds::ServiceState::Ready, detail);
  while (!node.started() && !node.stop_requested()) {
    s.on_ready_poll();
    node.sleep_for(5ms);
  }
  return node.started() && !node.stop_requested();
}

}  // namespace

LifecycleOptions lifecycle_options(const experiment::Experiment& /*e*/, const std::string& /*service*/) {
  return {};
}

namespace {
/// The time a service's last samples have to reach every reader before its writers go (5x the
/// 20 ms bursts in which `dcalnet record` and `watch` read their sockets).
constexpr auto kFinalGrace = 100ms;

/// Waits `d` unless a signal comes (beyond those already received): a Stop message does not cut it.
void final_grace(std::chrono::milliseconds d) {
  const int signals = stop_signals();
  for (const auto until = Clock::now() + d; Clock::now() < until && stop_signals() == signals;)
    std::this_thread::sleep_for(5ms);
}
}  // namespace

int run_lifecycle(ServiceNode& node, Lifecycle& s, const LifecycleOptions& opts) {
  bool configured = false;
  try {
    s.on_configure();
    configured = true;
    node.realtime_report(apply_realtime(opts.realtime));
    const std::string detail = node.detail();  // what the service said about itself
    bool late_join = false;
    if (!wait_ready(node, s) || !wait_start(node, s, detail, late_join)) {
      s.on_shutdown();
      node.set_state(dds::ServiceState::Stopped,
                     node.detail().rfind("stopped", 0) == 0 ? node.detail() : "stopped before Start");
      return stop_code(node);
    }
    s.on_activate(late_join);
    node.set_state(dds::ServiceState::Running, late_join ? "joined a running experiment" : detail);
    auto next_stats = Clock::now() + opts.stats_period;
    bool finished = false;
    while (!node.stop_requested()) {
      if (s.on_update() == Lifecycle::Update::Finished) {
        finished = true;
        break;
      }
      if (Clock::now() >= next_stats) {
        next_stats += opts.stats_period;
        s.publish_stats();
      }
    }
    node.set_state(dds::ServiceState::Stopping, node.detail());
    std::string last = s.on_deactivate(finished);
    node.mark_final_stats();
    s.publish_stats();  // the run's final counters (ServiceStats.final_sample)
    // Readers that act on the final state (the launcher's report) should have the final counters
    // by then: another topic, so no order between the two is promised — give them a moment. Kept
    // also when a Stop ended the run (only another signal cuts it): the writers go right after
    // it, and a reader that handles a writer's deletion (discovery: its own socket and thread)
    // before the data still queued in its data socket drops that data — seen as a stopped
    // controller's final link_stats lost by a recorder reading in 20 ms bursts, 10 ms after it
    // was written, when Stop cut this wait short.
    final_grace(kFinalGrace);
    node.set_state(dds::ServiceState::Stopped, last.empty() ? node.detail() : last);
    if (finished && s.lingers()) {
      while (node.sleep_for(100ms)) {
      }
    }
    s.on_shutdown();
    return finished || node.stopped_by_message() ? kExitCompleted : kExitInterrupted;
  } catch (const std::exception& err) {
    node.fail(err.what());
    if (configured) {
      try {
        s.on_shutdown();
      } catch (const std::exception& e2) {
        spdlog::error("shutdown after a failure: {}", e2.what());
      }
    }
    throw;
  }
}

}  // namespace dcalnet::svc
