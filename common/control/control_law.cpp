#include "control/control_law.hpp"

#include <cctype>
#include <cmath>
#include <stdexcept>
#include <string>

namespace dcalnet::control {
namespace {

[[noreturn]] void bad_gain(const std::string& key, double value, const char* rule) {
  throw std::invalid_argument("Gains: " + key + " = " + std::to_string(value) + " (" + rule + ")");
}

[[noreturn]] void bad_size(const char* what, Eigen::Index got, Eigen::Index want) {
  throw std::invalid_argument(std::string("ControlLaw: ") + what + " has " + std::to_string(got) +
                              " entries, expected " + std::to_string(want));
}

/// One class for all four laws: they differ only in where W comes from (model online vs. table),
/// in the nonlinear damping −σ_n|e|²e_v, and in whether Θ̂ moves. `kind` is fixed at construction,
/// so the branches below are perfectly predicted.
class Law final : public ControlLaw {
 public:
  Law(LawKind kind, std::shared_ptr<const model::ArmModel> arm, const Gains& g)
      : kind_(kind), arm_(std::move(arm)), g_(g), n_(arm_->dof()), r_(arm_->param_count()) {
    theta_.setZero(r_);
    e_.setZero(n_);
    ev_.setZero(n_);
    xhat_.setZero(n_);
    xhat_used_.setZero(n_);
    u_.setZero(n_);
    c_.setZero(n_);
    W_.setZero(n_, r_);
  }

  LawKind kind() const override { return kind_; }

  void reset(const Measurement& m0, const TableRow& d0, const ParamVec& theta0) override {
    check_sizes(m0, d0);
    if (theta0.size() != r_) bad_size("theta0", theta0.size(), r_);
    e_ = m0.xp - d0.xd;
    xhat_ = d0.vd - g_.lambda_p * e_;  // x̂_v(0) = ẋ_d(0) − λ_p e(0)
    xhat_used_ = xhat_;
    ev_ = m0.xv - xhat_;
    theta_ = theta0;
  }

  void step(const Measurement& m, const TableRow& d, double dt, Vec& tau) override {
    check_sizes(m, d);
    e_ = m.xp - d.xd;
    ev_ = m.xv - xhat_;
    xhat_used_ = xhat_;
    // Reference model input (17) with the measured ė = x_v − ẋ_d.
    u_ = d.ad - g_.lambda_p * (m.xv - d.vd);
    arm_->friction_compensation(m.xv, c_);  // only friction() is touched on the model

    const bool table = uses_table(kind_);
    if (table) {
      if (d.Wd.rows() != n_ || d.Wd.cols() != r_) bad_size("row Wd (rows*cols)", d.Wd.size(), n_ * r_);
    } else {
      arm_->regressor(m.xp, m.xv, xhat_, u_, W_);  // ECCL/ECAL: W(x_p, x_v, x̂_v, u) every period
    }
    const Regressor& W = table ? d.Wd : W_;

    // τ = W Θ̂ − F_v e_v − F_p e + c [− σ_n |e|² e_v]. Plain loops: at n = 2, r = 3 Eigen's
    // dynamic-size product kernels cost more than the arithmetic.
    const double damp = g_.sigma_v + (table ? g_.sigma_n * e_.squaredNorm() : 0.0);
    tau.resize(n_);
    for (Eigen::Index i = 0; i < n_; ++i) {
      double wt = 0.0;
      for (Eigen::Index j = 0; j < r_; ++j) wt += W(i, j) * theta_[j];
      tau[i] = wt - damp * ev_[i] - g_.sigma_p * e_[i] + c_[i];
    }

    if (is_adaptive(kind_)) {
      // dΘ̂/dt = −K Wᵀ e_v (45)/(66), explicit Euler over the period with this step's W.
      for (Eigen::Index j = 0; j < r_; ++j) {
        double wte = 0.0;
        for (Eigen::Index i = 0; i < n_; ++i) wte += W(i, j) * ev_[i];
        theta_[j] -= dt * g_.K_diag[j] * wte;
      }
    }
    xhat_ += dt * u_;  // d/dt x̂_v = u (16)
  }

  const ParamVec& theta_hat() const override { return theta_; }
  const Vec& e() const override { return e_; }
  const Vec& ev() const override { return ev_; }
  const Vec& xhat_v() const override { return xhat_used_; }

 private:
  void check_sizes(const Measurement& m, const TableRow& d) const {
    if (m.xp.size() != n_) bad_size("measurement xp", m.xp.size(), n_);
    if (m.xv.size() != n_) bad_size("measurement xv", m.xv.size(), n_);
    if (d.xd.size() != n_) bad_size("row xd", d.xd.size(), n_);
    if (d.vd.size() != n_) bad_size("row vd", d.vd.size(), n_);
    if (d.ad.size() != n_) bad_size("row ad", d.ad.size(), n_);
  }

  LawKind kind_;
  std::shared_ptr<const model::ArmModel> arm_;
  Gains g_;
  Eigen::Index n_, r_;
  ParamVec theta_;
  Vec e_, ev_, xhat_, xhat_used_, u_, c_;
  Regressor W_;
};

}  // namespace

std::string_view to_string(LawKind k) {
  switch (k) {
    case LawKind::ECCL: return "eccl";
    case LawKind::ECAL: return "ecal";
    case LawKind::DCCL: return "dccl";
    case LawKind::DCAL: return "dcal";
  }
  return "unknown";
}

std::optional<LawKind> law_from_string(std::string_view s) {
  std::string low(s);
  for (char& ch : low) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  for (LawKind k : {LawKind::ECCL, LawKind::ECAL, LawKind::DCCL, LawKind::DCAL}) {
    if (low == to_string(k)) return k;
  }
  return std::nullopt;
}

std::unique_ptr<ControlLaw> make_law(LawKind kind, std::shared_ptr<const model::ArmModel> arm,
                                     const Gains& gains) {
  if (!arm) throw std::invalid_argument("make_law: arm model is null");
  auto positive = [](const char* key, double v) {
    if (!(v > 0.0) || !std::isfinite(v)) bad_gain(key, v, "must be > 0");
  };
  positive("sigma_v", gains.sigma_v);
  positive("sigma_p", gains.sigma_p);
  positive("lambda_p", gains.lambda_p);
  if (!(gains.sigma_n >= 0.0) || !std::isfinite(gains.sigma_n)) bad_gain("sigma_n", gains.sigma_n, "must be >= 0");
  Gains g = gains;
  const int r = arm->param_count();
  if (is_adaptive(kind)) {
    if (g.K_diag.size() != r) {
      throw std::invalid_argument("Gains: K_diag has " + std::to_string(g.K_diag.size()) +
                                  " entries, arm '" + arm->name() + "' has r = " + std::to_string(r));
    }
    for (int i = 0; i < r; ++i) positive(("K_diag[" + std::to_string(i) + "]").c_str(), g.K_diag[i]);
  } else if (g.K_diag.size() != r) {
    g.K_diag.setZero(r);  // unused by fixed laws
  }
  return std::make_unique<Law>(kind, std::move(arm), g);
}

}  // namespace dcalnet::control
