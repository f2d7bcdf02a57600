// Fast DDS 2.9 driver: the vendor half of the adapter (dds/driver.hpp) — participant from the
// TransportConfig, writers and readers of any topic type (generated converters,
// fastdds_types_gen.cpp), status events to the contract, QoS read-back. Everything the contract
// promises beyond that lives in endpoint.cpp. Every Fast DDS header stays inside this folder.
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstring>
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
#include "fastdds_qos.hpp"
#include "fastdds_shm.hpp"
#include "fastdds_types.hpp"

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

Locator_t udp_locator(const std::string& address, const char* what) {
  Locator_t loc;  // port 0: Fast DDS fills in the well-known ports of the domain
  if (!IPLocator::isIPv4(address) || !IPLocator::setIPv4(loc, address)) {
    throw std::invalid_argument("Fast DDS driver: " + std::string(what) + " '" + address +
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
  if (t.socket_receive_buffer_bytes < 0)
    throw std::invalid_argument("Fast DDS backend: socket_receive_buffer_bytes must be >= 0");
  if (t.socket_receive_buffer_bytes > 0) {  // the kernel grants at most net.core.rmem_max
    udp->receiveBufferSize = static_cast<std::uint32_t>(t.socket_receive_buffer_bytes);
    pq.transport().listen_socket_buffer_size = static_cast<std::uint32_t>(t.socket_receive_buffer_bytes);
  }
  if (t.write_batch_ms > 0) {  // TransportConfig::write_batch_ms: Cyclone only
    static std::once_flag said;
    std::call_once(said, [&] {
      spdlog::info("dds[fastdds]: write batching ({} ms) is not available in Fast DDS 2.9: each sample is sent "
                   "at once", t.write_batch_ms);
    });
  }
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

  fdds::Topic* acquire_topic(const std::string& name, const FastType& t) {
    std::lock_guard lk(m);
    fdds::TypeSupport type(t.make_pubsub());
    const std::string type_name = type.get_type_name();
    if (auto it = topics.find(name); it != topics.end()) {
      if (it->second.type_name != type_name) {
        throw std::invalid_argument("Fast DDS driver: topic '" + name + "' already carries " +
                                    it->second.type_name + ", not " + type_name);
      }
      ++it->second.refs;
      return it->second.topic;
    }
    if (participant->find_type(type_name).empty() &&
        participant->register_type(type) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("Fast DDS driver: cannot register type " + type_name);
    }
    const fdds::TopicQos& tq =
        user_config ? participant->get_default_topic_qos() : fdds::TOPIC_QOS_DEFAULT;
    fdds::Topic* topic = participant->create_topic(name, type_name, tq);
    if (topic == nullptr) {
      throw std::runtime_error("Fast DDS driver: cannot create topic '" + name + "'");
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

// The listener object Fast DDS calls: forwards to the contract until close(). Kept alive by the
// Core until the DomainParticipant is gone (Fast DDS may still be inside a callback while an
// entity is deleted); close() waits for a callback in progress, and none forwards after it.
struct Forwarder final : fdds::DataWriterListener, fdds::DataReaderListener {
  explicit Forwarder(driver::Listener& l) : target(&l) {}

  template <class F>
  void forward(F&& f) {
    std::lock_guard lk(m);
    if (target != nullptr) f(*target);
  }
  void status(Event::Kind k, int count, std::string policy = {}) {
    forward([&](driver::Listener& l) { l.status(Event{k, count, std::move(policy)}); });
  }
  void close() {
    std::lock_guard lk(m);
    target = nullptr;
  }

  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& s) override {
    status(Event::Kind::PublicationMatched, s.current_count);
  }
  void on_offered_deadline_missed(fdds::DataWriter*, const fdds::OfferedDeadlineMissedStatus& s) override {
    status(Event::Kind::OfferedDeadlineMissed, static_cast<int>(s.total_count));
  }
  void on_offered_incompatible_qos(fdds::DataWriter*, const fdds::OfferedIncompatibleQosStatus& s) override {
    status(Event::Kind::OfferedIncompatibleQos, static_cast<int>(s.total_count), policy_name(s.last_policy_id));
  }
  void on_liveliness_lost(fdds::DataWriter*, const fdds::LivelinessLostStatus& s) override {
    status(Event::Kind::LivelinessLost, s.total_count);
  }
  void on_data_available(fdds::DataReader*) override {
    forward([](driver::Listener& l) { l.data_available(); });
  }
  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& s) override {
    status(Event::Kind::SubscriptionMatched, s.current_count);
  }
  void on_requested_deadline_missed(fdds::DataReader*, const fdds::RequestedDeadlineMissedStatus& s) override {
    status(Event::Kind::RequestedDeadlineMissed, static_cast<int>(s.total_count));
  }
  void on_liveliness_changed(fdds::DataReader*, const fdds::LivelinessChangedStatus& s) override {
    status(Event::Kind::LivelinessChanged, s.alive_count);
  }
  void on_requested_incompatible_qos(fdds::DataReader*, const fdds::RequestedIncompatibleQosStatus& s) override {
    status(Event::Kind::RequestedIncompatibleQos, static_cast<int>(s.total_count), policy_name(s.last_policy_id));
  }
  void on_sample_lost(fdds::DataReader*, const fdds::SampleLostStatus& s) override {
    status(Event::Kind::SampleLost, s.total_count);
  }

  std::mutex m;
  driver::Listener* target;
};

/// A fastddsgen sample owned through its type's create/destroy.
struct Sample {
  explicit Sample(const FastType& t) : type(t), p(t.create()) {}
  ~Sample() { type.destroy(p); }
  Sample(const Sample&) = delete;
  Sample& operator=(const Sample&) = delete;
  const FastType& type;
  void* p;
};

eprosima::fastrtps::Duration_t duration(std::chrono::nanoseconds d) {
  const auto ns = std::max<std::int64_t>(0, d.count());
  return eprosima::fastrtps::Duration_t(static_cast<std::int32_t>(ns / 1'000'000'000),
                                        static_cast<std::uint32_t>(ns % 1'000'000'000));
}

class FastWriter final : public driver::WriterDriver {
 public:
  FastWriter(std::shared_ptr<Core> core, const TypeInfo& type, std::string topic, const QosProfile& p,
             fdds::DataWriterQos qos, driver::Listener& l)
      : core_(std::move(core)), topic_name_(std::move(topic)), profile_(p.name), fwd_(std::make_shared<Forwarder>(l)),
        sample_(fast_type(type.index)) {
    core_->keep(fwd_);
    fdds::Topic* t = core_->acquire_topic(topic_name_, sample_.type);
    writer_ = core_->publisher->create_datawriter(t, qos, fwd_.get(), fdds::StatusMask::all());
    if (writer_ == nullptr) {
      core_->release_topic(topic_name_);
      throw std::runtime_error("Fast DDS driver: cannot create a writer on '" + topic_name_ + "' with QoS profile '" +
                               profile_ + "' (see Fast DDS's log)");
    }
  }
  ~FastWriter() override {
    fwd_->close();
    writer_->set_listener(nullptr);
    core_->publisher->delete_datawriter(writer_);
    core_->release_topic(topic_name_);
  }
  FastWriter(const FastWriter&) = delete;
  FastWriter& operator=(const FastWriter&) = delete;

  bool write(const void* s, std::string& why) override {
    std::lock_guard lk(write_m_);  // the fastddsgen sample is per writer
    if (const char* bad = sample_.type.to_fast(s, sample_.p)) {
      why = std::string("not a valid sample: ") + bad;
      return false;
    }
    if (writer_->write(sample_.p)) return true;
    why = "DataWriter::write failed (history full past max_blocking_time?)";
    return false;
  }
  int matched() const override {
    fdds::PublicationMatchedStatus st;
    writer_->get_publication_matched_status(st);
    return st.current_count;
  }
  QosProfile qos() const override { return read_back(writer_->get_qos(), profile_); }
  bool wait_for_acks(std::chrono::nanoseconds timeout) override {
    return writer_->wait_for_acknowledgments(duration(timeout)) == ReturnCode_t::RETCODE_OK;
  }

 private:
  std::shared_ptr<Core> core_;
  std::string topic_name_, profile_;
  std::shared_ptr<Forwarder> fwd_;
  fdds::DataWriter* writer_ = nullptr;
  std::mutex write_m_;
  Sample sample_;  ///< reused: steady-state writes do not allocate
};

class FastReader final : public driver::ReaderDriver {
 public:
  FastReader(std::shared_ptr<Core> core, const TypeInfo& type, std::string topic, const QosProfile& p,
             fdds::DataReaderQos qos, driver::Listener& l)
      : core_(std::move(core)), topic_name_(std::move(topic)), profile_(p.name), fwd_(std::make_shared<Forwarder>(l)),
        sample_(fast_type(type.index)) {
    core_->keep(fwd_);
    fdds::Topic* t = core_->acquire_topic(topic_name_, sample_.type);
    reader_ = core_->subscriber->create_datareader(t, qos, fwd_.get(), fdds::StatusMask::all());
    if (reader_ == nullptr) {
      core_->release_topic(topic_name_);
      throw std::runtime_error("Fast DDS driver: cannot create a reader on '" + topic_name_ + "' with QoS profile '" +
                               profile_ + "' (see Fast DDS's log)");
    }
  }
  ~FastReader() override {
    fwd_->close();  // waits for a callback in progress; none forwards after
    reader_->set_listener(nullptr);
    core_->subscriber->delete_datareader(reader_);
    core_->release_topic(topic_name_);
  }
  FastReader(const FastReader&) = delete;
  FastReader& operator=(const FastReader&) = delete;

  driver::Took take(void* out, SampleInfo* info, std::string& why) override {
    fdds::SampleInfo si;
    const ReturnCode_t rc = reader_->take_next_sample(sample_.p, &si);
    if (rc == ReturnCode_t::RETCODE_NO_DATA) return driver::Took::None;
    if (rc != ReturnCode_t::RETCODE_OK) {
      why = "take_next_sample returned " + std::to_string(rc());
      return driver::Took::Error;
    }
    if (!si.valid_data) return driver::Took::Skipped;
    if (const char* bad = sample_.type.from_fast(sample_.p, out)) {
      why = bad;
      return driver::Took::Malformed;
    }
    if (info != nullptr) {
      info->source_timestamp_ns = si.source_timestamp.to_ns();
      const auto& g = si.sample_identity.writer_guid();
      std::memcpy(info->writer.data(), g.guidPrefix.value, 12);
      std::memcpy(info->writer.data() + 12, g.entityId.value, 4);
    }
    return driver::Took::Sample;
  }
  bool wait_for_data(std::chrono::nanoseconds timeout) override {
    return reader_->wait_for_unread_message(duration(timeout));
  }
  int matched() const override {
    fdds::SubscriptionMatchedStatus st;
    reader_->get_subscription_matched_status(st);
    return st.current_count;
  }
  QosProfile qos() const override { return read_back(reader_->get_qos(), profile_); }

 private:
  std::shared_ptr<Core> core_;
  std::string topic_name_, profile_;
  std::shared_ptr<Forwarder> fwd_;
  fdds::DataReader* reader_ = nullptr;
  Sample sample_;  ///< take()'s buffer (the contract serialises take calls)
};

class FastParticipant final : public driver::ParticipantDriver {
 public:
  explicit FastParticipant(std::shared_ptr<Core> core) : core_(std::move(core)) {}

  Backend backend() const override { return Backend::FastDds; }
  int domain_id() const override { return core_->domain_id; }
  std::unique_ptr<driver::WriterDriver> create_writer(const TypeInfo& type, const std::string& topic,
                                                      const QosProfile& p, driver::Listener& l) override {
    // With a user profile its defaults (e.g. heartbeat periods) stay; our policies override.
    fdds::DataWriterQos q = core_->user_config ? core_->publisher->get_default_datawriter_qos()
                                               : fdds::DATAWRITER_QOS_DEFAULT;
    validate(p, "'" + topic + "'");
    apply(p, q);
    return std::make_unique<FastWriter>(core_, type, topic, p, q, l);
  }
  std::unique_ptr<driver::ReaderDriver> create_reader(const TypeInfo& type, const std::string& topic,
                                                      const QosProfile& p, driver::Listener& l) override {
    fdds::DataReaderQos q = core_->user_config ? core_->subscriber->get_default_datareader_qos()
                                               : fdds::DATAREADER_QOS_DEFAULT;
    validate(p, "'" + topic + "'");
    apply(p, q);
    return std::make_unique<FastReader>(core_, type, topic, p, q, l);
  }

 private:
  std::shared_ptr<Core> core_;
};

}  // namespace
}  // namespace dcalnet::dds::fastdds

namespace dcalnet::dds::detail {

std::unique_ptr<driver::ParticipantDriver> make_fastdds_driver(int domain_id, const ParticipantConfig& config) {
  namespace fd = dcalnet::dds::fastdds;
  namespace fdds = eprosima::fastdds::dds;
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  const TransportConfig& t = config.transport;
  if (config.security.enabled() && *config.security.missing())
    throw std::invalid_argument(std::string("Fast DDS driver: DDS Security needs ") + config.security.missing());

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
  if (config.security.enabled()) {
    // The builtin plugins (Fast DDS 2.9 is built with security): PKI-DH authentication, access
    // control by signed permissions, AES-GCM-GMAC crypto.
    const SecurityConfig& sc = config.security;
    const auto uri = [](const std::string& path) { return "file://" + path; };
    auto& props = pq.properties().properties();
    props.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
    props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", uri(sc.identity_ca));
    props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(sc.identity_certificate));
    props.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", uri(sc.private_key));
    props.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
    props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", uri(sc.permissions_ca));
    props.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", uri(sc.governance));
    props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", uri(sc.permissions));
    props.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  }
  for (const auto& [name, value] : config.properties) pq.properties().properties().emplace_back(name, value);

  if (core->shm) fd::clean_unused_shm(fd::kShmMinAgeAtStart);  // leftovers of crashed processes

  core->participant = factory->create_participant(domain_id, pq);
  if (core->participant == nullptr) {
    throw std::runtime_error("Fast DDS driver: cannot create a participant on domain " +
                             std::to_string(domain_id) +
                             (config.security.enabled()
                                  ? " with DDS Security (identity " + config.security.identity_certificate +
                                        ": not valid, or its permissions do not grant this domain)"
                                  : std::string(" (see Fast DDS's log)")));
  }
  core->publisher = core->participant->create_publisher(
      user ? core->participant->get_default_publisher_qos() : fdds::PUBLISHER_QOS_DEFAULT);
  core->subscriber = core->participant->create_subscriber(
      user ? core->participant->get_default_subscriber_qos() : fdds::SUBSCRIBER_QOS_DEFAULT);
  if (core->publisher == nullptr || core->subscriber == nullptr) {
    throw std::runtime_error("Fast DDS driver: cannot create publisher/subscriber");
  }
  return std::make_unique<fd::FastParticipant>(std::move(core));
}

}  // namespace dcalnet::dds::detail
