# A poor wireless-like link: 5 ms ± normal(1 ms) delay, light burst loss (≈ 2 %), 1 % duplicates
# and 1 % of samples overtaken (held 4 ms extra). For robustness runs, not a calibrated model.
state:
  delay_s: 0.005
  jitter: {distribution: normal, width_s: 0.001}
  loss: {model: gilbert_elliott, p_gb: 0.005, p_bg: 0.25, loss_good: 0.001, loss_bad: 0.9}
  duplicate_p: 0.01
  reorder: {p: 0.01, extra_delay_s: 0.004}
command:
  delay_s: 0.005
  jitter: {distribution: normal, width_s: 0.001}
  loss: {model: gilbert_elliott, p_gb: 0.005, p_bg: 0.25, loss_good: 0.001, loss_bad: 0.9}
  duplicate_p: 0.01
  reorder: {p: 0.01, extra_delay_s: 0.004}
