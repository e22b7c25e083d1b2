name: four-link-push-ladder
description: 4-link, one push direction scaled 2.5-20 N s, VIP-diag vs CMA-ES (diagnostic).
seed: 0
trials: 1
plant:
  name: four_link
  options:
    n_forces: 1
    force_seed: 0
    force_noise: 0.0
  actors: 0
budget:
  episodes: 15000
  batch_size: 30
evaluation:
  every: 600
  n_eval: 1
metric: success
sweep:
  plant.force_norm:
  - 2.5
  - 5.0
  - 10.0
  - 15.0
  - 20.0
variants:
  VIP-diag:
    learner: vip-i
    hyper:
      n_act: 10
      P_z: 100000.0
      learn_sigma: false
      init_action_var: 0.05
  CMA-ES:
    learner: cmaes
    hyper:
      popsize: 30
      report: mean
