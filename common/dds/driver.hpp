#pragma once
// The seam between the vendor-neutral contract (endpoint.hpp, participant.hpp) and a vendor
// driver (backends/<vendor>/). A driver is narrow on purpose: create participant / writer /
// reader with a QoS, write one sample, take one sample, wait for data, report status events and
// read back the effective QoS. Everything the contract promises beyond that — event queue and
// replay, dispatch to handlers, the exception policy, matched-waits, skipping malformed samples,
// rate-limited logging — lives once in endpoint.cpp, so the vendors cannot drift apart.
//
// Samples cross this seam type-erased: `const void*` / `void*` to the plain C++ struct of the
// TypeInfo the entity was created with (dds/type_info.hpp); a driver finds its vendor type and
// converters by TypeInfo::index (generated per vendor from the IDL).
#include <chrono>
#include <memory>
#include <string>

#include "dds/entity.hpp"
#include "dds/participant_config.hpp"
#include "dds/qos.hpp"
#include "dds/type_info.hpp"

namespace dcalnet::dds::driver {

/// The contract's side of an entity: a driver calls these from the vendor's threads. They never
/// block on a user's lock (they queue and return), so a driver may call them with vendor locks held.
class Listener {
 public:
  virtual void status(const Event& e) = 0;  ///< every status event, matched counts included
  virtual void data_available() = 0;        ///< readers: samples may be waiting for take()

 protected:
  ~Listener() = default;
};

enum class Took {
  Sample,     ///< `out` holds the next sample (and `info` its info, if asked for)
  None,       ///< nothing to take
  Skipped,    ///< a dispose/unregister notification: take again
  Malformed,  ///< a sample that does not fit the C++ type (`why` says how): take again
  Error,      ///< the vendor failed (`why` says how)
};

class WriterDriver {
 public:
  /// After the destructor returns, no Listener call is running or will come.
  virtual ~WriterDriver() = default;
  /// One sample; false with `why` on a conversion or vendor error.
  virtual bool write(const void* sample, std::string& why) = 0;
  virtual int matched() const = 0;           ///< matched readers now (read from the vendor)
  virtual QosProfile qos() const = 0;        ///< read back from the vendor entity
  virtual bool wait_for_acks(std::chrono::nanoseconds timeout) = 0;
};

class ReaderDriver {
 public:
  virtual ~ReaderDriver() = default;  ///< as WriterDriver's
  /// Takes one sample into `out`. Callers serialise take() and wait_for_data() per reader.
  virtual Took take(void* out, SampleInfo* info, std::string& why) = 0;
  /// Blocks the caller's thread until a sample may be available (true) or timeout (false).
  virtual bool wait_for_data(std::chrono::nanoseconds timeout) = 0;
  virtual int matched() const = 0;
  virtual QosProfile qos() const = 0;
};

class ParticipantDriver {
 public:
  virtual ~ParticipantDriver() = default;  ///< entities are destroyed before their participant
  virtual Backend backend() const = 0;
  virtual int domain_id() const = 0;
  /// The entity calls `listener` from the vendor's threads from inside this call on.
  virtual std::unique_ptr<WriterDriver> create_writer(const TypeInfo& type, const std::string& topic,
                                                      const QosProfile& qos, Listener& listener) = 0;
  virtual std::unique_ptr<ReaderDriver> create_reader(const TypeInfo& type, const std::string& topic,
                                                      const QosProfile& qos, Listener& listener) = 0;
};

using Factory = std::unique_ptr<ParticipantDriver> (*)(int domain_id, const ParticipantConfig& config);

/// The driver of a backend; throws std::runtime_error if that driver is not built.
Factory factory(Backend b);

}  // namespace dcalnet::dds::driver
