#pragma once
// An experiment: which scenario and law run, in which timing mode, on which DDS backend per
// process, over which (impaired) links, with which supervision policy. Loaded from
// deploy/experiments/<name>.yaml; the launcher writes the resolved experiment (with the scenario
// inlined by path) into the run folder and every service reads that same file.
// Strict like scenarios: unknown keys, wrong types, bad values → ExperimentError(file, key, value).
//
// Schema (only `scenario` is required; relative paths are relative to the experiment file's folder,
// defaults of paths are relative to the deploy folder, see default_deploy_dir()):
//   name: case2-dcal                  (default: the file's stem)
//   scenario: ../scenarios/case2.yaml (a path, or the scenario itself as a map, as to_yaml writes)
//   scenario_file: /abs/case2.yaml    (only beside an inline scenario: where it came from)
//   law: ecal|dcal|eccl|dccl          (default dcal)
//   mode: lockstep|realtime           (default lockstep)
//   backend: cyclone|fastdds          (default cyclone: every process's unless it names its own)
//   domains: {control: 10, telemetry: 11}          (0..232, distinct)
//   dds: {qos: qos/dcalnet.yaml, transport: dds/loopback.yaml}
//   links: {file: "", state: none, command: none}  (file "" = no impairment; names from the file)
//   seed: 1                           (default: the scenario's seed)
//   robot_id: 1
//   table_chunk_rows: 1000            (1..100000)
//   discovery_timeout_s: 20
//   controller: {hold_periods: 5, damping: 5.0, state_deadline_s: 0.005}
//   plant: {torque_limit: [], max_command_age_steps: 20, safe_hold_after: 50,   ([] = no clamp)
//           safe_hold_damping: 20.0, lockstep_timeout_s: 5.0}
//   processes:                        (a map by service name; absent services take the defaults)
//     planner: {backend: fastdds, host: local, enabled: true, restart: false, max_restarts: 3,
//               extra_args: []}
//     controller: {...}  plant: {...}  monitor: {...}  telemetry: {...}   (telemetry off by default)
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "control/control_law.hpp"
#include "scenario/scenario.hpp"

namespace dcalnet::experiment {

enum class Mode { Realtime, Lockstep };
std::string_view to_string(Mode m);  ///< "realtime" | "lockstep"
std::optional<Mode> mode_from_string(std::string_view s);

/// The services an experiment can run, in the order of Experiment::processes.
inline constexpr std::string_view kServices[] = {"planner", "controller", "plant", "monitor",
                                                 "telemetry"};
inline constexpr std::string_view kBackends[] = {"cyclone", "fastdds"};
inline constexpr int kMaxDomainId = 232;  ///< highest DDS domain id the RTPS port mapping allows

/// what() reads "<file>: <key> = '<value>': <reason>"; key is "" for file-level errors.
class ExperimentError : public std::runtime_error {
 public:
  ExperimentError(std::string file, std::string key, std::string value, const std::string& what);
  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }  ///< dotted path, e.g. "processes.plant.backend"
  const std::string& value() const { return value_; }

 private:
  std::string file_, key_, value_;
};

/// One service process of the experiment.
struct ProcessSpec {
  std::string name;              ///< "planner" | "controller" | "plant" | "monitor" | "telemetry"
  std::string backend;           ///< "cyclone" | "fastdds" (default: the experiment's)
  std::string host = "local";    ///< where it runs; only "local" is implemented
  bool enabled = true;
  bool restart = false;          ///< restart when it exits abnormally
  int max_restarts = 3;
  std::vector<std::string> extra_args;  ///< appended to its command line (tests: fault injection)
};

/// What the controller does when states or table rows are missing (documented in the controller).
struct ControllerPolicy {
  int hold_periods = 5;          ///< hold the last torque this many periods without a new state…
  double damping = 5.0;          ///< …then τ = −damping·x_v(last) (damping only) [N·m·s/rad]
  double state_deadline_s = 0.005;
};

