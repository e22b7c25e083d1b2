"""Algorithm 1 for a batch of situations that share one history window.

``vip_policies(s, w, C, S0, ...)`` returns, for every row ``s0`` of ``S0``, the
:class:`~vip.vip_learner.PolicyResult` that :func:`vip.vip_learner.vip_policy` returns for
it: the same lines of Algorithm 1 (the kernel start, the cost model, the tempering, the
projection, the conditioning), with a leading batch axis. The ``L`` iterations run in
lockstep over the batch; inside each I-projection every situation keeps its own step
sizes, line-search acceptance and stopping (:func:`vip.optimize.gradient_descent_batch`).
The arithmetic is the sequential function's, so the two agree to rounding (the test asks
1e-8 relative); :func:`vip.vip_learner.vip_policy` stays the reference.

Why batch: VIP computes a policy per situation, so an ``ask`` of 30 situations (and the
evaluation at 20 fixed situations every 50 episodes, Section 5) is 30 (20) I-projections on
the same samples. One vectorised problem pays numpy's per-call overhead once instead of 30
times, and the line search reuses the forward pass of an accepted trial point for its
gradient (see ``benchmarks/bench_batch_policy.py`` for the measured effect).

``optimizer="lbfgs"`` has no batched form (scipy's L-BFGS-B is one problem at a time);
the learner computes those situations one after the other with the reference.
"""

from __future__ import annotations

import logging

import numpy as np

from vip import batch_projection as bp
from vip import i_projection as ip
from vip.base import UNIFORM_VAR
from vip.gaussian import LOG_2PI, condition, positive_definite
from vip.optimize import gradient_descent_batch
from vip.policy_result import PolicyResult
from vip.reward import clamp_log_target, gaussian_cost_model_batch, temper_batch
from vip.stacked_linalg import precision_each

log = logging.getLogger(__name__)


def log_gaussian_kernel_batch(X, means, var) -> np.ndarray:
    """``log N(x_i | mean_b, diag(var))`` ``(B, N)``; an infinite variance is a flat dimension."""
    precision = np.where(np.isinf(var), 0.0, 1.0 / var)
    log_det = np.sum(np.log(var[np.isfinite(var)]))
    d = np.isfinite(var).sum()
    return -0.5 * (((X[None, :, :] - means[:, None, :]) ** 2) @ precision + log_det + d * LOG_2PI)


def log_gaussian_density_batch(moments: bp.Moments, mu, Sigma) -> np.ndarray:
    """``log N(x_i | mu_b, Sigma_b)`` up to a constant, ``(B, N)``, on the shared samples."""
    P, ok = precision_each(Sigma)
    if not ok.all():
        raise np.linalg.LinAlgError(f"Sigma is not positive definite in situations "
                                    f"{np.flatnonzero(~ok).tolist()}")  # fmt: skip
    return -0.5 * moments.quadratic(P, mu - moments.xbar)


def _m_projection(X, lp, mu_0, S_0, min_var):
    """The weighted ML estimate of ``p_R`` with the mean prior, for every row (Section 3.1)."""
    v = np.exp(lp)
    W = v.sum(axis=1)
    m = v @ X / W[:, None]
    E = X[None, :, :] - m[:, None, :]
    S = (E * v[:, :, None]).transpose(0, 2, 1) @ E / W[:, None, None]
    S = 0.5 * (S + S.transpose(0, 2, 1))
    A = S + np.diag(S_0)
    mu = mu_0 + S_0 * np.linalg.solve(A, (m - mu_0)[:, :, None])[:, :, 0]
    return mu, S + min_var * np.eye(X.shape[1])


