#include "live/series.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace dcalnet::live {

SeriesStore::SeriesStore(StoreOptions o) : o_(o) {
  if (!(o_.coarse_width >= o_.fine_width)) throw std::invalid_argument("coarse_width must be ≥ fine_width");
}

std::size_t SeriesStore::series(const SeriesInfo& info) {
  if (auto it = by_name_.find(info.name); it != by_name_.end()) return it->second;
  series_.push_back(Series{info, MinMaxDecimator(o_.fine_width), RingBuffer<Bucket>(o_.fine_capacity),
                           RingBuffer<Bucket>(o_.coarse_capacity), {}, {}, false, 0});
  by_name_[info.name] = series_.size() - 1;
  return series_.size() - 1;
}

void SeriesStore::closed(Series& s, const Bucket& b) {
  s.fine.push(b);
  s.pending.push_back(b);
  if (s.pending.size() > o_.pending_capacity) s.pending.erase(s.pending.begin());
  const auto ci = static_cast<std::int64_t>(std::floor(b.t0 / o_.coarse_width + 1e-9));
  if (s.coarse_has && ci != s.coarse_index) {
    s.coarse.push(s.coarse_open);
    s.coarse_has = false;
  }
  if (!s.coarse_has) {
    s.coarse_open = Bucket{};
    s.coarse_open.t0 = static_cast<double>(ci) * o_.coarse_width;
    s.coarse_index = ci;
    s.coarse_has = true;
  }
  merge_into(s.coarse_open, b);
}

void SeriesStore::add(std::size_t i, double t, double v) {
  Series& s = series_.at(i);
  if (auto b = s.dec.add(t, v)) closed(s, *b);
  latest_t_ = std::max(latest_t_, t);
}

void SeriesStore::close_open() {
  for (Series& s : series_)
    if (auto b = s.dec.close()) closed(s, *b);
}

std::vector<std::pair<std::size_t, std::vector<Bucket>>> SeriesStore::take_new() {
  std::vector<std::pair<std::size_t, std::vector<Bucket>>> out;
  for (std::size_t i = 0; i < series_.size(); ++i)
    if (!series_[i].pending.empty()) out.emplace_back(i, std::move(series_[i].pending)), series_[i].pending.clear();
  return out;
}

std::vector<Bucket> SeriesStore::window(std::size_t i, double t_from, double t_to, std::size_t max_buckets) const {
  const Series& s = series_.at(i);
  // the fine ring covers the window if it starts before it, or if it never lost anything
  const bool fine_covers = !s.fine.empty() && (s.fine.overwritten() == 0 || s.fine.front().t0 <= t_from);
  std::vector<Bucket> in;
  auto collect = [&](const RingBuffer<Bucket>& r) {
    for (std::size_t k = 0; k < r.size(); ++k)
      if (r[k].t0 >= t_from - 1e-12 && r[k].t0 <= t_to) in.push_back(r[k]);
  };
  if (fine_covers || s.coarse.empty()) collect(s.fine);
  else {
    collect(s.coarse);
    if (s.coarse_has && s.coarse_open.t0 <= t_to) in.push_back(s.coarse_open);
  }
  if (max_buckets == 0 || in.size() <= max_buckets || in.empty()) return in;
  const double span = std::max(t_to - t_from, in.back().t0 - in.front().t0);
  double w = span / static_cast<double>(max_buckets);
  // a width that is a whole multiple of the input's keeps buckets aligned
  const double base = fine_covers ? o_.fine_width : o_.coarse_width;
  w = base * std::max(1.0, std::ceil(w / base - 1e-9));
  std::vector<Bucket> out = rebucket(in, w);
  while (out.size() > max_buckets) out = rebucket(in, w *= 2.0);
  return out;
}

void SeriesStore::clear() {
  series_.clear();
  by_name_.clear();
  latest_t_ = 0.0;
}

std::size_t SeriesStore::memory_bytes() const {
  std::size_t n = 0;
  for (const Series& s : series_)
    n += (s.fine.capacity() + s.coarse.capacity() + s.pending.capacity()) * sizeof(Bucket) + sizeof(Series);
  return n;
}

}  // namespace dcalnet::live
