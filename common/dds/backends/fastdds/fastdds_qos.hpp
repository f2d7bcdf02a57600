#pragma once
// Internal to the Fast DDS backend: QosProfile <-> DataWriterQos/DataReaderQos (the table in
// dds/qos.hpp), read-back for effective_qos(), and policy names for incompatible-QoS events.
#include <string>
#include <string_view>

#include <fastdds/dds/core/policy/QosPolicies.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "dds/qos.hpp"

namespace dcalnet::dds::fastdds {

/// Overwrites every policy the profile names and turns DataSharing off (ENVIRONMENT.md pitfall 6).
/// Throws QosError (naming the profile) for combinations Fast DDS would refuse.
void apply(const QosProfile& p, eprosima::fastdds::dds::DataWriterQos& q);
void apply(const QosProfile& p, eprosima::fastdds::dds::DataReaderQos& q);

/// The profile an entity's QoS (entity->get_qos()) represents; `name` is not a vendor policy.
QosProfile read_back(const eprosima::fastdds::dds::DataWriterQos& q, const std::string& name);
QosProfile read_back(const eprosima::fastdds::dds::DataReaderQos& q, const std::string& name);

/// Name of a policy as Event::policy carries it ("RELIABILITY", ... see dds/wire.hpp).
std::string policy_name(eprosima::fastdds::dds::QosPolicyId_t id);

}  // namespace dcalnet::dds::fastdds
