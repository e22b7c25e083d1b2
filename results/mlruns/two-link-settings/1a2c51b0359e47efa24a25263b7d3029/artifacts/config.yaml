name: two-link-settings
description: Figure 4a's VIP-full over n_act x the history window N (2-link, F = 25
  Ns).
seed: 0
trials: 2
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
      P_z: 300
      learn_sigma: true
      init_action_var: 0.05
    sweep:
      n_act:
      - 2
      - 5
      - 10
      N:
      - 300
      - 1000
      - 3000
