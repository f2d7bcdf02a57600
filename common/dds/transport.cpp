// Transport profile loader (deploy/dds/*.yaml), declared with the configuration layer:
//   transport:
//     interfaces: [lo]                  # Cyclone NetworkInterface names
//     interface_addresses: [127.0.0.1]  # Fast DDS UDPv4 whitelist
//     peers: [127.0.0.1]                # unicast discovery peers
//     multicast: false
//     shared_memory: false
//     max_participants_per_host: 32
//     honour_user_config: true
// Every key is required; an unknown key or bad value is a TransportError (file, line, key, value).
#include "dds/transport.hpp"

#include <arpa/inet.h>

namespace dcalnet::dds {
namespace {

struct TransportFile {
  TransportConfig transport;
};

std::string ipv4_rule(const std::string& s) {
  in_addr a{};
  return inet_pton(AF_INET, s.c_str(), &a) == 1 ? "" : "not an IPv4 address";
}

const config::Schema<TransportFile>& file_schema() {
  static const config::Schema<TransportFile> s = [] {
    using T = TransportConfig;
    config::Schema<T> t("the transport");
    t.texts("interfaces", &T::interfaces).non_empty().required().doc("Cyclone's NetworkInterface names.");
    t.texts("interface_addresses", &T::interface_addresses).non_empty().rule("IPv4 addresses", ipv4_rule)
        .required().doc("Fast DDS's UDPv4 whitelist.");
    t.texts("peers", &T::peers).rule("IPv4 addresses", ipv4_rule).required()
        .doc("Unicast discovery peers (may be empty with multicast).");
    t.boolean("multicast", &T::multicast).required().doc("Multicast discovery.");
    t.boolean("shared_memory", &T::shared_memory).required()
        .doc("Fast DDS shared-memory transport (segments cleaned on exit and start).");
    // Cyclone's MaxAutoParticipantIndex and Fast DDS's maxInitialPeersRange; each index is a port.
    t.integer("max_participants_per_host", &T::max_participants_per_host).ge(1).le(120)
        .why("each participant index takes a port pair; 120 stays inside one domain's port range.")
        .required().doc("Participants one host may run.");
    t.integer("telemetry_batch_ms", &T::telemetry_batch_ms).ge(0).le(100)
        .why("a sample may reach a reader this much later; beyond 100 ms a live view lags visibly.")
        .doc("Services pack each telemetry writer's samples of this period into one datagram (Cyclone DDS; "
             "Fast DDS sends each at once); 0 = one datagram per sample. The control domain is never batched.");
    t.boolean("honour_user_config", &T::honour_user_config).required()
        .doc("Respect a user's CYCLONEDDS_URI / FASTRTPS_DEFAULT_PROFILES_FILE (with a warning).");
    t.check([](const T& v, const config::Check& c) {
      if (v.peers.empty() && !v.multicast)
        c.fail("peers", "[]", "is empty and multicast is false: nothing could be discovered");
    });
    config::Schema<TransportFile> f("a transport file");
    f.sub("transport", &TransportFile::transport, t).required();
    return f;
  }();
  return s;
}

}  // namespace

TransportConfig load_transport(const std::filesystem::path& file) {
  TransportFile f;
  try {
    config::decode(file_schema(), config::Document::load(file), f);
  } catch (const config::Error& e) {
    throw TransportError(e);
  }
  return f.transport;
}

config::Kind transport_kind() {
  return config::make_kind<TransportFile>(
      "transport", "DDS transport profiles", "`deploy/dds/*.yaml`",
      "Where DDS traffic may go. `loopback.yaml` (the default) keeps every byte on 127.0.0.1; a "
      "multi-host deployment names its interfaces and peers (`example-multihost.yaml`).",
      file_schema(), [] { return TransportFile{}; },
      [](const std::filesystem::path& p) { (void)load_transport(p); });
}

}  // namespace dcalnet::dds
