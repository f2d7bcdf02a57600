#include "web/foxglove.hpp"

namespace dcalnet::web::foxglove {

using nlohmann::json;

std::string server_info(const std::string& name, const std::string& session_id) {
  // No capabilities: the server is read-only (no clientPublish, parameters, services, assets).
  return json{{"op", "serverInfo"}, {"name", name}, {"capabilities", json::array()},
              {"supportedEncodings", json::array()}, {"metadata", json::object()}, {"sessionId", session_id}}
      .dump();
}

std::string advertise(const std::map<std::uint32_t, live::ChannelInfo>& channels) {
  json a = json::array();
  for (const auto& [id, c] : channels)
    a.push_back({{"id", id}, {"topic", c.topic}, {"encoding", "json"}, {"schemaName", c.schema_name},
                 {"schema", c.schema}, {"schemaEncoding", "jsonschema"}});
  return json{{"op", "advertise"}, {"channels", a}}.dump();
}

std::string unadvertise(const std::vector<std::uint32_t>& ids) {
  return json{{"op", "unadvertise"}, {"channelIds", ids}}.dump();
}

std::string status(StatusLevel level, const std::string& message, const std::string& id) {
  json j{{"op", "status"}, {"level", static_cast<int>(level)}, {"message", message}};
  if (!id.empty()) j["id"] = id;
  return j.dump();
}

void message_data_header(std::uint32_t sub, std::uint64_t t_ns, char (&out)[kMessageDataHeader]) {
  out[0] = '\x01';
  for (int i = 0; i < 4; ++i) out[1 + i] = static_cast<char>((sub >> (8 * i)) & 0xffu);
  for (int i = 0; i < 8; ++i) out[5 + i] = static_cast<char>((t_ns >> (8 * i)) & 0xffu);
}

std::string message_data(std::uint32_t sub, std::uint64_t t_ns, std::string_view payload) {
  char head[kMessageDataHeader];
  message_data_header(sub, t_ns, head);
  std::string f;
  f.reserve(sizeof head + payload.size());
  f.append(head, sizeof head);
  f.append(payload);
  return f;
}

ClientOp parse_client(std::string_view text) {
  ClientOp out;
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    out.error = "not a JSON object";
    return out;
  }
  const std::string op = j.value("op", "");
  try {
    if (op == "subscribe") {
      Subscribe s;
      for (const auto& e : j.at("subscriptions")) s.subs.emplace_back(e.at("id").get<std::uint32_t>(), e.at("channelId").get<std::uint32_t>());
      out.subscribe = std::move(s);
    } else if (op == "unsubscribe") {
      Unsubscribe u;
      for (const auto& e : j.at("subscriptionIds")) u.ids.push_back(e.get<std::uint32_t>());
      out.unsubscribe = std::move(u);
    } else if (op == "advertise" || op == "unadvertise" || op == "setParameters" || op == "callService" ||
               op == "subscribeParameterUpdates" || op == "fetchAsset") {
      out.error = "'" + op + "' is not accepted: this server is read-only";
    } else {
      out.error = "unknown op '" + op + "'";
    }
  } catch (const json::exception& e) {
    out.error = "malformed '" + op + "': " + e.what();
  }
  return out;
}

}  // namespace dcalnet::web::foxglove
