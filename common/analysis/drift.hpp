#pragma once
// Drift of Θ̂ where the paper says ECAL drifts: while the desired trajectory dwells (ẋ_d = ẍ_d = 0,
// "the adaptation signal becomes constant"). DwellDrift measures |Θ̂(end of dwell) − Θ̂(start)| for
// every dwell; DriftWindow measures |Θ̂(now) − Θ̂(now − T)| and its rate over a trailing window T
// (for a regulation run: how fast Θ̂ still moves at the end). Both are incremental, fixed-memory.
#include <vector>

#include "core/types.hpp"

namespace dcalnet::analysis {

struct Dwell {
  double t_start = 0.0, t_end = 0.0;  ///< first and last sample of the dwell [s]
  double drift = 0.0;                 ///< |Θ̂(t_end) − Θ̂(t_start)|
  double max_excursion = 0.0;         ///< max over the dwell of |Θ̂(t) − Θ̂(t_start)|
  bool open = false;                  ///< still dwelling at the last sample
};

class DwellDrift {
 public:
  /// Dwells shorter than `min_duration` [s] are ignored; at most `max_dwells` are kept (the
  /// maximum drift still covers all).
  explicit DwellDrift(int r, double min_duration = 0.05, std::size_t max_dwells = 4096);

  void add(double t, const Vec& vd, const Vec& ad, const ParamVec& theta_hat);
  /// Closed dwells plus the open one (if any).
  std::vector<Dwell> dwells() const;
  double max_drift() const;  ///< over every dwell seen, the open one included
  std::size_t count() const;  ///< dwells seen, the open one included

 private:
  int r_;
  double min_duration_;
  std::size_t max_dwells_;
  std::vector<Dwell> closed_;
  std::size_t closed_seen_ = 0;
  double closed_max_ = 0.0;
  bool in_dwell_ = false;
  Dwell current_;
  ParamVec start_theta_;
};

class DriftWindow {
 public:
  /// Keeps Θ̂ every `resolution` [s] over the trailing `window` [s].
  DriftWindow(int r, double window, double resolution = 0.01);
  void add(double t, const ParamVec& theta_hat);
  /// |Θ̂(now) − Θ̂(now − T)| with T the covered span (≤ window); 0 before two samples.
  double change() const;
  double span() const;  ///< covered span T [s]
  double rate() const { return span() > 0.0 ? change() / span() : 0.0; }  ///< [units/s]

 private:
  struct Entry {
    double t;
    double th[kMaxParams];
  };
  int r_;
  double window_, resolution_;
  std::vector<Entry> ring_;
  std::size_t head_ = 0, filled_ = 0;
  double next_t_ = 0.0;
  bool started_ = false;
  Entry now_{};
};

}  // namespace dcalnet::analysis
