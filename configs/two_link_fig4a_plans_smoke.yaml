# Smoke variant of two_link_fig4a_plans.yaml: 2 trials x 2 batches of 30 episodes.
name: fig4a-two-link-plans-smoke
description: Figure 4a plans smoke - 2-link, F = 25 Ns, kept final plans.
seed: 0
trials: 2
plant: {name: two_link, options: {force: 25.0}, actors: 0}
budget: {episodes: 60, batch_size: 30}
evaluation: {every: 30, n_eval: 1}
metric: success
variants:
  VIP-full: {learner: vip-i, hyper: {n_act: 5, P_z: 300, learn_sigma: true, init_action_var: 0.05}}
  VIP-diag: {learner: vip-i, hyper: {n_act: 5, P_z: 300, learn_sigma: false, init_action_var: 0.05}}
  CMA-ES: {learner: cmaes, hyper: {popsize: 30, report: mean}}
