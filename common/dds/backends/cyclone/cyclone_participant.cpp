// Cyclone DDS 0.10 backend (C API) of the vendor-neutral adapter (dds/participant.hpp).
//
// Participant: a DDS domain created in-process from an inline XML configuration built from the
//   TransportConfig (loopback only by default: NetworkInterface lo, no multicast, unicast peer
//   127.0.0.1, as shared/ENVIRONMENT.md found to keep every datagram on loopback). If the user set
//   CYCLONEDDS_URI and TransportConfig::honour_user_config, the domain is Cyclone's own, configured
//   from that URI, and a warning is logged once per process.
// Writer<T>/Reader<T>: one Cyclone topic + writer/reader per object, QoS mapped as in qos.hpp's
//   table (entity name = profile name, read back by effective_qos()). Conversion to the idlc
//   types aliases the domain struct's memory on write and deserializes into one sample kept per
//   reader (sequence/string buffers reused) on take, so the adapter adds no allocation on the
//   1 kHz path (Cyclone's own serializer still allocates its serdata per sample).
//   Every status event is forwarded as dds::Event from Cyclone's listener thread; events that
//   arrive before on_event() is called are queued (up to kMaxPendingEvents) and replayed to the
//   first handler, so "matched" or "incompatible QoS" raised during creation is not lost.
//   on_data() first drains samples already received, then is called from the listener.
// Handlers must not call on_event()/on_data()/take() of the same entity (they run under its lock).
#include <dds/dds.h>

#include <spdlog/spdlog.h>

#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "dcalnet.h"  // idlc output of idl/dcalnet.idl (this target's private include dir)
#include "dds/backend_factories.hpp"
#include "dds/wire.hpp"

