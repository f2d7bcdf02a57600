# The paper's case ii: case i plus measurement and input disturbances, 20 s (paper figs. 7-10), with ECAL, as a distributed system:
# planner, controller, plant and monitor as separate processes over Cyclone DDS on loopback, in
# lockstep (virtual time: deterministic, reproduces `dcalnet sim` of the same scenario and law).
#   dcalnet launch deploy/experiments/case2-ecal.yaml [--mode realtime] [--dds fastdds]
# Every key not given here takes its default (common/experiment/experiment.hpp); the run folder's
# experiment.yaml shows them all.
name: case2-ecal
scenario: ../scenarios/case2.yaml
law: ecal
mode: lockstep
backend: cyclone
