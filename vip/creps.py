"""Contextual relative entropy policy search, C-REPS (Kupcsik et al. AAAI 2013, AIJ 2017).

Our reading of the papers and of the survey (Deisenroth, Neumann, Peters, "A Survey on
Policy Search for Robotics", 2013, its section on contextual REPS). The upper-level policy
is ``pi(w | s) = N(A^T phi(s), Sigma)`` (:mod:`vip.features`). An update solves

    max_p  E_p[R]   s.t.   KL(p(s, w) || q(s, w)) <= epsilon,
                           E_p[phi(s)] = phibar   (the context distribution is not ours),

on the window of the last ``n_samples_per_update`` samples ``(s_i, w_i, R_i)``, ``q`` being
the empirical distribution of the window. Its dual, minimised over ``eta > 0`` and the
context baseline ``V(s) = theta^T phi(s)``, is

    g(eta, theta) = eta epsilon + theta^T phibar
                    + eta log( (1/N) sum_i exp((R_i - theta^T phi(s_i)) / eta) ),

with the analytic gradient (``p_i`` the softmax of ``z_i = (R_i - theta^T phi_i) / eta``)

    dg/dtheta = phibar - sum_i p_i phi_i,
    dg/deta   = epsilon + log((1/N) sum_i exp z_i) - sum_i p_i z_i.

The new sample weights are ``d_i = p_i``; ``A`` is their weighted least squares fit of ``w``
on ``phi(s)`` with a small ridge, ``Sigma`` the ``d``-weighted covariance of the residuals.

Decisions where the papers leave room:

- Costs are the plant's (lower is better): ``R = -C``, standardised over the window
  (``(R - mean) / std``) before the dual, which changes neither the weights nor the KL
  (``eta`` absorbs the scale) but keeps the optimiser's start ``eta = 1, theta = 0`` sensible.
  A failed episode (``C = inf``) counts as the window's worst finite cost.
- The dual is minimised with scipy's BFGS over ``log eta`` and ``theta`` (see
  :func:`solve_creps_dual`); a failed minimisation is logged and its last point used.
- ``Sigma`` uses the unbiased weighted estimator of the survey (divided by
  ``1 - sum d_i^2``, the weights summing to 1) plus ``min_var`` on the diagonal, so it
  stays sampleable when the weights concentrate.
- An update happens in ``tell`` whenever the number of episodes told crosses a multiple of
  ``train_freq`` (so a batch of 30 with ``train_freq = 50`` updates after 60, 120, 150,
  ... episodes: on average every 50). Until the first update the policy is
  ``N(0.5, initial_var I)``. Samples are clipped to ``[0, 1]``, as is the reported mean.

Defaults: ``epsilon = 1``, ``n_samples_per_update = 300`` and quadratic features are the
Cannon settings the project's issue 9 reports as tuned. The issue does not give the update
frequency, so ``train_freq = 50`` was chosen here (Cannon, 1000 episodes in batches of 10,
10 seeds of our own, median final distance: ``train_freq`` 10: 1.63 m, 25: 0.21 m, 50:
0.13 m, 100: 0.17 m, 300: 0.32 m; frequent updates re-use the same window and shrink
``Sigma`` too early). Around it: ``epsilon`` 0.5 / 2: 0.16 / 0.42 m; ``n_samples_per_update``
200 / 500: 0.10 / 0.17 m. ``initial_var = 0.03`` instead of the issue's 0.05: with 0.05 the
20-trial ``configs/peers.yaml`` run gave 0.160 m (target <= 0.15 m), so we scanned again on
two other sets of seeds (20 and 30 trials, never the sweep's): ``initial_var`` 0.02 / 0.03 /
0.05 gave 0.105 / 0.105 / 0.144 m and 0.123 / 0.122 / 0.138 m. The biased (ML) covariance
estimator instead of the unbiased one made no difference (0.142 against 0.144 m).
"""

from __future__ import annotations

