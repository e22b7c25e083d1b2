# A third diagnostic beside Figure 5b (not in the paper): the push ladder of
# four_link_ladder.yaml, but every learner starts from a stiffer upright hold. The plan's
# default start (all parameters 0.5, gains at the log-middle of their ranges) falls at every
# push of the ladder; the upright hold with Kp at 0.7 and Kd at 1.0 of their log ranges
# (plant options start_kp, start_kd -> the plant's start_params -> every learner's mean0)
# balances Figure 5b's 16 directions at 5 N s (tests/test_four_link.py). Does local search
# from there learn the larger pushes? One direction (force_seed 0) at 5 ... 25 N s; learner
# settings exactly as four_link_ladder.yaml, so the start is the only difference.
name: four-link-start-ladder
description: 4-link push ladder 5-25 N s from the stiff upright start, VIP-diag vs CMA-ES.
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
  plant.force_norm: [5.0, 10.0, 15.0, 20.0, 25.0]
variants:
  VIP-diag: {learner: vip-i, hyper: {n_act: 10, P_z: 1e5, learn_sigma: false, init_action_var: 0.05}}
  CMA-ES: {learner: cmaes, hyper: {popsize: 30, report: mean}}
