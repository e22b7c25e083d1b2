name: four-link-sigma
description: 4-link, one push from the stiff start, VIP-diag and CMA-ES over their
  exploration spread.
seed: 0
trials: 3
plant:
  name: four_link
  options:
    n_forces: 1
    force_seed: 0
    force_noise: 0.0
    start_kp: 0.7
    start_kd: 1.0
  actors: 0
budget:
  episodes: 15000
  batch_size: 30
evaluation:
  every: 600
  n_eval: 1
metric: success
sweep:
  plant.force_norm:
  - 10.0
  - 25.0
variants:
  VIP-diag:
    learner: vip-i
    hyper:
      n_act: 10
      P_z: 100000.0
      learn_sigma: false
    sweep:
      init_action_var:
      - 0.002
      - 0.005
      - 0.02
  CMA-ES:
    learner: cmaes
    hyper:
      popsize: 30
      report: mean
    sweep:
      sigma0:
      - 0.0447
      - 0.0707
      - 0.141
