# The issue's benchmark sweep: 3 cases x 4 laws x 8 delays x 6 losses x 5 seeds = 2 880 points.
#   /usr/bin/time -v build/bin/dcalnet study deploy/studies/grid-2880.yaml --out runs/grid-2880 -j 2 --no-validate
name: grid-2880
description: "3 cases x 4 laws x 8 total loop delays x 6 loss rates x 5 seeds (in process, lockstep semantics)."
cases:
  - {scenario: ../scenarios/case1.yaml}
  - {scenario: ../scenarios/case2.yaml}
  - {scenario: ../scenarios/case3.yaml}
laws: [ecal, dcal, eccl, dccl]
seeds: 5
grid:
  delay_steps: [0, 1, 2, 3, 4, 5, 6, 8]
  loss: [0, 0.01, 0.02, 0.05, 0.1, 0.2]
base:
  plant: {max_command_age_steps: 64}
