name: fig3-cannon
description: Figure 3 - Cannon, VIP-I vs VIP-M vs CRKR, 20 trials.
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
variants:
  VIP-I:
    learner: vip-i
    hyper:
      n_act: 5
      P_z: 10
  VIP-M:
    learner: vip-m
    hyper:
      n_act: 5
      P_z: 10
  CRKR:
    learner: crkr
    hyper:
      bandwidth: 1.0
      lam: 1.0
  C-REPS:
    learner: creps
  C-CMA-ES:
    learner: ccmaes
