#pragma once
// The Foxglove WebSocket protocol, `foxglove.websocket.v1` (github.com/foxglove/ws-protocol,
// docs/spec.md), server side, without the socket: the JSON of serverInfo / advertise /
// unadvertise / status, the binary messageData frame, and parsing of the client's operations.
// Only json message encoding with jsonschema schemas is offered (Foxglove and Lichtblick plot it).
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "live/channels.hpp"

namespace dcalnet::web::foxglove {

inline constexpr const char* kSubprotocol = "foxglove.websocket.v1";

enum class StatusLevel : int { Info = 0, Warning = 1, Error = 2 };

std::string server_info(const std::string& name, const std::string& session_id);
/// advertise of `channels` (id → channel)
std::string advertise(const std::map<std::uint32_t, live::ChannelInfo>& channels);
std::string unadvertise(const std::vector<std::uint32_t>& ids);
std::string status(StatusLevel level, const std::string& message, const std::string& id = "");
/// Binary frame: 0x01 | u32 subscription id | u64 timestamp ns | payload (little-endian).
std::string message_data(std::uint32_t subscription_id, std::uint64_t t_ns, std::string_view payload);
constexpr std::size_t kMessageDataHeader = 13;
/// The first kMessageDataHeader bytes of message_data into `out` (a server frames the rest in place).
void message_data_header(std::uint32_t subscription_id, std::uint64_t t_ns, char (&out)[kMessageDataHeader]);

struct Subscribe {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> subs;  ///< (subscription id, channel id)
};
struct Unsubscribe {
  std::vector<std::uint32_t> ids;
};
/// A client text message: subscribe, unsubscribe, or an error text saying why it is refused
/// (unknown op, bad JSON, operations this read-only server does not accept).
struct ClientOp {
  std::optional<Subscribe> subscribe;
  std::optional<Unsubscribe> unsubscribe;
  std::string error;
};
ClientOp parse_client(std::string_view text);

}  // namespace dcalnet::web::foxglove
