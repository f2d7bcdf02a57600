# Three hosts on this machine, each a network namespace that dcalnet makes and removes itself
# (`dcalnet hosts up|down deploy/hosts/netns-3.yaml`, or automatically around
# `dcalnet launch EXP --hosts deploy/hosts/netns-3.yaml`). Each host has one veth to a switch
# namespace and a private address from the subnet in this order (.1, .2, .3); its DDS transport
# profile is generated (its interface only, unicast peers = the three addresses, no multicast, no
# shared memory). Wire faults of an experiment act in the switch (services/hosts/wire_faults.hpp).
#
# The plant is alone on its host, so a fault "at the plant's host" cuts only the plant off; the
# controller and the planner share one; the monitor (and telemetry) watch from the third, which
# also carries the launcher's own participants (heartbeats, experiment control).
kind: netns
network:
  subnet: 10.77.0.0/24
hosts:
  plant-host:
    services: [plant]
  control-host:
    services: [controller, planner]
  ops-host:
    services: [monitor, telemetry, launcher]
