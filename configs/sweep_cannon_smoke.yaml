# Smoke variant of sweep_cannon.yaml: VIP-I 2 x 2 x 2, VIP-M 2 x 2 points, 1 trial x 60
# episodes. Every swept value matters at this budget (all 12 trials differ; checked): both
# windows N are below the 60 samples the history reaches (at N = 20 with n_act = 10 the P_z
# clamp never bit, so N starts at 30), and only VIP-I sweeps P_z.
name: sweep-cannon-nact-pz-n-smoke
description: Cannon, VIP sweep smoke.
seed: 0
trials: 1
plant: {name: cannon}
budget: {episodes: 60, batch_size: 1}
evaluation: {every: 30, n_eval: 5}
metric: distance
learner: {name: vip-i}
sweep:
  n_act: [5, 10]
  N: [30, 50]
variants:
  VIP-I: {projection: I, sweep: {P_z: [10, 1e5]}}
  VIP-M: {projection: M}
