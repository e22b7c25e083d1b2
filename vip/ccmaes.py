"""Contextual CMA-ES (Abdolmaleki et al., IJCAI 2017; "Contextual direct policy search", JIRS 2019).

Our reading. The search distribution is the upper-level policy
``pi(w | s) = N(A^T phi(s), sigma^2 C)`` (:mod:`vip.features`). A generation of ``lambda``
episodes ``(s_k, w_k, R_k)`` is drawn from it; then

1. **Baseline.** ``V(s) = beta^T psi(s)``, the least-squares fit of the returns on
   features of the context (quadratic by default), and the advantage ``R_k - V(s_k)``:
   ranking by the return alone would rank the easy situations first.
2. **Weights.** The best ``mu = lambda // 2`` samples by advantage get CMA-ES's
   ``d_i = ln(mu + 1/2) - ln(i)``, normalised; the others 0; ``mu_eff = 1 / sum d_i^2``.
3. **Mean.** ``A_new`` is the ``d``-weighted least-squares fit of ``w`` on ``phi(s)`` (small
   ridge): the contextual version of the weighted recombination.
4. **Paths and step size.** With ``delta = mean_k (A_new - A_old)^T phi(s_k) / sigma`` (the
   mean's move averaged over the generation's contexts),
   ``p_sigma <- (1 - c_sigma) p_sigma + sqrt(c_sigma (2 - c_sigma) mu_eff) C^-1/2 delta``,
   ``sigma <- sigma exp(c_sigma / d_sigma (|p_sigma| / E|N(0, I)| - 1))`` (CSA),
   ``p_c <- (1 - c_c) p_c + h_sigma sqrt(c_c (2 - c_c) mu_eff) delta``.
5. **Covariance.** Rank-one plus rank-mu, each sample measured from *its own* old mean:
   ``y_k = (w_k - A_old^T phi(s_k)) / sigma``,
   ``C <- (1 - c_1 - c_mu + (1 - h_sigma) c_1 c_c (2 - c_c)) C + c_1 p_c p_c^T
   + c_mu sum_k d_k y_k y_k^T``.

Decisions where the papers leave room:

- The learning rates ``c_sigma, d_sigma, c_c, c_1, c_mu`` are Hansen's defaults (CMA-ES
  tutorial, 2016) with ``n = param_dim + context_dim``, as the contextual papers do to
  account for the larger number of unknowns of the contextual mean; ``E|N(0, I)|`` and
  the ``h_sigma`` test use ``n = param_dim``, the dimension the path lives in.
- Default population ``lambda = 16 * n_features`` (96 on the Cannon with quadratic
  features), so that the ``mu = lambda / 2`` selected samples pin the contextual mean
  down (8 per unknown of each parameter's mean). The population grown with the context
  dimension that BOLeRo uses, ``4 + floor(3 ln(n)) (1 + 2 context_dim)`` = 24 on the
  Cannon, was too noisy there (Cannon, 1000 episodes, 10 seeds, median final distance:
  lambda = 24: 1.31 m, 50: 0.30 m, 70: 0.21 m, 100: 0.19 m, 150: 0.26 m, 200: 0.33 m).
  ``sigma0 = 0.2`` (initial variance 0.04, as C-REPS's 0.05): 0.1 and 0.3 gave 0.18 and
  0.20 m at lambda = 100.
- A generation closes at the first ``tell`` that brings it to ``lambda`` or more samples
  (all of them are used; the weights follow the actual count), so any batch size works.
  The old mean of a sample is the policy current when it is told, i.e. the one it was
  drawn from when ``ask`` and ``tell`` alternate (as in :func:`vip.run_experiment`).
- Costs are the plant's (``R = -C``); a failed episode (``C = inf``) ranks last. A
  generation without a ranking (fewer than 2 finite costs, or all equal) changes nothing
  (logged): its order would be arbitrary.
- Samples are clipped to ``[0, 1]`` and the update sees the clipped ones, as does the
  reported mean. Before the first update the mean is ``0.5`` in every situation.
- ``sigma`` changes by at most a factor ``e`` per generation, and ``C`` is kept symmetric
  with eigenvalues at least ``1e-12`` times its largest (logged when this bites).
"""

from __future__ import annotations

import logging
import math

import numpy as np

from vip import params as hp
from vip.base import Learner
from vip.features import ContextFeatures, weighted_least_squares
from vip.gaussian import safe_cholesky

