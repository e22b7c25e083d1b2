"""Cost-regularised kernel regression, CRKR (Kober et al. 2010).

The kernelised RWR: with a Gaussian kernel ``k`` over the situations (bandwidth in the
plant's natural units, a user setting), the Gram matrix ``K`` of the history window and
the cost regulariser ``C = diag(c_i)``,

    mean(s)  = 0.5 + k(s)^T (K + lam C)^-1 (W - 0.5)
    sigma^2(s) = k(s, s) + lam - k(s)^T (K + lam C)^-1 k(s)

A sample with high cost gets a large ``c_i`` and so little influence, as a large noise
term would in a GP. Decisions: ``c_i = exp((C_i - min C) / temperature)`` is the inverse of
the RWR weight ``exp(-C / temperature)`` (capped at ``exp(50)``, which is "no influence"
in double precision, and used for ``C = inf``); the regression is on ``W - 0.5`` so that
far from the data the mean returns to the centre of the parameter box; the policy
covariance is ``var_scale * sigma^2(s) * I``, because the GP variance is in kernel units
(1 + lam far from data) and the parameter box is ``[0, 1]``.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from vip import params as hp
from vip.base import HistoryLearner

MAX_LOG_COST = 50.0


class CRKR(HistoryLearner):
    """CRKR; hyperparameters ``bandwidth``, ``lam``, ``temperature``, ``var_scale``, ``N``."""

    name = "crkr"
    parameters = {
        **HistoryLearner.parameters,
        "bandwidth": hp.Vector(1.0, "context_dim", "situation kernel, natural units"),
        "lam": hp.Real(1.0, "weight of the cost regulariser"),
        "temperature": hp.Real(1.0, "c_i = exp((C_i - min C) / temperature)"),
        "var_scale": hp.Real(0.1, "policy covariance = var_scale * sigma^2(s) * I"),
    }

    def _reset(self) -> None:
        super()._reset()
        self._fitted = None

    def _kernel(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        d = (a[:, None, :] - b[None, :, :]) / self._hp["bandwidth"]
        return np.exp(-0.5 * np.sum(d * d, axis=2))

    def _fit(self, s, w, C):
        """Cholesky factor of ``K + lam C`` and ``(K + lam C)^-1 (W - 0.5)``: O(N^3)."""
        finite = np.isfinite(C)
        C_min = C[finite].min() if finite.any() else 0.0
        log_c = np.where(finite, (C - C_min) / self._hp["temperature"], MAX_LOG_COST)
        c = np.exp(np.minimum(log_c, MAX_LOG_COST))
        A = self._kernel(s, s) + self._hp["lam"] * np.diag(c)
        L = np.linalg.cholesky(A)  # K is PSD and lam C positive diagonal: A is PD
        return L, scipy.linalg.cho_solve((L, True), w - 0.5)

    def _policy(self, s0, s, w, C):
        # the fit depends on the window only: reuse it for every situation until a tell
        if self._fitted is None or self._fitted[0] != self.history.total:
            self._fitted = (self.history.total, *self._fit(s, w, C))
        _, L, dual_coef = self._fitted
        k = self._kernel(s0[None, :], s)[0]
        beta = scipy.linalg.solve_triangular(L, k, lower=True)
        mean = 0.5 + k @ dual_coef
        var = max(1.0 + self._hp["lam"] - float(beta @ beta), 1e-10)
        return mean, self._hp["var_scale"] * var * np.eye(self.param_dim)
