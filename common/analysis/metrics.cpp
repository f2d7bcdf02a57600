#include "analysis/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace dcalnet::analysis {

namespace {
bool all_finite(const auto& v) { return v.allFinite(); }
double max_abs(const auto& v) { return v.size() ? v.cwiseAbs().maxCoeff() : 0.0; }
}  // namespace

const char* divergence_reason(const Sample& s, const DivergenceBound& b) {
  if (!all_finite(s.q) || !all_finite(s.qd)) return "non-finite plant state";
  if (!all_finite(s.theta_hat)) return "non-finite parameter estimate";
  if (!all_finite(s.tau)) return "non-finite torque";
  if (max_abs(s.qd) > b.max_abs_qd) return "joint velocity beyond bound";
  if (max_abs(s.q) > b.max_abs_q) return "joint position beyond bound";
  if (max_abs(s.theta_hat) > b.max_abs_theta) return "parameter estimate beyond bound";
  if (max_abs(s.tau) > b.max_abs_tau) return "torque beyond bound";
  return nullptr;
}

RunMetrics::RunMetrics(int n, int r, double last_window, double sample_period,
                       DivergenceBound bound)
    : n_(n), r_(r), window_(last_window), period_(sample_period), bound_(bound) {
  if (n < 1 || n > kMaxJoints || r < 1 || r > kMaxParams)
    throw std::invalid_argument("RunMetrics: n = " + std::to_string(n) + ", r = " +
                                std::to_string(r) + " out of range");
  if (!(last_window >= 0.0) || !(sample_period > 0.0))
    throw std::invalid_argument("RunMetrics: last_window must be >= 0 and sample_period > 0");
  for (Vec* v : {&sum_e2_, &sum_ev2_, &sum_tau2_, &max_e_, &max_ev_, &max_tau_, &e_last_, &ev_last_})
    v->setZero(n);
  for (ParamVec* p : {&theta_last_, &theta_true_last_, &theta_max_each_}) p->setZero(r);
  ring_.resize(static_cast<std::size_t>(std::ceil(last_window / sample_period)) + 2);
}

void RunMetrics::add(const Sample& s) {
  if (count_ == 0) t_first_ = s.t;
  t_last_ = s.t;
  ++count_;
  if (bounded_) {
    if (const char* why = divergence_reason(s, bound_)) mark_unbounded(s.t, why);
  }
  Entry& en = ring_[head_];
  en.t = s.t;
  for (int i = 0; i < n_; ++i) {
    const double e = s.e(i), ev = s.ev(i);
    sum_e2_(i) += e * e;
    sum_ev2_(i) += ev * ev;
    // std::max would drop a NaN silently; a NaN sample already marked the run unbounded.
    max_e_(i) = std::max(max_e_(i), std::abs(e));
    max_ev_(i) = std::max(max_ev_(i), std::abs(ev));
    en.e[i] = e;
    en.ev[i] = ev;
    const double tau = s.tau.size() > i ? s.tau(i) : 0.0;
    sum_tau2_(i) += tau * tau;
    max_tau_(i) = std::max(max_tau_(i), std::abs(tau));
    en.tau[i] = tau;
  }
  head_ = (head_ + 1) % ring_.size();
  filled_ = std::min(filled_ + 1, ring_.size());
  e_last_ = s.e;
  ev_last_ = s.ev;
  theta_last_ = s.theta_hat;
  theta_true_last_ = s.theta;
  if (std::isfinite(s.theta_hat.norm())) {
    theta_max_norm_ = std::max(theta_max_norm_, s.theta_hat.norm());
    theta_max_each_ = theta_max_each_.cwiseMax(s.theta_hat.cwiseAbs());
  }
}

void RunMetrics::mark_unbounded(double t, const char* reason) {
  if (!bounded_) return;
  bounded_ = false;
  unbounded_at_ = t;
  reason_ = reason;
}

MetricsReport RunMetrics::report() const {
  MetricsReport m;
  m.samples = count_;
  m.t_first = t_first_;
  m.t_last = t_last_;
  const double c = count_ > 0 ? static_cast<double>(count_) : 1.0;
  m.rms_e = (sum_e2_ / c).cwiseSqrt();
  m.rms_ev = (sum_ev2_ / c).cwiseSqrt();
  m.max_abs_e = max_e_;
  m.max_abs_ev = max_ev_;
  m.rms_tau = (sum_tau2_ / c).cwiseSqrt();
  m.max_abs_tau = max_tau_;
  m.e_final = e_last_;
  m.ev_final = ev_last_;
  m.theta_final = theta_last_;
  m.theta_true_final = theta_true_last_;
  m.theta_err_final = (theta_last_ - theta_true_last_).norm();
  m.theta_max_abs = theta_max_norm_;
  m.theta_max_abs_each = theta_max_each_;
  m.bounded = bounded_;
  m.unbounded_at = unbounded_at_;
  m.unbounded_reason = reason_;

  // Last window: the samples of [t_end − window, t_end) with t_end = t_last + one period, i.e.
  // for a 20 s run at 1 kHz the 4000 samples t = 16.000 … 19.999 (half a period of slack).
  m.last_window = window_;
  Vec se = Vec::Zero(n_), sev = Vec::Zero(n_), stau = Vec::Zero(n_), me = Vec::Zero(n_),
      mev = Vec::Zero(n_);
  const double t0 = t_last_ + period_ - window_ - 0.5 * period_;
  long used = 0;
  double t_min = t_last_;
  for (std::size_t k = 0; k < filled_; ++k) {
    const Entry& en = ring_[(head_ + ring_.size() - 1 - k) % ring_.size()];  // newest first
    if (en.t < t0) break;
    ++used;
    t_min = en.t;
    for (int i = 0; i < n_; ++i) {
      se(i) += en.e[i] * en.e[i];
      sev(i) += en.ev[i] * en.ev[i];
      stau(i) += en.tau[i] * en.tau[i];
      me(i) = std::max(me(i), std::abs(en.e[i]));
      mev(i) = std::max(mev(i), std::abs(en.ev[i]));
    }
  }
  const double u = used > 0 ? static_cast<double>(used) : 1.0;
  m.rms_e_last = (se / u).cwiseSqrt();
  m.rms_ev_last = (sev / u).cwiseSqrt();
  m.rms_tau_last = (stau / u).cwiseSqrt();
  m.max_abs_e_last = me;
  m.max_abs_ev_last = mev;
  m.last_span = used > 0 ? t_last_ - t_min + period_ : 0.0;
  return m;
}

}  // namespace dcalnet::analysis