def vip_policies(
    s: np.ndarray,
    w: np.ndarray,
    C: np.ndarray,
    S0: np.ndarray,
    *,
    projection: str = "I",
    n_act: float = 5,
    P_z: float = 10.0,
    L: int = 10,
    learn_sigma: bool = True,
    optimizer: str = "gd",
    n_opt_iter: int = 10,
    init_state_var=1.0,
    init_action_var=1.0,
    prior_state_var: float = 1e-6,
    prior_action_var: float = 1e6,
    c_init: float = 0.1,
    use_baseline: bool = True,
    use_rho: bool = True,
    min_var: float = 1e-8,
    target_weights: str | None = None,
    warm_start: str = "target",
    line_search: str = "double",
    sigma2_action=None,
    c0_growth_max=None,
) -> list[PolicyResult]:
    """Algorithm 1 for every situation ``S0[b]`` (standardised, like ``s``) on ``(s, w, C)``.

    Same arguments as :func:`vip.vip_learner.vip_policy`, with ``S0`` ``(B, d_s)``.
    """
    S0 = np.atleast_2d(np.asarray(S0, dtype=float))
    if projection == "I" and optimizer != "gd":
        raise ValueError("vip_policies batches the 'gd' optimiser only; use vip_policy for lbfgs")
    if target_weights is None:
        target_weights = "model" if projection == "I" else "v"
    B, d_s, d_w = S0.shape[0], s.shape[1], w.shape[1]
    X = np.hstack([s, w])
    D = X.shape[1]
    mu_0 = np.hstack([S0, np.full((B, d_w), 0.5)])
    S_0 = np.concatenate([np.full(d_s, prior_state_var), np.full(d_w, prior_action_var)])
    var_0 = np.concatenate(
        [np.broadcast_to(init_state_var, (d_s,)), np.broadcast_to(init_action_var, (d_w,))]
    )

    # Alg. 1 line 2
    log_v = log_gaussian_kernel_batch(X, mu_0, var_0)
    log_v -= log_v.max(axis=1, keepdims=True)
    results = [
        PolicyResult(mean=np.full(d_w, 0.5), cov=np.eye(d_w) * UNIFORM_VAR) for _ in range(B)
    ]
    sigma2 = np.broadcast_to(ip.c0_sigma2(var_0, d_s, sigma2_action), (B, D)).copy()
    alpha, k, c = np.ones(B), np.ones(B), np.zeros((B, 0))
    Sigma_prev = np.zeros((B, 0, D, D))
    moments = bp.Moments.of(X) if projection == "I" or target_weights == "model" else None
    mu = Sigma = None

    for _ in range(L):
        v = np.exp(log_v)
        # lines 4-6
        V, rho = np.zeros((B, C.shape[0])), np.ones(B)
        if use_baseline or use_rho:
            V_fit, rho_fit = gaussian_cost_model_batch(s, C, v)
            V = V_fit if use_baseline else V
            rho = rho_fit if use_rho else rho
        with np.errstate(invalid="ignore"):
            finite_V = np.where(np.isfinite(V), V, 0.0)
            excess = np.where(np.isfinite(C), (C - finite_V) / rho[:, None], np.inf)
        lp, n_temper = temper_batch(log_v - excess, n_act)  # lines 7-10
        for b, r in enumerate(results):
            r.rho.append(float(rho[b]))
            r.tempering.append(int(n_temper[b]))
            r.n_effective.append(float(np.exp(lp[b]).sum()))

        if projection == "M":
            mu, Sigma = _m_projection(X, lp, mu_0, S_0, min_var)
            if target_weights == "model":
                log_v = log_gaussian_density_batch(moments, mu, Sigma)
            else:
                log_v = lp
            log_v = log_v - log_v.max(axis=1, keepdims=True)
            continue

        # line 12: the I-projection, all situations at once
        problem = bp.BatchProblem(
            moments=moments,
            log_p=clamp_log_target(lp, P_z),
            mu_0=mu_0,
            S_0=S_0,
            Sigma_prev=Sigma_prev,
            sigma2_fixed=None if learn_sigma else sigma2,
            k_max=c0_growth_max,
            c_max=None if c0_growth_max is None else c0_growth_max * c_init,
        )
        if c.shape[1] < Sigma_prev.shape[1]:
            c = np.hstack([c, np.full((B, 1), c_init)])
        start = lp if warm_start == "target" else log_v
        v0 = np.maximum(np.exp(start), 1e-300)  # log(0) would not come back
        parts = [np.log(v0), np.log(alpha)[:, None], np.log(k)[:, None]]
        if learn_sigma:
            parts.append(np.log(sigma2))
        bounds = bp.theta_bounds(problem)
        theta0, n_repair, start = bp.feasible_start(
            np.clip(np.hstack([*parts, np.log(c)]), *bounds), problem
        )
        if n_repair.any():
            log.warning("I-projection %d: Sigma not positive definite at the start in %d "
                        "situations; raised log alpha", len(results[0].kl) + 1,
                        int((n_repair > 0).sum()))  # fmt: skip
        for r, n in zip(results, n_repair, strict=True):
            r.alpha_repairs.append(int(n))
        runs, final = gradient_descent_batch(
            lambda th, idx, pb=problem: _evaluate(th, pb.subset(idx)),
            lambda f, idx, pb=problem: bp.gradient(f, pb.subset(idx)),
            theta0,
            n_iter=n_opt_iter,
            bounds=bounds,
            line_search=line_search,
            concat=bp.Forward.concat,
            start=(start.kl, start),
        )
        theta = np.stack([r.theta for r in runs])
        v_opt, alpha, k, sigma2_opt, c = bp.unpack(theta, problem)
        if learn_sigma:
            sigma2 = sigma2_opt
        mu, Sigma = bp.model(final, problem)
        for b in np.flatnonzero(~final.ok):  # only where no start was feasible
            Sigma[b] = positive_definite(Sigma[b], f"I-projection {len(results[b].kl) + 1}")
        if target_weights == "model":
            # log q_l(x_i) up to a constant is what the accepted forward pass computed:
            # g = log q~ - log p~ (recomputed only where Sigma needed the jitter)
            log_v = final.g + problem.log_p_normalised
            bad = ~final.ok
            if bad.any():
                log_v[bad] = log_gaussian_density_batch(moments, mu[bad], Sigma[bad])
            log_v = log_v - log_v.max(axis=1, keepdims=True)
        else:
            log_v = np.log(v_opt)
        Sigma_prev = np.concatenate([Sigma_prev, Sigma[:, None]], axis=1)
        for r, run in zip(results, runs, strict=True):
            r.kl.append(run.value)

    # line 17
    for b, r in enumerate(results):
        r.mean, r.cov = condition(mu[b], Sigma[b], d_s, S0[b])
        r.mu, r.Sigma, r.v = mu[b], Sigma[b], np.exp(log_v[b])
    return results


def _evaluate(theta, problem):
    f = bp.forward(theta, problem)
    return f.kl, f
