# 5 % independent (Bernoulli) loss on both directions, no delay.
state:
  loss: {model: bernoulli, p: 0.05}
command:
  loss: {model: bernoulli, p: 0.05}
