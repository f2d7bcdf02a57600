#include "analysis/drift.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace dcalnet::analysis {

namespace {
// The trajectories set ẋ_d = ẍ_d = 0 exactly in a dwell; the tolerance only absorbs rounding.
constexpr double kDwellTol = 1e-12;
}  // namespace

DwellDrift::DwellDrift(int r, double min_duration, std::size_t max_dwells)
    : r_(r), min_duration_(min_duration), max_dwells_(max_dwells) {
  if (r < 1 || r > kMaxParams) throw std::invalid_argument("DwellDrift: r out of range");
  closed_.reserve(std::min<std::size_t>(max_dwells, 4096));
  start_theta_.setZero(r);
}

void DwellDrift::add(double t, const Vec& vd, const Vec& ad, const ParamVec& theta_hat) {
  const bool dwelling =
      vd.cwiseAbs().maxCoeff() <= kDwellTol && ad.cwiseAbs().maxCoeff() <= kDwellTol;
  if (dwelling && !in_dwell_) {
    in_dwell_ = true;
    current_ = Dwell{t, t, 0.0, 0.0, true};
    start_theta_ = theta_hat;
  } else if (dwelling) {
    current_.t_end = t;
    double d = 0.0;
    for (int i = 0; i < r_; ++i) d += (theta_hat(i) - start_theta_(i)) * (theta_hat(i) - start_theta_(i));
    current_.drift = std::sqrt(d);
    current_.max_excursion = std::max(current_.max_excursion, current_.drift);
  } else if (in_dwell_) {
    in_dwell_ = false;
    if (current_.t_end - current_.t_start >= min_duration_) {
      current_.open = false;
      ++closed_seen_;
      closed_max_ = std::max(closed_max_, current_.drift);
      if (closed_.size() < max_dwells_) closed_.push_back(current_);  // reserved: rarely grows
    }
  }
}

std::vector<Dwell> DwellDrift::dwells() const {
  std::vector<Dwell> out = closed_;
  if (in_dwell_ && current_.t_end - current_.t_start >= min_duration_) out.push_back(current_);
  return out;
}

double DwellDrift::max_drift() const {
  double m = closed_max_;
  if (in_dwell_ && current_.t_end - current_.t_start >= min_duration_)
    m = std::max(m, current_.drift);
  return m;
}

std::size_t DwellDrift::count() const {
  return closed_seen_ + ((in_dwell_ && current_.t_end - current_.t_start >= min_duration_) ? 1 : 0);
}

DriftWindow::DriftWindow(int r, double window, double resolution)
    : r_(r), window_(window), resolution_(resolution) {
  if (r < 1 || r > kMaxParams) throw std::invalid_argument("DriftWindow: r out of range");
  if (!(resolution > 0.0) || !(window >= resolution))
    throw std::invalid_argument("DriftWindow: need resolution > 0 and window >= resolution");
  ring_.resize(static_cast<std::size_t>(std::ceil(window / resolution)) + 1);
}

void DriftWindow::add(double t, const ParamVec& theta_hat) {
  now_.t = t;
  for (int i = 0; i < r_; ++i) now_.th[i] = theta_hat(i);
  if (started_ && t + 1e-12 < next_t_) return;
  started_ = true;
  next_t_ = t + resolution_;
  ring_[head_] = now_;
  head_ = (head_ + 1) % ring_.size();
  filled_ = std::min(filled_ + 1, ring_.size());
}

double DriftWindow::span() const {
  if (filled_ == 0) return 0.0;
  // The oldest stored entry still inside the window.
  for (std::size_t k = filled_; k-- > 0;) {
    const Entry& en = ring_[(head_ + ring_.size() - 1 - k) % ring_.size()];
    if (now_.t - en.t <= window_ + 1e-9) return now_.t - en.t;
  }
  return 0.0;
}

double DriftWindow::change() const {
  if (filled_ == 0) return 0.0;
  for (std::size_t k = filled_; k-- > 0;) {
    const Entry& en = ring_[(head_ + ring_.size() - 1 - k) % ring_.size()];
    if (now_.t - en.t <= window_ + 1e-9) {
      double d = 0.0;
      for (int i = 0; i < r_; ++i) d += (now_.th[i] - en.th[i]) * (now_.th[i] - en.th[i]);
      return std::sqrt(d);
    }
  }
  return 0.0;
}

}  // namespace dcalnet::analysis
