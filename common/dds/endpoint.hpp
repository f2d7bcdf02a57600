#pragma once
// The contract of participant.hpp, implemented once for every driver: WriterCore and ReaderCore
// sit between the typed Writer<T>/Reader<T> and a vendor's WriterDriver/ReaderDriver.
//
// Dispatch. Two lanes per entity, status events and data, each handed to its handler by one
// thread at a time — whichever thread found the lane idle: for data the vendor's data-available
// thread (or the caller's thread when on_data() hands over what came earlier), for events the
// thread that raised the event (or the caller's, in on_event()). A notification that finds its
// lane running only counts itself and returns, so a vendor thread never blocks on a user's lock
// or handler (Fast DDS calls listeners with its entity lock held: blocking there deadlocked
// against a user thread calling into it), and the running thread goes round again before it
// stops, so nothing is stranded. Samples are taken only on the data lane: taking from inside a
// status callback re-enters the vendor's history update (Fast DDS 2.9 then fails an assertion in
// DataReaderInstance::update_state).
// Events raised before on_event() are kept (up to kMaxPendingEvents; any beyond are counted and
// reported once, when the handler arrives) and replayed to the first handler. Samples wait in
// the vendor's reader cache until on_data() or take().
// Exceptions. A handler that throws is logged (rate-limited) and counted; delivery goes on.
// Matched-waits. wait_for_readers/writers sleep on a condition variable signalled by the
// matched events themselves (no polling); a last look at the vendor's count at the timeout.
// Malformed samples (the driver says they do not fit the C++ type) are skipped, counted, logged
// rate-limited.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "dds/driver.hpp"
#include "dds/entity.hpp"
#include "dds/type_info.hpp"

namespace dcalnet::dds::detail {

/// Logs the first few occurrences of a recurring problem, then one in every 1000: a failing
/// 1 kHz loop must not flood the log, and the count says how often it happened.
class RateLimit {
 public:
  bool allow() {
    const auto k = n_.fetch_add(1, std::memory_order_relaxed);
    return k < 5 || k % 1000 == 0;
  }
  std::uint64_t count() const { return n_.load(std::memory_order_relaxed); }

 private:
  std::atomic<std::uint64_t> n_{0};
};

/// Status events, handler dispatch and matched counts: what writers and readers share.
class EntityCore : public driver::Listener {
 public:
  static constexpr std::size_t kMaxPendingEvents = 64;

  EntityCore(Backend backend, const TypeInfo& type, std::string topic);
  EntityCore(const EntityCore&) = delete;
  EntityCore& operator=(const EntityCore&) = delete;

  void on_event(EventHandler handler);
  int matched_now() const;  ///< from the events (the vendor's count if asked before any)
  bool wait_matched(int n, std::chrono::milliseconds timeout, const std::function<int()>& vendor_count) const;
  const std::string& topic() const { return topic_; }
  const TypeInfo& type() const { return type_; }
  std::uint64_t events_dropped() const { return events_dropped_.load(std::memory_order_relaxed); }
  std::uint64_t handler_errors() const { return handler_errors_.count(); }

  // driver::Listener
  void status(const Event& e) override;
  void data_available() override {}  ///< readers override

 protected:
  ~EntityCore() = default;
  /// One thread at a time runs a lane's pass until no notification is left (see above).
  struct Lane {
    std::atomic<std::uint32_t> work{0};  ///< notifications since the runner last looked
    std::mutex m;                        ///< held by the runner; guards the lane's handler
  };
  template <class Pass>
  void run(Lane& lane, Pass pass) {
    // The first notifier of an idle lane becomes its runner; later ones only count themselves.
    // The runner clears the count only if nothing arrived during its last pass, so a
    // notification is never left behind.
    if (lane.work.fetch_add(1, std::memory_order_acq_rel) != 0) return;
    std::uint32_t seen = 1;
    for (;;) {
      {
        std::lock_guard lk(lane.m);
        pass();
      }
      if (lane.work.compare_exchange_strong(seen, 0, std::memory_order_acq_rel, std::memory_order_acquire)) return;
    }
  }
  /// Calls f under the exception policy (what: "data" | "event").
  template <class F>
  void guarded(const char* what, F&& f) {
    try {
      f();
    } catch (const std::exception& ex) {
      report_handler_error(what, ex.what());
    } catch (...) {
      report_handler_error(what, "a non-standard exception");
    }
  }
  void report_handler_error(const char* what, const char* message);
  const char* backend_name() const;

  Lane data_lane_;  ///< readers: samples to the data handler

 private:
  void dispatch_events();
  Lane event_lane_;

  Backend backend_;
  const TypeInfo& type_;
  std::string topic_;

  mutable std::mutex m_;  ///< guards pending_ and matched_; never held while calling out
  mutable std::condition_variable matched_cv_;
  std::deque<Event> pending_;
  int matched_ = -1;  ///< -1: no matched event yet
  bool has_handler_ = false;
  std::uint64_t unreported_drops_ = 0;
  EventHandler event_handler_;  ///< guarded by event_lane_.m
  std::atomic<std::uint64_t> events_dropped_{0};
  RateLimit handler_errors_;
};

class WriterCore final : public EntityCore {
 public:
  WriterCore(driver::ParticipantDriver& p, const TypeInfo& type, const std::string& topic, const QosProfile& qos);
  ~WriterCore();

  bool write(const void* sample);
  int matched_readers() const;
  bool wait_for_readers(int n, std::chrono::milliseconds timeout) const;
  QosProfile effective_qos() const;
  bool wait_for_acknowledgments(std::chrono::milliseconds timeout);

 private:
  RateLimit write_errors_;
  std::atomic<std::uint64_t>* written_ = nullptr;  ///< this process's count for the topic (published_counts)
  std::unique_ptr<driver::WriterDriver> driver_;  ///< last: destroyed first, stops callbacks
};

class ReaderCore final : public EntityCore {
 public:
  using DataHandler = std::function<void(const void* sample, const SampleInfo& info)>;

  ReaderCore(driver::ParticipantDriver& p, const TypeInfo& type, const std::string& topic, const QosProfile& qos);
  ~ReaderCore();

  bool take(void* out, SampleInfo* info);
  bool wait_take(void* out, SampleInfo* info, std::chrono::nanoseconds timeout);
  /// `with_info`: fill SampleInfo for the handler (costs a GUID look-up on some vendors).
  void on_data(DataHandler handler, bool with_info);
  int matched_writers() const;
  bool wait_for_writers(int n, std::chrono::milliseconds timeout) const;
  QosProfile effective_qos() const;
  ReaderStats stats() const;
  void data_available() override;

 private:
  void deliver_data();  ///< the data lane's pass
  bool take_locked(void* out, SampleInfo* info);

  std::mutex take_m_;  ///< serialises the driver's take()/wait_for_data()
  AnySample drain_;    ///< the runner's sample buffer (capacity reused)
  SampleInfo drain_info_;
  DataHandler data_handler_;  ///< guarded by data_lane_.m
  bool with_info_ = false;    ///< guarded by data_lane_.m
  std::atomic<std::uint64_t> delivered_{0};
  RateLimit malformed_, take_errors_;
  std::atomic<driver::ReaderDriver*> ready_{nullptr};  ///< set once the driver exists
  std::unique_ptr<driver::ReaderDriver> driver_;       ///< last: destroyed first
};

}  // namespace dcalnet::dds::detail
