# Smoke variant of two_link_sigma.yaml: a few episodes.
name: two-link-sigma-smoke
description: Figure 4a's VIP-diag over its fixed exploration sigma^2 (smoke).
seed: 0
trials: 1
plant: {name: two_link, options: {force: 25.0}, actors: 0}
budget: {episodes: 60, batch_size: 30}
evaluation: {every: 30, n_eval: 1}
metric: success
variants:
  VIP-diag:
    learner: vip-i
    hyper: {n_act: 5, P_z: 300, learn_sigma: false}
    sweep: {init_action_var: [0.005, 0.02]}
