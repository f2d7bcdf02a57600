# Case ii with DCAL over links that lose 5 % of the states and commands (independent losses).
# A lost state is answered by an empty command; a lost command leaves the previous one applied.
#   dcalnet launch deploy/experiments/lossy-case2-dcal.yaml
name: lossy-case2-dcal
scenario: ../scenarios/case2.yaml
law: dcal
mode: lockstep
backend: cyclone
links:
  file: ../links/loss_5pct.yaml
  state: state
  command: command
seed: 1
