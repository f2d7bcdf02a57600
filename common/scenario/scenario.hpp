#pragma once
// A scenario: everything one run needs (arm, load, trajectory, disturbances, gains, timing).
// Loaded from YAML (deploy/scenarios/*.yaml); every key is checked — an unknown key, a wrong type
// or an out-of-range value throws ScenarioError naming file, key and value.
#include <filesystem>
#include <stdexcept>
#include <string>

#include "control/control_law.hpp"
#include "model/scara_model.hpp"
#include "plant/plant.hpp"
#include "trajectory/trajectory.hpp"

namespace dcalnet::scenario {

class ScenarioError : public std::runtime_error {
 public:
  ScenarioError(std::string file, std::string key, std::string value, const std::string& what);
  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }    ///< dotted path, e.g. "controller.gains.sigma_v"
  const std::string& value() const { return value_; }

 private:
  std::string file_, key_, value_;
};

/// Which Θ the fixed laws (ECCL, DCCL) use.
enum class FixedTheta { InitialTrue, FinalTrue, Explicit };

struct Scenario {
  std::string name;         ///< e.g. "case2"
  std::string description;
  std::string source_file;  ///< where it was loaded from ("" if built in code)

  model::ScaraParams arm;
  plant::PayloadSchedule payload;
  plant::Disturbances disturbances;
  trajectory::TrajectorySpec trajectory;

  control::Gains gains;
  ParamVec theta_hat0;            ///< Θ̂(0) for adaptive laws
  FixedTheta fixed_theta = FixedTheta::InitialTrue;
  ParamVec theta_fixed_explicit;  ///< used when fixed_theta == Explicit

  double duration = 20.0;         ///< [s]
  double control_period = 1e-3;   ///< [s]
  double plant_substep = 1e-4;    ///< [s]
  double record_period = 1e-3;    ///< timeseries row period [s] (multiple of control_period)
  Vec q0, qd0;                    ///< initial plant state
  std::uint64_t seed = 1;         ///< for anything random downstream (link emulation)

  int steps() const;              ///< round(duration / control_period)
  plant::PlantConfig plant_config() const;
  /// Θ the fixed laws use, resolved against the arm and payload.
  ParamVec theta_fixed(const model::ArmModel& arm) const;
};

Scenario load_scenario(const std::filesystem::path& file);
Scenario parse_scenario(const std::string& yaml_text, const std::string& file_label);
/// The resolved scenario as YAML (every key explicit), loadable again by parse_scenario.
std::string to_yaml(const Scenario& s);

}  // namespace dcalnet::scenario