namespace dcalnet::dds::detail {
namespace {

constexpr dds_duration_t kInfinity = std::numeric_limits<dds_duration_t>::max();  // DDS_INFINITY
constexpr std::size_t kMaxPendingEvents = 64;
constexpr auto kPollPeriod = std::chrono::milliseconds(2);

std::string retcode(dds_return_t rc) { return std::string(dds_strretcode(rc)) + " (" + std::to_string(rc) + ")"; }

[[noreturn]] void fail(const std::string& what, dds_return_t rc) {
  throw std::runtime_error("Cyclone DDS: " + what + ": " + retcode(rc));
}

/// Logs the first few occurrences of a recurring error, then one in every 1000: a failing 1 kHz
/// writer must not flood the log.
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

// --- conversions between domain structs and idlc types -------------------------------------------
// Writes alias the domain struct (sequences with _release = false, strings via c_str()): dds_write
// only reads the sample. Reads copy out of the reader's persistent sample.

template <class V>
dds_sequence_double alias(const V& v) {
  dds_sequence_double s{};
  s._maximum = s._length = static_cast<uint32_t>(v.size());
  s._buffer = const_cast<double*>(v.data());
  s._release = false;
  return s;
}
dds_sequence_double alias(const std::vector<double>& v) {
  dds_sequence_double s{};
  s._maximum = s._length = static_cast<uint32_t>(v.size());
  s._buffer = const_cast<double*>(v.data());
  s._release = false;
  return s;
}
char* alias(const std::string& s) { return const_cast<char*>(s.c_str()); }

template <class V>
bool get(V& out, const dds_sequence_double& s) { return wire::assign(out, s._buffer, s._length); }
void get(std::string& out, const char* s) { out.assign(s != nullptr ? s : ""); }

struct Scratch {
  wire::FlatRows flat;  // table chunks only
};

template <class T>
struct Conv;

template <>
struct Conv<JointStateMsg> {
  using C = dcalnet_msg_JointState;
  static constexpr const dds_topic_descriptor_t* desc = &dcalnet_msg_JointState_desc;
  static const char* to_c(const JointStateMsg& m, C& c, Scratch&) {
    c.robot_id = m.robot_id;
    c.seq = m.seq;
    c.plant_time = m.plant_time;
    c.send_stamp_ns = m.send_stamp_ns;
    c.q = alias(m.q);
    c.qd = alias(m.qd);
    return nullptr;
  }
  static const char* from_c(const C& c, JointStateMsg& m) {
    m.robot_id = c.robot_id;
    m.seq = c.seq;
    m.plant_time = c.plant_time;
    m.send_stamp_ns = c.send_stamp_ns;
    if (!get(m.q, c.q) || !get(m.qd, c.qd)) return "q/qd longer than kMaxJoints";
    return nullptr;
  }
};

template <>
struct Conv<TorqueCommandMsg> {
  using C = dcalnet_msg_TorqueCommand;
  static constexpr const dds_topic_descriptor_t* desc = &dcalnet_msg_TorqueCommand_desc;
  static const char* to_c(const TorqueCommandMsg& m, C& c, Scratch&) {
    c.robot_id = m.robot_id;
    c.seq = m.seq;
    c.state_seq = m.state_seq;
    c.send_stamp_ns = m.send_stamp_ns;
    c.tau = alias(m.tau);
    c.law = alias(m.law);
    return nullptr;
  }
  static const char* from_c(const C& c, TorqueCommandMsg& m) {
    m.robot_id = c.robot_id;
    m.seq = c.seq;
    m.state_seq = c.state_seq;
    m.send_stamp_ns = c.send_stamp_ns;
    if (!get(m.tau, c.tau)) return "tau longer than kMaxJoints";
    get(m.law, c.law);
    return nullptr;
  }
};

template <>
struct Conv<TableChunkMsg> {
  using C = dcalnet_msg_DcalTableChunk;
  static constexpr const dds_topic_descriptor_t* desc = &dcalnet_msg_DcalTableChunk_desc;
  static const char* to_c(const TableChunkMsg& m, C& c, Scratch& s) {
    if (m.rows.size() > std::numeric_limits<uint32_t>::max()) return "more than 2^32 rows";
    if (const char* why = wire::flatten(m, s.flat)) return why;
    c.table_id = m.table_id;
    c.version = m.version;
    c.first_row = m.first_row;
    c.total_rows = m.total_rows;
    c.row_period = m.row_period;
    c.n = m.n;
    c.r = m.r;
    c.row_count = static_cast<uint32_t>(m.rows.size());
    c.xd = alias(s.flat.xd);
    c.vd = alias(s.flat.vd);
    c.ad = alias(s.flat.ad);
    c.wd = alias(s.flat.wd);
    return nullptr;
  }
  static const char* from_c(const C& c, TableChunkMsg& m) {
    m.table_id = c.table_id;
    m.version = c.version;
    m.first_row = c.first_row;
    m.total_rows = c.total_rows;
    m.row_period = c.row_period;
    m.n = c.n;
    m.r = c.r;
    return wire::unflatten(c.row_count, c.xd._buffer, c.xd._length, c.vd._buffer, c.vd._length,
                           c.ad._buffer, c.ad._length, c.wd._buffer, c.wd._length, m);
  }
};

template <>
struct Conv<ParamEstimateMsg> {
  using C = dcalnet_msg_ParameterEstimate;
  static constexpr const dds_topic_descriptor_t* desc = &dcalnet_msg_ParameterEstimate_desc;
  static const char* to_c(const ParamEstimateMsg& m, C& c, Scratch&) {
    c.robot_id = m.robot_id;
    c.seq = m.seq;
    c.t = m.t;
    c.theta_hat = alias(m.theta_hat);
    c.law = alias(m.law);
    return nullptr;
  }
  static const char* from_c(const C& c, ParamEstimateMsg& m) {
    m.robot_id = c.robot_id;
    m.seq = c.seq;
    m.t = c.t;
    if (!get(m.theta_hat, c.theta_hat)) return "theta_hat longer than kMaxParams";
    get(m.law, c.law);
    return nullptr;
  }
};

template <>
struct Conv<PlantTruthMsg> {
  using C = dcalnet_msg_PlantTruth;
  static constexpr const dds_topic_descriptor_t* desc = &dcalnet_msg_PlantTruth_desc;
  static const char* to_c(const PlantTruthMsg& m, C& c, Scratch&) {
    c.robot_id = m.robot_id;
    c.seq = m.seq;
    c.t = m.t;
    c.theta = alias(m.theta);
    c.payload_mass = m.payload_mass;
    c.q = alias(m.q);
    c.qd = alias(m.qd);
    return nullptr;
  }
  static const char* from_c(const C& c, PlantTruthMsg& m) {
    m.robot_id = c.robot_id;
    m.seq = c.seq;
    m.t = c.t;
    m.payload_mass = c.payload_mass;
    if (!get(m.theta, c.theta)) return "theta longer than kMaxParams";
    if (!get(m.q, c.q) || !get(m.qd, c.qd)) return "q/qd longer than kMaxJoints";
    return nullptr;
  }
};

template <>
struct Conv<AdaptationStatusMsg> {
  using C = dcalnet_msg_AdaptationStatus;
  static constexpr const dds_topic_descriptor_t* desc = &dcalnet_msg_AdaptationStatus_desc;
  static const char* to_c(const AdaptationStatusMsg& m, C& c, Scratch&) {
    c.robot_id = m.robot_id;
    c.t = m.t;
    c.lyapunov_v = m.lyapunov_v;
    c.theta_error_norm = m.theta_error_norm;
    c.pe_index = m.pe_index;
    c.drift = m.drift;
    c.alarms = m.alarms;
    c.alarm_text = alias(m.alarm_text);
    return nullptr;
  }
  static const char* from_c(const C& c, AdaptationStatusMsg& m) {
    m.robot_id = c.robot_id;
    m.t = c.t;
    m.lyapunov_v = c.lyapunov_v;
    m.theta_error_norm = c.theta_error_norm;
    m.pe_index = c.pe_index;
    m.drift = c.drift;
    m.alarms = c.alarms;
    get(m.alarm_text, c.alarm_text);
    return nullptr;
  }
};

template <>
struct Conv<LinkStatsMsg> {
  using C = dcalnet_msg_LinkStatistics;
  static constexpr const dds_topic_descriptor_t* desc = &dcalnet_msg_LinkStatistics_desc;
  static const char* to_c(const LinkStatsMsg& m, C& c, Scratch&) {
    c.link = alias(m.link);
    c.delivered = m.delivered;
    c.lost = m.lost;
    c.duplicated = m.duplicated;
    c.reordered = m.reordered;
    c.latency_p50_us = m.latency_p50_us;
    c.latency_p90_us = m.latency_p90_us;
    c.latency_p99_us = m.latency_p99_us;
    c.latency_max_us = m.latency_max_us;
    return nullptr;
  }
  static const char* from_c(const C& c, LinkStatsMsg& m) {
    get(m.link, c.link);
    m.delivered = c.delivered;
    m.lost = c.lost;
    m.duplicated = c.duplicated;
    m.reordered = c.reordered;
    m.latency_p50_us = c.latency_p50_us;
    m.latency_p90_us = c.latency_p90_us;
    m.latency_p99_us = c.latency_p99_us;
    m.latency_max_us = c.latency_max_us;
    return nullptr;
  }
};

template <>
struct Conv<HeartbeatMsg> {
  using C = dcalnet_msg_Heartbeat;
  static constexpr const dds_topic_descriptor_t* desc = &dcalnet_msg_Heartbeat_desc;
  static const char* to_c(const HeartbeatMsg& m, C& c, Scratch&) {
    c.service = alias(m.service);
    c.pid = m.pid;
    c.state = wire::to_octet(m.state);
    c.t = m.t;
    c.counter = m.counter;
    c.detail = alias(m.detail);
    return nullptr;
  }
  static const char* from_c(const C& c, HeartbeatMsg& m) {
    const auto state = wire::service_state_from_octet(c.state);
    if (!state) return "state octet is not a ServiceState";
    get(m.service, c.service);
    m.pid = c.pid;
    m.state = *state;
    m.t = c.t;
    m.counter = c.counter;
    get(m.detail, c.detail);
    return nullptr;
  }
};

template <>
struct Conv<ExperimentControlMsg> {
  using C = dcalnet_msg_ExperimentControl;
  static constexpr const dds_topic_descriptor_t* desc = &dcalnet_msg_ExperimentControl_desc;
  static const char* to_c(const ExperimentControlMsg& m, C& c, Scratch&) {
    c.experiment_id = m.experiment_id;
    c.command = wire::to_octet(m.command);
    c.scenario = alias(m.scenario);
    c.law = alias(m.law);
    c.seed = m.seed;
    return nullptr;
  }
  static const char* from_c(const C& c, ExperimentControlMsg& m) {
    const auto cmd = wire::experiment_command_from_octet(c.command);
    if (!cmd) return "command octet is not an ExperimentCommand";
    m.experiment_id = c.experiment_id;
    m.command = *cmd;
    get(m.scenario, c.scenario);
    get(m.law, c.law);
    m.seed = c.seed;
    return nullptr;
  }
};

// --- entities ------------------------------------------------------------------------------------

/// Status events of one entity, queued until the first handler is installed.
class EventSink {
 public:
  void emit(Event e) {
    std::lock_guard lock(m_);
    if (handler_) {
      try {
        handler_(e);
      } catch (const std::exception& ex) {
        spdlog::error("dds[cyclone]: event handler threw: {}", ex.what());
      }
    } else if (pending_.size() < kMaxPendingEvents) {
      pending_.push_back(std::move(e));
    }
  }
  void set(EventHandler h) {
    std::lock_guard lock(m_);
    handler_ = std::move(h);
    if (!handler_) return;
    for (const Event& e : pending_) handler_(e);
    pending_.clear();
  }

