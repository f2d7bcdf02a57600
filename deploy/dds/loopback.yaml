# The default transport (= dds::TransportConfig{}): every byte stays on loopback. Unicast discovery
# to 127.0.0.1, no multicast, Fast DDS whitelists 127.0.0.1. A user's own CYCLONEDDS_URI or
# FASTRTPS_DEFAULT_PROFILES_FILE takes over when honour_user_config is true (logged as a warning).
transport:
  interfaces: [lo]                   # Cyclone NetworkInterface names
  interface_addresses: [127.0.0.1]   # Fast DDS UDPv4 interface whitelist
  peers: [127.0.0.1]                 # unicast discovery peers (both vendors)
  multicast: false
  shared_memory: false               # Fast DDS SHM transport (Cyclone: ignored)
  max_participants_per_host: 32      # Cyclone MaxAutoParticipantIndex, Fast maxInitialPeersRange
  honour_user_config: true
  telemetry_batch_ms: 25             # services send telemetry in 25 ms batches (Cyclone; 0 = per sample)
