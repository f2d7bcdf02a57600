#include "analysis/lyapunov.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace dcalnet::analysis {

InertiaBounds inertia_bounds(const model::ArmModel& arm, const std::vector<ParamVec>& thetas,
                             int samples) {
  if (thetas.empty()) throw std::invalid_argument("inertia_bounds: no Θ given");
  if (samples < 4) throw std::invalid_argument("inertia_bounds: samples must be >= 4");
  const int n = arm.dof();
  InertiaBounds b;
  b.lambda_m = std::numeric_limits<double>::infinity();
  b.lambda_M = 0.0;
  Vec xp = Vec::Zero(n);
  JointMatrix M;
  for (const ParamVec& th : thetas) {
    for (int k = 0; k < samples; ++k) {
      if (n > 1) xp(1) = 2.0 * std::numbers::pi * k / samples;
      arm.mass_matrix(th, xp, M);
      Eigen::SelfAdjointEigenSolver<JointMatrix> es(M, Eigen::EigenvaluesOnly);
      b.lambda_m = std::min(b.lambda_m, es.eigenvalues().minCoeff());
      b.lambda_M = std::max(b.lambda_M, es.eigenvalues().maxCoeff());
    }
  }
  return b;
}

double gamma_decay(double sigma_v, double lambda_p, double lambda_M) {
  if (!(lambda_M > 0.0)) throw std::invalid_argument("gamma_decay: lambda_M must be > 0");
  return std::min(sigma_v / lambda_M, lambda_p);
}

LyapunovValues lyapunov_terms(const JointMatrix& M, const Vec& e, const Vec& ev,
                              const ParamVec& theta_err, const ParamVec& K_diag, double sigma_p,
                              double lambda_p, double lambda_bar) {
  const double kin = 0.5 * ev.dot(M * ev);
  const double e2 = e.squaredNorm();
  double par = 0.0;
  for (int i = 0; i < theta_err.size(); ++i) par += theta_err(i) * theta_err(i) / K_diag(i);
  par *= 0.5;
  LyapunovValues v;
  v.v24 = kin + 0.5 * sigma_p * e2;
  v.v46 = v.v24 + par;
  v.v56 = kin + 0.5 * (sigma_p + lambda_p * lambda_p * lambda_bar) * e2;
  v.v67 = v.v56 + par;
  return v;
}

Lyapunov::Lyapunov(std::shared_ptr<const model::ArmModel> arm, const control::Gains& gains,
                   double lambda_bar)
    : arm_(std::move(arm)), g_(gains), lambda_bar_(lambda_bar) {
  if (!arm_) throw std::invalid_argument("Lyapunov: arm model is null");
  const int r = arm_->param_count();
  if (g_.K_diag.size() != r) g_.K_diag.setOnes(r);  // fixed laws: Θ̃ is constant, K only scales
  M_.setZero(arm_->dof(), arm_->dof());
  theta_err_.setZero(r);
}

LyapunovValues Lyapunov::operator()(const Sample& s) {
  arm_->mass_matrix(s.theta, s.q, M_);  // M(e + x_d) = M(x_p) at the true Θ(t)
  theta_err_ = s.theta_hat - s.theta;
  return lyapunov_terms(M_, s.e, s.ev, theta_err_, g_.K_diag, g_.sigma_p, g_.lambda_p,
                        lambda_bar_);
}

}  // namespace dcalnet::analysis