 private:
  std::mutex m_;
  EventHandler handler_;
  std::vector<Event> pending_;
};

/// Owns a topic + writer/reader pair of handles; deleting the entity waits for its listener
/// callbacks to finish, so the object they point to can go right after.
class Entities {
 public:
  Entities(dds_entity_t participant, const dds_topic_descriptor_t* desc, const std::string& topic)
      : topic_name_(topic) {
    topic_ = dds_create_topic(participant, desc, topic.c_str(), nullptr, nullptr);
    if (topic_ < 0) fail("dds_create_topic('" + topic + "', " + desc->m_typename + ")", topic_);
  }
  ~Entities() {
    if (entity_ > 0) dds_delete(entity_);
    if (topic_ > 0) dds_delete(topic_);
  }
  Entities(const Entities&) = delete;
  Entities& operator=(const Entities&) = delete;

  dds_entity_t topic_ = 0;
  dds_entity_t entity_ = 0;
  std::string topic_name_;
};

bool poll_until(std::chrono::milliseconds timeout, const auto& done) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    if (done()) return true;
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(kPollPeriod);
  }
}

template <class T>
class CycloneWriter final : public Writer<T> {
  using Cv = Conv<T>;

 public:
  CycloneWriter(dds_entity_t participant, const std::string& topic, const QosProfile& qos)
      : e_(participant, Cv::desc, topic) {
    validate(qos, "writer on '" + topic + "'");
    const CQos q(qos);
    dds_listener_t* l = dds_create_listener(this);
    dds_lset_publication_matched(l, &CycloneWriter::on_matched);
    dds_lset_offered_incompatible_qos(l, &CycloneWriter::on_incompatible);
    dds_lset_offered_deadline_missed(l, &CycloneWriter::on_deadline);
    dds_lset_liveliness_lost(l, &CycloneWriter::on_liveliness_lost);
    e_.entity_ = dds_create_writer(participant, e_.topic_, q.get(), l);
    dds_delete_listener(l);
    if (e_.entity_ < 0)
      fail("dds_create_writer('" + topic + "', profile '" + qos.name + "')", e_.entity_);
  }