import logging

import numpy as np
import scipy.optimize

from vip import params as hp
from vip.base import Learner
from vip.features import ContextFeatures, weighted_least_squares
from vip.gaussian import safe_cholesky
from vip.history import History

log = logging.getLogger(__name__)


def creps_dual(x: np.ndarray, R: np.ndarray, Phi: np.ndarray, epsilon: float):
    """``g(eta, theta)`` and its gradient; ``x = [eta, theta]``, a log-sum-exp for stability."""
    eta, theta = x[0], x[1:]
    z = (R - Phi @ theta) / eta
    z_max = z.max()
    e = np.exp(z - z_max)
    lse = z_max + np.log(e.mean())
    p = e / e.sum()
    phibar = Phi.mean(axis=0)
    g = eta * epsilon + theta @ phibar + eta * lse
    grad = np.empty_like(x)
    grad[0] = epsilon + lse - p @ z
    grad[1:] = phibar - p @ Phi
    return g, grad


def solve_creps_dual(R: np.ndarray, Phi: np.ndarray, epsilon: float, min_eta: float = 1e-8):
    """Minimise the dual; return the sample weights ``d`` (summing to 1), ``eta`` and ``theta``.

    ``R`` are rewards (higher is better), already finite. Decision: the minimisation is over
    ``[log eta, theta]``, unconstrained, by scipy's BFGS with the analytic gradient (chain
    rule ``dg/dlog eta = eta dg/deta``), from ``eta = 1, theta = 0``; ``eta`` is floored at
    ``min_eta``. L-BFGS-B with the bound ``eta >= min_eta`` found the same optimum but spent
    milliseconds per iteration in multi-threaded BLAS calls on a loaded machine.
    """

    def fun(y):
        x = np.concatenate([[max(np.exp(min(y[0], 700.0)), min_eta)], y[1:]])
        g, grad = creps_dual(x, R, Phi, epsilon)
        grad[0] *= x[0]
        return g, grad

    y0 = np.zeros(Phi.shape[1] + 1)
    res = scipy.optimize.minimize(
        fun, y0, jac=True, method="BFGS", options={"gtol": 1e-8, "maxiter": 1000}
    )
    if not res.success:
        log.debug("C-REPS dual: %s (gradient norm %.2g)", res.message, np.linalg.norm(res.jac))
        if not np.linalg.norm(res.jac) < 1e-4:
            log.warning("C-REPS dual did not converge (%s); using its last point", res.message)
    eta, theta = max(float(np.exp(min(res.x[0], 700.0))), min_eta), res.x[1:]
    z = (R - Phi @ theta) / eta
    d = np.exp(z - z.max())
    return d / d.sum(), eta, theta


def sample_kl(d: np.ndarray) -> float:
    """``KL(p || q)`` of the reweighted window ``p_i = d_i`` against the uniform ``q_i = 1/N``."""
    nz = d > 0
    return float(np.sum(d[nz] * np.log(d[nz] * d.size)))


