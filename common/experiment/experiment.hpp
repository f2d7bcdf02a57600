#pragma once
// An experiment: which scenario and law run, in which timing mode, on which DDS backend per
// process, over which (impaired) links, with which supervision policy. Loaded from
// deploy/experiments/<name>.yaml; the launcher writes the resolved experiment (with the scenario
// inlined by path) into the run folder and every service reads that same file.
// Strict like scenarios: unknown keys, wrong types, bad values → ExperimentError(file, key, value).
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "control/control_law.hpp"
#include "scenario/scenario.hpp"

namespace dcalnet::experiment {

enum class Mode { Realtime, Lockstep };
std::string_view to_string(Mode m);  ///< "realtime" | "lockstep"

class ExperimentError : public std::runtime_error {
 public:
  ExperimentError(std::string file, std::string key, std::string value, const std::string& what);
  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }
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
  Vec torque_limit;              ///< |τ_i| clamp [N·m] (n entries)
  int max_command_age_steps = 20;   ///< older commands are stale: rejected, counted
  int safe_hold_after = 50;      ///< periods without a valid command → safe hold (damping)
  double safe_hold_damping = 20.0;  ///< τ = −safe_hold_damping·q̇ in safe hold [N·m·s/rad]
  double lockstep_timeout_s = 0.5;  ///< lockstep: wait this long for command k, then declare it lost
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
  std::vector<ProcessSpec> processes;   ///< planner, controller, plant, monitor (+ telemetry)

  const ProcessSpec* process(const std::string& name) const;
};

Experiment load_experiment(const std::filesystem::path& file);
/// The resolved experiment as YAML (every key explicit, absolute paths); loadable again.
std::string to_yaml(const Experiment& e);

}  // namespace dcalnet::experiment
