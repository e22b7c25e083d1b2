# The sweep the paper does not show, on the 2-link multi-force task (issue 8: "the same on
# the 2-link multi-force task over n_act and P_z if time allows"): Figure 5a's VIP-I over
# n_act x P_z (3 x 3) and its VIP-M over n_act (P_z is an I-projection option), 12 points.
# Everything else is two_link_fig5a.yaml's (forces U[0, 25] N s, 30 situations a batch,
# 15,000 episodes, the same seeds), so the points VIP-I n_act 5 P_z 300 and VIP-M n_act 5
# are Figure 5a's VIP-I and VIP-M (the report sets them side by side, trial by trial).
# n_act 2 / 5 / 10 as two_link_settings.yaml, P_z 10 / 300 / 1e5 as sweep_cannon.yaml.
# About 12 CPU min a VIP-I trial and 3 a VIP-M one: about 2 CPU h for a trial of every
# point, 6 for the 3 trials. Trials checkpoint every 3000 episodes, so a run stopped with
# the session resumes mid-trial.
name: sweep-two-link-nact-pz
description: 2-link multi-force (Figure 5a's task), VIP sweep over projection x n_act x P_z.
seed: 0
trials: 3
plant: {name: two_link, options: {force_range: [0.0, 25.0]}, actors: 0}
budget: {episodes: 15000, batch_size: 30, checkpoint_every: 3000}
evaluation: {every: 300, n_eval: 20}
metric: success
learner: {name: vip-i, hyper: {n_act: 5, P_z: 300, learn_sigma: false, init_action_var: 0.05}}
sweep:
  n_act: [2, 5, 10]
variants:
  VIP-I: {projection: I, sweep: {P_z: [10, 300, 1e5]}}
  VIP-M: {projection: M}
