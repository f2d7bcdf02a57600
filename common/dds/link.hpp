#pragma once
// The link emulator on the DDS side: ImpairedReader<T> wraps any dds::Reader<T> and impairs what
// it delivers, identically whichever vendor carried the data.
//
//   auto cfg = linkemu::load_link("deploy/links/delay_2ms_jitter_1ms.yaml", "state");
//   dds::ImpairedReader<dds::JointStateMsg> r(p->create_reader<dds::JointStateMsg>(topic, qos),
//                                            linkemu::LinkEmulator(cfg, scenario.seed));
//   while (r.take(s)) ...                     // samples whose emulated delay has elapsed
//   stats_writer->write(r.link_stats());      // what this receiver saw
//
// Impairment happens on the reader side: each arrival (stamped in the backend's listener) goes
// through LinkEmulator::decide(seq) into a DelayLine, and take()/the handler see only copies whose
// release tick has passed. Why the reader side: the sender then needs no timer thread, the writer
// and its DDS history are untouched (reliability/repair act on the real network only), one writer
// can feed readers with different impairments, and the emulated delay adds to the transport's own
// latency the way a longer cable would. Decisions key on the message's own seq, so both vendors
// (and a re-run) see the same pattern.
//
// Header-only: it needs only entity.hpp's abstract Reader<T>; link dcalnet::linkemu.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>

#include "dds/entity.hpp"
#include "dds/link_traits.hpp"
#include "linkemu/delay_line.hpp"
#include "linkemu/link_emulator.hpp"
#include "linkemu/link_stats.hpp"

namespace dcalnet::dds {

// LinkTraits<T> (which member is the seq, which the send stamp) are generated from the IDL
// annotations @link_seq / @link_stamp: dds/link_traits.hpp.

template <class T>
std::uint64_t link_seq(const T& m) { return LinkTraits<T>::seq(m); }
template <class T>
std::optional<std::int64_t> link_send_stamp_ns(const T& m) { return LinkTraits<T>::send_stamp_ns(m); }

/// The wire form of a collector's figures (latencies in µs).
inline void fill_link_stats(LinkStatsMsg& out, const linkemu::LinkStatsCollector& c) {
  out.delivered = c.delivered();
  out.lost = c.lost();
  out.duplicated = c.duplicated();
  out.reordered = c.reordered();
  out.foreign = c.foreign();
  out.bad_stamps = c.bad_stamps();
  const auto& h = c.latency();
  out.latency_p50_us = h.quantile_ns(0.50) * 1e-3;
  out.latency_p90_us = h.quantile_ns(0.90) * 1e-3;
  out.latency_p99_us = h.quantile_ns(0.99) * 1e-3;
  out.latency_max_us = static_cast<double>(h.max_ns()) * 1e-3;
}
inline LinkStatsMsg make_link_stats(std::string link, const linkemu::LinkStatsCollector& c) {
  LinkStatsMsg m;
  m.link = std::move(link);
  fill_link_stats(m, c);
  return m;
}

/// Monotonic ns: the default realtime tick clock (what the release thread sleeps on).
inline std::int64_t steady_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch()).count();
}
/// CLOCK_REALTIME ns: what send_stamp_ns is stamped with.
inline std::int64_t wall_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch()).count();
}

template <class T>
struct ImpairedReaderOptions {
  linkemu::TimeBase time_base = linkemu::TimeBase::realtime();
  /// Current tick of time_base. Realtime default: steady_now_ns. Lockstep: required (the step).
  std::function<std::int64_t()> now;
  /// Tick a sample counts as arrived at. Default: realtime → now() in the listener; lockstep →
  /// the sample's seq (seq k is sent at step k), so the pattern doesn't depend on thread timing.
  std::function<std::int64_t(const T&)> arrival_tick;
  /// Receive stamp for latency (compared with send_stamp_ns). Default: wall_now_ns.
  std::function<std::int64_t()> wall_now;
  std::size_t capacity = 1024;  ///< delay line slots preallocated (it grows if ever full)
  /// Handler mode: a thread that releases each copy when due. Without it, call dispatch() from
  /// your loop (releases also happen on every arrival). Realtime with the default clock only.
  bool release_thread = false;
  std::optional<std::uint64_t> expect_first_seq;  ///< see LinkStatsCollector::expect_first
  /// False: not this run's sample (e.g. another experiment's robot_id) — dropped before the
  /// emulator and every statistic, counted in counters().not_accepted. Unset: every sample.
  std::function<bool(const T&)> accept;
};

