# Realtime example: case ii with DCAL, the plant ticking on the wall clock at 1 kHz (20 s of wall
# time). The controller answers each state as it arrives; the plant applies the newest valid
# command, rejects stale ones (older than 20 periods) and goes to its safe hold after 50 periods
# without one. network.json reports the measured latencies and misses.
#   dcalnet launch deploy/experiments/realtime-case2-dcal.yaml
name: realtime-case2-dcal
scenario: ../scenarios/case2.yaml
law: dcal
mode: realtime
backend: cyclone
controller:
  hold_periods: 5          # hold the last torque 5 ms without a new state, then damp
  damping: 5.0
  state_deadline_s: 0.005
plant:
  max_command_age_steps: 20
  safe_hold_after: 50
  safe_hold_damping: 20.0
processes:
  controller: {restart: true, max_restarts: 3}   # a crashed controller is restarted: the loop resumes