  bool write(const T& sample) override {
    typename Cv::C c{};
    dds_return_t rc = DDS_RETCODE_OK;
    {
      std::unique_lock lock(scratch_m_, std::defer_lock);
      if constexpr (std::is_same_v<T, TableChunkMsg>) lock.lock();  // only tables use scratch
      if (const char* why = Cv::to_c(sample, c, scratch_)) {
        if (errors_.allow())
          spdlog::error("dds[cyclone]: not writing a bad sample to '{}': {} ({} so far)",
                        e_.topic_name_, why, errors_.count());
        return false;
      }
      rc = dds_write(e_.entity_, &c);
    }
    if (rc < 0) {
      if (errors_.allow())
        spdlog::error("dds[cyclone]: dds_write to '{}' failed: {} ({} failures so far)",
                      e_.topic_name_, retcode(rc), errors_.count());
      return false;
    }
    return true;
  }

  int matched_readers() const override {
    dds_publication_matched_status_t st{};
    if (dds_get_publication_matched_status(e_.entity_, &st) < 0) return 0;
    return static_cast<int>(st.current_count);
  }
  bool wait_for_readers(int n, std::chrono::milliseconds timeout) const override {
    return poll_until(timeout, [&] { return matched_readers() >= n; });
  }
  void on_event(EventHandler handler) override { events_.set(std::move(handler)); }
  QosProfile effective_qos() const override { return read_qos(e_.entity_); }
  bool wait_for_acknowledgments(std::chrono::milliseconds timeout) override {
    return dds_wait_for_acks(e_.entity_, static_cast<dds_duration_t>(timeout.count()) * 1'000'000) ==
           DDS_RETCODE_OK;
  }

