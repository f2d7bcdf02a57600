// Cyclone DDS 0.10 driver (C API): the vendor half of the adapter (dds/driver.hpp). Everything
// the contract promises beyond creating, writing, taking and reporting lives in endpoint.cpp.
//
// Participant: a DDS domain created in-process from an inline XML configuration built from the
//   TransportConfig (loopback only by default: NetworkInterface lo, no multicast, unicast peer
//   127.0.0.1, which keeps every datagram on loopback). If the user set CYCLONEDDS_URI and
//   TransportConfig::honour_user_config, the domain is Cyclone's own, configured from that URI,
//   and a warning is logged once per process.
// Writers/readers: one Cyclone topic + writer/reader each, QoS mapped as in qos.hpp's table
//   (entity name = profile name, read back by qos()). Conversion to the idlc types is generated
//   (cyclone_types_gen.cpp): writes alias the plain struct's memory, takes deserialize into one C
//   sample kept per reader (buffers reused), so the driver adds no allocation on the 1 kHz path
//   (Cyclone's serializer still allocates its serdata per sample). Every status event goes to the
//   contract from Cyclone's listener thread; wait_for_data() blocks on a waitset with a read
//   condition, owned by the caller's thread.
// Write batching (TransportConfig::write_batch_ms > 0, a service's telemetry participant): the
//   domain is configured with Internal/WriteBatch, so a write queues its DATA in the writer's
//   message pack instead of sending it; the pack goes out when it is full, or when the
//   participant's flusher thread calls dds_write_flush on every writer each period, or before an
//   acknowledgment wait, or when the writer is deleted. One datagram then carries a period's
//   samples of one writer, and a reader's receive thread wakes once for all of them.
#include <dds/dds.h>

#include <spdlog/spdlog.h>

#include <cctype>
#include <cstddef>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <condition_variable>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <unordered_map>
#include <utility>
#include <vector>

#include "cyclone_types.hpp"
#include "dds/backend_factories.hpp"
#include "dds/wire.hpp"

namespace dcalnet::dds::cyclone {
namespace {

constexpr dds_duration_t kInfinity = std::numeric_limits<dds_duration_t>::max();  // DDS_INFINITY

std::string retcode(dds_return_t rc) { return std::string(dds_strretcode(rc)) + " (" + std::to_string(rc) + ")"; }

[[noreturn]] void fail(const std::string& what, dds_return_t rc) {
  throw std::runtime_error("Cyclone DDS: " + what + ": " + retcode(rc));
}

// --- durations (qos.hpp mapping) -----------------------------------------------------------------
dds_duration_t to_ns(double s) { return static_cast<dds_duration_t>(std::llround(s * 1e9)); }
dds_duration_t to_ns_zero_infinite(double s) { return s == 0.0 ? kInfinity : to_ns(s); }
double to_s(dds_duration_t ns) { return static_cast<double>(ns) / 1e9; }
double to_s_zero_infinite(dds_duration_t ns) { return ns == kInfinity ? 0.0 : to_s(ns); }

/// A Cyclone QoS object built from a profile (qos.hpp's mapping table).
class CQos {
 public:
  explicit CQos(const QosProfile& p) : q_(dds_create_qos()) {
    using P = QosProfile;
    dds_qset_entity_name(q_, p.name.c_str());
    dds_qset_reliability(q_,
                         p.reliability == P::Reliability::Reliable ? DDS_RELIABILITY_RELIABLE
                                                                   : DDS_RELIABILITY_BEST_EFFORT,
                         to_ns(p.max_blocking_time_s));
    dds_qset_durability(q_, p.durability == P::Durability::TransientLocal
                                ? DDS_DURABILITY_TRANSIENT_LOCAL
                                : DDS_DURABILITY_VOLATILE);
    dds_qset_history(q_, p.history == P::History::KeepAll ? DDS_HISTORY_KEEP_ALL : DDS_HISTORY_KEEP_LAST,
                     p.history_depth);
    dds_qset_deadline(q_, to_ns_zero_infinite(p.deadline_s));
    dds_liveliness_kind_t lk = DDS_LIVELINESS_AUTOMATIC;
    if (p.liveliness == P::Liveliness::ManualByParticipant) lk = DDS_LIVELINESS_MANUAL_BY_PARTICIPANT;
    if (p.liveliness == P::Liveliness::ManualByTopic) lk = DDS_LIVELINESS_MANUAL_BY_TOPIC;
    dds_qset_liveliness(q_, lk, to_ns_zero_infinite(p.liveliness_lease_s));
    dds_qset_latency_budget(q_, to_ns(p.latency_budget_s));
    dds_qset_resource_limits(q_, p.max_samples, p.max_instances, p.max_samples_per_instance);
    // Cyclone keeps what a transient-local writer retains for late joiners per its
    // durability-service history (default keep-last 1), not per its history: mirror the history
    // so that, as on Fast DDS, the writer's history is what late joiners get.
    dds_qset_durability_service(q_, 0, p.history == P::History::KeepAll ? DDS_HISTORY_KEEP_ALL : DDS_HISTORY_KEEP_LAST,
                                p.history_depth, p.max_samples, p.max_instances, p.max_samples_per_instance);
  }
  ~CQos() { dds_delete_qos(q_); }
  CQos(const CQos&) = delete;
  CQos& operator=(const CQos&) = delete;
  const dds_qos_t* get() const { return q_; }

