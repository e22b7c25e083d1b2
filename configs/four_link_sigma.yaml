# A fourth diagnostic beside Figure 5b (ours): VIP-diag's fixed exploration sigma^2. From the
# stiff upright start (four_link_start.yaml), which balances 5 N s by itself, VIP-diag with
# init_action_var 0.05 (std 0.22 per parameter, 39 parameters) lost it: its evaluated cost
# went from 272 at the start to 1000-16,000 and back, balancing at some evaluations only.
# The paper keeps "these factors fixed" at a value it does not give. Here the same task at
# 10 and 25 N s with sigma^2 = 0.002, 0.005, 0.02 (0.05 is four_link_start.yaml's), all else
# as four_link_start.yaml: does a smaller exploration keep and improve a good plan?
# CMA-ES (population 30) lost the same start too (5 N s: 272 at the start, 3525 at the end,
# with sigma0 = 0.3), so it runs beside VIP at the same spreads: sigma0 = sqrt(sigma^2).
name: four-link-sigma
description: 4-link, one push from the stiff start, VIP-diag and CMA-ES over their exploration spread.
seed: 0
trials: 3
plant:
  name: four_link
  options: {n_forces: 1, force_seed: 0, force_noise: 0.0, start_kp: 0.7, start_kd: 1.0}
  actors: 0
budget: {episodes: 15000, batch_size: 30}
evaluation: {every: 600, n_eval: 1}
metric: success
sweep:
  plant.force_norm: [10.0, 25.0]
variants:
  VIP-diag:
    learner: vip-i
    hyper: {n_act: 10, P_z: 1e5, learn_sigma: false}
    sweep: {init_action_var: [0.002, 0.005, 0.02]}
  CMA-ES:
    learner: cmaes
    hyper: {popsize: 30, report: mean}
    sweep: {sigma0: [0.0447, 0.0707, 0.141]}
