name: fig4a-two-link-single-force
description: Figure 4a - 2-link, F = 25 Ns, VIP-full vs VIP-diag vs CMA-ES.
seed: 0
trials: 20
plant:
  name: two_link
  options:
    force: 25.0
  actors: 0
budget:
  episodes: 15000
  batch_size: 30
evaluation:
  every: 300
  n_eval: 1
metric: success
variants:
  VIP-full:
    learner: vip-i
    hyper:
      n_act: 5
      P_z: 300
      learn_sigma: true
      init_action_var: 0.05
  VIP-diag:
    learner: vip-i
    hyper:
      n_act: 5
      P_z: 300
      learn_sigma: false
      init_action_var: 0.05
  CMA-ES:
    learner: cmaes
    hyper:
      popsize: 30
      report: mean
