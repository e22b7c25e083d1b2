# The hyperparameter sweep: n_act, P_z and the history window N for both projections on
# the Cannon (VIP-I: 3 x 3 x 3, VIP-M: 3 x 3 = 36 sweep points x 10 trials) at Figure 3's
# budget (1000 episodes in batches of 10; about 2 h of one core). P_z is an
# I-projection option, so only VIP-I sweeps it; N stops at the budget of 1000 episodes (a
# window of 10000 holds the same 1000 samples as one of 1000). Compare the points in the
# MLflow UI: select the runs of this experiment, "Compare", parallel coordinates of
# n_act, P_z, N, projection against final_cost_median.
name: sweep-cannon-nact-pz-n
description: Cannon, VIP sweep over projection x n_act x P_z x N.
seed: 0
trials: 10
plant: {name: cannon}
budget: {episodes: 1000, batch_size: 10}
evaluation: {every: 50, n_eval: 20}
metric: distance
learner: {name: vip-i}
sweep:
  n_act: [5, 10, 15]
  N: [100, 300, 1000]
variants:
  VIP-I: {projection: I, sweep: {P_z: [10, 300, 1e5]}}
  VIP-M: {projection: M}
