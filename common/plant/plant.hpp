#pragma once
// The simulated arm: true dynamics M(q) q̈ + v(q, q̇, q̇) + c(q̇) = τ + d_q, integrated with
// fixed-step RK4 substeps, stick-slip friction (6) as a real stick/slip switch, a time-varying tip
// payload (the truth Θ(t)), and the sinusoidal measurement and input disturbances of SCENARIOS.md.
#include <array>
#include <cstdint>
#include <memory>

#include "core/signals.hpp"
#include "model/arm_model.hpp"

namespace dcalnet::model {
class ScaraModel;
}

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
  /// |τ_i| saturation of the drives [N·m], n entries, or empty for none (the scenario's
  /// arm.torque_limit).
  Vec torque_limit;
};

/// The plant's integration scheme (what advance() does).
///
///   M(q, Θ(t)) q̈ + v(q, q̇, q̇) + c(q̇) = τ + d_q(t),   Θ(t) = arm.theta(payload.at(t)),
///   c_i = c_cm,i sign(q̇_i) + c_l,i q̇_i while joint i moves; stiction (6) while it rests.
///
/// advance(τ, dt) first saturates τ per joint at ±torque_limit (the drives' limit; counted in
/// saturated_steps()), then holds it (zero-order hold) over dt = N substeps of cfg.substep (N = round(dt /
/// substep)). Each substep is one classic RK4 step with d_q and Θ evaluated at every stage time and
/// the stick/slip mode frozen over the step:
///  1. Stick test at the start of the step. Joints with q̇_i exactly 0 and c_cm,i > 0 are candidates
///     (set S, the rest F). Solve M_FF q̈_F = τ_F + d_q − v_F − c_l,F q̇_F − c_cm,F dir_F with q̈_S = 0;
///     joint s ∈ S needs the holding torque h_s = M_sF q̈_F + v_s − τ_s − d_q. If |h_s| ≤ c_cm,s for
///     every s, they all stay stuck; otherwise the joint with the largest |h_s| − c_cm,s breaks away
///     with dir_s = sign(−h_s) (friction then opposes with c_cm,s) and the test is repeated.
///  2. RK4 over the step: stuck joints have q̇ = q̈ = 0 in every stage (they stay exactly at rest);
///     a moving joint's Coulomb term uses its direction of motion dir_i at the step start.
///  3. Velocity zero crossing: if a moving joint's velocity reaches or crosses zero, the crossing
///     time is estimated by linear interpolation of its velocity, the step is redone up to that
///     time, the joint's velocity is set to exactly 0, and the remainder of the substep starts
///     again at 1 (so it sticks, or breaks away — possibly backwards). At most 2·kMaxJoints + 2
///     such splits per substep; beyond that the joint is stopped at the end of the step.
/// Joints without Coulomb friction (c_cm = 0) have smooth dynamics and never stick.
/// No heap allocation: all state and scratch are bounded Eigen types.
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

  /// Applies τ saturated at ±torque_limit (zero-order hold) plus d_q(t) for dt, in RK4 substeps.
  /// Allocates nothing.
  void advance(const Vec& tau, double dt);

  /// τ as the drives deliver it: each τ_i clamped to ±torque_limit_i (unchanged without a limit).
  /// Returns whether any joint saturated.
  bool saturate(const Vec& tau, Vec& out) const;
  /// The torque the last advance() applied (after saturation); zeros before the first.
  const Vec& applied_torque() const { return applied_; }
  /// Whether the last advance() saturated a joint.
  bool saturated() const { return saturated_; }
  /// advance() calls in which at least one joint saturated (× dt = time saturated).
  std::uint64_t saturated_steps() const { return saturated_steps_; }

 private:
  /// Joint accelerations for the current mode: stuck joints (mask) have q̈ = 0, free joints obey
  /// M_ff q̈_f = τ_f + d_q − v_f − c_l q̇_f − c_cm dir_f.
  void accel(double t, const Vec& q, const Vec& qd, const Vec& tau, Vec& qdd);
  /// Θ(t) and d_q(t), each computed once per distinct stage time (cached by exact t).
  const ParamVec& theta_at(double t);
  double dq_at(double t);
  /// M(q) and v(q, q̇, q̇) into M_, v_ (the SCARA's in one sincos; any other arm through its model).
  void dynamics(const ParamVec& theta, const Vec& q, const Vec& qd);
  /// Decides which resting joints stay stuck at (t, q) under τ; sets stuck_ and dir_.
  void classify(double t, const Vec& tau);
  /// One RK4 step of length h from (t_, q_, qd_) in the current mode, into (q1_, qd1_).
  void rk4(const Vec& tau, double h);
  /// The SCARA's RK4 step in scalars (rk4's operations in rk4's order, bit for bit): Θ(t) and
  /// d_q(t) once per stage time, one sincos per stage, the 2×2 LLT written out.
  struct Stage {
    double t = 0.0, th0 = 0.0, th1 = 0.0, th2 = 0.0, dq = 0.0;
    bool valid = false;
  };
  Stage stage_at(double t) const;
  void accel2(const Stage& st, double q1, double qd0, double qd1, double tau0, double tau1,
              double& qdd0, double& qdd1);
  void rk4_scara(const Vec& tau, double h);
  void substep(const Vec& tau, double h);

  std::shared_ptr<const model::ArmModel> arm_;
  const model::ScaraModel* scara_ = nullptr;  ///< the arm, when it is the SCARA (the fast path)
  PlantConfig cfg_;
  struct Cached {
    double t = 0.0, dq = 0.0;
    ParamVec theta;
    bool valid = false;
  };
  std::array<Cached, 4> theta_cache_{};
  /// The SCARA's constants: Θ(m_L) = base + m_L·(l1² + l2², l2², l1 l2) (ScaraModel::theta's
  /// left-to-right sums, split after the payload-free part), the friction coefficients.
  double base0_ = 0.0, base1_ = 0.0, base2_ = 0.0, pay0_ = 0.0, pay1_ = 0.0, pay2_ = 0.0;
  double visc0_ = 0.0, visc1_ = 0.0, coul0_ = 0.0, coul1_ = 0.0;
  Stage end_;  ///< the last RK4 step's end time (the next step's start)
  std::uint64_t trig_arg_ = 0;  ///< bits of the last sincos argument (+ its values)
  double trig_s_ = 0.0, trig_c_ = 0.0;
  bool trig_valid_ = false;
  std::size_t theta_next_ = 0;
  int n_ = 0;
  double t_ = 0.0;
  Vec q_, qd_;
  Vec applied_;
  bool saturated_ = false;
  std::uint64_t saturated_steps_ = 0;
  std::array<bool, kMaxJoints> stuck_{};  ///< held by stiction during the current substep
  std::array<double, kMaxJoints> dir_{};  ///< Coulomb direction of a free joint, frozen per substep
  // Scratch (bounded Eigen types: no heap on the 1 kHz path).
  JointMatrix M_, Mff_;
  Vec v_, rhs_, qdd_, k1q_, k1v_, k2q_, k2v_, k3q_, k3v_, k4q_, k4v_, qs_, qds_, q1_, qd1_;
};

}  // namespace dcalnet::plant
