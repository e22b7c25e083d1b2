"""Finite-difference policy gradient with Gaussian state features (Kober et al. 2010).

The paper's slowest baseline ("converged after approximately 10^5 episodes"). The policy
mean is linear in fixed, normalised Gaussian basis functions of the situation,
``w(s) = clip(Theta phi(s), 0, 1)``, on a grid of ``n_centres`` centres per context
dimension spanning ``[context_low, context_high]``. Each episode perturbs ``Theta`` by
``dTheta ~ N(0, perturbation^2)``; once ``batch`` episodes are in, the gradient comes from
the least-squares fit ``C_k = b^T phi(s_k) + g^T vec(dTheta_k)`` (the ``b`` part is a
state-dependent baseline, needed because the episodes are in different situations), and
``Theta <- Theta - step * g / |g|`` (a normalised step, as in the usual FD-PG set-up).

Decisions: the grid spans ``[context_low, context_high]``, the plant's box (``sweep``
passes it to every learner that accepts it); without it the grid spans the situations of
the first ``ask`` (a single point for a batch of 1, widened to a unit box: give the box).
The default ``batch`` is twice the number of unknowns of the fit.
"""

from __future__ import annotations

import numpy as np

from vip import params as hp
from vip.base import UNIFORM_VAR, Learner


class FiniteDifferencePG(Learner):
    """FD-PG; hyperparameters ``n_centres``, ``perturbation``, ``step``, ``batch``, box."""

    name = "fd-pg"

    parameters = {
        "n_centres": hp.Int(3, "Gaussian centres per context dimension"),
        "perturbation": hp.Real(0.05, "standard deviation of dTheta"),
        "step": hp.Real(0.02, "length of the normalised gradient step"),
        "batch": hp.Int(None, "episodes per gradient (None: twice the unknowns)", minimum=2),
        "ridge": hp.Real(1e-6, "of the least-squares gradient fit", allow_zero=True),
        "context_low": hp.Box("lower corner of the grid (None: from the first ask)"),
        "context_high": hp.Box("upper corner of the grid (None: from the first ask)"),
    }

    def _reset(self) -> None:
        if self._hp["batch"] is None:
            n_unknown = self._hp["n_centres"] ** self.context_dim * (self.param_dim + 1)
            self._hp["batch"] = 2 * n_unknown
        self._theta = None
        self._pending: list[np.ndarray] = []
        self._buffer: list[tuple[np.ndarray, np.ndarray, float]] = []

    # -- features ------------------------------------------------------------------
    def _grid(self, contexts: np.ndarray) -> None:
        low = contexts.min(0) if self._hp["context_low"] is None else self._hp["context_low"]
        high = contexts.max(0) if self._hp["context_high"] is None else self._hp["context_high"]
        high = np.where(high > low, high, low + 1.0)
        axes = [
            np.linspace(lo, hi, self._hp["n_centres"]) for lo, hi in zip(low, high, strict=True)
        ]
        self._centres = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, len(axes))
        spacing = (high - low) / max(self._hp["n_centres"] - 1, 1)
        self._width = np.where(spacing > 0, spacing, 1.0)
        self._theta = np.full((self.param_dim, self._centres.shape[0]), 0.5)

    def features(self, contexts: np.ndarray) -> np.ndarray:
        """Normalised Gaussian basis functions ``phi(s)``, shape ``(n, n_features)``."""
        d = (contexts[:, None, :] - self._centres[None]) / self._width
        log_phi = -0.5 * np.sum(d * d, axis=2)
        phi = np.exp(log_phi - log_phi.max(axis=1, keepdims=True))
        return phi / phi.sum(axis=1, keepdims=True)

    # -- ask / tell ------------------------------------------------------------------
    def ask(self, contexts) -> np.ndarray:
        contexts = self._check_contexts(contexts)
        if self._theta is None:
            self._grid(contexts)
        phi = self.features(contexts)
        params = np.empty((contexts.shape[0], self.param_dim))
        for i in range(contexts.shape[0]):
            d_theta = self._hp["perturbation"] * self.rng.standard_normal(self._theta.shape)
            self._pending.append(d_theta)
            params[i] = (self._theta + d_theta) @ phi[i]
        return np.clip(params, 0.0, 1.0)

    def tell(self, contexts, params, costs) -> None:
        contexts, params, costs = self._check_tell(contexts, params, costs)
        n = contexts.shape[0]
        if n > len(self._pending):
            raise ValueError(f"tell got {n} episodes but only {len(self._pending)} were asked")
        perturbations, self._pending = self._pending[:n], self._pending[n:]
        phi = self.features(contexts)
        finite = costs[np.isfinite(costs)]
        worst = finite.max() if finite.size else 0.0
        for d_theta, f, c in zip(perturbations, phi, costs, strict=True):
            self._buffer.append((d_theta.ravel(), f, float(c) if np.isfinite(c) else worst))
        while len(self._buffer) >= self._hp["batch"]:
            chunk, self._buffer = (
                self._buffer[: self._hp["batch"]],
                self._buffer[self._hp["batch"] :],
            )
            self._update(chunk)

    def gradient(self, chunk) -> np.ndarray:
        """Least-squares FD gradient of the cost with respect to ``vec(Theta)``."""
        dT = np.array([c[0] for c in chunk])
        Phi = np.array([c[1] for c in chunk])
        y = np.array([c[2] for c in chunk])
        A = np.hstack([dT, Phi])
        coef = np.linalg.solve(A.T @ A + self._hp["ridge"] * np.eye(A.shape[1]), A.T @ y)
        return coef[: dT.shape[1]]

    def _update(self, chunk) -> None:
        g = self.gradient(chunk)
        norm = np.linalg.norm(g)
        if norm > 0 and np.isfinite(norm):
            self._theta = self._theta - self._hp["step"] * (g / norm).reshape(self._theta.shape)

    def policy(self, context) -> tuple[np.ndarray, np.ndarray]:
        s0 = self._check_context(context)
        if self._theta is None:
            return np.full(self.param_dim, 0.5), np.eye(self.param_dim) * UNIFORM_VAR
        phi = self.features(s0[None])[0]
        mean = np.clip(self._theta @ phi, 0.0, 1.0)
        cov = self._hp["perturbation"] ** 2 * float(phi @ phi) * np.eye(self.param_dim)
        return mean, cov
