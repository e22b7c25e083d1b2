# Figure 5b from the stiff upright start (ours, not the paper's): four_link_fig5b.yaml with
# every learner's search starting at the plant's start plan (start_kp 0.7, start_kd 1.0:
# the upright hold that balances the 16 directions at 5 N s, tests/test_four_link.py)
# instead of their defaults (VIP: uniform on the box; C-REPS, C-CMA-ES: all 0.5). All else
# as four_link_fig5b.yaml, so the start is the only difference; the report shows both.
# The lines with a small spread are a second change, on top of the start (ours): the sigma
# diagnostic (four_link_sigma.yaml) found VIP-diag keeps and improves the stiff plan at
# init_action_var 0.002 (10 and 25 N s balanced) and loses it at 0.05. So VIP-I runs at both
# spreads, and the peers beside it at the same spread (C-REPS initial_var 0.002, C-CMA-ES
# sigma0 = sqrt(0.002) = 0.0447) as well as at their defaults: each spread is compared
# with the same spread.
# "one policy a batch" (ours, a reading of Section 5.1: "for performance reasons, we always
# create 30 samples from the currently estimated policy"): each batch of 30 is one situation
# (budget.situations_per_batch 1, vip.run_experiment), so VIP computes one policy a batch and
# samples it 30 times, where the lines above draw 30 situations and compute 30 policies. The
# first such line differs from "VIP-I sigma2 0.002" in that alone; the N lines then raise the
# history window (the paper: "between 100 and 10000"; with 16 directions N = 1000 keeps
# about 60 samples of each), which the 30-fold cheaper batch makes affordable.
# "flat Sigma_0" (ours, the paper's "Sigma_0 ... almost flat in the action space"): Sigma_0 at
# the identity (init_action_var 1.0) and VIP-diag's fixed spread apart from it
# (sigma2_action 0.002); the lines above tie the two (init_action_var 0.002 is both), which
# makes Algorithm 1's first weights v_i = N(w_i | 0.5, 0.002 I) sharp (vip.vip_learner).
# It differs from "VIP-I sigma2 0.002 one policy a batch" in that alone.
# "local" (ours, a diagnostic, not the paper's "almost flat" Sigma_0 in the state space):
# Sigma_0 on the (standardised) push at 0.05 instead of 1, so that Algorithm 1's first
# weights, and through C_0 the models after them, keep to the samples of the push's own
# direction (neighbouring directions lie 1-2 standard deviations apart, a direction's
# noise about 0.2): does learning from the other directions' samples hold VIP back?
# It differs from "VIP-I sigma2 0.002 one policy a batch" in that alone.
# "4 directions" (ours, a diagnostic): the plant's first 4 of the 16 push directions only
# (n_forces 4 draws the same first rows from force_seed), so each direction gets 15,000 of
# the 60,000 episodes, as the single-push runs that learned 25 N s (four_link_sigma.yaml),
# and N = 1000 keeps about 250 samples of each. Does VIP learn several directions at once
# when each gets a single push's budget? It differs from "VIP-I sigma2 0.002 one policy a
# batch" in that alone.
# "1 direction" (ours, a diagnostic beside "4 directions"): the first direction only, with
# Figure 5b's noise, for 15,000 episodes (one direction's share of "4 directions"): the
# single push of four_link_sigma.yaml (which learned 25 N s in 15,000 episodes) with the
# +-2.5 N s noise on every component. Is it the noise, or the other directions, that a
# direction's 15,000 episodes do not overcome? It differs from "4 directions" in n_forces
# and the budget.
# "renormalised" (ours): the plant option renormalise (plants.four_link), the other reading
# of "we always normalized the force vector F, such that |F| = 25 Ns": the noise turns the
# push and |F| stays 25 N s, where the lines above add it after the normalisation (|F| about
# 20-30 N s). "1 direction renormalised" differs from "1 direction" in that alone.
# "1 direction no noise" (ours): "1 direction" with force_noise 0, the one nominal push
# exactly, so the report's no-noise check pairs the two: is it the noise that 15,000
# episodes of one direction do not overcome? It differs from "1 direction" in that alone.
# It is four_link_sigma.yaml's VIP-diag point at 25 N s, 0.002 by another route (the same
# learner, push, start, budget and seeds; 30 copies of one push a batch there): under one
# code version their final costs agree to 13-15 significant digits, not bitwise: the
# evaluation differs (16 copies of the push in one batched call, against one; README).
# "1 direction 60000 episodes", "1 direction no noise 60000 episodes" (ours, a diagnostic
# of the budget): the two "1 direction" lines with Figure 5b's whole 60,000 episodes on the
# one direction, 16 times a direction's share of Figure 5b. Each differs from its 15,000-
# episode line in the budget alone. If one direction is not learned even so, more episodes
# for the 16 (240,000, four times the paper's) are unlikely to reach 90 % of them.
# "20 N s" and "15 N s" (ours, a diagnostic of the push size): the N 3000 line with
# force_norm 20 or 15 (the +-2.5 N s noise kept), where the stiff start plan alone holds
# 0 of the 16 nominal pushes at either (tests/test_four_link.py). On our robot 25 N s needs the
# torque limits (docs/FEASIBILITY.md): does VIP learn the 16 directions at once when the
# pushes leave it some margin? Each differs from "N 3000" in force_norm alone.
# "20 N s no noise" (ours): "20 N s" with force_noise 0, the 16 nominal pushes exactly:
# is it the 16 directions, or the noise around them, that VIP does not learn?
# "17.5 N s" (ours): the N 3000 line at force_norm 17.5, between the 15 N s that VIP learned
# (16 of 16 counted, 2026-12-18) and the 20 N s it did not (7 of 16).
# "C-REPS var 0.002 15 N s", "C-CMA-ES sigma0 0.0447 15 N s" and the two at their default
# spreads (ours): the peers at 15 N s, so that VIP's 16 of 16 there has its baselines; each
# differs from the peer's 25 N s line in force_norm alone (30 situations a batch, the
# peers' own setting, as at 25 N s).
# "CMA-ES sigma0 0.0447 15 N s" (ours, a non-contextual baseline): plain CMA-ES learns one
# plan for all 16 pushes (population 30 = the batch, its spread VIP's sqrt(0.002), from the
# same stiff start plan). The report's Figure 6 found VIP's 15 N s policy to be one strategy
# (the plan averaged over the pushes balances all 16 as cheaply); does a learner without the
# context do as well? popsize is set: left unset, the evaluation at episode 0 (policy()
# before the first ask) fixed cma's default population, 14, and the first ask of 30 failed
# (vip/cmaes.py; fixed after these lines ran, 2026-12-18: the population follows the batch).
# "CMA-ES sigma0 0.0447 17.5 N s", "20 N s" and "25 N s" (ours): the same one-plan baseline
# at the larger pushes, each differing from the 15 N s line in force_norm alone: where does
# one plan for all 16 directions stop being enough, i.e. where does the context matter?
# "ramp 15-25 N s" (ours, a curriculum, not in the paper): the N 3000 line with its training
# pushes scaled from 0.6 (15 N s, the size VIP learned: 16 of 16 counted) up to 1 (25 N s)
# linearly over the first 45,000 episodes, then 15,000 episodes at 25 N s (budget.ramp_from,
# budget.ramp_episodes; vip.run_experiment). The whole push is scaled, its noise with it
# (+-1.5 N s at the start). Evaluations, and the counts, are at the 25 N s pushes throughout.
# Since the push is VIP's context, the policy for a push is computed from the samples of
# slightly smaller pushes: can the context carry what was learned at 15 N s to 25 N s?
# It differs from "N 3000" in the ramp alone; "CMA-ES sigma0 0.0447 ramp 15-25 N s" is the
# one-plan baseline with the same ramp (differs from "CMA-ES sigma0 0.0447 25 N s" in it).
# "torque x1.25" (ours, a diagnostic of the robot, not of VIP): the N 3000 line, and the
# one-plan CMA-ES baseline at 25 N s, on a robot whose torque limits are 1.25 times ours
# (plant option torque_scale, plants.push_recovery.plant.scaled_torques): for the ankle a
# foot 25 % longer (the centre of pressure up to 0.1625 m in front of the ankle, 0.0625 m
# behind), elsewhere 25 % stronger muscles. On it the saturated LQR holds 5 of the 16
# nominal pushes (ours: 1) and the stiff start plan 0 (ours: 0), so most pushes still need
# a strategy. Does VIP balance the 16 at 25 N s when the robot's limits leave it a margin?
# "1 direction torque x1.25", "1 direction no noise torque x1.25": the two 15,000-episode
# "1 direction" lines on that robot: does it make one noisy direction learnable alone?
# Each differs from its line on our robot in torque_scale alone.
# "push hidden" (ours, a diagnostic of the context): the N 3000 line on the x1.25 robot with
# budget.hide_context (vip.shown_contexts): VIP is shown zeros for the push, so it learns one
# plan for all 16 pushes, as the one-plan CMA-ES baseline does, while the plant runs the real
# pushes (the same draws). It differs from "N 3000 torque x1.25" in that alone: if it
# balances as many as the contextual line, VIP does not use the push; if it balances as many
# as one-plan CMA-ES (10 of 16), learning the 16 directions at once is what holds VIP back.
# "sigma2 0.005 ... push hidden" (ours, a diagnostic of VIP's search): the push-hidden line
# with VIP-diag's fixed spread 0.005 instead of 0.002 (init_action_var, which also sets
# Sigma_0's action part), since one plan learned by VIP (3, 4, 10 of 16) fell short of
# one-plan CMA-ES (10, 10, 10), whose step size adapts: is VIP's fixed exploration the
# difference? It differs from "sigma2 0.002 ... push hidden" in init_action_var alone.
# (VIP-diag fixes the factors sigma_i^2 of C_0 only; its policy's Sigma also follows the
# weighted samples, alpha, k and c (Section 4.2). Since 2026-12-24 every evaluation logs the
# spread of the policy itself, the metric policy_sd, vip.experiment.policy_spread.)
# "sigma2 0.0005 ... push hidden" (ours, the other side): 0.005 did no better (4, 4, 3 of 16)
# and one-plan CMA-ES narrows its step from 0.045 to 0.006-0.01 (policy_sd), a variance far
# below 0.002: does a narrower fixed spread let VIP refine its one plan as CMA-ES does? It
# differs from "sigma2 0.002 ... push hidden" in init_action_var alone (four times smaller).
# "C_0 bounded ... push hidden" (ours, a diagnostic of VIP's search): policy_sd showed the
# 0.002 line's spread at 0.3-0.4 for its first 6,000 episodes, eight times sqrt(0.002): Eq. 4
# normalises q over the samples and cannot see Sigma's scale beyond them, so the optimiser
# raises C_0's k (to about 40) and c_j freely (vip.i_projection.theta_bounds). The learner
# option c0_growth_max: 1 (ours, not the paper's) keeps k <= 1 and c_j <= c_init. Does VIP
# learn one plan as CMA-ES does when its exploration cannot balloon? It differs from
# "sigma2 0.002 ... push hidden" in c0_growth_max alone.
# "spread floor ... push hidden" (ours, a diagnostic of VIP's search): bounded or not, VIP's
# spread (policy_sd) collapsed to 1e-8 after some 6,000 episodes, where one-plan CMA-ES ends
# at 0.006-0.01 and balances 10 of 16. The learner option policy_var_min: 1e-4 (ours, not the
# paper's; as pycma's minstd) floors the eigenvalues of the sampled policy's covariance at a
# spread of 0.01, leaving the projection untouched. Is the collapse what holds VIP back? It
# differs from "sigma2 0.002 ... push hidden" in policy_var_min alone.
# "n_act 40 ... push hidden" (ours, a diagnostic of VIP's weighting): floored or not, VIP's
# one plan stays at 1-10 of 16. On this line Algorithm 1's tempering (lines 7-10) acted in
# every iteration read: the effective number of samples sum p_R / max p_R sat at 10-13,
# i.e. at n_act (vip.PolicyResult's n_effective, the last policy before each of the first
# five evaluations of a local run), so n_act = 10, not the cost model, decides the
# target, and 10 samples cannot shape a Gaussian over 39 plan parameters (the policy's
# spread collapses). n_act 40
# (just above the 39 parameters; the paper varied it between 5 and 15 for state spaces of
# 1-4 dimensions) asks whether a target spread over enough samples lets VIP refine its plan
# as one-plan CMA-ES does. It differs from "sigma2 0.002 ... push hidden" in n_act alone.
# "n_act 40 ... 1 direction no noise torque x1.25" (ours, its control): the one nominal push
# on that robot, which n_act 10 balances in 3 of 3 trials: does n_act 40 learn a single push
# as well? It differs from "1 direction no noise torque x1.25" in n_act alone.
# "VIP-full ... push hidden" (ours on this task; the paper ran VIP-full on the 2-link robot
# only, Figure 4a, and VIP-diag here for its cost): the push-hidden 0.002 line with
# learn_sigma: true, so the factors sigma_i^2 of C_0 are learned per plan parameter (Section
# 4.2) rather than fixed at 0.002 (their start). n_act 10 and 40, spread bounds and floors
# left VIP's one plan at 1-10 of 16: is VIP-full, the paper's best learner in Figure 4a, the
# one that refines its plan as one-plan CMA-ES does? It differs from "sigma2 0.002 ... push
# hidden" in learn_sigma alone.
# "P_z 10 ... push hidden" (ours on this task; P_z 10 is the paper's Cannon value): Section 4's
# penalty -P_z stands in for log p_R where p_R ~ 0, clamped at -P_z relative to the largest
# p_R (vip.reward.clamp_log_target). After Algorithm 1's tempering the target's log p_R
# reached only -29 to -36 on the push-hidden 0.002 line (a local probe, its first 1,500
# episodes; median -14 to -18), so by that margin the paper's P_z = 1e5 almost surely never
# binds here: the lines above ran with no penalty in effect. In the probe 80-90 % of the
# samples fell below -10, so at 10 the clamp holds most of them: does a bounded penalty for q's mass on poor samples keep VIP's one plan
# from collapsing onto the ten best? It differs from "sigma2 0.002 ... push hidden" in P_z.
# "no rho ... push hidden" (ours, a diagnostic of Algorithm 1's target): with the push hidden
# every sample's context is 0, so the cost model's baseline V is one constant, which the
# tempering's normalisation removes; its rho is the one part of it that acts, setting how
# much the last weights count against the costs in log v_i - C_i / rho (line 6) before
# lines 7-10 temper the whole. rho is the cost model's standard deviation (Section 4.3).
# In a local probe of "sigma2 0.002 ... push hidden" (its first 1,500 episodes) C_i / rho
# had a standard deviation of about 1-17 over the window, and log v_i (the sharp
# N(w | 0.5, 0.002 I) of line 2, then q's own density) one of 5-160: there the target
# favours the samples q already likes over the cheap ones (the 10 heaviest samples with
# rho and with rho = 1 share 0-4, and log v_i and -C_i hardly correlate, -0.3 to 0.2).
# use_rho: false (the paper's Algorithm 1 without its rho; rho = 1, costs of 1e4 and
# more) lets the costs decide, softened by the tempering to n_act samples, as CMA-ES's
# selection does. It differs from "sigma2 0.002 ... push hidden" in use_rho alone.
# "no rho ... N 3000 torque x1.25" (ours, the same diagnostic with the push shown): with the
# push shown the baseline V(s0) varies with the context and no longer drops out, so
# line 6's (C_i - V(s0_i)) / rho weighs each sample's cost against what its push is
# expected to cost; rho = 1 lets those differences (1e3 and more) decide before the
# tempering. It differs from "sigma2 0.002 one policy a batch N 3000 torque x1.25" in
# use_rho alone.
# "no rho spread cap ... N 3000 torque x1.25" (ours): on the no-rho line above the policy's
# spread spiked in every trial (largest sd 5.9e3, 6.5e3, 1.3e8; the box's is 0.29). Eq. 4
# normalises q over the samples, so along directions they barely span a Sigma far wider
# than them changes the KL little; such a policy samples the box's edges. Whether that
# holds VIP back is a reading, not shown: policy_var_max = 1/12, the box's own variance,
# caps the eigenvalues of the fitted pi(w | s0)'s covariance (the projection is
# untouched) and asks it. It differs from
# "no rho ... N 3000 torque x1.25" in policy_var_max alone.
# On 2 cores: --set plant.actors=0, and --only C-REPS --only C-CMA-ES first (minutes a
# trial) before VIP-I (about 95 CPU min a trial, checkpointed every 3000 episodes).
name: fig5b-four-link-start
description: Figure 5b from the stiff upright start - VIP-I (diag), C-REPS, C-CMA-ES.
seed: 0
trials: 3
plant:
  name: four_link
  options: {n_forces: 16, force_norm: 25.0, force_noise: 2.5, start_kp: 0.7, start_kd: 1.0}
  actors: 4
