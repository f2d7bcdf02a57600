// Transport profile loader (deploy/dds/*.yaml):
//   transport:
//     interfaces: [lo]                  # Cyclone NetworkInterface names
//     interface_addresses: [127.0.0.1]  # Fast DDS UDPv4 whitelist
//     peers: [127.0.0.1]                # unicast discovery peers
//     multicast: false
//     shared_memory: false
//     max_participants_per_host: 32
//     honour_user_config: true
// Every key is required; an unknown key or bad value is an error naming file and key.
#include "dds/transport.hpp"

#include <arpa/inet.h>

#include "dds/yaml_util.hpp"

namespace dcalnet::dds {
namespace {

using Map = detail::StrictMap<TransportError>;

bool is_ipv4(const std::string& s) {
  in_addr a{};
  return inet_pton(AF_INET, s.c_str(), &a) == 1;
}

}  // namespace

TransportConfig load_transport(const std::filesystem::path& file) {
  const YAML::Node root = detail::load_yaml_file<TransportError>(file);
  const Map top(root, file, "top level");
  top.reject_unknown({"transport"});
  const Map m(top.required("transport"), file, "transport");
  m.reject_unknown({"interfaces", "interface_addresses", "peers", "multicast", "shared_memory",
                    "max_participants_per_host", "honour_user_config"});
  TransportConfig t;
  t.interfaces = m.string_list("interfaces");
  t.interface_addresses = m.string_list("interface_addresses");
  t.peers = m.string_list("peers");
  t.multicast = m.boolean("multicast");
  t.shared_memory = m.boolean("shared_memory");
  // Cyclone's MaxAutoParticipantIndex and Fast DDS's maxInitialPeersRange; each index is a port.
  t.max_participants_per_host = static_cast<int>(m.integer("max_participants_per_host", 1, 120));
  t.honour_user_config = m.boolean("honour_user_config");

  if (t.interfaces.empty()) m.fail("interfaces", "must name at least one interface");
  if (t.interface_addresses.empty())
    m.fail("interface_addresses", "must name at least one IPv4 address");
  for (const auto& a : t.interface_addresses)
    if (!is_ipv4(a)) m.fail("interface_addresses", "'" + a + "' is not an IPv4 address");
  for (const auto& p : t.peers)
    if (!is_ipv4(p)) m.fail("peers", "'" + p + "' is not an IPv4 address");
  if (t.peers.empty() && !t.multicast)
    m.fail("peers", "is empty and multicast is false: nothing could be discovered");
  return t;
}

}  // namespace dcalnet::dds
