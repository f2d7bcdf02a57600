#pragma once
// A scenario: everything one run needs (arm, load, trajectory, disturbances, gains, timing).
// Loaded from YAML (deploy/scenarios/*.yaml); every key is checked — an unknown key, a wrong type
// or an out-of-range value throws ScenarioError naming file, key and value.
//
// Schema (every key optional; a missing key takes the value of SCENARIOS.md shown here):
//   name: case2                       description: "..."
//   arm:          {l1: 0.4, l2: 0.4, m1: 10.0, m2: 3.025, I1: 2.393, I2: 0.075,
//                  c_cm1: 2.0, c_cm2: 0.5, c_l1: 5.3, c_l2: 1.1}
//   payload:      {mass: 10.0, t_start: 4.0, t_end: 8.0}
//   trajectory:   {kind: move_dwell|regulation|sinusoid, amplitude: 1.0, move_time: 1.0,
//                  dwell_time: 1.0, frequency: 0.25, phase: 0.0, offset: 0.0}
//   disturbances: {d_p: {amplitude, frequency_hz, phase}, d_v: {...}, d_q: {...}}   (all 0)
//   controller:   {gains: {sigma_v: 40, sigma_p: 20, sigma_n: 10, lambda_p: 5},
//                  K: [5, 1, 1], theta_hat0: [0, 0, 0],
//                  fixed_theta: initial_true|final_true|explicit, theta_fixed: [..] (explicit only)}
//   timing:       {duration: 20, control_period: 0.001, plant_substep: 0.0001, record_period: 0.001}
//   initial_state: {q: [0, 0], qd: [0, 0]}
//   seed: 1
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "control/control_law.hpp"
#include "model/scara_model.hpp"
#include "plant/plant.hpp"
#include "trajectory/trajectory.hpp"

namespace dcalnet::scenario {

/// Thrown for any bad scenario. what() reads "<file>: <key> = <value>: <reason>"; the parts are
/// also available separately (key is "" for file-level errors such as a missing file).
class ScenarioError : public std::runtime_error {
 public:
  ScenarioError(std::string file, std::string key, std::string value, const std::string& what);
  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }    ///< dotted path, e.g. "controller.gains.sigma_v"
  const std::string& value() const { return value_; }
  const std::string& reason() const { return reason_; }  ///< what is wrong, without the prefix

 private:
  std::string file_, key_, value_, reason_;
};

/// Which Θ the fixed laws (ECCL, DCCL) use.
enum class FixedTheta { InitialTrue, FinalTrue, Explicit };

std::string to_string(FixedTheta f);  ///< "initial_true" | "final_true" | "explicit"

inline constexpr int kScaraJoints = 2;  ///< n of the SCARA (the only arm scenarios describe so far)
inline constexpr int kScaraParams = 3;  ///< r of the SCARA
inline constexpr long kMaxSteps = 1'000'000;  ///< bounds the DCAL table (≈1 kB a row: ≤ 1 GB)
inline constexpr double kMaxRecordPeriod = 10e-3;  ///< figures need ≥ 100 rows a second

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
  /// |τ_i| saturation of the drives [N·m]: n entries, or empty (the default) for none. The plant
  /// saturates (plant::PlantConfig::torque_limit); there is no other torque clamp.
  Vec torque_limit;
  std::uint64_t seed = 1;         ///< for anything random downstream (link emulation)

  int steps() const;              ///< round(duration / control_period)
  int record_every() const;       ///< round(record_period / control_period) ≥ 1
  plant::PlantConfig plant_config() const;
  /// Θ the fixed laws use, resolved against the arm and payload.
  ParamVec theta_fixed(const model::ArmModel& arm) const;
};

/// The defaults of SCENARIOS.md (case i's arm, load, controller and timing; no disturbance).
Scenario default_scenario();
/// Checks every range and cross-field rule; throws ScenarioError (file = s.source_file).
void validate(const Scenario& s);

Scenario load_scenario(const std::filesystem::path& file);
Scenario parse_scenario(const std::string& yaml_text, const std::string& file_label);
/// The resolved scenario as YAML (every key explicit), loadable again by parse_scenario.
std::string to_yaml(const Scenario& s);

}  // namespace dcalnet::scenario