/// What the emulator did (ground truth; the collector measures what arrived).
struct ImpairedReaderCounters {
  std::uint64_t arrivals = 0;          ///< samples the inner reader delivered (and accept() took)
  std::uint64_t not_accepted = 0;      ///< samples options.accept refused (before anything else)
  std::uint64_t dropped = 0;           ///< emulated losses
  std::uint64_t duplicated = 0;        ///< extra copies queued
  std::uint64_t reordered_copies = 0;  ///< copies taken out of the in-order queue
  std::uint64_t released = 0;          ///< copies handed to take()/the handler
  std::size_t queued = 0;              ///< copies waiting now
};

template <class T>
class ImpairedReader final : public Reader<T> {
  using Traits = LinkTraits<T>;

 public:
  ImpairedReader(std::unique_ptr<Reader<T>> inner, linkemu::LinkEmulator emulator,
                 ImpairedReaderOptions<T> opts = {})
      : emu_(std::move(emulator)), opts_(std::move(opts)), line_(opts_.capacity) {
    if (!inner) throw std::invalid_argument("ImpairedReader: null inner reader");
    const bool lockstep = opts_.time_base.kind == linkemu::TimeBase::Kind::Lockstep;
    if (lockstep && !opts_.now)
      throw std::invalid_argument("ImpairedReader(" + emu_.config().name +
                                  "): lockstep needs a step clock (options.now)");
    if (opts_.release_thread && (lockstep || opts_.now))
      throw std::invalid_argument("ImpairedReader(" + emu_.config().name +
                                  "): release_thread needs realtime with the default clock");
    if (!opts_.now) opts_.now = steady_now_ns;
    if (!opts_.wall_now) opts_.wall_now = wall_now_ns;
    if (!opts_.arrival_tick && lockstep && Traits::has_seq)
      opts_.arrival_tick = [](const T& m) { return static_cast<std::int64_t>(Traits::seq(m)); };
    if (opts_.expect_first_seq) stats_.expect_first(*opts_.expect_first_seq);
    inner_ = std::move(inner);
    inner_->on_data([this](const T& s) { arrive(s); });
  }

