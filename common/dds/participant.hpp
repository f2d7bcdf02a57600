#pragma once
// The vendor-neutral DDS adapter. Services include only this (and messages.hpp, qos.hpp); no
// vendor header is included outside common/dds/backends/.
//
//   auto p = dds::Participant::create(dds::Backend::Cyclone, /*domain*/ 0, transport);
//   auto w = p->create_writer<dds::JointStateMsg>("dcalnet/joint_state", qos);
//   auto r = p->create_reader<dds::JointStateMsg>("dcalnet/joint_state", qos);
//   r->on_data([](const dds::JointStateMsg& s) { ... });   // or: while (r->take(s)) ...
//
// Contract both backends keep (tests/dds checks it on each):
//  - Events raised before on_event() is called (e.g. "matched" during creation) are queued (up to
//    64) and replayed to the first handler; on_data() first delivers the samples already received,
//    then each new one. Handlers run on the backend's thread under the entity's lock: they must
//    not call on_event()/on_data()/take() of the same entity, and should return quickly.
//  - take()/on_data() deliver one instance's samples in arrival order (different instances may
//    interleave differently); dispose/unregister notifications and malformed samples (a vector
//    longer than its Eigen bound, an enum octet out of range) are skipped, the latter logged.
//  - Incompatible-QoS events name the policy as in the DDS spec ("RELIABILITY", "DURABILITY", ...).
//  - Destroy writers and readers before the participant that made them.
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>

#include "dds/messages.hpp"
#include "dds/qos.hpp"
#include "dds/transport.hpp"

namespace dcalnet::dds {

enum class Backend { Cyclone, FastDds };
std::string_view to_string(Backend b);                          ///< "cyclone" | "fastdds"
std::optional<Backend> backend_from_string(std::string_view s);
/// $DCALNET_DDS if set (an invalid value throws, naming it), else Cyclone.
Backend default_backend();

/// Status events surfaced by both backends in the same shape.
struct Event {
  enum class Kind {
    PublicationMatched,    ///< writer: matched reader count changed (count = current)
    SubscriptionMatched,   ///< reader: matched writer count changed
    OfferedIncompatibleQos,
    RequestedIncompatibleQos,
    OfferedDeadlineMissed,
    RequestedDeadlineMissed,
    LivelinessLost,        ///< writer failed its liveliness contract
    LivelinessChanged,     ///< reader: alive writer count changed (count = alive)
    SampleLost,
  };
  Kind kind;
  int count = 0;            ///< current count (matched, alive) or total count (missed, lost)
  std::string policy;       ///< incompatible-QoS events: name of the last offending policy
};
std::string_view to_string(Event::Kind k);
using EventHandler = std::function<void(const Event&)>;

template <class T>
class Writer {
 public:
  virtual ~Writer() = default;
  virtual bool write(const T& sample) = 0;  ///< false (and logged) on a vendor error
  virtual int matched_readers() const = 0;
  /// Blocks until at least n readers matched or timeout; true if matched.
  virtual bool wait_for_readers(int n, std::chrono::milliseconds timeout) const = 0;
  /// Called from the backend's thread for every status event of this writer.
  virtual void on_event(EventHandler handler) = 0;
  /// The QoS the vendor entity actually carries, read back from the entity.
  virtual QosProfile effective_qos() const = 0;
  /// Blocks until every reliable reader acknowledged what was written (or timeout).
  virtual bool wait_for_acknowledgments(std::chrono::milliseconds timeout) = 0;
};

template <class T>
class Reader {
 public:
  virtual ~Reader() = default;
  /// Polling: takes the next sample in arrival order; false if none.
  virtual bool take(T& out) = 0;
  /// Listener: called from the backend's thread for each arriving sample (instead of take()).
  virtual void on_data(std::function<void(const T&)> handler) = 0;
  virtual int matched_writers() const = 0;
  virtual bool wait_for_writers(int n, std::chrono::milliseconds timeout) const = 0;
  virtual void on_event(EventHandler handler) = 0;
  virtual QosProfile effective_qos() const = 0;
};

/// Every topic type the adapter carries (one IDL struct each), as an X-macro.
#define DCALNET_DDS_TOPIC_TYPES(X)                                                        \
  X(JointStateMsg) X(TorqueCommandMsg) X(TableChunkMsg) X(ParamEstimateMsg) X(PlantTruthMsg) \
  X(AdaptationStatusMsg) X(LinkStatsMsg) X(HeartbeatMsg) X(ExperimentControlMsg)

template <class T>
struct TypeTag {};

class Participant {
 public:
  virtual ~Participant() = default;

  /// A participant on `domain_id` with the given transport (default: loopback only).
  static std::unique_ptr<Participant> create(Backend backend, int domain_id,
                                             const TransportConfig& transport = {});

  virtual Backend backend() const = 0;
  virtual int domain_id() const = 0;

  template <class T>
  std::unique_ptr<Writer<T>> create_writer(const std::string& topic, const QosProfile& qos) {
    return make_writer(TypeTag<T>{}, topic, qos);
  }
  template <class T>
  std::unique_ptr<Reader<T>> create_reader(const std::string& topic, const QosProfile& qos) {
    return make_reader(TypeTag<T>{}, topic, qos);
  }

 protected:
  // Each backend implements one writer and one reader factory per topic type.
#define DCALNET_DDS_DECLARE_FACTORIES(T)                                                    \
  virtual std::unique_ptr<Writer<T>> make_writer(TypeTag<T>, const std::string& topic,      \
                                                 const QosProfile& qos) = 0;                \
  virtual std::unique_ptr<Reader<T>> make_reader(TypeTag<T>, const std::string& topic,      \
                                                 const QosProfile& qos) = 0;
  DCALNET_DDS_TOPIC_TYPES(DCALNET_DDS_DECLARE_FACTORIES)
#undef DCALNET_DDS_DECLARE_FACTORIES
};

}  // namespace dcalnet::dds
