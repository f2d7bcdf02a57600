# Gilbert burst loss with the same 5 % average as loss_5pct.yaml, for comparing bursty with
# independent loss: P(bad) = p_gb / (p_gb + p_bg) = 0.01 / 0.20 = 5 %, every sample in the bad
# state is lost, a burst lasts 1 / p_bg = 5.3 samples on average (5.3 ms at 1 kHz).
state:
  loss: {model: gilbert_elliott, p_gb: 0.01, p_bg: 0.19, loss_good: 0.0, loss_bad: 1.0}
command:
  loss: {model: gilbert_elliott, p_gb: 0.01, p_bg: 0.19, loss_good: 0.0, loss_bad: 1.0}
