#pragma once
// The vendor-neutral DDS adapter. Services include only this (with dds/topics.hpp, qos.hpp); no
// vendor header is included outside common/dds/backends/.
//
//   auto p = dds::Participant::create(dds::Backend::Cyclone, /*domain*/ 0, transport);
//   auto w = p->create_writer(dds::topics::joint_state, qos);        // typed topic handle
//   auto r = p->create_reader<dds::JointStateMsg>("dcalnet/joint_state", qos);   // or by name
//   r->on_data([](const dds::JointStateMsg& s) { ... });   // in the driver's listener thread
//   while (r->wait_take(s, 1ms)) ...                        // or on the caller's thread (waitset)
//   auto any = p->create_any_reader(*dds::find_topic("dcalnet/joint_state"), qos);   // JSON
//
// Contract (implemented once, in endpoint.cpp, for every driver; tests/dds/test_contract.cpp
// checks it on each):
//  - Events raised before on_event() is called (e.g. "matched" during creation) are queued (up to
//    64; more are counted in reader_stats().events_dropped and logged) and replayed to the first handler;
//    on_data() first delivers the samples already received, then each new one.
//  - An entity's data handler calls never overlap, nor do its event handler calls (a data and an
//    event handler may run at the same time). Data handlers run on the driver's data-available
//    thread, event handlers on the thread that raised the event (or, handing over earlier
//    samples/events, on the thread that installed them). They must not call on_event()/on_data()
//    of the same entity or destroy it, and should return quickly. A handler that throws is logged
//    (rate-limited) and counted (reader_stats().handler_errors); delivery goes on.
//  - Use either a data handler or take()/wait_take() on one reader: samples go to whichever gets
//    them first.
//  - take()/on_data() deliver one instance's samples in arrival order (different instances may
//    interleave differently); dispose/unregister notifications are skipped; malformed samples (a
//    vector longer than its Eigen bound, an enum octet out of range, an inconsistent table chunk)
//    are skipped, counted (reader_stats().malformed) and logged, rate-limited.
//  - wait_for_readers()/wait_for_writers() wake on the matched events (no polling).
//  - Incompatible-QoS events name the policy as in the DDS spec ("RELIABILITY", "DURABILITY", ...).
//  - Destroy writers and readers before the participant that made them.
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "dds/endpoint.hpp"
#include "dds/entity.hpp"
#include "dds/messages.hpp"
#include "dds/participant_config.hpp"
#include "dds/qos.hpp"
#include "dds/topics.hpp"
#include "dds/transport.hpp"
#include "dds/types.hpp"

namespace dcalnet::dds {

template <class T>
class TypedWriter final : public Writer<T> {
 public:
  TypedWriter(driver::ParticipantDriver& p, const std::string& topic, const QosProfile& qos)
      : core_(p, type_info<T>(), topic, qos) {}
  bool write(const T& sample) override { return core_.write(&sample); }
  int matched_readers() const override { return core_.matched_readers(); }
  bool wait_for_readers(int n, std::chrono::milliseconds timeout) const override {
    return core_.wait_for_readers(n, timeout);
  }
  void on_event(EventHandler handler) override { core_.on_event(std::move(handler)); }
  QosProfile effective_qos() const override { return core_.effective_qos(); }
  bool wait_for_acknowledgments(std::chrono::milliseconds timeout) override {
    return core_.wait_for_acknowledgments(timeout);
  }

 private:
  detail::WriterCore core_;
};

template <class T>
class TypedReader final : public Reader<T> {
 public:
  TypedReader(driver::ParticipantDriver& p, const std::string& topic, const QosProfile& qos)
      : core_(p, type_info<T>(), topic, qos) {}
  bool take(T& out) override { return core_.take(&out, nullptr); }
  bool take_with_info(T& out, SampleInfo& info) override { return core_.take(&out, &info); }
  bool wait_take(T& out, std::chrono::nanoseconds timeout) override {
    return core_.wait_take(&out, nullptr, timeout);
  }
  void on_data(std::function<void(const T&)> handler) override {
    if (!handler) {
      core_.on_data(nullptr, false);
      return;
    }
    core_.on_data([h = std::move(handler)](const void* s, const SampleInfo&) { h(*static_cast<const T*>(s)); },
                  /*with_info=*/false);
  }
  /// The handler with each sample's info.
  void on_data_with_info(std::function<void(const T&, const SampleInfo&)> handler) {
    core_.on_data([h = std::move(handler)](const void* s, const SampleInfo& i) { h(*static_cast<const T*>(s), i); },
                  /*with_info=*/true);
  }
  int matched_writers() const override { return core_.matched_writers(); }
  bool wait_for_writers(int n, std::chrono::milliseconds timeout) const override {
    return core_.wait_for_writers(n, timeout);
  }
  void on_event(EventHandler handler) override { core_.on_event(std::move(handler)); }
  QosProfile effective_qos() const override { return core_.effective_qos(); }
  ReaderStats reader_stats() const override { return core_.stats(); }

