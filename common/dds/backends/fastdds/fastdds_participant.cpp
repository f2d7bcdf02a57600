// Fast DDS 2.9 backend: participant from TransportConfig, one writer and one reader per topic type,
// status events, QoS read-back. Every Fast DDS header stays inside this folder.
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include "dds/backend_factories.hpp"
#include "fastdds_convert.hpp"
#include "fastdds_qos.hpp"
#include "fastdds_shm.hpp"

namespace dcalnet::dds::fastdds {
namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;
using eprosima::fastrtps::types::ReturnCode_t;

// SHM files younger than this are never removed: a participant being created right now may not
// have locked them yet. At exit ours are older than the short bound (created with the participant).
constexpr auto kShmMinAgeAtStart = std::chrono::milliseconds(2000);
constexpr auto kShmMinAgeAtExit = std::chrono::milliseconds(100);

// Logs the first few failures, then every 1000th: a failing 1 kHz loop must not flood the log.
class Throttle {
 public:
  bool pass() {
    const auto k = n_.fetch_add(1, std::memory_order_relaxed);
    return k < 5 || k % 1000 == 0;
  }
  std::uint64_t count() const { return n_.load(std::memory_order_relaxed); }

 private:
  std::atomic<std::uint64_t> n_{0};
};

Locator_t udp_locator(const std::string& address, const char* what) {
  Locator_t loc;  // port 0: Fast DDS fills in the well-known ports of the domain
  if (!IPLocator::isIPv4(address) || !IPLocator::setIPv4(loc, address)) {
    throw std::invalid_argument("Fast DDS backend: " + std::string(what) + " '" + address +
                                "' is not an IPv4 address");
  }
  return loc;
}

// The participant's whole transport, from dcalnet's TransportConfig (ENVIRONMENT.md: this keeps
// every byte on loopback with the default config): no builtin transports, one UDPv4 transport
// whitelisted to the interface addresses, unicast discovery to the peers, optional SHM.
void configure_transport(fdds::DomainParticipantQos& pq, const TransportConfig& t, int domain_id) {
  if (t.interface_addresses.empty()) {
    // An empty whitelist means "every interface" to Fast DDS.
    throw std::invalid_argument("Fast DDS backend: transport has no interface_addresses");
  }
  if (t.max_participants_per_host < 1) {
    throw std::invalid_argument("Fast DDS backend: max_participants_per_host must be >= 1");
  }
  pq.transport().use_builtin_transports = false;
  pq.transport().user_transports.clear();
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList = t.interface_addresses;
  udp->maxInitialPeersRange = static_cast<std::uint32_t>(t.max_participants_per_host);
  pq.transport().user_transports.push_back(udp);
  if (t.shared_memory) {
    pq.transport().user_transports.push_back(
        std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
  }

  auto& builtin = pq.wire_protocol().builtin;
  builtin.initialPeersList.clear();
  builtin.metatrafficUnicastLocatorList.clear();
  builtin.metatrafficMulticastLocatorList.clear();
  pq.wire_protocol().default_unicast_locator_list.clear();
  pq.wire_protocol().default_multicast_locator_list.clear();
  for (const auto& peer : t.peers) builtin.initialPeersList.push_back(udp_locator(peer, "peer"));
  for (const auto& a : t.interface_addresses) {
    builtin.metatrafficUnicastLocatorList.push_back(udp_locator(a, "interface address"));
    // With SHM on, leave user-data locators to the transports (SHM + the whitelisted UDP ones):
    // an explicit UDP-only list would keep SHM from ever carrying data.
    if (!t.shared_memory) {
      pq.wire_protocol().default_unicast_locator_list.push_back(udp_locator(a, "interface address"));
    }
  }
  if (t.multicast) {
    Locator_t mc = udp_locator("239.255.0.1", "multicast group");
    mc.port = pq.wire_protocol().port.getMulticastPort(static_cast<std::uint32_t>(domain_id));
    builtin.metatrafficMulticastLocatorList.push_back(mc);
    builtin.initialPeersList.push_back(mc);
  }
}

// Shared by a participant and all its entities, so that destroying them in any order is safe. The
// listener states of destroyed entities are kept until the DomainParticipant is gone: Fast DDS may
// still be inside a callback while an entity is being deleted.
struct Core {
  fdds::DomainParticipant* participant = nullptr;
  fdds::Publisher* publisher = nullptr;
  fdds::Subscriber* subscriber = nullptr;
  int domain_id = 0;
  bool user_config = false;  ///< the user's XML profile governs defaults
  bool shm = false;          ///< we configured the SHM transport: clean its files

  struct TopicRef {
    fdds::Topic* topic = nullptr;
    std::string type_name;
    int refs = 0;
  };
  std::mutex m;
  std::map<std::string, TopicRef> topics;
  std::vector<std::shared_ptr<void>> listener_states;

  Core() = default;
  Core(const Core&) = delete;
  Core& operator=(const Core&) = delete;

  ~Core() {
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    if (participant != nullptr) {
      participant->delete_contained_entities();
      if (factory->delete_participant(participant) != ReturnCode_t::RETCODE_OK) {
        spdlog::error("Fast DDS: delete_participant failed on domain {}", domain_id);
      }
    }
    listener_states.clear();
    // Our SHM segments are unlocked now; remove them and any a crashed process left.
    if (shm) clean_unused_shm(kShmMinAgeAtExit);
  }

  void keep(std::shared_ptr<void> state) {
    std::lock_guard lk(m);
    listener_states.push_back(std::move(state));
  }

  template <class T>
  fdds::Topic* acquire_topic(const std::string& name) {
    std::lock_guard lk(m);
    fdds::TypeSupport type(new typename FastType<T>::pubsub());
    const std::string type_name = type.get_type_name();
    if (auto it = topics.find(name); it != topics.end()) {
      if (it->second.type_name != type_name) {
        throw std::invalid_argument("Fast DDS backend: topic '" + name + "' already carries " +
                                    it->second.type_name + ", not " + type_name);
      }
      ++it->second.refs;
      return it->second.topic;
    }
    if (participant->find_type(type_name).empty() &&
        participant->register_type(type) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("Fast DDS backend: cannot register type " + type_name);
    }
    const fdds::TopicQos& tq =
        user_config ? participant->get_default_topic_qos() : fdds::TOPIC_QOS_DEFAULT;
    fdds::Topic* topic = participant->create_topic(name, type_name, tq);
    if (topic == nullptr) {
      throw std::runtime_error("Fast DDS backend: cannot create topic '" + name + "'");
    }
    topics.emplace(name, TopicRef{topic, type_name, 1});
    return topic;
  }

  void release_topic(const std::string& name) {
    std::lock_guard lk(m);
    auto it = topics.find(name);
    if (it == topics.end() || --it->second.refs > 0) return;
    participant->delete_topic(it->second.topic);
    topics.erase(it);
  }
};

// Status events and matched counts common to a writer's and a reader's listener state.
// Events raised before on_event() installed a handler (Fast DDS matches, and finds incompatible
// QoS, inside create_datareader/create_datawriter already) are kept and replayed to the handler.
//
// Lock order: Fast DDS calls listeners with the entity's own lock held, and a listener takes cb_m.
// So no other thread may call into Fast DDS while holding cb_m — or call a user handler under it
// that might (on_event/on_data hand over earlier events/samples without cb_m held).
struct EventSink {
  static constexpr std::size_t kMaxPending = 32;

  std::mutex cb_m;  ///< held while a listener-thread handler runs, so closing waits for it
  EventHandler handler;
  std::vector<Event> pending;
  bool replaying = false;  ///< on_event() is handing `pending` over from the caller's thread
  bool closed = false;

  std::mutex match_m;
  std::condition_variable match_cv;
  int matched = 0;

  void emit(Event::Kind kind, int count, std::string policy = {}) {
    std::lock_guard lk(cb_m);
    if (closed) return;
    if (handler && !replaying) {
      handler(Event{kind, count, std::move(policy)});
    } else if (pending.size() < kMaxPending) {
      pending.push_back(Event{kind, count, std::move(policy)});
    }
  }
  void set_handler(EventHandler h) {
    EventHandler local;
    std::vector<Event> batch;
    {
      std::lock_guard lk(cb_m);
      handler = std::move(h);
      if (!handler || pending.empty()) return;
      replaying = true;  // listeners queue meanwhile: events stay in order
    }
    for (;;) {
      {
        std::lock_guard lk(cb_m);
        if (closed || pending.empty()) {
          replaying = false;
          return;
        }
        batch.swap(pending);
        local = handler;
      }
      for (const Event& e : batch) local(e);
      batch.clear();
    }
  }
  void set_matched(int n) {
    {
      std::lock_guard lk(match_m);
      matched = n;
    }
    match_cv.notify_all();
  }
  bool wait_matched(int n, std::chrono::milliseconds timeout) {
    std::unique_lock lk(match_m);
    return match_cv.wait_for(lk, timeout, [&] { return matched >= n; });
  }
  void close() {
    std::lock_guard lk(cb_m);
    closed = true;
    handler = nullptr;
    pending.clear();
  }
};

template <class T>
class FastWriter final : public Writer<T> {
  struct State final : fdds::DataWriterListener, EventSink {
    void on_publication_matched(fdds::DataWriter*,
                                const fdds::PublicationMatchedStatus& s) override {
      set_matched(s.current_count);
      emit(Event::Kind::PublicationMatched, s.current_count);
    }
    void on_offered_deadline_missed(fdds::DataWriter*,
                                    const fdds::OfferedDeadlineMissedStatus& s) override {
      emit(Event::Kind::OfferedDeadlineMissed, static_cast<int>(s.total_count));
    }
    void on_offered_incompatible_qos(fdds::DataWriter*,
                                     const fdds::OfferedIncompatibleQosStatus& s) override {
      emit(Event::Kind::OfferedIncompatibleQos, static_cast<int>(s.total_count),
           policy_name(s.last_policy_id));
    }
    void on_liveliness_lost(fdds::DataWriter*, const fdds::LivelinessLostStatus& s) override {
      emit(Event::Kind::LivelinessLost, s.total_count);
    }
  };

 public:
  FastWriter(std::shared_ptr<Core> core, std::string topic, std::string profile,
             const fdds::DataWriterQos& qos)
      : core_(std::move(core)), topic_name_(std::move(topic)), profile_(std::move(profile)),
        state_(std::make_shared<State>()) {
    core_->keep(state_);
    fdds::Topic* t = core_->acquire_topic<T>(topic_name_);
    writer_ = core_->publisher->create_datawriter(t, qos, state_.get(), fdds::StatusMask::all());
    if (writer_ == nullptr) {
      core_->release_topic(topic_name_);
      throw std::runtime_error("Fast DDS backend: cannot create a writer on '" + topic_name_ +
                               "' with QoS profile '" + profile_ + "' (see Fast DDS's log)");
    }
  }

  ~FastWriter() override {
    state_->close();
    writer_->set_listener(nullptr);
    core_->publisher->delete_datawriter(writer_);
    core_->release_topic(topic_name_);
  }

  FastWriter(const FastWriter&) = delete;
  FastWriter& operator=(const FastWriter&) = delete;

  bool write(const T& s) override {
    std::lock_guard lk(write_m_);
    if (const char* err = to_fast(s, sample_)) {
      if (errors_.pass()) spdlog::error("Fast DDS: not writing to '{}': {}", topic_name_, err);
      return false;
    }
    if (!writer_->write(&sample_)) {
      if (errors_.pass()) {
        spdlog::error("Fast DDS: write to '{}' failed (history full past max_blocking_time?), "
                      "{} failures so far", topic_name_, errors_.count());
      }
      return false;
    }
    return true;
  }

  int matched_readers() const override {
    fdds::PublicationMatchedStatus st;
    writer_->get_publication_matched_status(st);
    return st.current_count;
  }

  bool wait_for_readers(int n, std::chrono::milliseconds timeout) const override {
    return state_->wait_matched(n, timeout) || matched_readers() >= n;
  }

  void on_event(EventHandler handler) override { state_->set_handler(std::move(handler)); }

  QosProfile effective_qos() const override { return read_back(writer_->get_qos(), profile_); }

  bool wait_for_acknowledgments(std::chrono::milliseconds timeout) override {
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(timeout).count();
    const eprosima::fastrtps::Duration_t d(static_cast<std::int32_t>(ns / 1'000'000'000),
                                           static_cast<std::uint32_t>(ns % 1'000'000'000));
    return writer_->wait_for_acknowledgments(d) == ReturnCode_t::RETCODE_OK;
  }

 private:
  std::shared_ptr<Core> core_;
  std::string topic_name_, profile_;
  std::shared_ptr<State> state_;
  fdds::DataWriter* writer_ = nullptr;
  std::mutex write_m_;
  typename FastType<T>::type sample_;  ///< reused: steady-state writes do not allocate
  Throttle errors_;
};

template <class T>
class FastReader final : public Reader<T> {
  using Gen = typename FastType<T>::type;

  struct State final : fdds::DataReaderListener, EventSink {
    std::string topic;
    std::function<void(const T&)> data_handler;  ///< guarded by cb_m
    Gen sample;                                  ///< listener-side buffers, guarded by cb_m
    T msg{};
    Throttle drops;

    bool user_draining = false;  ///< on_data() is handing earlier samples over (caller's thread)
    bool missed = false;         ///< data arrived meanwhile: on_data() takes it too

    // Takes everything available and hands it to the handler (listener thread, cb_m held).
    void drain(fdds::DataReader* r) {
      fdds::SampleInfo info;
      while (r->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;  // dispose/unregister notifications
        if (const char* err = from_fast(sample, msg)) {
          if (drops.pass()) spdlog::warn("Fast DDS: dropped a sample on '{}': {}", topic, err);
          continue;
        }
        data_handler(msg);
      }
    }

    void close_data() {
      std::lock_guard lk(cb_m);
      data_handler = nullptr;
    }
    void on_data_available(fdds::DataReader* r) override {
      std::lock_guard lk(cb_m);
      if (closed || !data_handler) return;  // no handler: samples wait for take()
      if (user_draining) {
        missed = true;
        return;
      }
      drain(r);
    }
    void on_subscription_matched(fdds::DataReader*,
                                 const fdds::SubscriptionMatchedStatus& s) override {
      set_matched(s.current_count);
      emit(Event::Kind::SubscriptionMatched, s.current_count);
    }
    void on_requested_deadline_missed(fdds::DataReader*,
                                      const fdds::RequestedDeadlineMissedStatus& s) override {
      emit(Event::Kind::RequestedDeadlineMissed, static_cast<int>(s.total_count));
    }
    void on_liveliness_changed(fdds::DataReader*,
                               const fdds::LivelinessChangedStatus& s) override {
      emit(Event::Kind::LivelinessChanged, s.alive_count);
    }
    void on_requested_incompatible_qos(fdds::DataReader*,
                                       const fdds::RequestedIncompatibleQosStatus& s) override {
      emit(Event::Kind::RequestedIncompatibleQos, static_cast<int>(s.total_count),
           policy_name(s.last_policy_id));
    }
    void on_sample_lost(fdds::DataReader*, const fdds::SampleLostStatus& s) override {
      emit(Event::Kind::SampleLost, s.total_count);
    }
  };

 public:
  FastReader(std::shared_ptr<Core> core, std::string topic, std::string profile,
             const fdds::DataReaderQos& qos)
      : core_(std::move(core)), topic_name_(std::move(topic)), profile_(std::move(profile)),
        state_(std::make_shared<State>()) {
    state_->topic = topic_name_;
    core_->keep(state_);
    fdds::Topic* t = core_->acquire_topic<T>(topic_name_);
    reader_ = core_->subscriber->create_datareader(t, qos, state_.get(), fdds::StatusMask::all());
    if (reader_ == nullptr) {
      core_->release_topic(topic_name_);
      throw std::runtime_error("Fast DDS backend: cannot create a reader on '" + topic_name_ +
                               "' with QoS profile '" + profile_ + "' (see Fast DDS's log)");
    }
  }

  ~FastReader() override {
    state_->close();  // waits for a running handler; none runs after
    state_->close_data();
    reader_->set_listener(nullptr);
    core_->subscriber->delete_datareader(reader_);
    core_->release_topic(topic_name_);
  }

  FastReader(const FastReader&) = delete;
  FastReader& operator=(const FastReader&) = delete;

  bool take(T& out) override {
    std::lock_guard lk(take_m_);
    fdds::SampleInfo info;
    while (reader_->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (const char* err = from_fast(sample_, out)) {
        if (state_->drops.pass()) {
          spdlog::warn("Fast DDS: dropped a sample on '{}': {}", topic_name_, err);
        }
        continue;
      }
      return true;
    }
    return false;
  }

  // Samples that arrived before the handler was installed are handed over at once, from this
  // thread and in order (the listener leaves new ones to this loop meanwhile); later ones come
  // from Fast DDS's listener thread.
  void on_data(std::function<void(const T&)> handler) override {
    std::function<void(const T&)> local;
    {
      std::lock_guard lk(state_->cb_m);
      state_->data_handler = std::move(handler);
      if (!state_->data_handler) return;
      state_->user_draining = true;
      local = state_->data_handler;
    }
    T msg{};
    for (;;) {
      if (take(msg)) {
        local(msg);
        continue;
      }
      std::lock_guard lk(state_->cb_m);
      if (state_->missed && !state_->closed) {
        state_->missed = false;
        continue;
      }
      state_->user_draining = false;
      return;
    }
  }

  int matched_writers() const override {
    fdds::SubscriptionMatchedStatus st;
    reader_->get_subscription_matched_status(st);
    return st.current_count;
  }

  bool wait_for_writers(int n, std::chrono::milliseconds timeout) const override {
    return state_->wait_matched(n, timeout) || matched_writers() >= n;
  }

  void on_event(EventHandler handler) override { state_->set_handler(std::move(handler)); }

  QosProfile effective_qos() const override { return read_back(reader_->get_qos(), profile_); }

 private:
  std::shared_ptr<Core> core_;
  std::string topic_name_, profile_;
  std::shared_ptr<State> state_;
  fdds::DataReader* reader_ = nullptr;
  std::mutex take_m_;
  Gen sample_;  ///< polling-side buffer, guarded by take_m_
};

class FastParticipant final : public Participant {
 public:
  explicit FastParticipant(std::shared_ptr<Core> core) : core_(std::move(core)) {}

  Backend backend() const override { return Backend::FastDds; }
  int domain_id() const override { return core_->domain_id; }

 protected:
#define DCALNET_FASTDDS_FACTORIES(T)                                                        \
  std::unique_ptr<Writer<T>> make_writer(TypeTag<T>, const std::string& topic,              \
                                         const QosProfile& qos) override {                  \
    return std::make_unique<FastWriter<T>>(core_, topic, qos.name, writer_qos(qos));        \
  }                                                                                         \
  std::unique_ptr<Reader<T>> make_reader(TypeTag<T>, const std::string& topic,              \
                                         const QosProfile& qos) override {                  \
    return std::make_unique<FastReader<T>>(core_, topic, qos.name, reader_qos(qos));        \
  }
  DCALNET_DDS_TOPIC_TYPES(DCALNET_FASTDDS_FACTORIES)
#undef DCALNET_FASTDDS_FACTORIES

 private:
  // With a user profile its defaults (e.g. heartbeat periods) stay; our policies override.
  fdds::DataWriterQos writer_qos(const QosProfile& p) const {
    fdds::DataWriterQos q = core_->user_config ? core_->publisher->get_default_datawriter_qos()
                                               : fdds::DATAWRITER_QOS_DEFAULT;
    apply(p, q);
    return q;
  }
  fdds::DataReaderQos reader_qos(const QosProfile& p) const {
    fdds::DataReaderQos q = core_->user_config ? core_->subscriber->get_default_datareader_qos()
                                               : fdds::DATAREADER_QOS_DEFAULT;
    apply(p, q);
    return q;
  }

  std::shared_ptr<Core> core_;
};

}  // namespace
}  // namespace dcalnet::dds::fastdds

namespace dcalnet::dds::detail {

std::unique_ptr<Participant> make_fastdds_participant(int domain_id, const TransportConfig& t) {
  namespace fd = dcalnet::dds::fastdds;
  namespace fdds = eprosima::fastdds::dds;
  auto* factory = fdds::DomainParticipantFactory::get_instance();

  const char* user_file = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE");
  const bool user = t.honour_user_config && user_file != nullptr && *user_file != '\0';

  auto core = std::make_shared<fd::Core>();
  core->domain_id = domain_id;
  core->user_config = user;
  core->shm = !user && t.shared_memory;

  fdds::DomainParticipantQos pq;
  if (user) {
    static std::once_flag warned;
    std::call_once(warned, [&] {
      spdlog::warn("Fast DDS: FASTRTPS_DEFAULT_PROFILES_FILE={} is in charge of the transport; "
                   "dcalnet applies none of its own (traffic may leave loopback)", user_file);
    });
    factory->load_profiles();
    pq = factory->get_default_participant_qos();
  } else {
    pq = fdds::PARTICIPANT_QOS_DEFAULT;
    fd::configure_transport(pq, t, domain_id);
  }
  pq.name("dcalnet");

  if (core->shm) fd::clean_unused_shm(fd::kShmMinAgeAtStart);  // leftovers of crashed processes

  core->participant = factory->create_participant(domain_id, pq);
  if (core->participant == nullptr) {
    throw std::runtime_error("Fast DDS backend: cannot create a participant on domain " +
                             std::to_string(domain_id) + " (see Fast DDS's log)");
  }
  core->publisher = core->participant->create_publisher(
      user ? core->participant->get_default_publisher_qos() : fdds::PUBLISHER_QOS_DEFAULT);
  core->subscriber = core->participant->create_subscriber(
      user ? core->participant->get_default_subscriber_qos() : fdds::SUBSCRIBER_QOS_DEFAULT);
  if (core->publisher == nullptr || core->subscriber == nullptr) {
    throw std::runtime_error("Fast DDS backend: cannot create publisher/subscriber");
  }
  return std::make_unique<fd::FastParticipant>(std::move(core));
}

}  // namespace dcalnet::dds::detail
