"""Variational Inference for Policy Search: Algorithm 1 with the I- or the M-projection.

For the current situation ``s0`` the policy is computed afresh from the last ``N``
samples of the history (Sections 4.1-4.4):

1. ``mu_0 = [s0; 0.5]``, ``v_i = N(x_i | mu_0, Sigma_0)`` (line 1-2).
2. ``L`` times: the cost model gives ``V(s_i)`` and ``rho`` (line 4); ``p_R(i) = v_i
   exp(-(C_i - V(s_i)) / rho)`` (line 6), tempered until ``sum p_R / max p_R >= n_act``
   (lines 7-10); then the projection gives new ``v_i``, ``mu_l``, ``Sigma_l`` (line 12):

   - ``I``: minimise ``KL(q || p_R)`` (Eq. 4) over ``v``, ``alpha``, ``k``, ``sigma^2``
     and ``c`` (:mod:`vip.i_projection`), with ``-P_z`` for ``log p_R`` where ``p_R ~ 0``;
   - ``M``: the weighted ML estimate of ``p_R``: ``v = p_R``, ``mu`` from ``m`` with the
     mean prior, ``Sigma = S`` (``KL(p_R || q)`` is minimised in closed form).
3. ``pi(w | s0)`` is ``N(mu_L, Sigma_L)`` conditioned on ``s0`` (line 17, Section 4.4).

Decisions where the paper is silent (each is a constructor argument):

- Contexts are standardised with the mean and standard deviation of the history window
  (a dimension that does not vary keeps scale 1), so ``Sigma_0``, the mean prior ``S_0``
  and the ``sigma^2`` prior mean the same for a push in Ns and a distance in m.
  Parameters are already in ``[0, 1]`` (Section 4).
- ``Sigma_0 = diag(init_state_var, ..., init_action_var, ...)`` = identity by default:
  "almost flat" over the unit parameter box and over one standard deviation of the
  situations. It also sets the starting (and, for ``learn_sigma=False``, the fixed)
  ``sigma^2`` of ``C_0``, unless ``sigma2_action`` is given.
- ``sigma2_action`` (None: ``init_action_var``): the action part of ``C_0``'s
  ``diag(sigma^2)`` apart from ``Sigma_0``: VIP-diag's fixed exploration spread, VIP-full's
  start, and the spread of a start at ``mean0``. The paper has ``Sigma_0`` "almost flat in
  the action space" and the method "almost invariant to this setting", while VIP-diag's
  ``sigma^2`` is an exploration rate. Tied together, a small spread (the 4-link's 0.002)
  also makes line 2's ``v_i = N(w_i | 0.5, 0.002 I)`` sharp: in 39 dimensions it puts
  nearly all weight on the few samples nearest the centre of the box, so line 4's cost
  model (``V`` and ``rho``) is fitted to those. On a window around a plan away from the
  centre ``rho`` comes out about 1e4 times smaller than with a flat ``Sigma_0``, and lines
  8-10 temper ``p_R`` some 90 times to undo it (tests/test_sigma2_action.py). With
  ``sigma2_action`` the two are set apart: ``init_action_var`` flat, ``sigma2_action`` small.
- ``S_0 = diag(prior_state_var, ..., prior_action_var, ...)`` = ``1e-6`` on the state and
  ``1e6`` on the action: "sharply peaked for the state variables and almost flat in the
  action space".
- ``C_0``'s sum runs over the covariances ``Sigma_1 .. Sigma_{l-1}`` of the earlier
  iterations of this policy computation (the equation of Section 4.2); ``Sigma_0`` enters
  through ``k diag(sigma^2)``.
- ``c0_growth_max`` (ours, not the paper's; None: unbounded, the paper's): how far ``k``
  and each ``c_j`` may grow from their starts, ``k <= c0_growth_max`` and ``c_j <=
  c0_growth_max * c_init``; they may still shrink. Eq. 4 normalises ``q`` over the
  samples, so it cannot see how wide ``Sigma`` is once it is wider than the samples, and
  where ``p_R`` is broad ``C_0`` drifts up: on the 4-link robot ``k`` to about 40 and one
  ``c_j`` to about 1, a policy spread eight times VIP-diag's fixed ``sqrt(sigma^2)``
  (:func:`vip.i_projection.theta_bounds`). Bounding ``k`` alone was not enough: on a
  39-dimensional window with a flat cost (``tests/test_c0_growth.py``'s) the ``c_j`` widened
  ``C_0`` instead (spread 0.109 against 0.090 unbounded; both bounded: 0.064). One number
  for both, so that a line with it differs from its twin in one hyperparameter.
- ``policy_var_min``, ``policy_var_max`` (ours, not the paper's; None: no bound, the
  paper's): the smallest and largest eigenvalue of the policy's covariance ``pi(w | s0)``
  that is sampled and returned; the projection and its history are untouched
  (:func:`vip.gaussian.clip_eigenvalues`). The floor: on the 4-link robot VIP's spread rose
  to 0.39 and then collapsed to 1e-8 within a trial (the policy ``Sigma`` shrinks onto the
  best samples of a peaked ``p~``), after which it can only follow its samples; CMA-ES ended
  at about 0.006. A floor, as pycma's ``minstd``, asks whether that collapse holds VIP back.
  The cap: on the x1.25 robot the spread of contextual VIP without ``rho`` spiked in every
  trial (largest sd 5.9e3 to 1.3e8, the box's is 0.29): Eq. 4 normalises ``q`` over the
  samples, so ``Sigma``'s determinant drops out, and along directions the samples barely
  span a ``Sigma`` far wider than them (``C_0``'s ``k`` at 600-3000 in policies
  recomputed from checkpoints) changes the KL little; such a policy samples the box's
  edges. ``policy_var_max = 1/12``, the box's variance, asks if those spikes hold VIP back
  (a reading, not shown). Both bound the fitted policy only; ``last_policy`` is unbounded.
- The meta-parameters start at ``alpha = 1``, ``k = 1``, ``c_j = c_init`` and are carried
  over from one iteration ``l`` to the next. ``warm_start``: where the optimiser starts
  the ``v_i`` of iteration ``l``: ``"target"`` (default) at the tempered ``p_R`` of that
  iteration, i.e. at the M-projection's solution, from which the I-projection moves
  towards the cost-averse one; ``"weights"`` at the weights of iteration ``l - 1``.
  Measured on the 2-link robot at F = 25 N s (VIP-diag, 5 seeds x 3000 episodes):
  ``"weights"`` balanced 0 of 5 seeds, ``"target"`` 5 of 5 (first balancing mean after a
  median of 900 episodes); on the Cannon both reach about 0.05-0.08 m in 600 episodes.
- Where the start of an I-projection has no positive definite ``Sigma`` (the carried-over
  ``alpha`` too small for the new weights), ``log alpha`` is raised until it has
  (:func:`vip.i_projection.feasible_start`, logged, counted in ``alpha_repairs``).
- With fewer than ``max(2, n_act)`` samples there is nothing to fit: the policy is the
  uniform distribution on the box (returned as its mean 0.5 and covariance ``I / 12``,
  and sampled uniformly).
- The M-projection's ``Sigma = S + min_var I``: ``S`` is singular when fewer samples than
  dimensions carry weight, and the policy must still be sampleable.
- A sample with cost ``+inf`` (a failed episode) has ``p_R = 0``; NaN costs are refused.
- ``target_weights``: what multiplies the reward in ``p_R`` at the next iteration. The
  paper (Section 4.2, last paragraph) uses the sample weights ``v_i`` of the previous
  minimisation instead of the model density ``p(s_i, w_i; theta)``. For the
  M-projection the two readings agree in spirit (its weights are ``p_R`` itself), so
  ``"v"`` is its default. For the I-projection we default to the model density
  ``q_l(x_i) = N(x_i | mu_l, Sigma_l)``: with exact gradients the optimiser is free to
  put the meta-weights ``v_i`` on far-away, high-leverage samples that shape ``S``
  (we saw them land on globally good samples in other situations and on the corners of
  the box), so ``p_R = v * reward`` stops being local to ``s0`` and the policy
  extrapolates. Measured on the Cannon task, 600 episodes, seeds 0 and 1: final mean
  distance 0.58 / 0.60 m with ``"v"``, 0.05 / 0.07 m with ``"model"``. ``"v"`` remains
  available for the faithful variant.

With ``projection="M"``, ``L=1``, ``use_rho=False``, ``use_baseline=False`` and
``n_act=1`` this is exactly reward-weighted regression (Section 4.4; see ``vip.rwr`` and
the test that checks it).
"""

