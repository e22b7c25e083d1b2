name: sweep-two-link-nact-pz
description: 2-link multi-force (Figure 5a's task), VIP sweep over projection x n_act
  x P_z.
seed: 0
trials: 3
plant:
  name: two_link
  options:
    force_range:
    - 0.0
    - 25.0
  actors: 0
budget:
  episodes: 15000
  batch_size: 30
  checkpoint_every: 3000
evaluation:
  every: 300
  n_eval: 20
metric: success
learner:
  name: vip-i
  hyper:
    n_act: 5
    P_z: 300
    learn_sigma: false
    init_action_var: 0.05
sweep:
  n_act:
  - 2
  - 5
  - 10
variants:
  VIP-I:
    projection: I
    sweep:
      P_z:
      - 10
      - 300
      - 100000.0
  VIP-M:
    projection: M
