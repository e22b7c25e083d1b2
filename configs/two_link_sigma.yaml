# A diagnostic beside Figure 4a (ours): VIP-diag's fixed exploration sigma^2. In Figure 4a
# (two_link_fig4a.yaml, init_action_var 0.05, std 0.22 per parameter) CMA-ES's mean ends
# below VIP-full and VIP-diag, where the paper has VIP-full best and VIP-diag ~ CMA-ES.
# The paper keeps VIP-diag's "factors fixed" at a value it does not give, and on the 4-link
# robot a smaller one changed the outcome (four_link_sigma.yaml). Here Figure 4a's VIP-diag
# at init_action_var 0.005, 0.01 and 0.02, all else as two_link_fig4a.yaml: does the
# ordering against CMA-ES come from our choice of sigma^2?
name: two-link-sigma
description: Figure 4a's VIP-diag over its fixed exploration sigma^2 (2-link, F = 25 Ns).
seed: 0
trials: 3
plant: {name: two_link, options: {force: 25.0}, actors: 0}
budget: {episodes: 15000, batch_size: 30}
evaluation: {every: 300, n_eval: 1}
metric: success
variants:
  VIP-diag:
    learner: vip-i
    hyper: {n_act: 5, P_z: 300, learn_sigma: false}
    sweep: {init_action_var: [0.005, 0.01, 0.02]}