 private:
  static CycloneWriter* self(void* arg) { return static_cast<CycloneWriter*>(arg); }
  static void on_matched(dds_entity_t, const dds_publication_matched_status_t st, void* arg) {
    self(arg)->events_.emit({Event::Kind::PublicationMatched, static_cast<int>(st.current_count), {}});
  }
  static void on_incompatible(dds_entity_t, const dds_offered_incompatible_qos_status_t st, void* arg) {
    self(arg)->events_.emit({Event::Kind::OfferedIncompatibleQos, static_cast<int>(st.total_count),
                             policy_name(st.last_policy_id)});
  }
  static void on_deadline(dds_entity_t, const dds_offered_deadline_missed_status_t st, void* arg) {
    self(arg)->events_.emit({Event::Kind::OfferedDeadlineMissed, static_cast<int>(st.total_count), {}});
  }
  static void on_liveliness_lost(dds_entity_t, const dds_liveliness_lost_status_t st, void* arg) {
    self(arg)->events_.emit({Event::Kind::LivelinessLost, static_cast<int>(st.total_count), {}});
  }

  // Declared first so it is destroyed last: the entity is deleted in e_'s destructor.
  EventSink events_;
  std::mutex scratch_m_;
  Scratch scratch_;
  RateLimit errors_;
  Entities e_;
};

template <class T>
class CycloneReader final : public Reader<T> {
  using Cv = Conv<T>;

 public:
  CycloneReader(dds_entity_t participant, const std::string& topic, const QosProfile& qos)
      : e_(participant, Cv::desc, topic) {
    validate(qos, "reader on '" + topic + "'");
    const CQos q(qos);
    dds_listener_t* l = dds_create_listener(this);
    dds_lset_data_available(l, &CycloneReader::on_data_available);
    dds_lset_subscription_matched(l, &CycloneReader::on_matched);
    dds_lset_requested_incompatible_qos(l, &CycloneReader::on_incompatible);
    dds_lset_requested_deadline_missed(l, &CycloneReader::on_deadline);
    dds_lset_liveliness_changed(l, &CycloneReader::on_liveliness);
    dds_lset_sample_lost(l, &CycloneReader::on_sample_lost);
    e_.entity_ = dds_create_reader(participant, e_.topic_, q.get(), l);
    dds_delete_listener(l);
    if (e_.entity_ < 0)
      fail("dds_create_reader('" + topic + "', profile '" + qos.name + "')", e_.entity_);
  }
  ~CycloneReader() override {
    // Stop callbacks before freeing the sample they deserialize into.
    if (e_.entity_ > 0) {
      dds_delete(e_.entity_);
      e_.entity_ = 0;
    }
    dds_sample_free(&sample_, Cv::desc, DDS_FREE_CONTENTS);
  }

  bool take(T& out) override {
    std::lock_guard lock(m_);
    return take_locked(out);
  }
  void on_data(std::function<void(const T&)> handler) override {
    std::lock_guard lock(m_);
    handler_ = std::move(handler);
    drain_locked();  // samples that arrived before the handler
  }
  int matched_writers() const override {
    dds_subscription_matched_status_t st{};
    if (dds_get_subscription_matched_status(e_.entity_, &st) < 0) return 0;
    return static_cast<int>(st.current_count);
  }
  bool wait_for_writers(int n, std::chrono::milliseconds timeout) const override {
    return poll_until(timeout, [&] { return matched_writers() >= n; });
  }
  void on_event(EventHandler handler) override { events_.set(std::move(handler)); }
  QosProfile effective_qos() const override { return read_qos(e_.entity_); }

 private:
  // Takes one valid sample (skipping dispose/unregister notifications and malformed samples).
  bool take_locked(T& out) {
    for (;;) {
      void* buf[1] = {&sample_};
      dds_sample_info_t info{};
      const dds_return_t n = dds_take(e_.entity_, buf, &info, 1, 1);
      if (n < 0) {
        if (errors_.allow())
          spdlog::error("dds[cyclone]: dds_take on '{}' failed: {}", e_.topic_name_, retcode(n));
        return false;
      }
      if (n == 0) return false;
      if (!info.valid_data) continue;
      if (const char* why = Cv::from_c(sample_, out)) {
        if (errors_.allow())
          spdlog::error("dds[cyclone]: dropped a malformed sample on '{}': {} ({} so far)",
                        e_.topic_name_, why, errors_.count());
        continue;
      }
      return true;
    }
  }
  void drain_locked() {
    if (!handler_) return;
    while (take_locked(msg_)) {
      try {
        handler_(msg_);
      } catch (const std::exception& ex) {
        if (errors_.allow())
          spdlog::error("dds[cyclone]: data handler on '{}' threw: {}", e_.topic_name_, ex.what());
      }
    }
  }

