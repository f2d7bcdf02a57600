#pragma once
// Internal to the Fast DDS backend: domain structs (dds/messages.hpp) <-> fastddsgen types.
// Includes the generated header, so it must never be included outside backends/fastdds/.
#include "dcalnetPubSubTypes.h"
#include "dds/messages.hpp"

namespace dcalnet::dds::fastdds {

/// FastType<Msg>::type is the generated struct, ::pubsub its TopicDataType.
template <class T>
struct FastType;

#define DCALNET_FASTDDS_TYPE(Msg, Gen)                \
  template <>                                         \
  struct FastType<Msg> {                              \
    using type = ::dcalnet::msg::Gen;                 \
    using pubsub = ::dcalnet::msg::Gen##PubSubType;   \
  };
DCALNET_FASTDDS_TYPE(JointStateMsg, JointState)
DCALNET_FASTDDS_TYPE(TorqueCommandMsg, TorqueCommand)
DCALNET_FASTDDS_TYPE(TableChunkMsg, DcalTableChunk)
DCALNET_FASTDDS_TYPE(ParamEstimateMsg, ParameterEstimate)
DCALNET_FASTDDS_TYPE(PlantTruthMsg, PlantTruth)
DCALNET_FASTDDS_TYPE(AdaptationStatusMsg, AdaptationStatus)
DCALNET_FASTDDS_TYPE(LinkStatsMsg, LinkStatistics)
DCALNET_FASTDDS_TYPE(HeartbeatMsg, Heartbeat)
DCALNET_FASTDDS_TYPE(ExperimentControlMsg, ExperimentControl)
#undef DCALNET_FASTDDS_TYPE

// Field mapping as in dds/wire.hpp (shared with the Cyclone backend). Each returns nullptr on
// success, else a static reason: to_fast for a malformed domain sample (a table row whose sizes
// disagree with n, r), from_fast for a wire sample that does not fit the domain type (a vector
// longer than kMaxJoints/kMaxParams, inconsistent chunk lengths, an octet outside its enum); the
// caller drops it. Both reuse the capacity of `out`, so steady-state conversion does not allocate.
#define DCALNET_FASTDDS_CONVERT(Msg)                                       \
  const char* to_fast(const Msg& in, FastType<Msg>::type& out);            \
  const char* from_fast(const FastType<Msg>::type& in, Msg& out);
DCALNET_FASTDDS_CONVERT(JointStateMsg)
DCALNET_FASTDDS_CONVERT(TorqueCommandMsg)
DCALNET_FASTDDS_CONVERT(TableChunkMsg)
DCALNET_FASTDDS_CONVERT(ParamEstimateMsg)
DCALNET_FASTDDS_CONVERT(PlantTruthMsg)
DCALNET_FASTDDS_CONVERT(AdaptationStatusMsg)
DCALNET_FASTDDS_CONVERT(LinkStatsMsg)
DCALNET_FASTDDS_CONVERT(HeartbeatMsg)
DCALNET_FASTDDS_CONVERT(ExperimentControlMsg)
#undef DCALNET_FASTDDS_CONVERT

}  // namespace dcalnet::dds::fastdds
