# Smoke variant of sweep_two_link.yaml: VIP-I 2 x 2 and VIP-M 2 points, 1 trial x 60
# episodes.
name: sweep-two-link-nact-pz-smoke
description: 2-link multi-force VIP sweep smoke.
seed: 0
trials: 1
plant: {name: two_link, options: {force_range: [0.0, 25.0]}, actors: 0}
budget: {episodes: 60, batch_size: 30, checkpoint_every: 30}
evaluation: {every: 30, n_eval: 5}
metric: success
learner: {name: vip-i, hyper: {n_act: 5, P_z: 300, learn_sigma: false, init_action_var: 0.05}}
sweep:
  n_act: [2, 5]
variants:
  VIP-I: {projection: I, sweep: {P_z: [10, 300]}}
  VIP-M: {projection: M}
