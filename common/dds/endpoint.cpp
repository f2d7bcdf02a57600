// The vendor-neutral contract (endpoint.hpp): dispatch, replay, exception policy, matched-waits,
// malformed-sample skipping and rate-limited logging, the same for every driver.
#include "dds/endpoint.hpp"

#include <spdlog/spdlog.h>

#include <map>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

namespace dcalnet::dds::detail {

namespace {
bool is_matched(Event::Kind k) {
  return k == Event::Kind::PublicationMatched || k == Event::Kind::SubscriptionMatched;
}
}  // namespace

EntityCore::EntityCore(Backend backend, const TypeInfo& type, std::string topic)
    : backend_(backend), type_(type), topic_(std::move(topic)) {}

const char* EntityCore::backend_name() const { return to_string(backend_).data(); }

void EntityCore::status(const Event& e) {
  {
    std::lock_guard lk(m_);
    if (is_matched(e.kind)) {
      matched_ = e.count;
      matched_cv_.notify_all();
    }
    // With a handler the runner empties the queue at once; without one the queue keeps the first
    // kMaxPendingEvents for the handler to come and counts the rest (reported when it comes).
    if (!has_handler_ && pending_.size() >= kMaxPendingEvents) {
      ++unreported_drops_;
      events_dropped_.fetch_add(1, std::memory_order_relaxed);
    } else {
      pending_.push_back(e);
    }
  }
  run(event_lane_, [this] { dispatch_events(); });
}

void EntityCore::dispatch_events() {
  if (!event_handler_) return;
  for (;;) {
    std::deque<Event> batch;
    std::uint64_t dropped = 0;
    {
      std::lock_guard lk(m_);
      batch.swap(pending_);
      std::swap(dropped, unreported_drops_);
    }
    if (dropped > 0)
      spdlog::warn("dds[{}]: {} status events on '{}' came before on_event() beyond the first {} "
                   "and were dropped", backend_name(), dropped, topic_, kMaxPendingEvents);
    if (batch.empty()) return;
    for (const Event& e : batch) guarded("event", [&] { event_handler_(e); });
  }
}

void EntityCore::on_event(EventHandler handler) {
  {
    std::lock_guard lane(event_lane_.m);
    event_handler_ = std::move(handler);
    std::lock_guard lk(m_);
    has_handler_ = static_cast<bool>(event_handler_);  // without one: queue again, bounded
  }
  run(event_lane_, [this] { dispatch_events(); });  // replay what came before
}

int EntityCore::matched_now() const {
  std::lock_guard lk(m_);
  return matched_;
}

bool EntityCore::wait_matched(int n, std::chrono::milliseconds timeout,
                              const std::function<int()>& vendor_count) const {
  if (vendor_count() >= n) return true;
  std::unique_lock lk(m_);
  if (matched_cv_.wait_for(lk, timeout, [&] { return matched_ >= n; })) return true;
  lk.unlock();
  return vendor_count() >= n;  // one last look (not a poll): the vendor's own count
}

void EntityCore::report_handler_error(const char* what, const char* message) {
  if (handler_errors_.allow())
    spdlog::error("dds[{}]: the {} handler on '{}' threw: {} ({} so far; delivery goes on)", backend_name(),
                  what, topic_, message, handler_errors_.count());
}

// --- writer -----------------------------------------------------------------------------------------

namespace {
// Samples written per topic by this process (every writer, both participants); entries are never
// removed, so a count outlives its writers (published_counts()).
struct WriteCounts {
  std::mutex m;
  std::map<std::string, std::unique_ptr<std::atomic<std::uint64_t>>> by_topic;
};
WriteCounts& write_counts() {
  static WriteCounts c;
  return c;
}
}  // namespace

WriterCore::WriterCore(driver::ParticipantDriver& p, const TypeInfo& type, const std::string& topic,
                       const QosProfile& qos)
    : EntityCore(p.backend(), type, topic) {
  {
    WriteCounts& c = write_counts();
    std::lock_guard lk(c.m);
    auto& slot = c.by_topic[topic];
    if (!slot) slot = std::make_unique<std::atomic<std::uint64_t>>(0);
    written_ = slot.get();
  }
  driver_ = p.create_writer(type, topic, qos, *this);
}

WriterCore::~WriterCore() { driver_.reset(); }

bool WriterCore::write(const void* sample) {
  std::string why;
  if (driver_->write(sample, why)) {
    written_->fetch_add(1, std::memory_order_relaxed);
    return true;
  }
  if (write_errors_.allow())
    spdlog::error("dds[{}]: write to '{}' failed: {} ({} failures so far)", backend_name(), topic(), why,
                  write_errors_.count());
  return false;
}

int WriterCore::matched_readers() const { return driver_->matched(); }

bool WriterCore::wait_for_readers(int n, std::chrono::milliseconds timeout) const {
  return wait_matched(n, timeout, [this] { return driver_->matched(); });
}

QosProfile WriterCore::effective_qos() const { return driver_->qos(); }

bool WriterCore::wait_for_acknowledgments(std::chrono::milliseconds timeout) {
  return driver_->wait_for_acks(timeout);
}

// --- reader -----------------------------------------------------------------------------------------

ReaderCore::ReaderCore(driver::ParticipantDriver& p, const TypeInfo& type, const std::string& topic,
                       const QosProfile& qos)
    : EntityCore(p.backend(), type, topic), drain_(type) {
  driver_ = p.create_reader(type, topic, qos, *this);
  ready_.store(driver_.get(), std::memory_order_release);
  data_available();  // anything that arrived while the driver was being created
}

void ReaderCore::data_available() {
  run(data_lane_, [this] { deliver_data(); });
}

ReaderCore::~ReaderCore() {
  ready_.store(nullptr, std::memory_order_release);
  driver_.reset();
}

bool ReaderCore::take_locked(void* out, SampleInfo* info) {
  driver::ReaderDriver* d = ready_.load(std::memory_order_acquire);
  if (d == nullptr) return false;
  std::string why;
  for (;;) {
    switch (d->take(out, info, why)) {
      case driver::Took::Sample:
        delivered_.fetch_add(1, std::memory_order_relaxed);
        return true;
      case driver::Took::None:
        return false;
      case driver::Took::Skipped:
        continue;
      case driver::Took::Malformed:
        if (malformed_.allow())
          spdlog::warn("dds[{}]: skipped a malformed sample on '{}': {} ({} so far)", backend_name(), topic(),
                       why, malformed_.count());
        why.clear();
        continue;
      case driver::Took::Error:
        if (take_errors_.allow())
          spdlog::error("dds[{}]: take on '{}' failed: {} ({} so far)", backend_name(), topic(), why,
                        take_errors_.count());
        return false;
    }
  }
}

bool ReaderCore::take(void* out, SampleInfo* info) {
  std::lock_guard lk(take_m_);
  return take_locked(out, info);
}

bool ReaderCore::wait_take(void* out, SampleInfo* info, std::chrono::nanoseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  std::lock_guard lk(take_m_);
  for (;;) {
    if (take_locked(out, info)) return true;
    const auto left = deadline - std::chrono::steady_clock::now();
    if (left <= std::chrono::nanoseconds::zero()) return false;
    driver::ReaderDriver* d = ready_.load(std::memory_order_acquire);
    if (d == nullptr || !d->wait_for_data(left)) return take_locked(out, info);
  }
}

void ReaderCore::on_data(DataHandler handler, bool with_info) {
  {
    std::lock_guard lane(data_lane_.m);
    data_handler_ = std::move(handler);
    with_info_ = with_info;
  }
  data_available();  // the samples that came before, here or in the runner now active
}

void ReaderCore::deliver_data() {
  if (!data_handler_) return;  // samples stay in the vendor's cache for take()
  for (;;) {
    {
      // Never wait for a user's take()/wait_take() here (this may be the vendor's thread, with
      // its locks held): whoever holds take_m_ gets the samples.
      std::unique_lock lk(take_m_, std::try_to_lock);
      if (!lk || !take_locked(drain_.get(), with_info_ ? &drain_info_ : nullptr)) return;
    }
    guarded("data", [&] { data_handler_(drain_.get(), drain_info_); });
  }
}

int ReaderCore::matched_writers() const {
  const driver::ReaderDriver* d = ready_.load(std::memory_order_acquire);
  return d == nullptr ? 0 : d->matched();
}

bool ReaderCore::wait_for_writers(int n, std::chrono::milliseconds timeout) const {
  return wait_matched(n, timeout, [this] { return matched_writers(); });
}

QosProfile ReaderCore::effective_qos() const { return driver_->qos(); }

ReaderStats ReaderCore::stats() const {
  ReaderStats s;
  s.delivered = delivered_.load(std::memory_order_relaxed);
  s.malformed = malformed_.count();
  s.handler_errors = handler_errors();
  s.events_dropped = events_dropped();
  return s;
}

}  // namespace dcalnet::dds::detail

namespace dcalnet::dds {

std::vector<std::pair<std::string, std::uint64_t>> published_counts() {
  detail::WriteCounts& c = detail::write_counts();
  std::lock_guard lk(c.m);
  std::vector<std::pair<std::string, std::uint64_t>> out;
  out.reserve(c.by_topic.size());
  for (const auto& [topic, n] : c.by_topic) out.emplace_back(topic, n->load(std::memory_order_relaxed));
  return out;
}

}  // namespace dcalnet::dds
