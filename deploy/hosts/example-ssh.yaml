# EXAMPLE ONLY (not tested here: this machine has no other hosts). Three real machines on a private
# control network 192.168.50.0/24:
#   desk   this machine: runs `dcalnet launch EXP --hosts deploy/hosts/example-ssh.yaml`, the
#          launcher's own participants and the monitor (the run folder is collected here)
#   rig    the robot's real-time PC: the plant (in a real cell, the plant service drives the arm)
#   ctrl   the controller PC: controller and planner
#
# What each remote host needs (once):
#   - dcalnet built there (./deploy/setup.sh && cmake ... as in README.md); `bin_dir` is the
#     build's bin folder relative to the remote user's home (or leave it out when the dcalnet-*
#     programs are on the remote PATH) — never an absolute path of this machine;
#   - key-based ssh from this machine without a prompt (`ssh -o BatchMode=yes robot@rig.lab true`
#     must succeed): the launcher starts each service as
#       ssh -o BatchMode=yes -tt robot@rig.lab 'cd dcalnet-runs/<run> && exec dcalnet/build/bin/dcalnet-plant ...'
#     after copying the resolved experiment and the host's transport profile into
#     ~/dcalnet-runs/<run>/ with scp, and copies the logs and record files back at the end;
#   - the control network's interface named below; DDS discovery is unicast to the three addresses
#     (no multicast), so the hosts need no other configuration. Open UDP 7400-7700 between them.
# Wire faults (nftables) need namespace hosts: on real machines only process faults apply.
kind: ssh
hosts:
  desk:
    address: 192.168.50.1
    interface: eth1
    services: [monitor, telemetry, launcher]
  rig:
    ssh: robot@rig.lab
    address: 192.168.50.11
    interface: enp3s0
    bin_dir: dcalnet/build/bin
    work_dir: dcalnet-runs
    services: [plant]
  ctrl:
    ssh: control@ctrl.lab
    address: 192.168.50.12
    interface: enp2s0
    bin_dir: dcalnet/build/bin
    work_dir: dcalnet-runs
    services: [controller, planner]
