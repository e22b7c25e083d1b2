name: fig4b-two-link-noisy-force
description: Figure 4b - 2-link, F = 25 + U[-2.5, 0] Ns, VIP-diag vs CMA-ES.
seed: 0
trials: 20
plant:
  name: two_link
  options:
    force: 25.0
    force_noise:
    - -2.5
    - 0.0
  actors: 0
budget:
  episodes: 15000
  batch_size: 30
evaluation:
  every: 300
  n_eval: 20
metric: success
variants:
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
