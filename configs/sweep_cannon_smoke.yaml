# Smoke variant of sweep_cannon.yaml: 2 x 2 x 2 x 2 points, 1 trial x 60 episodes.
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
  projection: [I, M]
  n_act: [5, 10]
  P_z: [10, 1e5]
  N: [100, 1000]
