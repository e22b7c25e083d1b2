name: fig5a-two-link-multi-force
description: Figure 5a - 2-link multi-force, I- vs M-projection vs VIP-single.
seed: 0
trials: 20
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
variants:
  VIP-I:
    projection: I
  VIP-M:
    projection: M
  VIP-I (v):
    projection: I
    hyper:
      target_weights: v
  VIP-M (model):
    projection: M
    hyper:
      target_weights: model
  VIP-single:
    projection: I
    plant:
      options:
        force_noise:
        - -1.25
        - 1.25
    sweep:
      plant.force:
      - 2.5
      - 5.0
      - 7.5
      - 10.0
      - 12.5
      - 15.0
      - 17.5
      - 20.0
      - 22.5
      - 25.0
  VIP-I one policy a batch:
    projection: I
    sweep:
      budget.situations_per_batch:
      - 1
  VIP-M one policy a batch:
    projection: M
    sweep:
      budget.situations_per_batch:
      - 1
  C-REPS:
    learner: creps
  C-CMA-ES:
    learner: ccmaes
  VIP-I range 0-27.5 N s:
    projection: I
    plant:
      options:
        force_range:
        - 0.0
        - 27.5
