#pragma once
// ServiceNode: what every dcalnet service does on DDS besides its own topics —
//   participants on the experiment's control and telemetry domains (the experiment's transport,
//   loopback by default), QoS profiles from the experiment's qos file, the lifecycle heartbeat,
//   and the experiment-control subscription (Start / Stop / Abort for this experiment id).
//
// Topics (all services):
//   out dcalnet/heartbeat          telemetry domain, QoS `heartbeat` (reliable, transient-local,
//                                  keep-last 1, manual-by-topic liveliness, 1 s lease): every
//                                  250 ms and on every state change. `t` = the service's time
//                                  (plant time for plant/controller/monitor); `detail` = a short
//                                  text (never counters); experiment_id = the experiment's
//                                  robot_id, experiment = its name.
//   out dcalnet/service_stats      telemetry domain, QoS `status` (reliable, transient-local,
//                                  keep-last 8 per service): the service's run counters (its
//                                  typed section), filled by the service, stamped here with pid,
//                                  experiment_id, seq, t, rss_kb (/proc/self/statm), rss_peak_kb
//                                  (getrusage), published (what this process wrote per topic:
//                                  dds::published_counts — a recorder's exact loss); about every second while running (the lifecycle's
//                                  stats period) and once after it stopped (final_sample = true).
//   in  dcalnet/experiment_control control domain, QoS `experiment_control` (reliable,
//                                  transient-local, keep-last 1): a late or restarted service still
//                                  sees the Start; only experiment_id == robot_id counts.
// Lifecycle: Starting → Ready → Running (after Start) → Stopping → Stopped | Failed.
// SIGINT/SIGTERM (svc::stop_requested()) count as Stop.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "dds/participant.hpp"
#include "experiment/experiment.hpp"
#include "svc/options.hpp"
#include "svc/realtime.hpp"

namespace dcalnet::svc {

/// The backend of this process: --dds, else the experiment's process spec, else its default.
dds::Backend backend_of(const experiment::Experiment& e, const ServiceOptions& o);

class ServiceNode {
 public:
  static constexpr std::chrono::milliseconds kBeatPeriod{250};

  ServiceNode(std::string service, const experiment::Experiment& e, dds::Backend backend);
  ~ServiceNode();
  ServiceNode(const ServiceNode&) = delete;
  ServiceNode& operator=(const ServiceNode&) = delete;

  const std::string& service() const { return service_; }
  const experiment::Experiment& experiment() const { return e_; }
  dds::Backend backend() const { return backend_; }
  dds::Participant& control() { return *control_; }
  dds::Participant& telemetry() { return *telemetry_; }
  /// A profile of the experiment's QoS file (QosError names file and profile).
  dds::QosProfile qos(const std::string& profile) const;
  /// The profile of a topic of the table (dds/topics.hpp).
  template <class T>
  dds::QosProfile qos(const dds::Topic<T>& topic) const {
    return qos(std::string(topic.qos_profile));
  }

  /// Publishes a heartbeat now with the new state (and detail).
  void set_state(dds::ServiceState s, const std::string& detail = "");
  dds::ServiceState state() const;
  /// Text of the following heartbeats (a short state detail); published with the next beat, or
  /// now with publish_now.
  void set_detail(const std::string& detail, bool publish_now = false);
  void set_time(double t) { t_.store(t, std::memory_order_relaxed); }
  double time() const { return t_.load(std::memory_order_relaxed); }

  /// Publishes the service's counters on dcalnet/service_stats: `s` carries the service's
  /// section; service, pid, experiment_id, seq, t, rss_kb, rss_peak_kb and final_sample are
  /// filled here. Thread-safe. False if the write failed.
  bool publish_stats(dds::ServiceStatsMsg& s);
  /// From now on the stats are the run's final ones (the lifecycle sets it after on_deactivate).
  void mark_final_stats() { final_stats_.store(true); }

  bool started() const { return started_.load(); }
  /// Stop or Abort received, or SIGINT/SIGTERM.
  bool stop_requested() const { return stop_.load() || svc::stop_requested(); }
  /// A Stop or Abort message (not a signal) ended the run.
  bool stopped_by_message() const { return stop_.load(); }
  bool aborted() const { return aborted_.load(); }
  /// The heartbeat's current detail text.
  std::string detail() const;
  /// What the realtime knobs achieved (logged, kept for the final heartbeat).
  void realtime_report(const RealtimeReport& r);
  const RealtimeReport& realtime() const { return realtime_; }
  /// Waits until Start (true) or a stop (false). `poll` runs about every 10 ms meanwhile.
  bool wait_for_start(const std::function<void()>& poll = {});
  /// Sleeps up to `d`, waking early on a stop; returns !stop_requested().
  bool sleep_for(std::chrono::nanoseconds d);
  /// Waits until `ready()` holds (true), a stop, or timeout (false); polls every 5 ms.
  bool wait_until(const std::function<bool()>& ready, std::chrono::milliseconds timeout);

  /// Marks the service Failed with `why` (heartbeat published) — for fatal run-time errors.
  void fail(const std::string& why);

 private:
  void beat_locked();
  void beat_loop();

  std::string service_;
  experiment::Experiment e_;
  dds::Backend backend_;
  std::unique_ptr<dds::Participant> telemetry_, control_;
  std::unique_ptr<dds::Writer<dds::HeartbeatMsg>> hb_writer_;
  std::unique_ptr<dds::Reader<dds::ExperimentControlMsg>> control_reader_;
  std::unique_ptr<dds::Writer<dds::ServiceStatsMsg>> stats_writer_;
  std::mutex stats_m_;
  std::uint64_t stats_seq_ = 0;
  std::atomic<bool> final_stats_{false};

  mutable std::mutex m_;
  std::condition_variable cv_;
  dds::HeartbeatMsg hb_;
  std::atomic<double> t_{0.0};
  std::atomic<bool> started_{false}, stop_{false}, aborted_{false}, quit_{false};
  std::thread beat_thread_;
  RealtimeReport realtime_;
};

/// The shared main(): parses the command line, sets up logging and signals, loads the
/// experiment and runs `body`. Exit codes as in options.hpp: bad input (command line,
/// experiment, scenario, QoS, links file) → 2 with the message naming file/key/value; other
/// errors → 1.
int service_main(const std::string& service, int argc, char** argv,
                 const std::function<int(const ServiceOptions&, const experiment::Experiment&)>& body,
                 const std::function<void(CLI::App&)>& add_flags = {});

}  // namespace dcalnet::svc
