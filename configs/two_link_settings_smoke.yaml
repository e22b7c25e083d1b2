# Smoke variant of two_link_settings.yaml: a few episodes.
name: two-link-settings-smoke
description: Figure 4a's VIP-full over n_act x the history window N (smoke).
seed: 0
trials: 1
plant: {name: two_link, options: {force: 25.0}, actors: 0}
budget: {episodes: 60, batch_size: 30}
evaluation: {every: 30, n_eval: 1}
metric: success
variants:
  VIP-full:
    learner: vip-i
    hyper: {P_z: 300, learn_sigma: true, init_action_var: 0.05, L: 2}
    sweep: {n_act: [2, 5], N: [30, 60]}
