#pragma once
// Per-run metrics of SCENARIOS.md ("What every run reports"), accumulated one sample at a time so
// that a live monitor can use them as well as the in-process runner:
//   RMS and max |·| of e and e_v per joint, over the whole run and over the last `window` seconds,
//   final Θ̂, Θ and |Θ̃| = |Θ̂ − Θ|, max |Θ̂| over the run, and whether the state stayed bounded;
//   also RMS and max of the commanded torque (a drifting Θ̂ shows up there first).
// add() allocates nothing; the last-window statistics come from a fixed ring buffer sized for the
// expected sample period (samples arriving faster shorten the covered window: see last_span).
#include <cstdint>
#include <vector>

#include "analysis/sample.hpp"

namespace dcalnet::analysis {

/// What counts as "the state left any sensible region" (the run is then stopped, bounded = false).
struct DivergenceBound {
  double max_abs_qd = 1e3;     ///< [rad/s]; the cases stay below ~10 rad/s
  double max_abs_q = 1e4;      ///< [rad]
  double max_abs_theta = 1e6;  ///< |Θ̂_i|; true Θ is O(1..10) kg·m²
  double max_abs_tau = 1e7;    ///< [N·m]
};

/// nullptr when `s` is inside `b` and finite everywhere, else a static string saying what left.
const char* divergence_reason(const Sample& s, const DivergenceBound& b);

struct MetricsReport {
  long samples = 0;
  double t_first = 0.0, t_last = 0.0;
  Vec rms_e, max_abs_e, rms_ev, max_abs_ev;                  ///< whole run, per joint
  double last_window = 4.0;                                  ///< requested [s]
  double last_span = 0.0;                                    ///< covered by the samples used [s]
  Vec rms_e_last, max_abs_e_last, rms_ev_last, max_abs_ev_last;  ///< last window, per joint
  Vec rms_tau, rms_tau_last, max_abs_tau;                    ///< commanded torque [N·m]
  Vec e_final, ev_final;
  ParamVec theta_final, theta_true_final;
  double theta_err_final = 0.0;   ///< |Θ̂ − Θ| at the last sample
  double theta_max_abs = 0.0;     ///< max over the run of |Θ̂| (Euclidean)
  ParamVec theta_max_abs_each;    ///< max over the run of |Θ̂_i|
  bool bounded = true;
  double unbounded_at = -1.0;     ///< t of the first sample outside the bound (−1: never)
  const char* unbounded_reason = nullptr;
};

class RunMetrics {
 public:
  /// `sample_period` sizes the ring for the last window; `bound` decides `bounded`.
  RunMetrics(int n, int r, double last_window = 4.0, double sample_period = 1e-3,
             DivergenceBound bound = {});

  void add(const Sample& s);
  /// Marks the run unbounded from outside (e.g. the plant threw); keeps the first reason.
  void mark_unbounded(double t, const char* reason);
  bool bounded() const { return bounded_; }
  long samples() const { return count_; }
  MetricsReport report() const;

 private:
  struct Entry {
    double t;
    double e[kMaxJoints], ev[kMaxJoints], tau[kMaxJoints];
  };
  int n_, r_;
  double window_, period_;
  DivergenceBound bound_;
  long count_ = 0;
  double t_first_ = 0.0, t_last_ = 0.0;
  Vec sum_e2_, sum_ev2_, sum_tau2_, max_e_, max_ev_, max_tau_, e_last_, ev_last_;
  ParamVec theta_last_, theta_true_last_, theta_max_each_;
  double theta_max_norm_ = 0.0;
  bool bounded_ = true;
  double unbounded_at_ = -1.0;
  const char* reason_ = nullptr;
  std::vector<Entry> ring_;
  std::size_t head_ = 0, filled_ = 0;
};

}  // namespace dcalnet::analysis