log = logging.getLogger(__name__)


def default_population(n_features: int) -> int:
    """``lambda = 16 * n_features`` (see the module docstring for how it was chosen)."""
    return 16 * n_features


def rank_weights(advantage: np.ndarray) -> np.ndarray:
    """CMA-ES's log-rank weights on the best ``lambda // 2`` advantages, 0 on the rest."""
    n = advantage.size
    mu = max(n // 2, 1)
    ranked = np.log(mu + 0.5) - np.log(np.arange(1, mu + 1))
    d = np.zeros(n)
    d[np.argsort(-advantage, kind="stable")[:mu]] = ranked / ranked.sum()
    return d


def learning_rates(n: int, mu_eff: float) -> dict[str, float]:
    """Hansen's default constants for an ``n``-dimensional problem."""
    c_sigma = (mu_eff + 2) / (n + mu_eff + 5)
    d_sigma = 1 + 2 * max(0.0, math.sqrt((mu_eff - 1) / (n + 1)) - 1) + c_sigma
    c_c = (4 + mu_eff / n) / (n + 4 + 2 * mu_eff / n)
    c_1 = 2 / ((n + 1.3) ** 2 + mu_eff)
    c_mu = min(1 - c_1, 2 * (mu_eff - 2 + 1 / mu_eff) / ((n + 2) ** 2 + mu_eff))
    return {"c_sigma": c_sigma, "d_sigma": d_sigma, "c_c": c_c, "c_1": c_1, "c_mu": c_mu}


class ContextualCMAES(Learner):
    """C-CMA-ES; hyperparameters ``sigma0``, ``n_samples_per_update``, ``features``,
    ``baseline_features``, ``ridge``."""

    name = "ccmaes"

    parameters = {
        "sigma0": hp.Real(0.2, "initial step size"),
        "n_samples_per_update": hp.Int(
            None, "population lambda (None: 16 * n_features)", minimum=2
        ),
        "features": hp.Features("quadratic", "context features of the mean"),
        "baseline_features": hp.Features("quadratic", "context features of the baseline"),
        "mean0": hp.Start("the mean before the first update (None: 0.5)"),
        "ridge": hp.Real(1e-6, "relative ridge of the fits", allow_zero=True),
    }

    def _reset(self) -> None:
        self.phi = ContextFeatures(self._hp["features"], self.context_dim)
        self.psi = ContextFeatures(self._hp["baseline_features"], self.context_dim)
        self.psi.dim()  # a callable is checked here, on a zero context
        if self._hp["n_samples_per_update"] is None:
            self._hp["n_samples_per_update"] = default_population(self.phi.dim())
        self.A = None  # (n_features, param_dim); None: mean 0.5 everywhere
        self.sigma = self._hp["sigma0"]
        self.C = np.eye(self.param_dim)
        self.p_sigma = np.zeros(self.param_dim)
        self.p_c = np.zeros(self.param_dim)
        self.generation = 0
        self._buffer: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []

    # -- the policy ------------------------------------------------------------------
    def _means(self, contexts: np.ndarray) -> np.ndarray:
        if self.A is None:
            m = self._hp["mean0"]
            start = np.full(self.param_dim, 0.5) if m is None else np.asarray(m, float)
            return np.broadcast_to(start, (contexts.shape[0], self.param_dim)).copy()
        return self.phi(contexts) @ self.A

    def _cov(self) -> np.ndarray:
        return self.sigma**2 * self.C

    def policies(self, contexts) -> tuple[np.ndarray, np.ndarray]:
        """Means ``(n, d)`` (clipped to the box) and covariances ``(n, d, d)`` at once."""
        contexts = self._check_contexts(contexts)
        cov = self._cov()
        means = np.clip(self._means(contexts), 0.0, 1.0)
        return means, np.broadcast_to(cov, (contexts.shape[0], *cov.shape)).copy()

    def policy(self, context) -> tuple[np.ndarray, np.ndarray]:
        s0 = self._check_context(context)
        return np.clip(self._means(s0[None])[0], 0.0, 1.0), self._cov()

    def ask(self, contexts) -> np.ndarray:
        contexts = self._check_contexts(contexts)
        L = safe_cholesky(self._cov(), "C-CMA-ES search covariance")
        noise = self.rng.standard_normal((contexts.shape[0], self.param_dim))
        return np.clip(self._means(contexts) + noise @ L.T, 0.0, 1.0)

    # -- learning --------------------------------------------------------------------
    def tell(self, contexts, params, costs) -> None:
        contexts, params, costs = self._check_tell(contexts, params, costs)
        if np.any((params < 0) | (params > 1)):
            raise ValueError("params must lie in [0, 1] (the scaled parameter box)")
        self._buffer.append((contexts, params, costs))
        if sum(c.shape[0] for c, _, _ in self._buffer) >= self._hp["n_samples_per_update"]:
            s, w, C = (np.concatenate(x) for x in zip(*self._buffer, strict=True))
            self._buffer = []
            self.update(s, w, C)

    def advantages(self, s: np.ndarray, C: np.ndarray) -> np.ndarray:
        """``R - V(s)`` with ``R = -C`` and the fitted baseline ``V`` (step 1)."""
        finite = np.isfinite(C)
        worst = C[finite].max() if finite.any() else 0.0
        R = -np.where(finite, C, worst)
        self.psi.freeze(s)
        Psi = self.psi(s)
        beta = weighted_least_squares(Psi, R, np.ones(R.size), self._hp["ridge"])
        adv = R - Psi @ beta
        # a failed episode ranks below every finite one
        return np.where(finite, adv, adv.min() - 1.0 - np.abs(adv).max())

    def update(self, s: np.ndarray, w: np.ndarray, C: np.ndarray) -> None:
        """One generation (steps 1-5 of the module docstring)."""
        n, n_all = self.param_dim, self.param_dim + self.context_dim
        finite = C[np.isfinite(C)]
        if finite.size < 2 or np.ptp(finite) == 0:
            log.info("C-CMA-ES: no ranking in this generation (equal or failed costs); no update")
            return
        d = rank_weights(self.advantages(s, C))
        mu_eff = 1.0 / float(d @ d)
        rates = learning_rates(n_all, mu_eff)
        self.phi.freeze(s)
        Phi = self.phi(s)
        old = self._means(s)
        A = weighted_least_squares(Phi, w, d, self._hp["ridge"])
        if not np.all(np.isfinite(A)):
            log.warning("C-CMA-ES: the weighted mean fit is not finite; generation skipped")
            return
        sigma = self.sigma
        delta = (Phi @ A - old).mean(axis=0) / sigma
        y = (w - old) / sigma

        evals, B = np.linalg.eigh(self.C)
        inv_sqrt_C = (B / np.sqrt(np.maximum(evals, 1e-300))) @ B.T
        c_s, d_s, c_c = rates["c_sigma"], rates["d_sigma"], rates["c_c"]
        self.p_sigma = (1 - c_s) * self.p_sigma + math.sqrt(c_s * (2 - c_s) * mu_eff) * (
            inv_sqrt_C @ delta
        )
        chi_n = math.sqrt(n) * (1 - 1 / (4 * n) + 1 / (21 * n * n))
        norm_ps = float(np.linalg.norm(self.p_sigma))
        self.generation += 1
        h_sigma = float(
            norm_ps / math.sqrt(1 - (1 - c_s) ** (2 * self.generation))
            < (1.4 + 2 / (n + 1)) * chi_n
        )
        self.p_c = (1 - c_c) * self.p_c + h_sigma * math.sqrt(c_c * (2 - c_c) * mu_eff) * delta
        c_1, c_mu = rates["c_1"], rates["c_mu"]
        rank_mu = (y * d[:, None]).T @ y
        Cn = (1 - c_1 - c_mu + (1 - h_sigma) * c_1 * c_c * (2 - c_c)) * self.C
        Cn = Cn + c_1 * np.outer(self.p_c, self.p_c) + c_mu * rank_mu
        self.C = self._repair(0.5 * (Cn + Cn.T))
        self.sigma = sigma * math.exp(min(1.0, c_s / d_s * (norm_ps / chi_n - 1)))
        self.A = A

    @staticmethod
    def _repair(C: np.ndarray) -> np.ndarray:
        """Keep ``C`` positive definite: floor its eigenvalues at ``1e-12`` of the largest."""
        evals, B = np.linalg.eigh(C)
        floor = 1e-12 * max(float(evals.max()), 1e-300)
        if evals.min() >= floor:
            return C
        log.warning("C-CMA-ES covariance lost definiteness (min eigenvalue %.3g)", evals.min())
        return (B * np.maximum(evals, floor)) @ B.T