 private:
  dds_qos_t* q_;
};

/// The profile an entity actually carries (dds_get_qos + dds_qget_*), inverse of CQos.
QosProfile read_qos(dds_entity_t e) {
  using P = QosProfile;
  dds_qos_t* q = dds_create_qos();
  const dds_return_t rc = dds_get_qos(e, q);
  if (rc < 0) {
    dds_delete_qos(q);
    fail("dds_get_qos", rc);
  }
  P p;
  char* name = nullptr;
  if (dds_qget_entity_name(q, &name) && name != nullptr) {
    p.name = name;
    dds_free(name);
  }
  dds_reliability_kind_t rk{};
  dds_duration_t blocking = 0;
  if (dds_qget_reliability(q, &rk, &blocking)) {
    p.reliability = rk == DDS_RELIABILITY_RELIABLE ? P::Reliability::Reliable : P::Reliability::BestEffort;
    p.max_blocking_time_s = to_s(blocking);
  }
  dds_durability_kind_t dk{};
  if (dds_qget_durability(q, &dk))
    p.durability = dk == DDS_DURABILITY_TRANSIENT_LOCAL ? P::Durability::TransientLocal
                                                         : P::Durability::Volatile;
  dds_history_kind_t hk{};
  int32_t depth = 0;
  if (dds_qget_history(q, &hk, &depth)) {
    p.history = hk == DDS_HISTORY_KEEP_ALL ? P::History::KeepAll : P::History::KeepLast;
    p.history_depth = depth;
  }
  dds_duration_t d = 0;
  if (dds_qget_deadline(q, &d)) p.deadline_s = to_s_zero_infinite(d);
  dds_liveliness_kind_t lk{};
  if (dds_qget_liveliness(q, &lk, &d)) {
    p.liveliness = lk == DDS_LIVELINESS_MANUAL_BY_TOPIC         ? P::Liveliness::ManualByTopic
                   : lk == DDS_LIVELINESS_MANUAL_BY_PARTICIPANT ? P::Liveliness::ManualByParticipant
                                                                : P::Liveliness::Automatic;
    p.liveliness_lease_s = to_s_zero_infinite(d);
  }
  if (dds_qget_latency_budget(q, &d)) p.latency_budget_s = to_s(d);
  int32_t ms = 0, mi = 0, mspi = 0;
  if (dds_qget_resource_limits(q, &ms, &mi, &mspi)) {
    p.max_samples = ms;
    p.max_instances = mi;
    p.max_samples_per_instance = mspi;
  }
  dds_delete_qos(q);
  return p;
}

std::string policy_name(uint32_t id) {
  switch (id) {
    case DDS_PROPERTY_QOS_POLICY_ID:
      return "PROPERTY";
    case DDS_TYPE_CONSISTENCY_ENFORCEMENT_QOS_POLICY_ID:
      return "TYPE_CONSISTENCY_ENFORCEMENT";
    case DDS_DATA_REPRESENTATION_QOS_POLICY_ID:
      return "DATA_REPRESENTATION";
    default:
      break;
  }
  const auto n = wire::policy_name(static_cast<int>(id));
  return n.empty() ? "policy " + std::to_string(id) : std::string(n);
}


// --- entities ------------------------------------------------------------------------------------

dds_duration_t to_ns(std::chrono::nanoseconds d) {
  return d.count() <= 0 ? 0 : static_cast<dds_duration_t>(d.count());
}

/// A topic handle plus the writer or reader made on it. Deleting the entity waits for its
/// listener callbacks to finish, so the contract's object they call can go right after.
class Endpoint {
 public:
  Endpoint(dds_entity_t participant, const TypeInfo& type, const std::string& topic, const QosProfile& qos,
           driver::Listener& listener)
      : t_(cyclone_type(type.index)), listener_(listener), topic_name_(topic), profile_(qos.name) {
    validate(qos, "'" + topic + "'");
    topic_ = dds_create_topic(participant, t_.desc, topic.c_str(), nullptr, nullptr);
    if (topic_ < 0) fail("dds_create_topic('" + topic + "', " + t_.desc->m_typename + ")", topic_);
  }
  ~Endpoint() {
    if (entity_ > 0) dds_delete(entity_);
    if (topic_ > 0) dds_delete(topic_);
  }
  Endpoint(const Endpoint&) = delete;
  Endpoint& operator=(const Endpoint&) = delete;

