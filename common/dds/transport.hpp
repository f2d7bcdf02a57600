#pragma once
// Where DDS traffic may go. The default keeps every byte on loopback (no multicast, peer
// 127.0.0.1), as this project's machines require; a deployment profile (deploy/dds/*.yaml) can name
// other interfaces and peers for real multi-host use. A user's own CYCLONEDDS_URI or
// FASTRTPS_DEFAULT_PROFILES_FILE is honoured: then the backend applies no transport settings of
// its own and logs (warn) that the user's file is in charge.
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "config/config.hpp"

namespace dcalnet::dds {

struct TransportConfig {
  std::vector<std::string> interfaces{"lo"};          ///< Cyclone interface names
  std::vector<std::string> interface_addresses{"127.0.0.1"};  ///< Fast DDS UDPv4 whitelist
  std::vector<std::string> peers{"127.0.0.1"};        ///< unicast discovery peers
  bool multicast = false;
  bool shared_memory = false;  ///< Fast DDS SHM transport (segments cleaned on exit/start)
  int max_participants_per_host = 32;  ///< Cyclone MaxAutoParticipantIndex, Fast maxInitialPeersRange
  bool honour_user_config = true;      ///< respect CYCLONEDDS_URI / FASTRTPS_DEFAULT_PROFILES_FILE
  /// Socket receive buffer to request [bytes] (0 = the vendor's default: Cyclone asks 1 MiB, Fast
  /// DDS the OS default). Not a transport-file key: a tool sets it for its own participants (the
  /// recorder, so that a burst does not overflow the kernel buffer: UdpRcvbufErrors). The kernel
  /// grants at most net.core.rmem_max; both vendors accept what they get.
  int socket_receive_buffer_bytes = 0;
  /// Telemetry write batching [ms] (transport-file key, optional; 0 = off): a service's telemetry
  /// participant (services/svc/node.cpp) packs what each of its writers writes within one period
  /// into one datagram instead of one datagram per sample, so that a reader of the 1 kHz
  /// telemetry streams (monitor, recorder, watcher) wakes once per period and writer, not once per
  /// sample. Samples reach readers up to this much later; the control domain is never batched.
  int telemetry_batch_ms = 25;
  /// Write batching of this participant [ms] (0 = off; not a transport-file key: ServiceNode sets
  /// it from telemetry_batch_ms on its telemetry participant). Cyclone: Internal/WriteBatch and a
  /// flush of every writer each period, before an acknowledgment wait and when a writer goes
  /// away. Fast DDS 2.9 has no write batching: its driver sends each sample at once (and says so).
  int write_batch_ms = 0;
};

/// A bad transport file: "file:line: transport.<key> = 'value': reason" (a config::Error).
class TransportError : public config::Error {
 public:
  using config::Error::Error;
  explicit TransportError(const config::Error& e) : config::Error(e) {}
};

/// Loads a deployment transport profile (deploy/dds/*.yaml; schema in transport.cpp, reference in
/// docs/CONFIG.md); TransportError on any bad key or value.
TransportConfig load_transport(const std::filesystem::path& file);

/// `dcalnet check` and docs/CONFIG.md: the transport kind of file.
config::Kind transport_kind();

}  // namespace dcalnet::dds
