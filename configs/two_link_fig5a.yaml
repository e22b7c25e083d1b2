# Figure 5a: the multi-force setup, F ~ U[0, 25] N s: VIP-I against VIP-M (VIP-diag), and
# VIP-single: a separate VIP per force 2.5, 5, ..., 25 N s with noise U[-1.25, 1.25]
# (one sweep point per force; the paper plots their average).
# VIP-I and VIP-M use each projection's default target_weights (I "model", M "v"), so they
# differ in more than the projection; "VIP-I (v)" and "VIP-M (model)" complete the 2x2
# (as configs/cannon_target_weights.yaml for the Cannon), so that the report can compare
# the projections with everything else equal, in either column.
# "one policy a batch" (ours): each batch of 30 is one situation (budget.situations_per_batch
# 1), so VIP computes one policy a batch and samples it 30 times, our reading of Section
# 5.1's "for performance reasons, we always create 30 samples from the currently estimated
# policy"; the lines above draw 30 situations a batch. I against M differs, within each
# reading, only as the headline lines do (each projection's default target_weights).
name: fig5a-two-link-multi-force
description: Figure 5a - 2-link multi-force, I- vs M-projection vs VIP-single.
seed: 0
trials: 20
plant: {name: two_link, options: {force_range: [0.0, 25.0]}, actors: 0}
budget: {episodes: 15000, batch_size: 30}
evaluation: {every: 300, n_eval: 20}
metric: success
learner: {name: vip-i, hyper: {n_act: 5, P_z: 300, learn_sigma: false, init_action_var: 0.05}}
variants:
  VIP-I: {projection: I}
  VIP-M: {projection: M}
  VIP-I (v): {projection: I, hyper: {target_weights: v}}
  VIP-M (model): {projection: M, hyper: {target_weights: model}}
  VIP-single:
    projection: I
    plant: {options: {force_noise: [-1.25, 1.25]}}
    sweep: {plant.force: [2.5, 5.0, 7.5, 10.0, 12.5, 15.0, 17.5, 20.0, 22.5, 25.0]}
  VIP-I one policy a batch: {projection: I, sweep: {budget.situations_per_batch: [1]}}
  VIP-M one policy a batch: {projection: M, sweep: {budget.situations_per_batch: [1]}}
  C-REPS: {learner: creps}
  C-CMA-ES: {learner: ccmaes}
  # Ours, a diagnostic for `vip-sweep force-bands`: every contextual line above falls on
  # pushes of 21-25 N s, the top of its range, where VIP-single balances all. Is it the
  # push or the range's edge? The same VIP-I trained (and evaluated) on U[0, 27.5] N s, all
  # of it recoverable (docs/FEASIBILITY.md: trajectories found to 28.75 N s); its pushes
  # are VIP-I's times 1.1 (the same seeds). The band table compares it inside [0, 25].
  VIP-I range 0-27.5 N s: {projection: I, plant: {options: {force_range: [0.0, 27.5]}}}