  void emit(Event::Kind k, std::uint32_t count, std::string policy = {}) {
    listener_.status(Event{k, static_cast<int>(count), std::move(policy)});
  }

  const CycloneType& t_;
  driver::Listener& listener_;
  std::string topic_name_, profile_;
  dds_entity_t topic_ = 0;
  dds_entity_t entity_ = 0;
};

Endpoint* self(void* arg) { return static_cast<Endpoint*>(arg); }

/// The writers of a write-batching participant, flushed every period by one thread (see the top).
/// A sample flushed only when its writer goes can still be lost by a reader that handles the
/// writer's deletion first (discovery has its own socket): the services keep their writers a
/// grace period after their last samples (svc/lifecycle.cpp), far longer than this period.
class Flusher {
 public:
  explicit Flusher(std::chrono::milliseconds period) : period_(period), thread_([this] { run(); }) {}
  ~Flusher() {
    {
      std::lock_guard lk(m_);
      quit_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  Flusher(const Flusher&) = delete;
  Flusher& operator=(const Flusher&) = delete;
  void add(dds_entity_t w) {
    std::lock_guard lk(m_);
    writers_.insert(w);
  }
  /// After this returns the thread no longer touches `w` (it is flushed here one last time).
  void remove(dds_entity_t w) {
    std::lock_guard lk(m_);
    writers_.erase(w);
    dds_write_flush(w);
  }

 private:
  void run() {
    std::unique_lock lk(m_);
    while (!cv_.wait_for(lk, period_, [this] { return quit_; }))
      for (const dds_entity_t w : writers_) dds_write_flush(w);  // only sends what is queued
  }
  std::chrono::milliseconds period_;
  std::mutex m_;
  std::condition_variable cv_;
  bool quit_ = false;
  std::set<dds_entity_t> writers_;
  std::thread thread_;
};

class CycloneWriter final : public driver::WriterDriver {
 public:
  CycloneWriter(dds_entity_t pp, const TypeInfo& type, const std::string& topic, const QosProfile& qos,
                driver::Listener& listener, Flusher* flusher)
      : ep_(pp, type, topic, qos, listener), flusher_(flusher),
        sample_((ep_.t_.desc->m_size + sizeof(std::max_align_t) - 1) / sizeof(std::max_align_t)) {
    const CQos q(qos);
    dds_listener_t* l = dds_create_listener(&ep_);
    dds_lset_publication_matched(l, [](dds_entity_t, const dds_publication_matched_status_t st, void* a) {
      self(a)->emit(Event::Kind::PublicationMatched, st.current_count);
    });
    dds_lset_offered_incompatible_qos(l, [](dds_entity_t, const dds_offered_incompatible_qos_status_t st, void* a) {
      self(a)->emit(Event::Kind::OfferedIncompatibleQos, st.total_count, policy_name(st.last_policy_id));
    });
    dds_lset_offered_deadline_missed(l, [](dds_entity_t, const dds_offered_deadline_missed_status_t st, void* a) {
      self(a)->emit(Event::Kind::OfferedDeadlineMissed, st.total_count);
    });
    dds_lset_liveliness_lost(l, [](dds_entity_t, const dds_liveliness_lost_status_t st, void* a) {
      self(a)->emit(Event::Kind::LivelinessLost, st.total_count);
    });
    ep_.entity_ = dds_create_writer(pp, ep_.topic_, q.get(), l);
    dds_delete_listener(l);
    if (ep_.entity_ < 0) fail("dds_create_writer('" + topic + "', profile '" + qos.name + "')", ep_.entity_);
    if (flusher_ != nullptr) flusher_->add(ep_.entity_);
  }
  ~CycloneWriter() override {
    if (flusher_ != nullptr) flusher_->remove(ep_.entity_);  // (sends what is still queued)
  }
  CycloneWriter(const CycloneWriter&) = delete;
  CycloneWriter& operator=(const CycloneWriter&) = delete;

  bool write(const void* sample, std::string& why) override {
    std::lock_guard lock(m_);  // the C sample is per writer
    if (const char* bad = ep_.t_.to_c(sample, sample_.data())) {
      why = std::string("not a valid sample: ") + bad;
      return false;
    }
    const dds_return_t rc = dds_write(ep_.entity_, sample_.data());
    if (rc >= 0) return true;
    why = "dds_write: " + retcode(rc);
    return false;
  }
  int matched() const override {
    dds_publication_matched_status_t st{};
    return dds_get_publication_matched_status(ep_.entity_, &st) < 0 ? 0 : static_cast<int>(st.current_count);
  }
  QosProfile qos() const override { return read_qos(ep_.entity_); }
  bool wait_for_acks(std::chrono::nanoseconds timeout) override {
    if (flusher_ != nullptr) dds_write_flush(ep_.entity_);  // a queued sample cannot be acknowledged
    return dds_wait_for_acks(ep_.entity_, to_ns(timeout)) == DDS_RETCODE_OK;
  }

 private:
  Endpoint ep_;
  Flusher* flusher_;  ///< the participant's, when it batches writes
  std::mutex m_;
  std::vector<std::max_align_t> sample_;  ///< idlc's C struct (aliases the caller's sample)
};

class CycloneReader final : public driver::ReaderDriver {
 public:
  CycloneReader(dds_entity_t pp, const TypeInfo& type, const std::string& topic, const QosProfile& qos,
                driver::Listener& listener)
      : ep_(pp, type, topic, qos, listener), pp_(pp), sample_(dds_alloc(ep_.t_.desc->m_size)) {
    const CQos q(qos);
    dds_listener_t* l = dds_create_listener(&ep_);
    dds_lset_data_available(l, [](dds_entity_t, void* a) { self(a)->listener_.data_available(); });
    dds_lset_subscription_matched(l, [](dds_entity_t, const dds_subscription_matched_status_t st, void* a) {
      self(a)->emit(Event::Kind::SubscriptionMatched, st.current_count);
    });
    dds_lset_requested_incompatible_qos(l, [](dds_entity_t, const dds_requested_incompatible_qos_status_t st, void* a) {
      self(a)->emit(Event::Kind::RequestedIncompatibleQos, st.total_count, policy_name(st.last_policy_id));
    });
    dds_lset_requested_deadline_missed(l, [](dds_entity_t, const dds_requested_deadline_missed_status_t st, void* a) {
      self(a)->emit(Event::Kind::RequestedDeadlineMissed, st.total_count);
    });
    dds_lset_liveliness_changed(l, [](dds_entity_t, const dds_liveliness_changed_status_t st, void* a) {
      self(a)->emit(Event::Kind::LivelinessChanged, st.alive_count);
    });
    dds_lset_sample_lost(l, [](dds_entity_t, const dds_sample_lost_status_t st, void* a) {
      self(a)->emit(Event::Kind::SampleLost, st.total_count);
    });
    ep_.entity_ = dds_create_reader(pp, ep_.topic_, q.get(), l);
    dds_delete_listener(l);
    if (ep_.entity_ < 0) {
      dds_sample_free(sample_, ep_.t_.desc, DDS_FREE_ALL);
      fail("dds_create_reader('" + topic + "', profile '" + qos.name + "')", ep_.entity_);
    }
  }
  ~CycloneReader() override {
    if (waitset_ > 0) dds_delete(waitset_);  // also detaches the read condition
    dds_delete(ep_.entity_);  // stops callbacks before the sample they deserialize into goes
    ep_.entity_ = 0;
    dds_sample_free(sample_, ep_.t_.desc, DDS_FREE_ALL);
  }

  driver::Took take(void* out, SampleInfo* info, std::string& why) override {
    void* buf[1] = {sample_};
    dds_sample_info_t si{};
    const dds_return_t n = dds_take(ep_.entity_, buf, &si, 1, 1);
    if (n < 0) {
      why = "dds_take: " + retcode(n);
      return driver::Took::Error;
    }
    if (n == 0) return driver::Took::None;
    if (!si.valid_data) return driver::Took::Skipped;
    if (const char* bad = ep_.t_.from_c(sample_, out)) {
      why = bad;
      return driver::Took::Malformed;
    }
    if (info != nullptr) {
      info->source_timestamp_ns = si.source_timestamp;
      info->writer = writer_guid(si.publication_handle);
    }
    return driver::Took::Sample;
  }

  bool wait_for_data(std::chrono::nanoseconds timeout) override {
    if (waitset_ == 0) {
      // Triggers while any sample is in the reader's cache (take() empties it).
      const dds_entity_t rc = dds_create_readcondition(ep_.entity_, DDS_ANY_STATE);
      if (rc < 0) fail("dds_create_readcondition('" + ep_.topic_name_ + "')", rc);
      const dds_entity_t ws = dds_create_waitset(pp_);
      if (ws < 0) fail("dds_create_waitset", ws);
      const dds_return_t a = dds_waitset_attach(ws, rc, rc);
      if (a < 0) fail("dds_waitset_attach", a);
      waitset_ = ws;
    }
    return dds_waitset_wait(waitset_, nullptr, 0, to_ns(timeout)) > 0;
  }

  int matched() const override {
    dds_subscription_matched_status_t st{};
    return dds_get_subscription_matched_status(ep_.entity_, &st) < 0 ? 0 : static_cast<int>(st.current_count);
  }
  QosProfile qos() const override { return read_qos(ep_.entity_); }

 private:
  /// The RTPS GUID of a matched writer, looked up once per publication handle.
  Guid writer_guid(dds_instance_handle_t h) {
    if (auto it = guids_.find(h); it != guids_.end()) return it->second;
    Guid g{};
    if (dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(ep_.entity_, h)) {
      std::memcpy(g.data(), ep->key.v, g.size());
      dds_builtintopic_free_endpoint(ep);
    }
    return guids_.emplace(h, g).first->second;
  }

  Endpoint ep_;
  dds_entity_t pp_;
  void* sample_;  ///< idlc's C struct, deserialized into by dds_take (buffers reused)
  dds_entity_t waitset_ = 0;
  std::unordered_map<dds_instance_handle_t, Guid> guids_;
};

// --- domains and the participant -----------------------------------------------------------------

bool is_safe_token(const std::string& s) {
  if (s.empty()) return false;
  for (char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (!(std::isalnum(c) || c == '.' || c == '_' || c == '-' || c == ':')) return false;
  }
  return true;
}

/// The inline Cyclone XML configuration equivalent to `t` (see ENVIRONMENT.md).
std::string cyclone_config(const TransportConfig& t) {
  if (t.interfaces.empty()) throw std::invalid_argument("TransportConfig: no interface named");
  if (t.peers.empty() && !t.multicast)
    throw std::invalid_argument("TransportConfig: no peers and no multicast: nothing to discover");
  if (t.max_participants_per_host < 1 || t.max_participants_per_host > 120)
    throw std::invalid_argument("TransportConfig: max_participants_per_host " +
                                std::to_string(t.max_participants_per_host) + " not in [1, 120]");
  std::string x = R"(<CycloneDDS xmlns="https://cdds.io/config"><Domain Id="any"><General><Interfaces>)";
  for (const auto& i : t.interfaces) {
    if (!is_safe_token(i)) throw std::invalid_argument("TransportConfig: bad interface name '" + i + "'");
    x += "<NetworkInterface name=\"" + i + "\"" + (t.multicast ? " multicast=\"true\"" : "") + "/>";
  }
  x += "</Interfaces><AllowMulticast>";
  x += t.multicast ? "true" : "false";
  x += "</AllowMulticast></General><Discovery>";
  if (!t.peers.empty()) {
    x += "<Peers>";
    for (const auto& p : t.peers) {
      if (!is_safe_token(p)) throw std::invalid_argument("TransportConfig: bad peer '" + p + "'");
      x += "<Peer address=\"" + p + "\"/>";
    }
    x += "</Peers>";
  }
  x += "<ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>" +
       std::to_string(t.max_participants_per_host) + "</MaxAutoParticipantIndex></Discovery>";
  // Let one NACK round retransmit a whole DCAL table (60 000 rows ≈ 6 MB) to a late joiner: with
  // the default 512 kB / 200 messages, a Fast DDS reader joining late took ~4 s for it instead of
  // ~1.3 s (Cyclone readers ask differently and are unaffected).
  x += "<Internal><MaxQueuedRexmitBytes>8MB</MaxQueuedRexmitBytes>"
       "<MaxQueuedRexmitMessages>5000</MaxQueuedRexmitMessages>";
  if (t.socket_receive_buffer_bytes < 0)
    throw std::invalid_argument("TransportConfig: socket_receive_buffer_bytes " +
                                std::to_string(t.socket_receive_buffer_bytes) + " < 0");
  if (t.socket_receive_buffer_bytes > 0)  // request this much, accept what the kernel grants
    x += "<SocketReceiveBufferSize min=\"default\" max=\"" + std::to_string(t.socket_receive_buffer_bytes) + "B\"/>";
  if (t.write_batch_ms < 0 || t.write_batch_ms > 1000)
    throw std::invalid_argument("TransportConfig: write_batch_ms " + std::to_string(t.write_batch_ms) +
                                " not in [0, 1000]");
  if (t.write_batch_ms > 0) x += "<WriteBatch>true</WriteBatch>";  // flushed by the participant's Flusher
  x += "</Internal>";
  x += "</Domain></CycloneDDS>";
  return x;
}

/// Domains this process created with dds_create_domain, shared by its participants on the same
/// id (Cyclone allows one configuration per domain id and process).
class DomainRegistry {
 public:
  static DomainRegistry& instance() {
    static DomainRegistry r;
    return r;
  }
  void acquire(int domain_id, const std::string& config) {
    std::lock_guard lock(m_);
    auto it = domains_.find(domain_id);
    if (it != domains_.end()) {
      if (it->second.config != config)
        throw std::runtime_error("Cyclone DDS: domain " + std::to_string(domain_id) +
                                 " already exists in this process with another transport");
      ++it->second.refs;
      return;
    }
    const dds_entity_t d = dds_create_domain(static_cast<dds_domainid_t>(domain_id), config.c_str());
    if (d < 0) fail("dds_create_domain(" + std::to_string(domain_id) + ")", d);
    domains_.emplace(domain_id, Entry{d, 1, config});
  }
  void release(int domain_id) {
    std::lock_guard lock(m_);
    auto it = domains_.find(domain_id);
    if (it == domains_.end()) return;
    if (--it->second.refs == 0) {
      dds_delete(it->second.handle);
      domains_.erase(it);
    }
  }

 private:
  struct Entry {
    dds_entity_t handle;
    int refs;
    std::string config;
  };
  std::mutex m_;
  std::map<int, Entry> domains_;
};


/// DDS Security through participant QoS properties: Cyclone's builtin plugins, loaded by full
/// path (Debian installs them outside the loader's path; CMake found their folder at configure
/// time), and the identity, CA, governance and permissions files as "file:" URIs.
dds_qos_t* security_qos(const SecurityConfig& sc) {
#ifndef DCALNET_CYCLONE_SECURITY_DIR
  (void)sc;
  throw std::runtime_error("Cyclone DDS driver: built without Cyclone's security plugins "
                           "(libdds_security_auth.so was not found at configure time)");
#else
  dds_qos_t* q = dds_create_qos();
  const std::string dir = DCALNET_CYCLONE_SECURITY_DIR;
  const auto plugin = [&](const char* kind, const char* lib, const char* init, const char* fini) {
    dds_qset_prop(q, (std::string("dds.sec.") + kind + ".library.path").c_str(), (dir + "/" + lib).c_str());
    dds_qset_prop(q, (std::string("dds.sec.") + kind + ".library.init").c_str(), init);
    dds_qset_prop(q, (std::string("dds.sec.") + kind + ".library.finalize").c_str(), fini);
  };
  plugin("auth", "libdds_security_auth.so", "init_authentication", "finalize_authentication");
  plugin("crypto", "libdds_security_crypto.so", "init_crypto", "finalize_crypto");
  plugin("access", "libdds_security_ac.so", "init_access_control", "finalize_access_control");
  const auto file = [&](const char* name, const std::string& path) {
    dds_qset_prop(q, name, ("file:" + path).c_str());
  };
  file("dds.sec.auth.identity_ca", sc.identity_ca);
  file("dds.sec.auth.identity_certificate", sc.identity_certificate);
  file("dds.sec.auth.private_key", sc.private_key);
  file("dds.sec.access.permissions_ca", sc.permissions_ca);
  file("dds.sec.access.governance", sc.governance);
  file("dds.sec.access.permissions", sc.permissions);
  return q;
#endif
}

class CycloneParticipant final : public driver::ParticipantDriver {
 public:
  CycloneParticipant(int domain_id, const ParticipantConfig& config) : domain_id_(domain_id) {
    // Port mapping 7400 + 250·d + ... must stay below 65536 (the same on both vendors).
    if (domain_id < 0 || domain_id > 232)
      throw std::invalid_argument("Cyclone DDS: domain id " + std::to_string(domain_id) + " not in [0, 232]");
    if (config.security.enabled() && *config.security.missing())
      throw std::invalid_argument(std::string("Cyclone DDS driver: DDS Security needs ") + config.security.missing());
    if (!config.properties.empty())
      throw std::invalid_argument("Cyclone DDS driver: participant property '" + config.properties.front().first +
                                  "' is not supported");
    const TransportConfig& transport = config.transport;
    const char* uri = std::getenv("CYCLONEDDS_URI");
    const bool user = transport.honour_user_config && uri != nullptr && *uri != '\0';
    if (user) {
      static std::once_flag warned;
      std::call_once(warned, [&] {
        spdlog::warn("dds[cyclone]: CYCLONEDDS_URI is set ('{}'): using it instead of dcalnet's "
                     "transport settings (traffic may leave loopback)", uri);
      });
    } else {
      DomainRegistry::instance().acquire(domain_id, cyclone_config(transport));
      owns_domain_ref_ = true;
    }
    // Also under a user's CYCLONEDDS_URI: whether that file batches or not, flushing is then
    // harmless (a writer with nothing queued sends nothing) and a batching one needs it.
    if (transport.write_batch_ms > 0)
      flusher_ = std::make_unique<Flusher>(std::chrono::milliseconds(transport.write_batch_ms));
    dds_qos_t* pq = config.security.enabled() ? security_qos(config.security) : nullptr;
    pp_ = dds_create_participant(static_cast<dds_domainid_t>(domain_id), pq, nullptr);
    if (pq) dds_delete_qos(pq);
    if (pp_ < 0) {
      const dds_return_t rc = pp_;
      if (owns_domain_ref_) DomainRegistry::instance().release(domain_id);
      fail("dds_create_participant(domain " + std::to_string(domain_id) + ")" +
               (config.security.enabled() ? " with DDS Security (identity " + config.security.identity_certificate +
                                                ": not valid, or its permissions do not grant this domain)"
                                          : std::string()),
           rc);
    }
  }
  ~CycloneParticipant() override {
    flusher_.reset();  // (its writers are gone: the contract destroys them first)
    dds_delete(pp_);  // also deletes any entity still alive (their own delete is then a no-op)
    if (owns_domain_ref_) DomainRegistry::instance().release(domain_id_);
  }
  CycloneParticipant(const CycloneParticipant&) = delete;
  CycloneParticipant& operator=(const CycloneParticipant&) = delete;

  Backend backend() const override { return Backend::Cyclone; }
  int domain_id() const override { return domain_id_; }
  std::unique_ptr<driver::WriterDriver> create_writer(const TypeInfo& type, const std::string& topic,
                                                      const QosProfile& qos, driver::Listener& l) override {
    return std::make_unique<CycloneWriter>(pp_, type, topic, qos, l, flusher_.get());
  }
  std::unique_ptr<driver::ReaderDriver> create_reader(const TypeInfo& type, const std::string& topic,
                                                      const QosProfile& qos, driver::Listener& l) override {
    return std::make_unique<CycloneReader>(pp_, type, topic, qos, l);
  }

 private:
  int domain_id_;
  bool owns_domain_ref_ = false;
  dds_entity_t pp_ = 0;
  std::unique_ptr<Flusher> flusher_;
};

}  // namespace
}  // namespace dcalnet::dds::cyclone

namespace dcalnet::dds::detail {

std::unique_ptr<driver::ParticipantDriver> make_cyclone_driver(int domain_id, const ParticipantConfig& c) {
  return std::make_unique<cyclone::CycloneParticipant>(domain_id, c);
}

}  // namespace dcalnet::dds::detail
