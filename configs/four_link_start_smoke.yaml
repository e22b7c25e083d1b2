# Smoke variant of four_link_start.yaml: two magnitudes, a few episodes.
name: four-link-start-ladder-smoke
description: 4-link start ladder smoke - VIP-diag vs CMA-ES from the stiff upright start.
seed: 0
trials: 2
plant:
  name: four_link
  options: {n_forces: 1, force_seed: 0, force_noise: 0.0, start_kp: 0.7, start_kd: 1.0}
  actors: 0
budget: {episodes: 60, batch_size: 30}
evaluation: {every: 30, n_eval: 1}
metric: success
sweep:
  plant.force_norm: [5.0, 25.0]
variants:
  VIP-diag: {learner: vip-i, hyper: {n_act: 10, P_z: 1e5, learn_sigma: false, init_action_var: 0.05}}
  CMA-ES: {learner: cmaes, hyper: {popsize: 30, report: mean}}
