# Mixed vendors: the planner on Fast DDS hands the DCAL table to a controller on Cyclone DDS (the
# plant and monitor on Cyclone too), lockstep so that the run reproduces the single-vendor one.
#   dcalnet launch deploy/experiments/mixed-vendor-case2-dcal.yaml
name: mixed-vendor-case2-dcal
scenario: ../scenarios/case2.yaml
law: dcal
mode: lockstep
backend: cyclone
processes:
  planner: {backend: fastdds}
  controller: {backend: cyclone}
