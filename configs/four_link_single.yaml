# A diagnostic beside Figure 5b (not in the paper): the 4-link robot with ONE fixed push of
# 25 N s per sweep point (n_forces 1, no noise; force_seed picks the direction; seed 0 is
# the first of Figure 5b's 16), learned from scratch by VIP-diag (Figure 5b's settings) and
# by CMA-ES (population 30 = the batch; mean evaluated, best-so-far in the report's
# learner table), as Figure 4a on the 2-link. Question: is a single 4-link push learnable
# from the plan's start (all parameters 0.5) at all within 15,000 episodes? If it is and
# the 16-push task is not, the difficulty is the multi-situation learning; if it is not,
# it is the exploration from the start. One situation per point, so VIP computes one policy
# per batch: a trial costs minutes, not hours.
name: four-link-single-push
description: 4-link, one fixed 25 N s push per point, VIP-diag vs CMA-ES (diagnostic).
seed: 0
trials: 3
plant: {name: four_link, options: {n_forces: 1, force_norm: 25.0, force_noise: 0.0}, actors: 0}
budget: {episodes: 15000, batch_size: 30}
evaluation: {every: 600, n_eval: 1}
metric: success
sweep:
  plant.force_seed: [0, 1, 2, 3]
variants:
  VIP-diag: {learner: vip-i, hyper: {n_act: 10, P_z: 1e5, learn_sigma: false, init_action_var: 0.05}}
  CMA-ES: {learner: cmaes, hyper: {popsize: 30, report: mean}}
