#include "fastdds_qos.hpp"

#include <cmath>
#include <cstdint>
#include <limits>

#include "dds/wire.hpp"

namespace dcalnet::dds::fastdds {
namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::Duration_t;

namespace {

// Seconds <-> Duration_t through integer nanoseconds, so that s -> Duration -> s is exact for every
// value with ns resolution (effective_qos() compares equal to the profile it was made from).
Duration_t to_duration(double s) {
  if (!std::isfinite(s) || s >= static_cast<double>(std::numeric_limits<std::int32_t>::max())) {
    return eprosima::fastrtps::c_TimeInfinite;
  }
  const long long ns = s > 0.0 ? std::llround(s * 1e9) : 0;
  return Duration_t(static_cast<std::int32_t>(ns / 1'000'000'000),
                    static_cast<std::uint32_t>(ns % 1'000'000'000));
}

// 0 means infinite for deadline and liveliness lease (dds/qos.hpp).
Duration_t to_duration_or_infinite(double s) {
  return s > 0.0 ? to_duration(s) : eprosima::fastrtps::c_TimeInfinite;
}

double from_duration(const Duration_t& d, double infinite_as) {
  if (d.is_infinite()) return infinite_as;
  return static_cast<double>(d.to_ns()) / 1e9;
}

// Fast DDS treats every limit <= 0 as unlimited; 0 rather than -1, because its KEEP_LAST history
// sizes itself as depth * max_instances and a negative product is not "unlimited" there.
std::int32_t to_limit(int v) { return v > 0 ? static_cast<std::int32_t>(v) : 0; }
int from_limit(std::int32_t v) { return v > 0 ? static_cast<int>(v) : -1; }

// Fast DDS refuses (or silently rewrites) some limits DDS and Cyclone accept: fail loudly instead,
// so a profile means the same on both vendors or is rejected.
void check_fast_consistency(const QosProfile& p) {
  const auto ms = to_limit(p.max_samples), mi = to_limit(p.max_instances),
             mspi = to_limit(p.max_samples_per_instance);
  if (ms > 0 && (mi == 0 || mspi == 0)) {
    throw QosError("QoS profile '" + p.name +
                   "': Fast DDS requires max_samples unlimited (-1) when max_instances or "
                   "max_samples_per_instance is unlimited");
  }
  if (ms > 0 && static_cast<long long>(mi) * mspi > ms) {
    throw QosError("QoS profile '" + p.name +
                   "': Fast DDS requires max_samples >= max_instances * max_samples_per_instance");
  }
  if (p.history == QosProfile::History::KeepLast && p.history_depth <= 0) {
    throw QosError("QoS profile '" + p.name + "': KEEP_LAST needs history_depth >= 1");
  }
  if (p.history == QosProfile::History::KeepLast && mspi > 0 && p.history_depth > mspi) {
    throw QosError("QoS profile '" + p.name +
                   "': history_depth exceeds max_samples_per_instance");
  }
}

template <class Q>
void apply_common(const QosProfile& p, Q& q) {
  check_fast_consistency(p);
  q.reliability().kind = p.reliability == QosProfile::Reliability::Reliable
                             ? fdds::RELIABLE_RELIABILITY_QOS
                             : fdds::BEST_EFFORT_RELIABILITY_QOS;
  q.reliability().max_blocking_time = to_duration(p.max_blocking_time_s);
  q.durability().kind = p.durability == QosProfile::Durability::TransientLocal
                            ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS
                            : fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = p.history == QosProfile::History::KeepAll ? fdds::KEEP_ALL_HISTORY_QOS
                                                               : fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = static_cast<std::int32_t>(p.history_depth);
  q.deadline().period = to_duration_or_infinite(p.deadline_s);
  switch (p.liveliness) {
    case QosProfile::Liveliness::Automatic:
      q.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
      break;
    case QosProfile::Liveliness::ManualByParticipant:
      q.liveliness().kind = fdds::MANUAL_BY_PARTICIPANT_LIVELINESS_QOS;
      break;
    case QosProfile::Liveliness::ManualByTopic:
      q.liveliness().kind = fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
      break;
  }
  q.liveliness().lease_duration = to_duration_or_infinite(p.liveliness_lease_s);
  q.latency_budget().duration = to_duration(p.latency_budget_s);
  q.resource_limits().max_samples = to_limit(p.max_samples);
  q.resource_limits().max_instances = to_limit(p.max_instances);
  q.resource_limits().max_samples_per_instance = to_limit(p.max_samples_per_instance);
  // A finite history must not preallocate more than it may hold.
  if (q.resource_limits().max_samples > 0 &&
      q.resource_limits().allocated_samples > q.resource_limits().max_samples) {
    q.resource_limits().allocated_samples = q.resource_limits().max_samples;
  }
  // Fast DDS 2.9 enables DataSharing for fixed-size types even with UDP-only transports.
  q.data_sharing().off();
}

template <class Q>
QosProfile read_common(const Q& q, const std::string& name) {
  QosProfile p;
  p.name = name;
  p.reliability = q.reliability().kind == fdds::RELIABLE_RELIABILITY_QOS
                      ? QosProfile::Reliability::Reliable
                      : QosProfile::Reliability::BestEffort;
  p.max_blocking_time_s = from_duration(q.reliability().max_blocking_time, 0.0);
  p.durability = q.durability().kind == fdds::VOLATILE_DURABILITY_QOS
                     ? QosProfile::Durability::Volatile
                     : QosProfile::Durability::TransientLocal;
  p.history = q.history().kind == fdds::KEEP_ALL_HISTORY_QOS ? QosProfile::History::KeepAll
                                                             : QosProfile::History::KeepLast;
  p.history_depth = static_cast<int>(q.history().depth);
  p.deadline_s = from_duration(q.deadline().period, 0.0);
  switch (q.liveliness().kind) {
    case fdds::AUTOMATIC_LIVELINESS_QOS:
      p.liveliness = QosProfile::Liveliness::Automatic;
      break;
    case fdds::MANUAL_BY_PARTICIPANT_LIVELINESS_QOS:
      p.liveliness = QosProfile::Liveliness::ManualByParticipant;
      break;
    case fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS:
      p.liveliness = QosProfile::Liveliness::ManualByTopic;
      break;
  }
  p.liveliness_lease_s = from_duration(q.liveliness().lease_duration, 0.0);
  p.latency_budget_s = from_duration(q.latency_budget().duration, 0.0);
  p.max_samples = from_limit(q.resource_limits().max_samples);
  p.max_instances = from_limit(q.resource_limits().max_instances);
  p.max_samples_per_instance = from_limit(q.resource_limits().max_samples_per_instance);
  return p;
}

}  // namespace

void apply(const QosProfile& p, fdds::DataWriterQos& q) {
  apply_common(p, q);
  // Fast DDS requires announcement_period < lease_duration for a finite lease; announce well
  // inside the lease so that a loaded host does not miss it.
  if (p.liveliness_lease_s > 0.0) {
    q.liveliness().announcement_period = to_duration(p.liveliness_lease_s * 0.4);
  } else {
    q.liveliness().announcement_period = eprosima::fastrtps::c_TimeInfinite;
  }
  // Fast DDS's default writer heartbeat is 3 s: a sample lost on the way to a Cyclone reader then
  // waits ~3 s for repair. 100 ms matches Cyclone's own heartbeat interval.
  q.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 100'000'000);
}

void apply(const QosProfile& p, fdds::DataReaderQos& q) { apply_common(p, q); }

QosProfile read_back(const fdds::DataWriterQos& q, const std::string& name) {
  return read_common(q, name);
}
QosProfile read_back(const fdds::DataReaderQos& q, const std::string& name) {
  return read_common(q, name);
}

std::string policy_name(fdds::QosPolicyId_t id) {
  // 1..22 are the DDS-spec ids, named once for both backends; the rest are Fast DDS numbering.
  const auto spec = wire::policy_name(static_cast<int>(id));
  if (!spec.empty()) return std::string(spec);
  switch (id) {
    case fdds::DATAREPRESENTATION_QOS_POLICY_ID: return "DATA_REPRESENTATION";
    case fdds::TYPECONSISTENCYENFORCEMENT_QOS_POLICY_ID: return "TYPE_CONSISTENCY_ENFORCEMENT";
    case fdds::DISABLEPOSITIVEACKS_QOS_POLICY_ID: return "DISABLE_POSITIVE_ACKS";
    default: return "FASTDDS_POLICY_" + std::to_string(static_cast<unsigned>(id));
  }
}

}  // namespace dcalnet::dds::fastdds
