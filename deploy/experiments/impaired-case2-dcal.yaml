# Case ii with DCAL over impaired links (deploy/links/): 2 ms ± 1 ms on the state and command links.
# In lockstep, delays count in whole steps and every decision is seeded (seed below), so the
# run is repeatable; with --mode realtime the same preset acts on the wall clock.
#   dcalnet launch deploy/experiments/impaired-case2-dcal.yaml
name: impaired-case2-dcal
scenario: ../scenarios/case2.yaml
law: dcal
mode: lockstep
backend: cyclone
links:
  file: ../links/delay_2ms_jitter_1ms.yaml
  state: state
  command: command
seed: 1