  static CycloneReader* self(void* arg) { return static_cast<CycloneReader*>(arg); }
  static void on_data_available(dds_entity_t, void* arg) {
    CycloneReader* r = self(arg);
    std::lock_guard lock(r->m_);
    r->drain_locked();  // without a handler the samples stay for take()
  }
  static void on_matched(dds_entity_t, const dds_subscription_matched_status_t st, void* arg) {
    self(arg)->events_.emit({Event::Kind::SubscriptionMatched, static_cast<int>(st.current_count), {}});
  }
  static void on_incompatible(dds_entity_t, const dds_requested_incompatible_qos_status_t st, void* arg) {
    self(arg)->events_.emit({Event::Kind::RequestedIncompatibleQos, static_cast<int>(st.total_count),
                             policy_name(st.last_policy_id)});
  }
  static void on_deadline(dds_entity_t, const dds_requested_deadline_missed_status_t st, void* arg) {
    self(arg)->events_.emit({Event::Kind::RequestedDeadlineMissed, static_cast<int>(st.total_count), {}});
  }
  static void on_liveliness(dds_entity_t, const dds_liveliness_changed_status_t st, void* arg) {
    self(arg)->events_.emit({Event::Kind::LivelinessChanged, static_cast<int>(st.alive_count), {}});
  }
  static void on_sample_lost(dds_entity_t, const dds_sample_lost_status_t st, void* arg) {
    self(arg)->events_.emit({Event::Kind::SampleLost, static_cast<int>(st.total_count), {}});
  }

  EventSink events_;
  std::mutex m_;
  std::function<void(const T&)> handler_;
  typename Cv::C sample_{};  // deserialization target, buffers reused between takes
  T msg_;                    // listener-side conversion target
  RateLimit errors_;
  Entities e_;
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
       "<MaxQueuedRexmitMessages>5000</MaxQueuedRexmitMessages></Internal>";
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

class CycloneParticipant final : public Participant {
 public:
  CycloneParticipant(int domain_id, const TransportConfig& transport) : domain_id_(domain_id) {
    // Port mapping 7400 + 250·d + ... must stay below 65536 (the same on both vendors).
    if (domain_id < 0 || domain_id > 232)
      throw std::invalid_argument("Cyclone DDS: domain id " + std::to_string(domain_id) +
                                  " not in [0, 232]");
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
    pp_ = dds_create_participant(static_cast<dds_domainid_t>(domain_id), nullptr, nullptr);
    if (pp_ < 0) {
      const dds_return_t rc = pp_;
      if (owns_domain_ref_) DomainRegistry::instance().release(domain_id);
      fail("dds_create_participant(domain " + std::to_string(domain_id) + ")", rc);
    }
  }
  ~CycloneParticipant() override {
    dds_delete(pp_);  // also deletes any writer/reader still alive (their own delete is then a no-op)
    if (owns_domain_ref_) DomainRegistry::instance().release(domain_id_);
  }
  CycloneParticipant(const CycloneParticipant&) = delete;
  CycloneParticipant& operator=(const CycloneParticipant&) = delete;

  Backend backend() const override { return Backend::Cyclone; }
  int domain_id() const override { return domain_id_; }

 protected:
#define DCALNET_CYCLONE_FACTORIES(T)                                                          \
  std::unique_ptr<Writer<T>> make_writer(TypeTag<T>, const std::string& topic,                \
                                         const QosProfile& qos) override {                    \
    return std::make_unique<CycloneWriter<T>>(pp_, topic, qos);                              \
  }                                                                                           \
  std::unique_ptr<Reader<T>> make_reader(TypeTag<T>, const std::string& topic,                \
                                         const QosProfile& qos) override {                    \
    return std::make_unique<CycloneReader<T>>(pp_, topic, qos);                              \
  }
  DCALNET_DDS_TOPIC_TYPES(DCALNET_CYCLONE_FACTORIES)
#undef DCALNET_CYCLONE_FACTORIES

 private:
  int domain_id_;
  bool owns_domain_ref_ = false;
  dds_entity_t pp_ = 0;
};

}  // namespace

std::unique_ptr<Participant> make_cyclone_participant(int domain_id, const TransportConfig& t) {
  return std::make_unique<CycloneParticipant>(domain_id, t);
}

}  // namespace dcalnet::dds::detail
