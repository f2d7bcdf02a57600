#include "analysis/excitation.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <stdexcept>
#include <string>

namespace dcalnet::analysis {

PersistentExcitation::PersistentExcitation(int n, int r, double window, double dt)
    : n_(n), r_(r), window_(window), dt_(dt) {
  if (n < 1 || n > kMaxJoints || r < 1 || r > kMaxParams)
    throw std::invalid_argument("PersistentExcitation: n = " + std::to_string(n) + ", r = " +
                                std::to_string(r) + " out of range");
  if (!(dt > 0.0) || !(window >= dt))
    throw std::invalid_argument("PersistentExcitation: need dt > 0 and window >= dt");
  cap_ = static_cast<std::size_t>(std::lround(window / dt));
  ring_.assign(cap_ * static_cast<std::size_t>(n * r), 0.0);
  G_.setZero(r, r);
  scratch_.setZero(r, r);
}

void PersistentExcitation::add(const Regressor& W) {
  if (W.rows() != n_ || W.cols() != r_)
    throw std::invalid_argument("PersistentExcitation::add: W is " + std::to_string(W.rows()) +
                                "x" + std::to_string(W.cols()) + ", expected " +
                                std::to_string(n_) + "x" + std::to_string(r_));
  double* slot = ring_.data() + head_ * static_cast<std::size_t>(n_ * r_);
  // G += dt·(WᵀW − W_oldᵀW_old), row by row (each row of W is a rank-one term). The term of
  // (a, b) is the term of (b, a) bit for bit (products commute): the lower triangle (what the
  // eigensolver reads) is updated and mirrored (6 updates instead of 9 for r = 3).
  for (int i = 0; i < n_; ++i) {
    double* old_row = slot + i * r_;
    for (int a = 0; a < r_; ++a) {
      for (int b = 0; b <= a; ++b) {
        G_(a, b) += dt_ * (W(i, a) * W(i, b) - old_row[a] * old_row[b]);
      }
    }
    for (int a = 0; a < r_; ++a) old_row[a] = W(i, a);
  }
  for (int a = 0; a < r_; ++a)
    for (int b = a + 1; b < r_; ++b) G_(a, b) = G_(b, a);
  head_ = (head_ + 1) % cap_;
  if (filled_ < cap_) ++filled_;
  if (++since_rebuild_ >= cap_) rebuild();
}

// Only the lower triangle is summed (the eigensolver reads nothing else) and mirrored: the upper
// one may differ from a full sum's by rounding (dt·w_a·w_b is not dt·w_b·w_a bit for bit).
void PersistentExcitation::rebuild() {
  since_rebuild_ = 0;
  G_.setZero(r_, r_);
  const std::size_t rows = cap_ * static_cast<std::size_t>(n_);
  for (std::size_t k = 0; k < rows; ++k) {
    const double* row = ring_.data() + k * static_cast<std::size_t>(r_);
    for (int a = 0; a < r_; ++a)
      for (int b = 0; b <= a; ++b) G_(a, b) += dt_ * row[a] * row[b];
  }
  for (int a = 0; a < r_; ++a)
    for (int b = a + 1; b < r_; ++b) G_(a, b) = G_(b, a);
}

double PersistentExcitation::index() const {
  if (filled_ == 0) return 0.0;
  Eigen::SelfAdjointEigenSolver<ParamMatrix> es(G_, Eigen::EigenvaluesOnly);
  return std::max(0.0, es.eigenvalues().minCoeff());  // G ≥ 0: a tiny negative is rounding
}

}  // namespace dcalnet::analysis
