#pragma once
// What a live source offers (the Foxglove server advertises each as a channel, the recorder writes
// each as an MCAP channel): one topic with its type name and the JSON Schema of its json encoding.
#include <cstdint>
#include <string>

namespace dcalnet::live {

struct ChannelInfo {
  std::string topic;        ///< e.g. "dcalnet/joint_state"
  std::string schema_name;  ///< e.g. "dcalnet.msg.JointState"
  std::string schema;       ///< JSON Schema text
  std::string domain;       ///< "control" | "telemetry"
  /// How many of the newest samples a client that subscribes late is sent first (what DDS
  /// transient-local durability gives a late reader: the whole table, the last start command).
  std::size_t latched = 0;
};

/// One sample: `json` is the message as JSON text; `t_ns` the time the viewer stamps it with
/// (receive time, ns since the epoch), `source_ns` the writer's source timestamp (0 = unknown).
struct LiveSample {
  std::uint32_t channel = 0;
  std::uint64_t t_ns = 0, source_ns = 0;
  std::string json;
};

}  // namespace dcalnet::live
