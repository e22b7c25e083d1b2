name: two-link-sigma
description: Figure 4a's VIP-diag over its fixed exploration sigma^2 (2-link, F =
  25 Ns).
seed: 0
trials: 3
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
  VIP-diag:
    learner: vip-i
    hyper:
      n_act: 5
      P_z: 300
      learn_sigma: false
    sweep:
      init_action_var:
      - 0.005
      - 0.01
      - 0.02
