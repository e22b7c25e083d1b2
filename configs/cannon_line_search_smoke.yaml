# Smoke variant of cannon_line_search.yaml: 2 trials x 100 episodes.
name: cannon-line-search-smoke
description: Cannon line search smoke - VIP-I "double" vs "bb".
seed: 0
trials: 2
plant: {name: cannon}
budget: {episodes: 100, batch_size: 10}
evaluation: {every: 50, n_eval: 10}
metric: distance
learner: {name: vip-i, hyper: {n_act: 5, P_z: 10}}
sweep:
  line_search: [double, bb]
