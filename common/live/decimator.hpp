#pragma once
// Min/max decimation: the plant runs at 1 kHz, a browser draws a few thousand points per line. A
// bucket of width w keeps the minimum and the maximum sample (with their times) and the last one,
// so a one-sample spike survives any decimation (the max of the output over any span of whole
// buckets equals the max of the input over it). Buckets merge into coarser ones the same way.
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

namespace dcalnet::live {

struct Bucket {
  double t0 = 0.0;                  ///< start of the bucket [s]
  double t_min = 0.0, v_min = 0.0;  ///< the smallest sample and its time
  double t_max = 0.0, v_max = 0.0;  ///< the largest sample and its time
  double t_last = 0.0, v_last = 0.0;
  std::uint32_t n = 0;              ///< samples in it (non-finite ones included)
  std::uint32_t n_finite = 0;
};

/// Merges b into a (a's t0 kept); a's times are not required to precede b's.
void merge_into(Bucket& a, const Bucket& b);

class MinMaxDecimator {
 public:
  /// `width` [s] > 0.
  explicit MinMaxDecimator(double width);
  /// Adds one sample. Returns the bucket this sample closed, if it started a new one. A sample
  /// older than the open bucket is folded into it (late samples are rare; counted).
  std::optional<Bucket> add(double t, double v);
  /// The open bucket, if any (not yet closed).
  const std::optional<Bucket>& open() const { return open_; }
  /// Closes the open bucket (e.g. no sample for a while) and returns it.
  std::optional<Bucket> close();
  double width() const { return width_; }
  std::uint64_t late() const { return late_; }

 private:
  double width_;
  std::optional<Bucket> open_;
  std::int64_t open_index_ = 0;
  std::uint64_t late_ = 0;
};

/// Re-buckets `in` (ordered by t0) into buckets of `width` (a multiple of theirs or not): each
/// output bucket merges every input bucket whose t0 falls in it.
std::vector<Bucket> rebucket(const std::vector<Bucket>& in, double width);

}  // namespace dcalnet::live
