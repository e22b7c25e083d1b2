# The hyperparameter sweep: n_act, P_z and the history window N for both projections on
# the Cannon (2 x 3 x 3 x 3 = 54 sweep points x 20 trials). Compare the points in the
# MLflow UI: select the runs of this experiment, "Compare", parallel coordinates of
# n_act, P_z, N, projection against final_cost_median.
name: sweep-cannon-nact-pz-n
description: Cannon, VIP sweep over projection x n_act x P_z x N.
seed: 0
trials: 20
plant: {name: cannon}
budget: {episodes: 1000, batch_size: 1}
evaluation: {every: 50, n_eval: 20}
metric: distance
learner: {name: vip-i}
sweep:
  projection: [I, M]
  n_act: [5, 10, 15]
  P_z: [10, 300, 1e5]
  N: [100, 1000, 10000]
