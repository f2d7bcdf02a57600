#pragma once
// The simulated arm: true dynamics M(q) q̈ + v(q, q̇, q̇) + c(q̇) = τ + d_q, integrated with
// fixed-step RK4 substeps, stick-slip friction (6) as a real stick/slip switch, a time-varying tip
// payload (the truth Θ(t)), and the sinusoidal measurement and input disturbances of SCENARIOS.md.
#include <memory>

#include "core/signals.hpp"
#include "model/arm_model.hpp"

namespace dcalnet::plant {

/// a·sin(2π f t + φ), the same on every joint.
struct Sinusoid {
  double amplitude = 0.0;
  double frequency_hz = 0.0;
  double phase = 0.0;
  double at(double t) const;
};

struct Disturbances {
  Sinusoid d_p;  ///< added to the measured position [rad]
  Sinusoid d_v;  ///< added to the measured velocity [rad/s]
  Sinusoid d_q;  ///< added to the applied torque [N·m]
};

/// Tip payload: 0 until t_start, rising linearly to `mass` at t_end, then held.
struct PayloadSchedule {
  double t_start = 4.0, t_end = 8.0, mass = 10.0;
  double at(double t) const;
};

struct PlantConfig {
  double substep = 1e-4;  ///< RK4 step [s]
  PayloadSchedule payload;
  Disturbances disturbances;
  Vec q0, qd0;  ///< initial state (n entries)
};

class Plant {
 public:
  Plant(std::shared_ptr<const model::ArmModel> arm, PlantConfig cfg);

  double time() const;
  const Vec& q() const;   ///< true positions
  const Vec& qd() const;  ///< true velocities
  bool stuck(int joint) const;  ///< joint held by stiction
  double payload_mass() const;  ///< m_L(t)
  ParamVec theta_true() const;  ///< Θ(t)

  /// What a sensor reads now: q + d_p(t), q̇ + d_v(t).
  Measurement measure() const;

  /// Applies τ (zero-order hold) plus d_q(t) for dt, in RK4 substeps. Allocates nothing.
  void advance(const Vec& tau, double dt);

 private:
  // (implementation state: owned by plant/; the public API above is the contract)
};

}  // namespace dcalnet::plant