/// What the plant does with commands (the hardware side's own safety).
struct PlantPolicy {
  /// |τ_i| clamp [N·m]: n entries, or none (empty, the default) for no clamp. No default
  /// value fits every case: ECAL in case ii commands over 1000 N·m once its estimate drifts,
  /// and the in-process loop, which a lockstep run must reproduce, has no clamp.
  Vec torque_limit;
  int max_command_age_steps = 20;   ///< older commands are stale: rejected, counted
  int safe_hold_after = 50;      ///< periods without a valid command → safe hold (damping)
  double safe_hold_damping = 20.0;  ///< τ = −safe_hold_damping·q̇ in safe hold [N·m·s/rad]
  /// Lockstep: wait this long for command k, then declare it lost. Generous on purpose: lockstep
  /// trades wall time for determinism, emulated losses never wait (the plant knows their fate),
  /// so this fires only on a real delay — and a Fast DDS reliable repair at start-up was seen
  /// to take over 0.5 s here, which turned a bit-exact run into a different one.
  double lockstep_timeout_s = 5.0;
};

/// What the monitor raises alarms on (services/monitor/monitor_core.hpp, AdaptationStatusMsg bits).
/// Not yet read from YAML: the defaults apply (a `monitor:` map would mirror these names).
struct MonitorPolicy {
  double drift = 0.5;                 ///< |ΔΘ̂| over one dwell [kg·m²] → drift alarm
  double instability_e = 0.5;         ///< |e| [rad] → instability alarm (the cases track within ~0.05)
  std::uint64_t deadline_misses = 1;  ///< controller state-deadline misses → deadline alarm (0 = off)
  double link_loss_fraction = 0.01;   ///< lost/(delivered+lost) on a link … → link alarm
  std::uint64_t link_loss_min = 10;   ///< … once at least this many were lost
  double heartbeat_gap_s = 1.0;       ///< heartbeat silence → outage alarm (= the heartbeat lease)
  int status_every = 100;             ///< rows between AdaptationStatus samples (0.1 s at 1 kHz)
};

struct Experiment {
  std::string name;
  std::string source_file;
  std::filesystem::path scenario_file;  ///< resolved against the experiment file's folder
  scenario::Scenario scenario;          ///< loaded from scenario_file
  control::LawKind law = control::LawKind::DCAL;
  Mode mode = Mode::Lockstep;
  std::string backend = "cyclone";      ///< default backend for every process
  int control_domain = 10;
  int telemetry_domain = 11;
  std::filesystem::path qos_file;       ///< deploy/qos/dcalnet.yaml by default
  std::filesystem::path transport_file; ///< deploy/dds/loopback.yaml by default
  std::filesystem::path links_file;     ///< deploy/links/*.yaml ("" = no impairment)
  std::string state_link = "none";      ///< link names in links_file
  std::string command_link = "none";
  std::uint64_t seed = 1;
  std::uint32_t robot_id = 1;
  std::uint32_t table_chunk_rows = 1000;
  double discovery_timeout_s = 20.0;
  ControllerPolicy controller;
  PlantPolicy plant;
  MonitorPolicy monitor;
  std::vector<ProcessSpec> processes;   ///< planner, controller, plant, monitor (+ telemetry)

  /// The process spec of a service (enabled or not), nullptr if absent.
  const ProcessSpec* process(const std::string& name) const;
  ProcessSpec* process(const std::string& name);
};

/// $DCALNET_DEPLOY_DIR if set, else the source tree's deploy/ (compiled in).
std::filesystem::path default_deploy_dir();

/// Loads and checks a file (relative paths against its folder).
Experiment load_experiment(const std::filesystem::path& file);
/// Parses YAML text; `file_label` names it in errors and its parent folder anchors relative paths.
Experiment parse_experiment(const std::string& yaml_text, const std::filesystem::path& file_label);
/// Range and cross-field checks of an experiment built or edited in code (file = e.source_file).
void validate(const Experiment& e);
/// Sets every process (and the default) to one backend: what `--dds` means.
void set_backend_all(Experiment& e, std::string_view backend);
/// The resolved experiment as YAML (every key explicit, absolute paths, the scenario inlined with
/// its origin in scenario_file); loadable again and equal to `e`.
std::string to_yaml(const Experiment& e);

}  // namespace dcalnet::experiment
