#pragma once
// SeriesStore: every line the dashboard draws, decimated at two resolutions into fixed rings:
//   fine:   `fine_width` buckets (default 10 ms),  `fine_capacity` of them (default 6 000 = 1 min)
//   coarse: `coarse_width` buckets (default 0.5 s), `coarse_capacity` (default 7 200 = 1 h)
// Each bucket is a live::Bucket (72 B), so a series costs (6 000 + 7 200) × 72 B ≈ 0.95 MB allocated
// once, whatever the run's length (≈ 40 MB for the ~40 lines of a run); memory_bytes() says what the store holds. The time axis is the
// sample's own time (plant time), never arrival time.
#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "live/decimator.hpp"
#include "live/ring.hpp"

namespace dcalnet::live {

struct SeriesInfo {
  std::string name;   ///< unique key, e.g. "theta_hat1"
  std::string group;  ///< panel, e.g. "theta"
  std::string label;  ///< legend text, e.g. "Θ̂1"
  std::string unit;   ///< e.g. "rad"
};

struct StoreOptions {
  double fine_width = 0.01;
  std::size_t fine_capacity = 6000;
  double coarse_width = 0.5;
  std::size_t coarse_capacity = 7200;
  std::size_t pending_capacity = 4096;  ///< closed fine buckets kept per series for take_new()
};

class SeriesStore {
 public:
  explicit SeriesStore(StoreOptions o = {});
  /// The series' index (created on first use).
  std::size_t series(const SeriesInfo& info);
  std::size_t size() const { return series_.size(); }
  const SeriesInfo& info(std::size_t i) const { return series_.at(i).info; }
  const std::string& name(std::size_t i) const { return series_.at(i).info.name; }

  void add(std::size_t s, double t, double v);
  /// Closes every open bucket (the source went quiet, or a snapshot must include the newest).
  void close_open();
  /// Fine buckets closed since the last call, per series (index, buckets); bounded by
  /// pending_capacity per series (older ones are dropped from the live feed only, never from the store).
  std::vector<std::pair<std::size_t, std::vector<Bucket>>> take_new();
  /// Buckets of series `s` with t0 in [t_from, t_to], from the finest ring that still covers t_from,
  /// re-bucketed so that there are at most `max_buckets`.
  std::vector<Bucket> window(std::size_t s, double t_from, double t_to, std::size_t max_buckets) const;
  /// Newest sample time of any series (plant time), or 0.
  double latest_t() const { return latest_t_; }
  void clear();  ///< a new run: forget every sample, keep nothing (series definitions too)
  std::size_t memory_bytes() const;
  const StoreOptions& options() const { return o_; }

 private:
  struct Series {
    SeriesInfo info;
    MinMaxDecimator dec;
    RingBuffer<Bucket> fine, coarse;
    std::vector<Bucket> pending;
    Bucket coarse_open;
    bool coarse_has = false;
    std::int64_t coarse_index = 0;
  };
  void closed(Series& s, const Bucket& b);
  StoreOptions o_;
  std::vector<Series> series_;
  std::map<std::string, std::size_t> by_name_;
  double latest_t_ = 0.0;
};

}  // namespace dcalnet::live
