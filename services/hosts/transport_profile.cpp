#include "hosts/transport_profile.hpp"

#include <algorithm>
#include <sstream>

namespace dcalnet::hosts {

TransportProfile transport_profile(const HostsFile& h, const std::string& host) {
  const Host* me = h.find(host);
  if (!me) throw HostsError(h.source.string() + ": no host '" + host + "'");
  TransportProfile p;
  p.interface = me->interface;
  p.address = me->address;
  for (const auto& other : h.hosts) p.peers.push_back(other.address);
  // Each participant of a host takes a participant index (a port pair) per domain; Fast DDS probes
  // that many ports per peer during discovery. The services placed here, the launcher, and room
  // for tools that join (a watcher, the security tests' intruders).
  p.max_participants_per_host = std::max<int>(8, static_cast<int>(me->services.size()) + 4);
  return p;
}

std::string to_yaml(const TransportProfile& p, const std::string& comment) {
  std::ostringstream y;
  std::istringstream c(comment);
  for (std::string line; std::getline(c, line);) y << "# " << line << "\n";
  y << "transport:\n"
    << "  interfaces: [" << p.interface << "]\n"
    << "  interface_addresses: [" << p.address << "]\n"
    << "  peers: [";
  for (std::size_t i = 0; i < p.peers.size(); ++i) y << (i ? ", " : "") << p.peers[i];
  y << "]\n"
    << "  multicast: false\n"
    << "  shared_memory: false\n"
    << "  max_participants_per_host: " << p.max_participants_per_host << "\n"
    << "  honour_user_config: false\n";
  return y.str();
}

}  // namespace dcalnet::hosts
