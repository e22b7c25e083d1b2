# The project's main job (`make run`): Figure 3 in small. VIP-I, VIP-M and CRKR on the
# Cannon, 4 seeds x 600 episodes in batches of 10, on a local Ray; a few minutes on 2 cores.
# Writes the MLflow store to ./mlflow.db + ./mlruns and the figure to ./outputs/main.png.
name: main-cannon
description: Cannon task, VIP with the I- and the M-projection against CRKR (Figure 3, short).
seed: 0
trials: 4
plant: {name: cannon}
budget: {episodes: 600, batch_size: 10}
evaluation: {every: 50, n_eval: 20}
metric: distance
variants:
  VIP-I: {learner: vip-i, hyper: {n_act: 5, P_z: 10}}
  VIP-M: {learner: vip-m, hyper: {n_act: 5, P_z: 10}}
  CRKR: {learner: crkr, hyper: {bandwidth: 1.0, lam: 1.0}}
output: {plot: outputs/main.png, table: outputs/main.csv}
