#pragma once
// The DDS transport profile of one host (the deploy/dds/*.yaml format, read by
// dds::load_transport): its own interface and address only, unicast discovery to every host's
// address (its own included: two services on one host find each other through it), no
// multicast, no shared memory (nothing may bypass the wire between hosts, and on one host it
// would bypass the faults too), and the user's CYCLONEDDS_URI / FASTRTPS_DEFAULT_PROFILES_FILE
// not honoured (they would take the traffic elsewhere).
#include <string>
#include <vector>

#include "hosts/hosts_file.hpp"

namespace dcalnet::hosts {

struct TransportProfile {
  std::string interface;
  std::string address;
  std::vector<std::string> peers;
  int max_participants_per_host = 8;
};

/// The profile of `host` in `h` (HostsError if no such host).
TransportProfile transport_profile(const HostsFile& h, const std::string& host);

/// As YAML, with a comment saying where it came from.
std::string to_yaml(const TransportProfile& p, const std::string& comment);

}  // namespace dcalnet::hosts
