"""Reward-weighted regression, locally weighted (Kober et al. 2010; Section 3.1).

The M-projection baseline: for the situation ``s0`` every sample gets the weight

    u_i = exp(-|(s_i - s0) / bandwidth|^2 / 2) * exp(-(C_i - min_j C_j) / temperature)

(a Gaussian kernel in the state times the reward transformation ``p(R|tau) ~ exp(-C)``
of Section 3; the shift by ``min C`` only rescales all weights). The policy mean is the
weighted linear regression of ``w`` on ``[1, s - s0]`` evaluated at ``s0``, its covariance
the weighted (ML) covariance of the residuals, plus ``min_var`` so that it stays
sampleable. The bandwidth is the user's setting, in the plant's natural units (a scalar or
one per context dimension), as the paper says RWR needs.

This is what VIP's loop computes with ``projection="M"``, ``L=1``, no baseline, no ``rho``,
``n_act=1`` and ``Sigma_0`` flat in the action (Section 4.4), which the tests check; the
implementation here is deliberately independent of ``vip.vip_learner`` (least squares,
not Gaussian conditioning).
"""

from __future__ import annotations

import numpy as np

from vip import params as hp
from vip.base import HistoryLearner


def rwr_weights(s, C, s0, bandwidth, temperature) -> np.ndarray:
    """``u_i``: state kernel times ``exp(-C / temperature)``; 0 for ``C = inf``."""
    kernel = -0.5 * np.sum(((s - s0) / bandwidth) ** 2, axis=1)
    finite = np.isfinite(C)
    if not finite.any():
        return np.exp(kernel - kernel.max())
    log_u = kernel - np.where(finite, C - C[finite].min(), np.inf) / temperature
    return np.exp(log_u - log_u[np.isfinite(log_u)].max())


def weighted_linear_regression(s, w, u, s0, ridge: float = 1e-10):
    """Mean at ``s0`` and residual covariance of the ``u``-weighted regression of ``w`` on ``s``."""
    Phi = np.hstack([np.ones((s.shape[0], 1)), s - s0])
    PhiU = Phi * u[:, None]
    A = PhiU.T @ Phi + ridge * np.eye(Phi.shape[1])
    beta = np.linalg.solve(A, PhiU.T @ w)
    residual = w - Phi @ beta
    cov = (residual * u[:, None]).T @ residual / u.sum()
    return beta[0], 0.5 * (cov + cov.T)


class RWR(HistoryLearner):
    """Locally weighted RWR; hyperparameters ``bandwidth``, ``temperature``, ``N``, ``min_var``."""

    name = "rwr"
    parameters = {
        **HistoryLearner.parameters,
        "bandwidth": hp.Vector(1.0, "context_dim", "state kernel, natural units"),
        "temperature": hp.Real(1.0, "of the reward transformation exp(-C / temperature)"),
        "min_var": hp.Real(1e-6, "added to the policy covariance", allow_zero=True),
    }

    def _policy(self, s0, s, w, C):
        u = rwr_weights(s, C, s0, self._hp["bandwidth"], self._hp["temperature"])
        mean, cov = weighted_linear_regression(s, w, u, s0)
        return mean, cov + self._hp["min_var"] * np.eye(self.param_dim)
