#pragma once
// The adapter's entity interfaces: Writer<T>, Reader<T>, their status events and sample info.
// Vendor-free; participant.hpp creates them (see the contract there).
#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "dds/messages.hpp"
#include "dds/qos.hpp"

namespace dcalnet::dds {

enum class Backend { Cyclone, FastDds };
std::string_view to_string(Backend b);                          ///< "cyclone" | "fastdds"
std::optional<Backend> backend_from_string(std::string_view s);
/// $DCALNET_DDS if set (an invalid value throws, naming it), else Cyclone.
Backend default_backend();

/// Status events, the same shape on every driver.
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

/// An RTPS GUID (12-byte participant prefix + 4-byte entity id): the same writer has the same
/// GUID on every vendor's reader.
using Guid = std::array<std::uint8_t, 16>;
std::string to_string(const Guid& g);  ///< "0112...|00000103": hex prefix, '|', hex entity id

/// What DDS says about a sample besides its data.
struct SampleInfo {
  std::int64_t source_timestamp_ns = 0;  ///< the writer's clock at write (CLOCK_REALTIME) [ns]
  Guid writer{};                         ///< the writer that sent it
};

/// A reader's own counts (what the contract skipped or caught rather than delivered).
struct ReaderStats {
  std::uint64_t delivered = 0;       ///< samples handed to take() or the data handler
  std::uint64_t malformed = 0;       ///< skipped: do not fit the C++ type (logged, rate-limited)
  std::uint64_t handler_errors = 0;  ///< data/event handler calls that threw (logged, rate-limited)
  std::uint64_t events_dropped = 0;  ///< status events beyond the queue before on_event() (logged)
};

template <class T>
class Writer {
 public:
  virtual ~Writer() = default;
  virtual bool write(const T& sample) = 0;  ///< false (and logged) on a vendor error
  virtual int matched_readers() const = 0;
  /// Blocks until at least n readers matched or timeout; true if matched.
  virtual bool wait_for_readers(int n, std::chrono::milliseconds timeout) const = 0;
  /// Called from the driver's thread for every status event of this writer.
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
  /// Listener: called from the driver's thread for each arriving sample (instead of take()).
  virtual void on_data(std::function<void(const T&)> handler) = 0;
  virtual int matched_writers() const = 0;
  virtual bool wait_for_writers(int n, std::chrono::milliseconds timeout) const = 0;
  virtual void on_event(EventHandler handler) = 0;
  virtual QosProfile effective_qos() const = 0;

  /// take() with the sample's info (readers that have none leave `info` default).
  virtual bool take_with_info(T& out, SampleInfo& info) {
    info = {};
    return take(out);
  }
  /// Blocking take on the caller's thread (a vendor waitset, no listener hop): waits up to
  /// `timeout` for a sample. Readers without a wait primitive just take().
  virtual bool wait_take(T& out, std::chrono::nanoseconds timeout) {
    (void)timeout;
    return take(out);
  }
  virtual ReaderStats reader_stats() const { return {}; }
};

}  // namespace dcalnet::dds
