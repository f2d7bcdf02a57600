# Case ii on direct-drive motors: case2.yaml with the drives' torque saturated per joint
# (arm.torque_limit, applied and counted by the plant; summary.json saturated_s). Limits: the
# maximum output torque of the Megatorque class of direct-drive motors the paper's arm (an NSK
# direct-drive SCARA) uses. NSK's EDD Megatorque manual lists the PS and PN series by model,
# whose number is the maximum torque in N·m (M-PS1006 … M-PS3090, M-PN4135, M-PN4180): the base
# joint gets the largest, a PN4180-class motor (180 N·m), the elbow a PS3090-class one (90 N·m).
# The unimpaired DCAL runs stay below both (case ii peaks at 134 / 78 N·m); ECAL's drifting Θ̂
# commands over 1000 N·m and saturates.
# Case ii of Sadegh & Horowitz (1990), section 4, made exact in docs/SCENARIOS.md:
# as case i plus d_p = 0.5 sin(2pi 10 t) rad, d_v = 1.0 sin(2pi 15 t) rad/s, d_q = 5.0 sin(2pi 2 t) N m;
# repeated quintic move/dwell on both joints.
name: case2-dd
description: "Case ii: as case i plus sinusoidal measurement and input disturbances (paper figs. 7-10); direct-drive torque limits 180 / 90 N m"
arm:
  l1: 0.4
  l2: 0.4
  m1: 10.0
  m2: 3.025
  I1: 2.393        # about the centroid, includes the rotor
  I2: 0.075
  c_cm1: 2.0       # Coulomb / stiction magnitude [N m]
  c_cm2: 0.5
  c_l1: 5.3        # viscous [N m s/rad]
  c_l2: 1.1
  torque_limit: [180.0, 90.0]   # N m per joint: PN4180- and PS3090-class Megatorque motors
payload:
  mass: 10.0       # point mass at the tip of link 2 [kg]
  t_start: 4.0     # 0 kg until here, linear ramp ...
  t_end: 8.0       # ... to 10 kg here, then held
trajectory:
  kind: move_dwell # 0 -> 1 rad in 1 s, dwell 1 s, 1 -> 0 rad in 1 s, dwell 1 s; period 4 s
  amplitude: 1.0
  move_time: 1.0
  dwell_time: 1.0
disturbances:
  d_p: {amplitude: 0.5, frequency_hz: 10.0}
  d_v: {amplitude: 1.0, frequency_hz: 15.0}
  d_q: {amplitude: 5.0, frequency_hz: 2.0}
controller:
  gains: {sigma_v: 40.0, sigma_p: 20.0, sigma_n: 10.0, lambda_p: 5.0}
  K: [5.0, 1.0, 1.0]
  theta_hat0: [0.0, 0.0, 0.0]
  fixed_theta: final_true   # ECCL/DCCL baselines use the loaded arm's Θ (held from 8 s on)
timing:
  duration: 20.0
  control_period: 0.001
  plant_substep: 0.0001    # RK4, 10 substeps per control period
  record_period: 0.001
initial_state:
  q: [0.0, 0.0]
  qd: [0.0, 0.0]
seed: 1
