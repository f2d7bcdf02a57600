#include "live/decimator.hpp"

#include <stdexcept>

namespace dcalnet::live {

namespace {
Bucket single(double t0, double t, double v) {
  Bucket b;
  b.t0 = t0;
  b.t_min = b.t_max = b.t_last = t;
  b.v_min = b.v_max = b.v_last = v;
  b.n = 1;
  b.n_finite = std::isfinite(v) ? 1 : 0;
  if (!std::isfinite(v)) b.v_min = b.v_max = std::numeric_limits<double>::quiet_NaN();
  return b;
}
}  // namespace

void merge_into(Bucket& a, const Bucket& b) {
  if (b.n == 0) return;
  if (a.n == 0) {
    const double t0 = a.t0;
    a = b;
    a.t0 = t0;
    return;
  }
  if (b.n_finite > 0) {
    if (a.n_finite == 0 || b.v_min < a.v_min) { a.v_min = b.v_min; a.t_min = b.t_min; }
    if (a.n_finite == 0 || b.v_max > a.v_max) { a.v_max = b.v_max; a.t_max = b.t_max; }
  }
  if (b.t_last >= a.t_last) { a.t_last = b.t_last; a.v_last = b.v_last; }
  a.n += b.n;
  a.n_finite += b.n_finite;
}

MinMaxDecimator::MinMaxDecimator(double width) : width_(width) {
  if (!(width > 0.0) || !std::isfinite(width)) throw std::invalid_argument("decimation width must be > 0");
}

std::optional<Bucket> MinMaxDecimator::add(double t, double v) {
  // (+1e-9: k·1 ms / 10 ms must land in bucket k/10, not one below it by rounding)
  const auto idx = static_cast<std::int64_t>(std::floor(t / width_ + 1e-9));
  if (!open_) {
    open_ = single(static_cast<double>(idx) * width_, t, v);
    open_index_ = idx;
    return std::nullopt;
  }
  if (idx <= open_index_) {
    if (idx < open_index_) ++late_;
    merge_into(*open_, single(open_->t0, t, v));
    return std::nullopt;
  }
  std::optional<Bucket> closed = open_;
  open_ = single(static_cast<double>(idx) * width_, t, v);
  open_index_ = idx;
  return closed;
}

std::optional<Bucket> MinMaxDecimator::close() {
  std::optional<Bucket> b = open_;
  open_.reset();
  return b;
}

std::vector<Bucket> rebucket(const std::vector<Bucket>& in, double width) {
  if (!(width > 0.0)) throw std::invalid_argument("rebucket width must be > 0");
  std::vector<Bucket> out;
  std::int64_t cur = 0;
  for (const Bucket& b : in) {
    const auto idx = static_cast<std::int64_t>(std::floor(b.t0 / width + 1e-9));
    if (out.empty() || idx != cur) {
      Bucket nb;
      nb.t0 = static_cast<double>(idx) * width;
      out.push_back(nb);
      cur = idx;
    }
    merge_into(out.back(), b);
  }
  return out;
}

}  // namespace dcalnet::live
