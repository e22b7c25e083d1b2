name: sweep-cannon-nact-pz-n
description: Cannon, VIP sweep over projection x n_act x P_z x N.
seed: 0
trials: 10
plant:
  name: cannon
budget:
  episodes: 1000
  batch_size: 10
evaluation:
  every: 50
  n_eval: 20
metric: distance
learner:
  name: vip-i
sweep:
  n_act:
  - 5
  - 10
  - 15
  N:
  - 100
  - 300
  - 1000
variants:
  VIP-I:
    projection: I
    sweep:
      P_z:
      - 10
      - 300
      - 100000.0
  VIP-M:
    projection: M
