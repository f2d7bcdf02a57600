# The paper's case iii: regulation to 1 rad with disturbances, 60 s (paper figs. 11-16), with DCAL, as a distributed system:
# planner, controller, plant and monitor as separate processes over Cyclone DDS on loopback, in
# lockstep (virtual time: deterministic, reproduces `dcalnet sim` of the same scenario and law).
#   dcalnet launch deploy/experiments/case3-dcal.yaml [--mode realtime] [--dds fastdds]
# Every key not given here takes its default (common/experiment/experiment.hpp); the run folder's
# experiment.yaml shows them all.
name: case3-dcal
scenario: ../scenarios/case3.yaml
law: dcal
mode: lockstep
backend: cyclone
