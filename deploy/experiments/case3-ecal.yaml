# The paper's case iii: regulation to 1 rad with disturbances, 60 s (paper figs. 11-16), with ECAL, as a distributed system:
# planner, controller, plant and monitor as separate processes over Cyclone DDS on loopback, in
# lockstep (virtual time: deterministic, reproduces `dcalnet sim` of the same scenario and law).
#   dcalnet launch deploy/experiments/case3-ecal.yaml [--mode realtime] [--dds fastdds]
# Every key not given here takes its default (common/experiment/experiment.hpp); the run folder's
# experiment.yaml shows them all.
name: case3-ecal
scenario: ../scenarios/case3.yaml
law: ecal
mode: lockstep
backend: cyclone