  ~ImpairedReader() override {
    {
      std::lock_guard lk(m_);
      stop_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
    inner_.reset();  // no listener call may outlive *this
  }

  ImpairedReader(const ImpairedReader&) = delete;
  ImpairedReader& operator=(const ImpairedReader&) = delete;

  /// The next copy whose release tick is <= now(); false if none is due.
  bool take(T& out) override {
    std::lock_guard lk(m_);
    return pop_locked(out);
  }

  /// Handler mode: `handler` gets each copy when released — from the listener thread on arrival,
  /// from dispatch(), or from the release thread (options.release_thread). Calls are serialised
  /// and in release order; the handler may call take() but not dispatch().
  void on_data(std::function<void(const T&)> handler) override {
    {
      std::lock_guard dl(dispatch_m_);
      handler_ = std::move(handler);
    }
    if (opts_.release_thread && !thread_.joinable()) thread_ = std::thread([this] { release_loop(); });
    dispatch();
  }

  /// Hands every due copy to the handler; returns how many.
  std::size_t dispatch() {
    std::lock_guard dl(dispatch_m_);
    if (!handler_) return 0;
    std::size_t n = 0;
    for (;;) {
      {
        std::lock_guard lk(m_);
        if (!pop_locked(scratch_)) break;
      }
      handler_(scratch_);
      ++n;
    }
    return n;
  }

  int matched_writers() const override { return inner_->matched_writers(); }
  bool wait_for_writers(int n, std::chrono::milliseconds timeout) const override {
    return inner_->wait_for_writers(n, timeout);
  }
  void on_event(EventHandler handler) override { inner_->on_event(std::move(handler)); }
  QosProfile effective_qos() const override { return inner_->effective_qos(); }
  ReaderStats reader_stats() const override { return inner_->reader_stats(); }

  /// Lockstep: waits until the inner reader delivered a sample with seq >= `seq` (so its fate is
  /// decided, lost or queued). True if it did within the timeout.
  bool wait_for_arrival(std::uint64_t seq, std::chrono::milliseconds timeout) {
    std::unique_lock lk(m_);
    return cv_.wait_for(lk, timeout, [&] { return last_arrival_ && *last_arrival_ >= seq; });
  }
  /// Highest seq the inner reader delivered (before impairment).
  std::optional<std::uint64_t> last_arrival_seq() const {
    std::lock_guard lk(m_);
    return last_arrival_;
  }
  std::optional<std::int64_t> next_release_tick() const {
    std::lock_guard lk(m_);
    return line_.next_release();
  }

  const std::string& link() const { return emu_.config().name; }
  ImpairedReaderCounters counters() const {
    std::lock_guard lk(m_);
    auto c = counters_;
    c.queued = line_.size();
    return c;
  }
  linkemu::LinkStatsCollector stats() const {  ///< a copy (8 KB); not for every sample
    std::lock_guard lk(m_);
    return stats_;
  }
  LinkStatsMsg link_stats() const {
    std::lock_guard lk(m_);
    return make_link_stats(emu_.config().name, stats_);
  }

 private:
  void arrive(const T& s) {
    if (opts_.accept && !opts_.accept(s)) {
      std::lock_guard lk(m_);
      ++counters_.not_accepted;
      return;
    }
    {
      std::lock_guard lk(m_);
      ++counters_.arrivals;
      const std::uint64_t seq = Traits::has_seq ? Traits::seq(s) : arrival_counter_++;
      if (!last_arrival_ || seq > *last_arrival_) last_arrival_ = seq;
      const auto dec = emu_.decide(seq);
      if (dec.copies == 0) {
        ++counters_.dropped;
      } else {
        const std::int64_t at = opts_.arrival_tick ? opts_.arrival_tick(s) : opts_.now();
        if (dec.copies > 1) ++counters_.duplicated;
        for (int c = 0; c < dec.copies; ++c) {
          const auto& cp = dec.copy[static_cast<std::size_t>(c)];
          if (cp.reordered) ++counters_.reordered_copies;
          line_.push(s, at + opts_.time_base.ticks(cp.delay_s), cp.reordered);
        }
      }
    }
    cv_.notify_all();
    dispatch();
  }

  bool pop_locked(T& out) {
    if (!line_.pop(opts_.now(), out)) return false;
    ++counters_.released;
    // Unsequenced types: the collector can only count deliveries, in release order.
    const std::uint64_t seq = Traits::has_seq ? Traits::seq(out) : released_counter_++;
    stats_.record(seq, Traits::send_stamp_ns(out), opts_.wall_now());
    return true;
  }

  void release_loop() {
    std::unique_lock lk(m_);
    while (!stop_) {
      if (const auto next = line_.next_release()) {
        const auto due = std::chrono::steady_clock::time_point(std::chrono::nanoseconds(*next));
        cv_.wait_until(lk, due);
      } else {
        cv_.wait(lk);
      }
      if (stop_) break;
      lk.unlock();
      dispatch();
      lk.lock();
    }
  }

  linkemu::LinkEmulator emu_;
  ImpairedReaderOptions<T> opts_;
  mutable std::mutex m_;  ///< guards everything below except the handler state
  std::condition_variable cv_;
  linkemu::DelayLine<T> line_;
  linkemu::LinkStatsCollector stats_;
  ImpairedReaderCounters counters_;
  std::optional<std::uint64_t> last_arrival_;
  std::uint64_t arrival_counter_ = 0, released_counter_ = 0;
  bool stop_ = false;

  std::mutex dispatch_m_;  ///< serialises handler calls (taken before m_, never inside it)
  std::function<void(const T&)> handler_;
  T scratch_{};

  std::thread thread_;
  std::unique_ptr<Reader<T>> inner_;  ///< last: its listener captures this
};

}  // namespace dcalnet::dds
