name: fig4a-two-link-plans
description: Figure 4a's lines, 5 trials, keeping their final plans for vip-sweep
  robustness.
seed: 0
trials: 5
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
