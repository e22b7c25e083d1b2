name: fig5b-four-link-start
description: Figure 5b from the stiff upright start - VIP-I (diag), C-REPS, C-CMA-ES.
seed: 0
trials: 4
plant:
  name: four_link
  options:
    n_forces: 16
    force_norm: 25.0
    force_noise: 2.5
    start_kp: 0.7
    start_kd: 1.0
  actors: 0
budget:
  episodes: 60000
  batch_size: 30
  checkpoint_every: 3000
evaluation:
  every: 600
  n_eval: 16
metric: success
learner:
  name: vip-i
  hyper:
    n_act: 10
    P_z: 100000.0
    learn_sigma: false
    init_action_var: 0.05
variants:
  VIP-I:
    projection: I
  C-REPS:
    learner: creps
  C-CMA-ES:
    learner: ccmaes
  VIP-I sigma2 0.002:
    projection: I
    hyper:
      init_action_var: 0.002
  C-REPS var 0.002:
    learner: creps
    hyper:
      initial_var: 0.002
  C-CMA-ES sigma0 0.0447:
    learner: ccmaes
    hyper:
      sigma0: 0.0447
  VIP-I sigma2 0.002 one policy a batch:
    projection: I
    hyper:
      init_action_var: 0.002
    sweep:
      budget.situations_per_batch:
      - 1
  VIP-I sigma2 0.002 one policy a batch flat Sigma_0:
    projection: I
    hyper:
      init_action_var: 1.0
      sigma2_action: 0.002
    sweep:
      budget.situations_per_batch:
      - 1
  VIP-I sigma2 0.002 one policy a batch local:
    projection: I
    hyper:
      init_action_var: 0.002
      init_state_var: 0.05
    sweep:
      budget.situations_per_batch:
      - 1
  VIP-I sigma2 0.002 one policy a batch N 3000:
    projection: I
    hyper:
      init_action_var: 0.002
      N: 3000
    sweep:
      budget.situations_per_batch:
      - 1
  VIP-I sigma2 0.002 one policy a batch N 10000:
    projection: I
    hyper:
      init_action_var: 0.002
      N: 10000
    sweep:
      budget.situations_per_batch:
      - 1
  VIP-I sigma2 0.002 one policy a batch 4 directions:
    projection: I
    hyper:
      init_action_var: 0.002
    plant:
      options:
        n_forces: 4
    sweep:
      budget.situations_per_batch:
      - 1
  VIP-I sigma2 0.002 one policy a batch 1 direction:
    projection: I
    hyper:
      init_action_var: 0.002
    plant:
      options:
        n_forces: 1
    sweep:
      budget.situations_per_batch:
      - 1
      budget.episodes:
      - 15000
  VIP-I sigma2 0.002 one policy a batch 1 direction no noise:
    projection: I
    hyper:
      init_action_var: 0.002
    plant:
      options:
        n_forces: 1
        force_noise: 0.0
    sweep:
      budget.situations_per_batch:
      - 1
      budget.episodes:
      - 15000
  VIP-I sigma2 0.002 one policy a batch 1 direction renormalised:
    projection: I
    hyper:
      init_action_var: 0.002
    plant:
      options:
        n_forces: 1
        renormalise: true
    sweep:
      budget.situations_per_batch:
      - 1
      budget.episodes:
      - 15000
  VIP-I sigma2 0.002 one policy a batch 1 direction 60000 episodes:
    projection: I
    hyper:
      init_action_var: 0.002
    plant:
      options:
        n_forces: 1
    sweep:
      budget.situations_per_batch:
      - 1
  VIP-I sigma2 0.002 one policy a batch 1 direction no noise 60000 episodes:
    projection: I
    hyper:
      init_action_var: 0.002
    plant:
      options:
        n_forces: 1
        force_noise: 0.0
    sweep:
      budget.situations_per_batch:
      - 1
  VIP-I sigma2 0.002 one policy a batch N 3000 20 N s:
    projection: I
    hyper:
      init_action_var: 0.002
      N: 3000
    plant:
      options:
        force_norm: 20.0
    sweep:
      budget.situations_per_batch:
      - 1
  VIP-I sigma2 0.002 one policy a batch N 3000 15 N s:
    projection: I
    hyper:
      init_action_var: 0.002
      N: 3000
    plant:
      options:
        force_norm: 15.0
    sweep:
      budget.situations_per_batch:
      - 1
  VIP-I sigma2 0.002 one policy a batch N 3000 20 N s no noise:
    projection: I
    hyper:
      init_action_var: 0.002
      N: 3000
    plant:
      options:
        force_norm: 20.0
        force_noise: 0.0
    sweep:
      budget.situations_per_batch:
      - 1
  VIP-I sigma2 0.002 one policy a batch N 3000 17.5 N s:
    projection: I
    hyper:
      init_action_var: 0.002
      N: 3000
    plant:
      options:
        force_norm: 17.5
    sweep:
      budget.situations_per_batch:
      - 1
  C-REPS var 0.002 15 N s:
    learner: creps
    hyper:
      initial_var: 0.002
    plant:
      options:
        force_norm: 15.0
  C-CMA-ES sigma0 0.0447 15 N s:
    learner: ccmaes
    hyper:
      sigma0: 0.0447
    plant:
      options:
        force_norm: 15.0
  CMA-ES sigma0 0.0447 15 N s:
    learner: cmaes
    hyper:
      sigma0: 0.0447
      popsize: 30
      report: mean
    plant:
      options:
        force_norm: 15.0
  CMA-ES sigma0 0.0447 17.5 N s:
    learner: cmaes
    hyper:
      sigma0: 0.0447
      popsize: 30
      report: mean
    plant:
      options:
        force_norm: 17.5
  CMA-ES sigma0 0.0447 20 N s:
    learner: cmaes
    hyper:
      sigma0: 0.0447
      popsize: 30
      report: mean
    plant:
      options:
        force_norm: 20.0
  CMA-ES sigma0 0.0447 25 N s:
    learner: cmaes
    hyper:
      sigma0: 0.0447
      popsize: 30
      report: mean
  VIP-I sigma2 0.002 one policy a batch N 3000 ramp 15-25 N s:
    projection: I
    hyper:
      init_action_var: 0.002
      N: 3000
    sweep:
      budget.situations_per_batch:
      - 1
      budget.ramp_from:
      - 0.6
      budget.ramp_episodes:
      - 45000
  CMA-ES sigma0 0.0447 ramp 15-25 N s:
    learner: cmaes
    hyper:
      sigma0: 0.0447
      popsize: 30
      report: mean
    sweep:
      budget.ramp_from:
      - 0.6
      budget.ramp_episodes:
      - 45000
  C-REPS 15 N s:
    learner: creps
    plant:
      options:
        force_norm: 15.0
  C-CMA-ES 15 N s:
    learner: ccmaes
    plant:
      options:
        force_norm: 15.0
  VIP-I sigma2 0.002 one policy a batch N 3000 torque x1.25:
    projection: I
    hyper:
      init_action_var: 0.002
      N: 3000
    plant:
      options:
        torque_scale: 1.25
    sweep:
      budget.situations_per_batch:
      - 1
  CMA-ES sigma0 0.0447 25 N s torque x1.25:
    learner: cmaes
    hyper:
      sigma0: 0.0447
      popsize: 30
      report: mean
    plant:
      options:
        torque_scale: 1.25
  VIP-I sigma2 0.002 one policy a batch 1 direction torque x1.25:
    projection: I
    hyper:
      init_action_var: 0.002
    plant:
      options:
        n_forces: 1
        torque_scale: 1.25
    sweep:
      budget.situations_per_batch:
      - 1
      budget.episodes:
      - 15000
  VIP-I sigma2 0.002 one policy a batch 1 direction no noise torque x1.25:
    projection: I
    hyper:
      init_action_var: 0.002
    plant:
      options:
        n_forces: 1
        force_noise: 0.0
        torque_scale: 1.25
    sweep:
      budget.situations_per_batch:
      - 1
      budget.episodes:
      - 15000
  VIP-I sigma2 0.002 one policy a batch N 3000 push hidden torque x1.25:
    projection: I
    hyper:
      init_action_var: 0.002
      N: 3000
    plant:
      options:
        torque_scale: 1.25
    sweep:
      budget.situations_per_batch:
      - 1
      budget.hide_context:
      - true
  VIP-I sigma2 0.005 one policy a batch N 3000 push hidden torque x1.25:
    projection: I
    hyper:
      init_action_var: 0.005
      N: 3000
    plant:
      options:
        torque_scale: 1.25
    sweep:
      budget.situations_per_batch:
      - 1
      budget.hide_context:
      - true
  VIP-I sigma2 0.0005 one policy a batch N 3000 push hidden torque x1.25:
    projection: I
    hyper:
      init_action_var: 0.0005
      N: 3000
    plant:
      options:
        torque_scale: 1.25
    sweep:
      budget.situations_per_batch:
      - 1
      budget.hide_context:
      - true
  VIP-I sigma2 0.002 C_0 bounded one policy a batch N 3000 push hidden torque x1.25:
    projection: I
    hyper:
      init_action_var: 0.002
      N: 3000
      c0_growth_max: 1.0
    plant:
      options:
        torque_scale: 1.25
    sweep:
      budget.situations_per_batch:
      - 1
      budget.hide_context:
      - true
  VIP-I sigma2 0.002 spread floor 1e-4 one policy a batch N 3000 push hidden torque x1.25:
    projection: I
    hyper:
      init_action_var: 0.002
      N: 3000
      policy_var_min: 0.0001
    plant:
      options:
        torque_scale: 1.25
    sweep:
      budget.situations_per_batch:
      - 1
      budget.hide_context:
      - true
  VIP-I sigma2 0.002 n_act 40 one policy a batch N 3000 push hidden torque x1.25:
    projection: I
    hyper:
      init_action_var: 0.002
      N: 3000
      n_act: 40
    plant:
      options:
        torque_scale: 1.25
    sweep:
      budget.situations_per_batch:
      - 1
      budget.hide_context:
      - true
  VIP-I sigma2 0.002 n_act 40 one policy a batch 1 direction no noise torque x1.25:
    projection: I
    hyper:
      init_action_var: 0.002
      n_act: 40
    plant:
      options:
        n_forces: 1
        force_noise: 0.0
        torque_scale: 1.25
    sweep:
      budget.situations_per_batch:
      - 1
      budget.episodes:
      - 15000
  VIP-full sigma2 0.002 one policy a batch N 3000 push hidden torque x1.25:
    projection: I
    hyper:
      init_action_var: 0.002
      N: 3000
      learn_sigma: true
    plant:
      options:
        torque_scale: 1.25
    sweep:
      budget.situations_per_batch:
      - 1
      budget.hide_context:
      - true
  VIP-I sigma2 0.002 P_z 10 one policy a batch N 3000 push hidden torque x1.25:
    projection: I
    hyper:
      init_action_var: 0.002
      N: 3000
      P_z: 10.0
    plant:
      options:
        torque_scale: 1.25
    sweep:
      budget.situations_per_batch:
      - 1
      budget.hide_context:
      - true
  VIP-I sigma2 0.002 no rho one policy a batch N 3000 push hidden torque x1.25:
    projection: I
    hyper:
      init_action_var: 0.002
      N: 3000
      use_rho: false
    plant:
      options:
        torque_scale: 1.25
    sweep:
      budget.situations_per_batch:
      - 1
      budget.hide_context:
      - true
  VIP-I sigma2 0.002 no rho one policy a batch N 3000 torque x1.25:
    projection: I
    hyper:
      init_action_var: 0.002
      N: 3000
      use_rho: false
    plant:
      options:
        torque_scale: 1.25
    sweep:
      budget.situations_per_batch:
      - 1
  VIP-I sigma2 0.002 no rho spread cap one policy a batch N 3000 torque x1.25:
    projection: I
    hyper:
      init_action_var: 0.002
      N: 3000
      use_rho: false
      policy_var_max: 0.08333333333333333
    plant:
      options:
        torque_scale: 1.25
    sweep:
      budget.situations_per_batch:
      - 1
