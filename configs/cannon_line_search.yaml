# The line search of the I-projection (ours, not the paper's; see vip/optimize.py,
# LINE_SEARCHES): VIP-I on Figure 3's setting with the default rule "double" against the
# Barzilai-Borwein rule "bb". The two lines differ only in line_search; the report shows
# both with the time per trial.
name: cannon-line-search
description: Cannon, VIP-I with the line search "double" (default) vs "bb".
seed: 0
trials: 20
plant: {name: cannon}
budget: {episodes: 1000, batch_size: 10}
evaluation: {every: 50, n_eval: 20}
metric: distance
learner: {name: vip-i, hyper: {n_act: 5, P_z: 10}}
sweep:
  line_search: [double, bb]
