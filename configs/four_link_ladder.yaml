# A second diagnostic beside Figure 5b (not in the paper): how large a push can VIP-diag and
# CMA-ES learn to recover from, starting from the plan's start (all parameters 0.5)?
# four_link_single.yaml showed that neither learns any of four fixed 25 N s pushes in
# 15,000 episodes; here ONE direction (force_seed 0, the first of Figure 5b's 16) is scaled
# to |F| = 2.5 ... 20 N s. The start plan falls at every one of them (after 1.5 s at
# 2.5 N s, 0.36 s at 20 N s), so each point asks whether local search from the start
# finds a balancing plan at all, and where that stops. Settings as four_link_single.yaml.
name: four-link-push-ladder
description: 4-link, one push direction scaled 2.5-20 N s, VIP-diag vs CMA-ES (diagnostic).
seed: 0
trials: 3
plant: {name: four_link, options: {n_forces: 1, force_seed: 0, force_noise: 0.0}, actors: 0}
budget: {episodes: 15000, batch_size: 30}
evaluation: {every: 600, n_eval: 1}
metric: success
sweep:
  plant.force_norm: [2.5, 5.0, 10.0, 15.0, 20.0]
variants:
  VIP-diag: {learner: vip-i, hyper: {n_act: 10, P_z: 1e5, learn_sigma: false, init_action_var: 0.05}}
  CMA-ES: {learner: cmaes, hyper: {popsize: 30, report: mean}}