class CREPS(Learner):
    """C-REPS; hyperparameters ``epsilon``, ``initial_var``, ``n_samples_per_update``,
    ``train_freq``, ``features``, ``ridge``, ``min_eta``, ``min_var``."""

    name = "creps"

    parameters = {
        "epsilon": hp.Real(1.0, "KL bound of an update"),
        "initial_var": hp.Real(0.03, "policy variance before the first update"),
        "n_samples_per_update": hp.Int(300, "window of the last samples", minimum=2, window=True),
        "train_freq": hp.Int(50, "episodes between updates"),
        "features": hp.Features("quadratic", "context features of the mean"),
        "mean0": hp.Start("the mean of the initial policy (None: 0.5)"),
        "ridge": hp.Real(1e-6, "relative ridge of the mean fit", allow_zero=True),
        "min_eta": hp.Real(1e-8, "floor of the dual's eta"),
        "min_var": hp.Real(1e-10, "added to Sigma's diagonal", allow_zero=True),
    }

    def _reset(self) -> None:
        self.phi = ContextFeatures(self._hp["features"], self.context_dim)
        self.phi.dim()  # a callable is checked here, on a zero context, not at the first update
        self.A = None  # (n_features, param_dim); None: the initial policy N(0.5, initial_var I)
        self.Sigma = np.eye(self.param_dim) * self._hp["initial_var"]
        self.history = History(self.context_dim, self.param_dim, self._hp["n_samples_per_update"])
        self.n_updates = 0
        self.last_update: dict = {}

    # -- the policy ------------------------------------------------------------------
    def _means(self, contexts: np.ndarray) -> np.ndarray:
        if self.A is None:
            m = self._hp["mean0"]
            start = np.full(self.param_dim, 0.5) if m is None else np.asarray(m, float)
            return np.broadcast_to(start, (contexts.shape[0], self.param_dim)).copy()
        return self.phi(contexts) @ self.A

    def policies(self, contexts) -> tuple[np.ndarray, np.ndarray]:
        """Means ``(n, d)`` (clipped to the box) and covariances ``(n, d, d)`` at once."""
        contexts = self._check_contexts(contexts)
        means = np.clip(self._means(contexts), 0.0, 1.0)
        covs = np.broadcast_to(self.Sigma, (contexts.shape[0], *self.Sigma.shape)).copy()
        return means, covs

    def policy(self, context) -> tuple[np.ndarray, np.ndarray]:
        s0 = self._check_context(context)
        return np.clip(self._means(s0[None])[0], 0.0, 1.0), self.Sigma.copy()

    def ask(self, contexts) -> np.ndarray:
        contexts = self._check_contexts(contexts)
        L = safe_cholesky(self.Sigma, "C-REPS policy covariance")
        noise = self.rng.standard_normal((contexts.shape[0], self.param_dim))
        return np.clip(self._means(contexts) + noise @ L.T, 0.0, 1.0)

    # -- learning --------------------------------------------------------------------
    def tell(self, contexts, params, costs) -> None:
        contexts, params, costs = self._check_tell(contexts, params, costs)
        if np.any((params < 0) | (params > 1)):
            raise ValueError("params must lie in [0, 1] (the scaled parameter box)")
        before = self.history.total
        self.history.add(contexts, params, costs)
        if self.history.total // self._hp["train_freq"] > before // self._hp["train_freq"]:
            self.update()

    def update(self) -> None:
        """One C-REPS step on the window (the module docstring's equations)."""
        s, w, C = self.history.arrays()
        finite = np.isfinite(C)
        if finite.sum() < 2:
            log.warning("C-REPS: fewer than 2 finite costs in the window; no update")
            return
        C = np.where(finite, C, C[finite].max())
        R = -C
        sd = R.std()
        if not sd > 0:
            log.info("C-REPS: all costs in the window are equal; no update")
            return
        R = (R - R.mean()) / sd
        self.phi.freeze(s)
        Phi = self.phi(s)
        d, eta, theta = solve_creps_dual(R, Phi, self._hp["epsilon"], self._hp["min_eta"])
        A = weighted_least_squares(Phi, w, d, self._hp["ridge"])
        e = w - Phi @ A
        Sigma = (e * d[:, None]).T @ e / max(1.0 - float(d @ d), 1e-12)
        Sigma = 0.5 * (Sigma + Sigma.T) + self._hp["min_var"] * np.eye(self.param_dim)
        if not np.all(np.isfinite(A)) or not np.all(np.isfinite(Sigma)):
            log.warning("C-REPS: the weighted fit is not finite; keeping the old policy")
            return
        self.last_update = {
            "eta": eta,
            "theta": theta,
            "d": d,
            "kl": sample_kl(d),
            "contexts": s,
            "old": (self._means(s), self.Sigma.copy()),
        }
        self.A, self.Sigma = A, Sigma
        self.n_updates += 1
