# Theorem 1 of Sadegh & Horowitz (1990): with the true parameters (ECCL/DCCL), no disturbance and
# exact compensation, V of (24) decays at least as exp(-gamma t), gamma = min(sigma_v/lambda_M,
# lambda_p) (30). Exact compensation rules out stiction (a sampled sign(x_v) cannot cancel it at
# rest), so this arm has no Coulomb term; the load is constant (0 kg) and e(0) != 0.
# `dcalnet reproduce` also runs it with the arm's real Coulomb friction, to show what stiction does.
name: theorem1
description: "Theorem 1: ECCL with true, constant parameters, no disturbance, no Coulomb friction, e(0) = (0.2, -0.3) rad"
arm:
  l1: 0.4
  l2: 0.4
  m1: 10.0
  m2: 3.025
  I1: 2.393
  I2: 0.075
  c_cm1: 0.0
  c_cm2: 0.0
  c_l1: 5.3
  c_l2: 1.1
payload: {mass: 0.0, t_start: 0.0, t_end: 0.0}
trajectory: {kind: move_dwell, amplitude: 1.0, move_time: 1.0, dwell_time: 1.0}
controller:
  gains: {sigma_v: 40.0, sigma_p: 20.0, sigma_n: 10.0, lambda_p: 5.0}
  K: [5.0, 1.0, 1.0]
  theta_hat0: [0.0, 0.0, 0.0]
  fixed_theta: initial_true
timing: {duration: 5.0, control_period: 0.001, plant_substep: 0.0001, record_period: 0.001}
initial_state:
  q: [0.2, -0.3]
  qd: [0.0, 0.0]
seed: 1
