# 2 ms one-way delay with ±1 ms uniform jitter on both directions (netem "delay 2ms 1ms" style;
# here jitter never reorders: a sample is held until the one before it is released).
state:
  delay_s: 0.002
  jitter: {distribution: uniform, width_s: 0.001}
command:
  delay_s: 0.002
  jitter: {distribution: uniform, width_s: 0.001}
