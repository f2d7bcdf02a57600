# The paper's case i: no disturbance, periodic move/dwell, 20 s (paper figs. 3-6), with ECAL, as a distributed system:
# planner, controller, plant and monitor as separate processes over Cyclone DDS on loopback, in
# lockstep (virtual time: deterministic, reproduces `dcalnet sim` of the same scenario and law).
#   dcalnet launch deploy/experiments/case1-ecal.yaml [--mode realtime] [--dds fastdds]
# Every key not given here takes its default (common/experiment/experiment.hpp); the run folder's
# experiment.yaml shows them all.
name: case1-ecal
scenario: ../scenarios/case1.yaml
law: ecal
mode: lockstep
backend: cyclone
