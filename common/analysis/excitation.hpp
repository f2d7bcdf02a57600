#pragma once
// Persistent-excitation index (appendix A, A.3): W is P.E. iff ∫_s^{s+δ} WᵀW dτ ≥ α I for all s.
// PersistentExcitation keeps G = Σ WᵀW·dt over a sliding window of the last δ seconds and reports
// α(t) = λ_min(G). Incremental for 1 kHz use: add() is O(n r²) and allocates nothing (a ring of
// the window's regressors); index() solves an r×r symmetric eigenproblem on request.
#include <vector>

#include "core/types.hpp"

namespace dcalnet::analysis {

class PersistentExcitation {
 public:
  /// `window` δ [s] and the sample period `dt` [s] fix the ring length round(δ/dt).
  PersistentExcitation(int n, int r, double window, double dt);

  /// Adds W(t)ᵀW(t)·dt and drops the sample that left the window.
  void add(const Regressor& W);
  /// λ_min of the windowed Gram matrix (0 before the first sample).
  double index() const;
  const ParamMatrix& gram() const { return G_; }
  bool full() const { return filled_ == cap_; }  ///< the window holds δ seconds of samples
  double window() const { return window_; }

 private:
  void rebuild();  // recompute G from the ring: cancels the rounding of add/subtract

  int n_, r_;
  double window_, dt_;
  std::size_t cap_;
  std::vector<double> ring_;  ///< cap_ regressors, n·r each, row-major
  std::size_t head_ = 0, filled_ = 0, since_rebuild_ = 0;
  ParamMatrix G_, scratch_;
};

}  // namespace dcalnet::analysis
