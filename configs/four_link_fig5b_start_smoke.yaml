# Smoke variant of four_link_fig5b_start.yaml: a few episodes, rollouts in the trial.
name: fig5b-four-link-start-smoke
description: Figure 5b from the stiff upright start, smoke.
seed: 0
trials: 1
plant:
  name: four_link
  options: {n_forces: 16, force_norm: 25.0, force_noise: 2.5, start_kp: 0.7, start_kd: 1.0}
  actors: 0
budget: {episodes: 60, batch_size: 30}
evaluation: {every: 30, n_eval: 4}
metric: success
learner: {name: vip-i, hyper: {n_act: 10, P_z: 1e5, learn_sigma: false, init_action_var: 0.05}}
variants:
  VIP-I: {projection: I}
  C-REPS: {learner: creps}
  C-CMA-ES: {learner: ccmaes}
  VIP-I one policy a batch: {projection: I, sweep: {budget.situations_per_batch: [1]}}
  VIP-I one policy a batch ramp:
    projection: I
    sweep: {budget.situations_per_batch: [1], budget.ramp_from: [0.6], budget.ramp_episodes: [30]}
