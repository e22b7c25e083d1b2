# A second diagnostic beside Figure 4a (ours): VIP-full's n_act and history window N. In
# Figure 4a (two_link_fig4a.yaml: n_act 5, N 1000, P_z 300) VIP-full flattens at a final
# cost of about 2450 from 6000-9000 episodes on while CMA-ES's mean goes down to 2005; the
# paper has VIP-full best. VIP-diag's fixed sigma^2 did not explain it (two_link_sigma.yaml).
# The Cannon sweep (sweep_cannon.yaml) found n_act and N the settings VIP is most sensitive
# to (P_z the least), so here Figure 4a's VIP-full on the grid n_act x N, all else as
# two_link_fig4a.yaml (the point n_act 5, N 1000 is Figure 4a's VIP-full, same seeds).
# This is the issue's 2-link sweep on the single-push task, not the multi-force one: a
# 5a-task trial costs about 9 CPU min against 4-8 here.
name: two-link-settings
description: Figure 4a's VIP-full over n_act x the history window N (2-link, F = 25 Ns).
seed: 0
trials: 3
plant: {name: two_link, options: {force: 25.0}, actors: 0}
budget: {episodes: 15000, batch_size: 30}
evaluation: {every: 300, n_eval: 1}
metric: success
variants:
  VIP-full:
    learner: vip-i
    hyper: {P_z: 300, learn_sigma: true, init_action_var: 0.05}
    sweep: {n_act: [2, 5, 10], N: [300, 1000, 3000]}
