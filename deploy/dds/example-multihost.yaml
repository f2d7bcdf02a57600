# EXAMPLE ONLY, never used by default: two hosts joined by a dedicated link, here the veth pair of
# two network namespaces as in docs/DDS.md ("Several hosts on one machine"): this host
# is 10.77.0.1 on veth-dcal0, its peer 10.77.0.2. For real hosts, put the dedicated interface and
# the other hosts' addresses here, and keep discovery unicast unless the link is private.
transport:
  interfaces: [veth-dcal0]
  interface_addresses: [10.77.0.1]
  peers: [10.77.0.2]
  multicast: false
  shared_memory: false
  max_participants_per_host: 32
  honour_user_config: true