 private:
  detail::ReaderCore core_;
};

/// A reader of a type known at run time (record, watch, topic echo): samples as SampleRef (to
/// JSON on demand) with their SampleInfo.
class AnyReader {
 public:
  using Handler = std::function<void(const SampleRef& sample, const SampleInfo& info)>;
  AnyReader(driver::ParticipantDriver& p, const TypeInfo& type, const std::string& topic, const QosProfile& qos);

  const TypeInfo& type() const { return type_; }
  const std::string& topic() const { return topic_; }
  bool take(AnySample& out, SampleInfo& info);  ///< `out` must be of type()
  bool wait_take(AnySample& out, SampleInfo& info, std::chrono::nanoseconds timeout);
  /// The handler gets each sample (valid during the call) in the driver's listener thread.
  void on_sample(Handler handler);
  /// Convenience: each sample as JSON (TypeInfo::to_json) with its info.
  void on_json(std::function<void(const nlohmann::json& sample, const SampleInfo& info)> handler);
  int matched_writers() const { return core_.matched_writers(); }
  bool wait_for_writers(int n, std::chrono::milliseconds timeout) const { return core_.wait_for_writers(n, timeout); }
  void on_event(EventHandler handler) { core_.on_event(std::move(handler)); }
  QosProfile effective_qos() const { return core_.effective_qos(); }
  ReaderStats reader_stats() const { return core_.stats(); }

 private:
  const TypeInfo& type_;
  std::string topic_;
  detail::ReaderCore core_;
};

/// Samples this process wrote per topic (every writer of every participant, successful writes,
/// since the process started; topics sorted): a service publishes them in ServiceStats.published,
/// so a recorder can count exactly what it missed, first and last samples included.
std::vector<std::pair<std::string, std::uint64_t>> published_counts();

class Participant {
 public:
  /// A participant on `domain_id` with the given transport (default: loopback only).
  static std::unique_ptr<Participant> create(Backend backend, int domain_id, const TransportConfig& transport = {});
  /// The same with participant-level settings (security, properties): see participant_config.hpp.
  static std::unique_ptr<Participant> create_with(Backend backend, int domain_id, const ParticipantConfig& config);

  explicit Participant(std::unique_ptr<driver::ParticipantDriver> driver);
  virtual ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  Backend backend() const;
  int domain_id() const;

  template <class T>
  std::unique_ptr<Writer<T>> create_writer(const std::string& topic, const QosProfile& qos) {
    return std::make_unique<TypedWriter<T>>(*driver_, topic, qos);
  }
  template <class T>
  std::unique_ptr<Reader<T>> create_reader(const std::string& topic, const QosProfile& qos) {
    return std::make_unique<TypedReader<T>>(*driver_, topic, qos);
  }
  /// By typed topic handle (dds/topics.hpp): its name and type; the QoS is the caller's (e.g.
  /// the experiment's profile named topic.qos_profile).
  template <class T>
  std::unique_ptr<Writer<T>> create_writer(const Topic<T>& topic, const QosProfile& qos) {
    return create_writer<T>(std::string(topic.name), qos);
  }
  template <class T>
  std::unique_ptr<Reader<T>> create_reader(const Topic<T>& topic, const QosProfile& qos) {
    return create_reader<T>(std::string(topic.name), qos);
  }
  std::unique_ptr<AnyReader> create_any_reader(const TypeInfo& type, const std::string& topic, const QosProfile& qos);
  std::unique_ptr<AnyReader> create_any_reader(const TopicInfo& topic, const QosProfile& qos);

 private:
  std::unique_ptr<driver::ParticipantDriver> driver_;
};

}  // namespace dcalnet::dds
