name: fig5b-four-link
description: Figure 5b - 4-link, 16 random forces, VIP-I (diag).
seed: 0
trials: 3
plant:
  name: four_link
  options:
    n_forces: 16
    force_norm: 25.0
    force_noise: 2.5
  actors: 0
budget:
  episodes: 60000
  batch_size: 30
  checkpoint_every: 3000
evaluation:
  every: 600
  n_eval: 16
metric: success
learner:
  name: vip-i
  hyper:
    n_act: 10
    P_z: 100000.0
    learn_sigma: false
    init_action_var: 0.05
variants:
  VIP-I:
    projection: I
  C-REPS:
    learner: creps
  C-CMA-ES:
    learner: ccmaes
