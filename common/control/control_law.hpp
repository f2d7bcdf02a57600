#pragma once
// The four laws of Sadegh & Horowitz (1990) behind one interface. See docs/MODEL.md.
//   reference model (16)–(17): d/dt x̂_v = u,  u = ẍ_d − λ_p ė,  x̂_v(0) = ẋ_d(0) − λ_p e(0)
//   e = x_p − x_d,  e_v = x_v − x̂_v,  F_p = σ_p I,  F_v = σ_v I
//   ECCL (19):        τ = W(x_p,x_v,x̂_v,u) Θ  − F_v e_v − F_p e + c
//   ECAL (19, 45):    τ = W(x_p,x_v,x̂_v,u) Θ̂ − F_v e_v − F_p e + c,  dΘ̂/dt = −K Wᵀ e_v
//   DCCL (49, 55):    τ = W_d Θ  − F_v e_v − F_p e + c − σ_n |e|² e_v
//   DCAL (49, 55, 66):τ = W_d Θ̂ − F_v e_v − F_p e + c − σ_n |e|² e_v,  dΘ̂/dt = −K W_dᵀ e_v
// c = c(x_p, x_v) is the known friction evaluated on the measured velocity.
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "core/signals.hpp"
#include "model/arm_model.hpp"

namespace dcalnet::control {

enum class LawKind { ECCL, ECAL, DCCL, DCAL };

std::string_view to_string(LawKind k);            ///< "eccl" | "ecal" | "dccl" | "dcal"
std::optional<LawKind> law_from_string(std::string_view s);  ///< case-insensitive
inline bool is_adaptive(LawKind k) { return k == LawKind::ECAL || k == LawKind::DCAL; }
inline bool uses_table(LawKind k) { return k == LawKind::DCCL || k == LawKind::DCAL; }

struct Gains {
  double sigma_v = 40.0, sigma_p = 20.0, sigma_n = 10.0, lambda_p = 5.0;
  ParamVec K_diag;  ///< adaptation gain K = diag(K_diag), r entries, all > 0
};

class ControlLaw {
 public:
  virtual ~ControlLaw() = default;

  virtual LawKind kind() const = 0;

  /// Starts the reference model at x̂_v(0) = ẋ_d(0) − λ_p e(0) and sets Θ̂ (adaptive laws: the
  /// initial estimate; fixed laws: the fixed Θ used throughout).
  virtual void reset(const Measurement& m0, const TableRow& d0, const ParamVec& theta0) = 0;

  /// One control period: computes τ from the measurement and the desired row, then integrates
  /// the reference model and (adaptive laws) Θ̂ over dt. Allocates nothing.
  virtual void step(const Measurement& m, const TableRow& d, double dt, Vec& tau) = 0;

  /// Θ̂ after the last step (fixed laws: the fixed Θ).
  virtual const ParamVec& theta_hat() const = 0;
  /// Errors of the last step: e = x_p − x_d and e_v = x_v − x̂_v, and x̂_v itself (before update).
  virtual const Vec& e() const = 0;
  virtual const Vec& ev() const = 0;
  virtual const Vec& xhat_v() const = 0;
};

/// Builds a law over an arm model. DCCL/DCAL step() calls nothing on the model but friction():
/// the regressor comes from the table row (no trigonometric function online).
std::unique_ptr<ControlLaw> make_law(LawKind kind, std::shared_ptr<const model::ArmModel> arm,
                                     const Gains& gains);

}  // namespace dcalnet::control
