# The default robustness study (`./deploy/run-study.sh` runs it after the paper's reproduction):
# the three cases of section 4 with the four laws over a delay × loss grid, 5 seeds where a link
# is random. Keys: docs/CONFIG.md ("Sweep"); `dcalnet check` validates the file. A point's delay
# is the total loop delay (state link + command link) in control periods; its loss acts on each link.
#   dcalnet study deploy/studies/default.yaml --out runs/study-default -j 2
name: default
description: "Cases i-iii x ECAL, DCAL, ECCL, DCCL over total loop delay x packet loss (lockstep, in process)."
cases:
  - {scenario: ../scenarios/case1.yaml}
  - {scenario: ../scenarios/case2.yaml}
  - {scenario: ../scenarios/case3.yaml}
laws: [ecal, dcal, eccl, dccl]
seeds: 5
grid:
  delay_steps: [0, 2, 4, 8]
  delay_split: 0.5
  jitter_steps: [0]
  loss: [0, 0.05, 0.2]
  burst_len: [1]
base:
  # Up to 60 periods of delay must not make every command stale (the default ages them out after 20).
  plant: {max_command_age_steps: 64}
validate:
  - {case: case2, law: dcal, delay_steps: 2, loss: 0.05, seed: 1}
