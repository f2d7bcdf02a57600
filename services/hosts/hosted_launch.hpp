#pragma once
// What `dcalnet launch EXP --hosts FILE` adds to a launch, through the launcher's hooks:
//
//   adjust_experiment  every process's `host` from the hosts file (the services read the
//                      placement from it: lockstep fault windows are per host path), the
//                      launcher's own transport = its host's generated profile, and (once the wire
//                      is up) one data flow per domain and ordered host pair counted in the switch;
//   wrap_spawn         each service runs on its host: `ip netns exec <ns> …` (namespace hosts) or
//                      ssh (real machines), with an experiment file of its own whose transport is
//                      its host's profile (<run>/hosts/<host>.experiment.yaml);
//   before_dds         the launcher's thread moves into its host's namespace before it opens its
//                      participants;
//   extend_report      launcher.json gets "hosts" (placement, namespaces, wire counters per
//                      port and per flow, and `wire.reliable`: per reliable control-domain topic
//                      crossing the wire, its data frames sent/dropped, repairs and the reader's
//                      own losses — reliable_wire_report() in wire_faults.hpp).
// The fault schedule, its log and the outcome judge are RunHooks' (run_hooks.hpp), installed on
// every launch; with --hosts it acts on this deployment's wire().
// Order in `dcalnet launch`: the constructor (hosts up), install(), check_isolation() (the listen
// inside the launcher's host), start_wire(), then the run.
// The namespaces come up in the constructor (a guardian removes them however this process ends)
// and go in the destructor, after the run — unless a `dcalnet hosts up` of the same file is up,
// which the launch then uses and leaves up.
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "hosts/deployment.hpp"
#include "hosts/wire_faults.hpp"
#include "hosts/hosts_file.hpp"
#include "hosts/isolation.hpp"
#include "launcher/launcher.hpp"

namespace dcalnet::hosts {

class HostedLaunch {
 public:
  /// Loads the hosts file (HostsError on bad input) and brings its hosts up.
  HostedLaunch(const std::filesystem::path& hosts_file, const UpOptions& up);
  ~HostedLaunch();
  HostedLaunch(const HostedLaunch&) = delete;
  HostedLaunch& operator=(const HostedLaunch&) = delete;

  /// Installs the hooks above into `o` (this object must outlive the launch).
  void install(launcher::LaunchOptions& o);

  /// The launch's isolation check (isolation.hpp) where the launcher will run: inside its namespace
  /// host, with `e` (adjusted: the launcher host's transport profile). Fresh namespaces hear
  /// nothing; hosts of a `dcalnet hosts up` that another launch already uses hear that launch.
  IsolationResult check_isolation(const experiment::Experiment& e, bool isolate);
  /// Installs the wire-fault table in the switch (namespace hosts; after check_isolation: on hosts
  /// another launch uses, that would replace its table and counters).
  void start_wire();

  const Deployment& deployment() const { return *dep_; }
  /// The wire faults of namespace hosts (null for ssh hosts, and before start_wire()): RunHooks acts on them.
  WireFaults* wire() const { return wire_.get(); }

 private:
  void adjust(experiment::Experiment& e);
  void wrap(launcher::SupervisedSpec& s, const experiment::ProcessSpec& p);
  std::filesystem::path host_experiment(const std::filesystem::path& run_experiment, const Host& h);
  nlohmann::json report();

  HostsFile file_;
  std::unique_ptr<Deployment> dep_;
  std::unique_ptr<WireFaults> wire_;
  experiment::Experiment e_;  ///< as adjusted (placement, faults, thresholds)
  std::filesystem::path run_dir_;
  bool flows_added_ = false;
  std::mutex m_;
};

}  // namespace dcalnet::hosts