from __future__ import annotations

import logging

import numpy as np

from vip import i_projection as ip
from vip import params as hp
from vip.base import UNIFORM_VAR, HistoryLearner
from vip.batch_policy import vip_policies
from vip.gaussian import (
    clip_eigenvalues,
    condition,
    log_gaussian_density,
    log_gaussian_kernel,
    positive_definite,
    weighted_moments,
)
from vip.optimize import LINE_SEARCHES, OPTIMIZERS
from vip.policy_result import PolicyResult
from vip.reward import clamp_log_target, gaussian_cost_model, log_target, temper

log = logging.getLogger(__name__)


def standardise(s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mean and scale of the contexts; a dimension that does not vary keeps scale 1."""
    centre = s.mean(axis=0)
    scale = s.std(axis=0)
    scale = np.where(scale > 1e-12 * (1.0 + np.abs(centre)), scale, 1.0)
    return centre, scale


def vip_policy(
    s: np.ndarray,
    w: np.ndarray,
    C: np.ndarray,
    s0: np.ndarray,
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
) -> PolicyResult:
    """Algorithm 1 for the situation ``s0`` on the samples ``(s, w, C)``.

    ``s``: ``(N, d_s)`` contexts, already standardised, as is ``s0``; ``w``: ``(N, d_w)``
    parameters in ``[0, 1]``; ``C``: ``(N,)`` costs (``+inf`` allowed).
    """
    d_s, d_w = s.shape[1], w.shape[1]
    if target_weights is None:
        target_weights = "model" if projection == "I" else "v"
    X = np.hstack([s, w])
    mu_0 = np.concatenate([s0, np.full(d_w, 0.5)])
    S_0 = np.concatenate([np.full(d_s, prior_state_var), np.full(d_w, prior_action_var)])
    var_0 = np.concatenate(
        [np.broadcast_to(init_state_var, (d_s,)), np.broadcast_to(init_action_var, (d_w,))]
    )

    # Alg. 1 line 2
    log_v = log_gaussian_kernel(X, mu_0, var_0)
    log_v -= log_v.max()
    result = PolicyResult(mean=np.full(d_w, 0.5), cov=np.eye(d_w) * UNIFORM_VAR)
    sigma2 = ip.c0_sigma2(var_0, d_s, sigma2_action)
    meta = ip.MetaParameters(v=np.exp(log_v), alpha=1.0, k=1.0, sigma2=sigma2, c=np.zeros(0))
    Sigma_prev: list[np.ndarray] = []
    minimise = OPTIMIZERS[optimizer]
    search = {"line_search": line_search} if optimizer == "gd" else {}
    mu = Sigma = None

    for _ in range(L):
        v = np.exp(log_v)
        # lines 4-6
        V, rho = np.zeros_like(C), 1.0
        if use_baseline or use_rho:
            V_fit, rho_fit = gaussian_cost_model(s, C, v)
            V = V_fit if use_baseline else V
            rho = rho_fit if use_rho else rho
        lp, n_temper = temper(log_target(log_v, C, V, rho), n_act)  # lines 7-10
        result.rho.append(rho)
        result.tempering.append(n_temper)
        result.n_effective.append(float(np.exp(lp).sum()))

        if projection == "M":
            v_new = np.exp(lp)
            m, S = weighted_moments(X, v_new)
            A = S + np.diag(S_0)
            mu = mu_0 + S_0 * np.linalg.solve(A, m - mu_0)
            Sigma = S + min_var * np.eye(X.shape[1])
            log_v = log_gaussian_density(X, mu, Sigma) if target_weights == "model" else lp
            log_v -= log_v.max()
            continue

        # line 12: the I-projection
        problem = ip.ProjectionProblem(
            X=X,
            log_p=clamp_log_target(lp, P_z),
            mu_0=mu_0,
            S_0=S_0,
            Sigma_prev=np.array(Sigma_prev).reshape(len(Sigma_prev), X.shape[1], X.shape[1]),
            sigma2_fixed=None if learn_sigma else sigma2,
            k_max=c0_growth_max,
            c_max=None if c0_growth_max is None else c0_growth_max * c_init,
        )
        if len(meta.c) < len(Sigma_prev):
            meta.c = np.append(meta.c, c_init)
        start = lp if warm_start == "target" else log_v
        meta.v = np.maximum(np.exp(start), 1e-300)  # log(0) would not come back
        bounds = ip.theta_bounds(problem)
        theta0, n_repair = ip.feasible_start(np.clip(ip.pack(meta, problem), *bounds), problem)
        if n_repair:
            log.warning("I-projection %d: Sigma not positive definite at the start; raised "
                        "log alpha by %d", len(result.kl) + 1, n_repair)  # fmt: skip
        result.alpha_repairs.append(n_repair)
        opt = minimise(
            lambda th, pb=problem: ip.safe_kl_and_gradient(th, pb),
            lambda th, pb=problem: ip.kl(th, pb),
            theta0,
            n_iter=n_opt_iter,
            bounds=bounds,
            **search,
        )
        meta = ip.unpack(opt.theta, problem)
        mu, Sigma = ip.model(opt.theta, problem)
        if not np.isfinite(opt.value):  # no feasible start: see gaussian.positive_definite
            Sigma = positive_definite(Sigma, f"I-projection {len(result.kl) + 1}")
        if target_weights == "model":
            log_v = log_gaussian_density(X, mu, Sigma)
            log_v -= log_v.max()
        else:
            log_v = np.log(meta.v)
        Sigma_prev.append(Sigma)
        result.kl.append(opt.value)

    # line 17
    mean, cov = condition(mu, Sigma, d_s, s0)
    result.mean, result.cov = mean, cov
    result.mu, result.Sigma, result.v = mu, Sigma, np.exp(log_v)
    return result


class VIP(HistoryLearner):
    """VIP behind the ask/tell interface; one policy computation per distinct situation.

    Hyperparameters (defaults from the paper where it gives them): ``projection`` "I" or
    "M"; ``n_act`` = 5 (effective number of activations, Section 4.3); ``P_z`` = 10
    (penalty for ``p_R ~ 0``, Cannon; 300 for the 2-link, 1e5 for the 4-link robot);
    ``N`` = 1000 (history window, "between 100 and 10000"); ``L`` = 10 iterations;
    ``learn_sigma`` (True: VIP-full; False: VIP-diag with ``sigma^2`` fixed);
    ``optimizer`` "gd" (the paper's, ``n_opt_iter`` = 10) or "lbfgs" (default 50
    iterations); ``target_weights`` "model" or "v" (default: "model" for I, "v" for M);
    ``warm_start`` "target" or "weights"; ``line_search`` "double" (default, the rule the
    published results were computed with), "adaptive" (fewer objective evaluations) or
    "bb" (the Barzilai-Borwein step, fewest; :data:`vip.optimize.LINE_SEARCHES`). ``ask``
    and ``policies`` compute the policies of all situations of a call as one batched
    problem (:mod:`vip.batch_policy`), ``policy`` one at a time with the sequential
    reference; the two agree to rounding.
    The rest are the decisions documented in the module docstring. ``last_policy``
    keeps the :class:`PolicyResult` of the latest computation.
    """

    name = "vip"
    parameters = {
        **HistoryLearner.parameters,
        "projection": hp.Choice("I", ("I", "M"), "I- or M-projection (vip-i / vip-m)"),
        "n_act": hp.Real(5, "effective number of activations (Section 4.3)"),
        "P_z": hp.Real(
            10.0,
            "penalty -P_z for log p_R where p_R ~ 0 (Section 4.2)",
            only_if=("projection", "I"),
        ),
        "L": hp.Int(10, "iterations of Algorithm 1"),
        "learn_sigma": hp.Bool(
            True, "VIP-full (True) or VIP-diag with sigma^2 fixed", only_if=("projection", "I")
        ),
        "optimizer": hp.Choice(
            "gd", sorted(OPTIMIZERS), "the paper's gd or L-BFGS", only_if=("projection", "I")
        ),
        "n_opt_iter": hp.Int(
            None,
            "optimiser iterations (None: 10 for gd, 50 for lbfgs)",
            only_if=("projection", "I"),
        ),
        "init_state_var": hp.Vector(1.0, "context_dim", "Sigma_0 on the state", allow_inf=True),
        "init_action_var": hp.Vector(1.0, "param_dim", "Sigma_0 on the action", allow_inf=True),
        "sigma2_action": hp.Vector(
            None,
            "param_dim",
            "C_0's sigma^2 on the action (VIP-diag: fixed; None: init_action_var)",
            added_later=True,
        ),
        "c0_growth_max": hp.Real(
            None,
            "largest growth of C_0's k and c_j from their starts (ours; None: unbounded)",
            only_if=("projection", "I"),
            added_later=True,
        ),
        "policy_var_min": hp.Real(
            None,
            "smallest eigenvalue of pi(w | s0)'s covariance (ours; None: no floor)",
            added_later=True,
        ),
        "policy_var_max": hp.Real(
            None,
            "largest eigenvalue of pi(w | s0)'s covariance (ours; None: no cap)",
            added_later=True,
        ),
        "prior_state_var": hp.Real(1e-6, "mean prior S_0 on the state"),
        "prior_action_var": hp.Real(1e6, "mean prior S_0 on the action"),
        "c_init": hp.Real(0.1, "start of the C_0 coefficients c_j", only_if=("projection", "I")),
        "use_baseline": hp.Bool(True, "subtract the cost model's V(s)"),
        "use_rho": hp.Bool(True, "divide by the cost model's rho"),
        "min_var": hp.Real(
            1e-8, "added to the M-projection's Sigma", allow_zero=True, only_if=("projection", "M")
        ),
        "target_weights": hp.Choice(
            None, ("model", "v"), "what weights the next target (None: model for I, v for M)"
        ),
        "warm_start": hp.Choice(
            "target", ("target", "weights"), "start of the v_i", only_if=("projection", "I")
        ),
        "line_search": hp.Choice(
            "double", sorted(LINE_SEARCHES), "gd's line search", only_if=("projection", "I")
        ),
    }

    @classmethod
    def check_params(cls, values: dict) -> None:
        if values["N"] < values["n_act"]:
            raise hp.ParamError("N", values["N"], f"N (history window) must be >= n_act, got "
                                f"N={values['N']}, n_act={values['n_act']}")  # fmt: skip
        low, high = values["policy_var_min"], values["policy_var_max"]
        if low is not None and high is not None and low > high:
            raise hp.ParamError("policy_var_min", low, f"policy_var_min must be <= "
                                f"policy_var_max, got {low} > {high}")  # fmt: skip

    def _reset(self) -> None:
        super()._reset()
        if self._hp["n_opt_iter"] is None:
            self._hp["n_opt_iter"] = 10 if self._hp["optimizer"] == "gd" else 50
        self.min_samples = max(2, int(np.ceil(self._hp["n_act"])))
        self.last_policy: PolicyResult | None = None

    def _options(self) -> dict:
        shell = ("N", "mean0", "policy_var_min", "policy_var_max")  # not Algorithm 1's
        return {name: self._hp[name] for name in self.parameters if name not in shell}

    def _bounded(self, cov: np.ndarray) -> np.ndarray:
        var_min, var_max = self._hp["policy_var_min"], self._hp["policy_var_max"]
        if var_min is None and var_max is None:
            return cov
        return clip_eigenvalues(cov, var_min, var_max)

    def _start_var(self) -> np.ndarray:
        """VIP starts where it is told with its own action spread, ``sigma2_action`` or else
        ``init_action_var`` (the fixed ``sigma^2`` of VIP-diag); an infinite one (flat
        ``Sigma_0``) falls back to the uniform box's ``1 / 12``."""
        spread = self._hp["sigma2_action"]
        spread = self._hp["init_action_var"] if spread is None else spread
        var = np.broadcast_to(np.asarray(spread, float), (self.param_dim,))
        return np.where(np.isfinite(var), var, 1.0 / 12.0)

    def _policy(self, s0, s, w, C) -> tuple[np.ndarray, np.ndarray]:
        centre, scale = standardise(s)
        result = vip_policy((s - centre) / scale, w, C, (s0 - centre) / scale, **self._options())
        self.last_policy = result
        return result.mean, self._bounded(result.cov)

    def _policies(self, S0, s, w, C) -> tuple[np.ndarray, np.ndarray]:
        """All situations of ``S0`` in one batched problem (:mod:`vip.batch_policy`).

        L-BFGS has no batched form: there the situations are computed one by one.
        """
        if self._hp["projection"] == "I" and self._hp["optimizer"] != "gd":
            return super()._policies(S0, s, w, C)
        centre, scale = standardise(s)
        results = vip_policies((s - centre) / scale, w, C, (S0 - centre) / scale, **self._options())
        self.last_policy = results[-1]
        return np.array([r.mean for r in results]), self._bounded(
            np.array([r.cov for r in results])
        )
