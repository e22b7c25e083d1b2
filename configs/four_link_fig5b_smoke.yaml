# Smoke variant of four_link_fig5b.yaml, with the rollouts on 1 simulator actor (needs 2 CPUs).
name: fig5b-four-link-smoke
description: Figure 5b smoke - 4-link, VIP-I (diag), rollouts on a simulator actor.
seed: 0
trials: 2
plant: {name: four_link, options: {n_forces: 16, force_norm: 25.0, force_noise: 2.5}, actors: 1}
budget: {episodes: 60, batch_size: 30}
evaluation: {every: 30, n_eval: 4}
metric: success
learner: {name: vip-i, hyper: {n_act: 10, P_z: 1e5, learn_sigma: false, init_action_var: 0.05}}
