name: cannon-line-search
description: Cannon, VIP-I with the line search "double" (default) vs "bb".
seed: 0
trials: 20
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
  hyper:
    n_act: 5
    P_z: 10
sweep:
  line_search:
  - double
  - bb