budget: {episodes: 60000, batch_size: 30, checkpoint_every: 3000}
evaluation: {every: 600, n_eval: 16}
metric: success
learner: {name: vip-i, hyper: {n_act: 10, P_z: 1e5, learn_sigma: false, init_action_var: 0.05}}
variants:
  VIP-I: {projection: I}
  C-REPS: {learner: creps}
  C-CMA-ES: {learner: ccmaes}
  VIP-I sigma2 0.002: {projection: I, hyper: {init_action_var: 0.002}}
  C-REPS var 0.002: {learner: creps, hyper: {initial_var: 0.002}}
  C-CMA-ES sigma0 0.0447: {learner: ccmaes, hyper: {sigma0: 0.0447}}
  VIP-I sigma2 0.002 one policy a batch:
    projection: I
    hyper: {init_action_var: 0.002}
    sweep: {budget.situations_per_batch: [1]}
  VIP-I sigma2 0.002 one policy a batch flat Sigma_0:
    projection: I
    hyper: {init_action_var: 1.0, sigma2_action: 0.002}
    sweep: {budget.situations_per_batch: [1]}
  VIP-I sigma2 0.002 one policy a batch local:
    projection: I
    hyper: {init_action_var: 0.002, init_state_var: 0.05}
    sweep: {budget.situations_per_batch: [1]}
  VIP-I sigma2 0.002 one policy a batch N 3000:
    projection: I
    hyper: {init_action_var: 0.002, N: 3000}
    sweep: {budget.situations_per_batch: [1]}
  VIP-I sigma2 0.002 one policy a batch N 10000:
    projection: I
    hyper: {init_action_var: 0.002, N: 10000}
    sweep: {budget.situations_per_batch: [1]}
  VIP-I sigma2 0.002 one policy a batch 4 directions:
    projection: I
    hyper: {init_action_var: 0.002}
    plant: {options: {n_forces: 4}}
    sweep: {budget.situations_per_batch: [1]}
  VIP-I sigma2 0.002 one policy a batch 1 direction:
    projection: I
    hyper: {init_action_var: 0.002}
    plant: {options: {n_forces: 1}}
    sweep: {budget.situations_per_batch: [1], budget.episodes: [15000]}
  VIP-I sigma2 0.002 one policy a batch 1 direction no noise:
    projection: I
    hyper: {init_action_var: 0.002}
    plant: {options: {n_forces: 1, force_noise: 0.0}}
    sweep: {budget.situations_per_batch: [1], budget.episodes: [15000]}
  VIP-I sigma2 0.002 one policy a batch 1 direction renormalised:
    projection: I
    hyper: {init_action_var: 0.002}
    plant: {options: {n_forces: 1, renormalise: true}}
    sweep: {budget.situations_per_batch: [1], budget.episodes: [15000]}
  VIP-I sigma2 0.002 one policy a batch 1 direction 60000 episodes:
    projection: I
    hyper: {init_action_var: 0.002}
    plant: {options: {n_forces: 1}}
    sweep: {budget.situations_per_batch: [1]}
  VIP-I sigma2 0.002 one policy a batch 1 direction no noise 60000 episodes:
    projection: I
    hyper: {init_action_var: 0.002}
    plant: {options: {n_forces: 1, force_noise: 0.0}}
    sweep: {budget.situations_per_batch: [1]}
  VIP-I sigma2 0.002 one policy a batch N 3000 20 N s:
    projection: I
    hyper: {init_action_var: 0.002, N: 3000}
    plant: {options: {force_norm: 20.0}}
    sweep: {budget.situations_per_batch: [1]}
  VIP-I sigma2 0.002 one policy a batch N 3000 15 N s:
    projection: I
    hyper: {init_action_var: 0.002, N: 3000}
    plant: {options: {force_norm: 15.0}}
    sweep: {budget.situations_per_batch: [1]}
  VIP-I sigma2 0.002 one policy a batch N 3000 20 N s no noise:
    projection: I
    hyper: {init_action_var: 0.002, N: 3000}
    plant: {options: {force_norm: 20.0, force_noise: 0.0}}
    sweep: {budget.situations_per_batch: [1]}
  VIP-I sigma2 0.002 one policy a batch N 3000 17.5 N s:
    projection: I
    hyper: {init_action_var: 0.002, N: 3000}
    plant: {options: {force_norm: 17.5}}
    sweep: {budget.situations_per_batch: [1]}
  C-REPS var 0.002 15 N s:
    learner: creps
    hyper: {initial_var: 0.002}
    plant: {options: {force_norm: 15.0}}
  C-CMA-ES sigma0 0.0447 15 N s:
    learner: ccmaes
    hyper: {sigma0: 0.0447}
    plant: {options: {force_norm: 15.0}}
  CMA-ES sigma0 0.0447 15 N s:
    learner: cmaes
    hyper: {sigma0: 0.0447, popsize: 30, report: mean}
    plant: {options: {force_norm: 15.0}}
  CMA-ES sigma0 0.0447 17.5 N s:
    learner: cmaes
    hyper: {sigma0: 0.0447, popsize: 30, report: mean}
    plant: {options: {force_norm: 17.5}}
  CMA-ES sigma0 0.0447 20 N s:
    learner: cmaes
    hyper: {sigma0: 0.0447, popsize: 30, report: mean}
    plant: {options: {force_norm: 20.0}}
  CMA-ES sigma0 0.0447 25 N s:
    learner: cmaes
    hyper: {sigma0: 0.0447, popsize: 30, report: mean}
  VIP-I sigma2 0.002 one policy a batch N 3000 ramp 15-25 N s:
    projection: I
    hyper: {init_action_var: 0.002, N: 3000}
    sweep:
      budget.situations_per_batch: [1]
      budget.ramp_from: [0.6]
      budget.ramp_episodes: [45000]
  CMA-ES sigma0 0.0447 ramp 15-25 N s:
    learner: cmaes
    hyper: {sigma0: 0.0447, popsize: 30, report: mean}
    sweep: {budget.ramp_from: [0.6], budget.ramp_episodes: [45000]}
  C-REPS 15 N s:
    learner: creps
    plant: {options: {force_norm: 15.0}}
  C-CMA-ES 15 N s:
    learner: ccmaes
    plant: {options: {force_norm: 15.0}}
  VIP-I sigma2 0.002 one policy a batch N 3000 torque x1.25:
    projection: I
    hyper: {init_action_var: 0.002, N: 3000}
    plant: {options: {torque_scale: 1.25}}
    sweep: {budget.situations_per_batch: [1]}
  CMA-ES sigma0 0.0447 25 N s torque x1.25:
    learner: cmaes
    hyper: {sigma0: 0.0447, popsize: 30, report: mean}
    plant: {options: {torque_scale: 1.25}}
  VIP-I sigma2 0.002 one policy a batch 1 direction torque x1.25:
    projection: I
    hyper: {init_action_var: 0.002}
    plant: {options: {n_forces: 1, torque_scale: 1.25}}
    sweep: {budget.situations_per_batch: [1], budget.episodes: [15000]}
  VIP-I sigma2 0.002 one policy a batch 1 direction no noise torque x1.25:
    projection: I
    hyper: {init_action_var: 0.002}
    plant: {options: {n_forces: 1, force_noise: 0.0, torque_scale: 1.25}}
    sweep: {budget.situations_per_batch: [1], budget.episodes: [15000]}
  VIP-I sigma2 0.002 one policy a batch N 3000 push hidden torque x1.25:
    projection: I
    hyper: {init_action_var: 0.002, N: 3000}
    plant: {options: {torque_scale: 1.25}}
    sweep: {budget.situations_per_batch: [1], budget.hide_context: [true]}
  VIP-I sigma2 0.005 one policy a batch N 3000 push hidden torque x1.25:
    projection: I
    hyper: {init_action_var: 0.005, N: 3000}
    plant: {options: {torque_scale: 1.25}}
    sweep: {budget.situations_per_batch: [1], budget.hide_context: [true]}
  VIP-I sigma2 0.0005 one policy a batch N 3000 push hidden torque x1.25:
    projection: I
    hyper: {init_action_var: 0.0005, N: 3000}
    plant: {options: {torque_scale: 1.25}}
    sweep: {budget.situations_per_batch: [1], budget.hide_context: [true]}
  VIP-I sigma2 0.002 C_0 bounded one policy a batch N 3000 push hidden torque x1.25:
    projection: I
    hyper: {init_action_var: 0.002, N: 3000, c0_growth_max: 1.0}
    plant: {options: {torque_scale: 1.25}}
    sweep: {budget.situations_per_batch: [1], budget.hide_context: [true]}
  VIP-I sigma2 0.002 spread floor 1e-4 one policy a batch N 3000 push hidden torque x1.25:
    projection: I
    hyper: {init_action_var: 0.002, N: 3000, policy_var_min: 1.0e-4}
    plant: {options: {torque_scale: 1.25}}
    sweep: {budget.situations_per_batch: [1], budget.hide_context: [true]}
  VIP-I sigma2 0.002 n_act 40 one policy a batch N 3000 push hidden torque x1.25:
    projection: I
    hyper: {init_action_var: 0.002, N: 3000, n_act: 40}
    plant: {options: {torque_scale: 1.25}}
    sweep: {budget.situations_per_batch: [1], budget.hide_context: [true]}
  VIP-I sigma2 0.002 n_act 40 one policy a batch 1 direction no noise torque x1.25:
    projection: I
    hyper: {init_action_var: 0.002, n_act: 40}
    plant: {options: {n_forces: 1, force_noise: 0.0, torque_scale: 1.25}}
    sweep: {budget.situations_per_batch: [1], budget.episodes: [15000]}
  VIP-full sigma2 0.002 one policy a batch N 3000 push hidden torque x1.25:
    projection: I
    hyper: {init_action_var: 0.002, N: 3000, learn_sigma: true}
    plant: {options: {torque_scale: 1.25}}
    sweep: {budget.situations_per_batch: [1], budget.hide_context: [true]}
  VIP-I sigma2 0.002 P_z 10 one policy a batch N 3000 push hidden torque x1.25:
    projection: I
    hyper: {init_action_var: 0.002, N: 3000, P_z: 10.0}
    plant: {options: {torque_scale: 1.25}}
    sweep: {budget.situations_per_batch: [1], budget.hide_context: [true]}
  VIP-I sigma2 0.002 no rho one policy a batch N 3000 push hidden torque x1.25:
    projection: I
    hyper: {init_action_var: 0.002, N: 3000, use_rho: false}
    plant: {options: {torque_scale: 1.25}}
    sweep: {budget.situations_per_batch: [1], budget.hide_context: [true]}
  VIP-I sigma2 0.002 no rho one policy a batch N 3000 torque x1.25:
    projection: I
    hyper: {init_action_var: 0.002, N: 3000, use_rho: false}
    plant: {options: {torque_scale: 1.25}}
    sweep: {budget.situations_per_batch: [1]}
  VIP-I sigma2 0.002 no rho spread cap one policy a batch N 3000 torque x1.25:
    projection: I
    hyper: {init_action_var: 0.002, N: 3000, use_rho: false, policy_var_max: 0.08333333333333333}
    plant: {options: {torque_scale: 1.25}}
    sweep: {budget.situations_per_batch: [1]}
