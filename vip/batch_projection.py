"""Eq. 4 and its exact gradient for a batch of I-projections that share their samples.

Algorithm 1 runs once per situation ``s0``; the situations of one ``ask`` (and the 20
evaluation situations of Section 5) see the same history window, so their I-projections
share the samples ``X`` and differ only in what follows from ``s0``: the mean prior
``mu_0``, the target ``log p_R``, the covariances ``Sigma_j`` of the earlier iterations and
the meta-parameters ``theta``. This module computes what :mod:`vip.i_projection` computes
(the sequential reference), with a leading batch axis ``b``.

The formulation differs from the reference in one way, and that is where the speed comes
from. Every ``O(N D^2)`` term of the objective and its gradient is a quadratic form in the
samples, ``sum_i a_bi x_i x_i^T`` or ``x_i^T A_b x_i``. Both are products with the shared
matrix ``XX`` ``(N, D(D+1)/2)`` of the samples' second moments ``x_id x_ie`` (``d <= e``),
built once per window, so for the whole batch they are single large matrix products
(``(B, N) @ (N, K)``, ``(B, K) @ (K, N)``) at half the flops of the symmetric products,
instead of ``2 B`` products of ``(N, D)`` blocks:

- ``S_b = sum_i v_bi x_i x_i^T / W_b - m_b m_b^T``;
- ``z_bi = -1/2 (x_i - mu_b)^T P_b (x_i - mu_b)`` (``P = Sigma^-1``), expanded;
- in the gradient ``sum_i z_bar_bi (x_i - mu_b)(x_i - mu_b)^T`` and
  ``(x_i - m_b)^T S_bar_b (x_i - m_b)``, expanded the same way.

The samples are centred on their mean first, which keeps the expansion's cancellation
small (the quantities are differences of terms of size ``|x|^2 ||P||``; after centring,
the measured agreement of one evaluation with the reference is about 1e-12 relative).

:func:`forward` returns a :class:`Forward` that :func:`gradient` reuses, so a line search
that accepts a trial point gets its gradient without a second forward pass
(:func:`vip.optimize.gradient_descent_batch`). A problem whose ``Sigma`` is not positive
definite (or not finite) gets ``KL = inf`` and a zero gradient, like the reference's
``safe_*`` functions; the other problems of the batch are unaffected.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from vip import i_projection as ip
from vip.stacked_linalg import precision_each, spd_solve_again, spd_solve_each


def logsumexp_rows(z: np.ndarray) -> np.ndarray:
    """``log sum_i exp z_bi`` for every row ``b``."""
    top = z.max(axis=1)
    return top + np.log(np.exp(z - top[:, None]).sum(axis=1))


@dataclass(frozen=True)
class Moments:
    """The shared samples, centred, and their packed second moments (built once per window).

    ``Xc = X - xbar``; ``XX[i, k] = Xc[i, d_k] Xc[i, e_k]`` over the upper triangle
    ``d_k <= e_k``; ``twice`` is 1 on the diagonal and 2 off it, so that
    ``x^T A x = XX @ (A[iu] * twice)`` for a symmetric ``A``.
    """

    X: np.ndarray
    xbar: np.ndarray
    Xc: np.ndarray
    XX: np.ndarray
    iu: tuple[np.ndarray, np.ndarray]
    twice: np.ndarray

    @classmethod
    def of(cls, X: np.ndarray) -> Moments:
        xbar = X.mean(axis=0)
        Xc = X - xbar
        iu = np.triu_indices(X.shape[1])
        return cls(X, xbar, Xc, Xc[:, iu[0]] * Xc[:, iu[1]], iu, np.where(iu[0] == iu[1], 1.0, 2.0))

    def symmetric(self, packed: np.ndarray) -> np.ndarray:
        """``(B, K)`` upper triangles to ``(B, D, D)`` symmetric matrices."""
        D = self.X.shape[1]
        out = np.empty((packed.shape[0], D, D))
        out[:, self.iu[0], self.iu[1]] = packed
        out[:, self.iu[1], self.iu[0]] = packed
        return out

    def quadratic(self, A: np.ndarray, a: np.ndarray) -> np.ndarray:
        """``(x_i - a_b)^T A_b (x_i - a_b)`` ``(B, N)`` for symmetric ``A_b``, centred ``a_b``."""
        Aa = np.einsum("bde,be->bd", A, a)
        packed = A[:, self.iu[0], self.iu[1]] * self.twice
        return packed @ self.XX.T - 2.0 * Aa @ self.Xc.T + np.einsum("bd,bd->b", Aa, a)[:, None]

    def weighted_outer(self, weights: np.ndarray, a: np.ndarray) -> np.ndarray:
        """``sum_i w_bi (x_i - a_b)(x_i - a_b)^T`` ``(B, D, D)`` for centred ``a_b``."""
        raw = self.symmetric(weights @ self.XX)
        first = weights @ self.Xc
        cross = first[:, :, None] * a[:, None, :]
        total = weights.sum(axis=1)[:, None, None]
        return raw - cross - cross.transpose(0, 2, 1) + total * (a[:, :, None] * a[:, None, :])


@dataclass(frozen=True)
class BatchProblem:
    """The fixed data of ``B`` I-projections on shared samples (one ``l`` of Algorithm 1).

    ``moments``: the shared samples ``X`` ``(N, D)`` (:class:`Moments`); ``log_p``:
    ``(B, N)`` clamped ``log p_R``; ``mu_0``: ``(B, D)``; ``S_0``: ``(D,)`` the mean prior's
    diagonal; ``Sigma_prev``: ``(B, J, D, D)``; ``sigma2_fixed``: ``None`` (learn
    ``sigma^2``) or ``(B, D)``; ``k_max``, ``c_max``: None or the largest ``k``
    and ``c_j`` (ours, :func:`vip.i_projection.theta_bounds`).
    """

    moments: Moments
    log_p: np.ndarray
    mu_0: np.ndarray
    S_0: np.ndarray
    Sigma_prev: np.ndarray
    sigma2_fixed: np.ndarray | None = None
    k_max: float | None = None
    c_max: float | None = None

    @property
    def X(self) -> np.ndarray:
        return self.moments.X

    @property
    def B(self) -> int:
        return self.log_p.shape[0]

    @property
    def N(self) -> int:
        return self.X.shape[0]

    @property
    def D(self) -> int:
        return self.X.shape[1]

    @property
    def n_prev(self) -> int:
        return self.Sigma_prev.shape[1]

    @property
    def n_params(self) -> int:
        return self.N + 2 + (0 if self.sigma2_fixed is not None else self.D) + self.n_prev

    @cached_property
    def log_p_normalised(self) -> np.ndarray:
        """``log p~_bi = log p_R(bi) - log Z_p(b)``."""
        return self.log_p - logsumexp_rows(self.log_p)[:, None]

    def subset(self, idx: np.ndarray) -> BatchProblem:
        """The problems ``idx`` of the batch (the samples stay shared)."""
        if idx.size == self.B and np.array_equal(idx, np.arange(self.B)):
            return self
        sub = BatchProblem(
            moments=self.moments,
            log_p=self.log_p[idx],
            mu_0=self.mu_0[idx],
            S_0=self.S_0,
            Sigma_prev=self.Sigma_prev[idx],
            sigma2_fixed=None if self.sigma2_fixed is None else self.sigma2_fixed[idx],
            k_max=self.k_max,
            c_max=self.c_max,
        )
        sub.__dict__["log_p_normalised"] = self.log_p_normalised[idx]
        return sub

    def problem(self, b: int) -> ip.ProjectionProblem:
        """Problem ``b`` as the sequential reference's :class:`ProjectionProblem`."""
        return ip.ProjectionProblem(
            X=self.X,
            log_p=self.log_p[b],
            mu_0=self.mu_0[b],
            S_0=self.S_0,
            Sigma_prev=self.Sigma_prev[b],
            sigma2_fixed=None if self.sigma2_fixed is None else self.sigma2_fixed[b],
            k_max=self.k_max,
            c_max=self.c_max,
        )


def feasible_start(theta: np.ndarray, pb: BatchProblem) -> tuple[np.ndarray, np.ndarray, Forward]:
    """:func:`vip.i_projection.feasible_start` for every row: ``theta``, the steps taken, and
    the :func:`forward` at the returned ``theta`` (the optimiser starts from it)."""
    i_alpha, high = pb.N, ip.LOG_PRIOR_BOUNDS[1]
    theta = theta.copy()
    steps = np.zeros(pb.B, dtype=int)
    start = forward(theta, pb)
    todo = np.flatnonzero(~np.isfinite(start.kl) & (theta[:, i_alpha] < high))
    while todo.size:
        theta[todo, i_alpha] = np.minimum(theta[todo, i_alpha] + ip.ALPHA_STEP, high)
        steps[todo] += 1
        repaired = forward(theta[todo], pb.subset(todo))
        start.put(todo, repaired)
        todo = todo[~np.isfinite(repaired.kl) & (theta[todo, i_alpha] < high)]
    return theta, steps, start


def theta_bounds(pb: BatchProblem) -> tuple[np.ndarray, np.ndarray]:
    return ip.theta_bounds(pb.problem(0))


@dataclass
class Forward:
    """Everything the objective computed at ``theta`` that the gradient needs again.

    Means (``m``, ``mu``) are in the centred coordinates of :class:`Moments`.
    """

    kl: np.ndarray  # (B,), inf where Sigma is not positive definite
    ok: np.ndarray  # (B,) bool
    v: np.ndarray
    alpha: np.ndarray
    k: np.ndarray
    sigma2: np.ndarray  # (B, D)
    c: np.ndarray  # (B, J)
    W: np.ndarray
    m: np.ndarray
    S: np.ndarray
    A: np.ndarray  # S + S_0, or its Cholesky factor (see spd_solve_each)
    u: np.ndarray
    mu: np.ndarray
    C_0: np.ndarray
    Sigma: np.ndarray
    P: np.ndarray  # Sigma^-1
    q: np.ndarray
    g: np.ndarray

    def take(self, mask: np.ndarray) -> Forward:
        if mask.all():
            return self
        return Forward(**{k: v[mask] for k, v in self.__dict__.items()})

    def put(self, idx: np.ndarray, other: Forward) -> None:
        """Rows ``idx`` from ``other`` (the batched optimiser's final points)."""
        for k, v in self.__dict__.items():
            v[idx] = other.__dict__[k]

    @staticmethod
    def concat(parts: list[Forward]) -> Forward:
        keys = parts[0].__dict__
        return Forward(**{k: np.concatenate([p.__dict__[k] for p in parts]) for k in keys})


def unpack(theta: np.ndarray, pb: BatchProblem):
    """``v`` (max 1), ``alpha``, ``k``, ``sigma^2``, ``c`` for every row of ``theta``.

    As the reference: ``v`` and ``alpha`` are rescaled together so that ``max v = 1``.
    """
    N, D = pb.N, pb.D
    log_v = theta[:, :N]
    shift = log_v.max(axis=1)
    i = N + 2
    if pb.sigma2_fixed is None:
        sigma2 = np.exp(theta[:, i : i + D])
        i += D
    else:
        sigma2 = pb.sigma2_fixed
    v = np.exp(log_v - shift[:, None])
    alpha = np.exp(theta[:, N] - shift)
    k = np.exp(theta[:, N + 1])
    return v, alpha, k, sigma2, np.exp(theta[:, i:])


def forward(theta: np.ndarray, pb: BatchProblem) -> Forward:
    """Eq. 4 for every problem of the batch, keeping what :func:`gradient` needs."""
    M, S_0, D = pb.moments, pb.S_0, pb.D
    mu_0 = pb.mu_0 - M.xbar
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        v, alpha, k, sigma2, c = unpack(theta, pb)
        W = v.sum(axis=1)
        m = v @ M.Xc / W[:, None]
        S = M.symmetric(v @ M.XX / W[:, None]) - m[:, :, None] * m[:, None, :]
        u, A, ok = spd_solve_each(S + np.diag(S_0), m - mu_0)
        mu = mu_0 + S_0 * u  # mu = mu_0 + S_0 (S_0 + S)^-1 (m - mu_0), Section 4.2
        C_0 = k[:, None, None] * (sigma2[:, :, None] * np.eye(D))
        if pb.n_prev:
            C_0 = C_0 + np.einsum("bj,bjde->bde", c, pb.Sigma_prev)
        denom = W + alpha
        Sigma = (W[:, None, None] * S + alpha[:, None, None] * C_0) / denom[:, None, None]
        P, pd = precision_each(Sigma)
        ok &= pd
        z = -0.5 * M.quadratic(P, mu)
        top = z.max(axis=1, keepdims=True)
        q = np.exp(z - top)
        total = q.sum(axis=1, keepdims=True)
        q /= total
        log_q = z - (top + np.log(total))
        g = log_q - pb.log_p_normalised
        kl = np.einsum("bn,bn->b", q, g)
        ok &= np.isfinite(kl)
        kl = np.where(ok, kl, np.inf)
    return Forward(
        kl=kl, ok=ok, v=v, alpha=alpha, k=k, sigma2=sigma2, c=c, W=W, m=m, S=S, A=A, u=u,
        mu=mu, C_0=C_0, Sigma=Sigma, P=P, q=q, g=g,
    )  # fmt: skip


def gradient(f: Forward, pb: BatchProblem) -> np.ndarray:
    """``dKL/dtheta`` ``(B, n_params)`` from a :func:`forward`, reverse mode as the reference.

    ``dKL/dz_i = q~_i (g_i - KL)``; ``mu_bar = P R^T z_bar``; ``Sigma_bar = 1/2 P (R^T
    diag(z_bar) R) P``; then through ``Sigma = (W S + alpha C_0) / (W + alpha)``, the mean
    prior and the weighted moments to ``theta`` (see :func:`vip.i_projection.kl_and_gradient`).
    Problems whose ``KL`` or gradient is not finite get a zero gradient.
    """
    M = pb.moments
    with np.errstate(over="ignore", invalid="ignore"):
        kl = np.where(f.ok, f.kl, 0.0)
        z_bar = np.where(f.ok[:, None], f.q * (f.g - kl[:, None]), 0.0)
        Rz = z_bar @ M.Xc - z_bar.sum(axis=1)[:, None] * f.mu
        mu_bar = np.einsum("bde,be->bd", f.P, Rz)
        Sigma_bar = 0.5 * f.P @ M.weighted_outer(z_bar, f.mu) @ f.P
        denom = (f.W + f.alpha)[:, None, None]
        S_bar = Sigma_bar * (f.W[:, None, None] / denom)
        C0_bar = Sigma_bar * (f.alpha[:, None, None] / denom)
        alpha_bar = np.einsum("bde,bde->b", Sigma_bar, f.C_0 - f.Sigma) / denom[:, 0, 0]
        W_bar = np.einsum("bde,bde->b", Sigma_bar, f.S - f.Sigma) / denom[:, 0, 0]

        u_bar = pb.S_0 * mu_bar
        b_bar = spd_solve_again(f.A, u_bar)
        outer = b_bar[:, :, None] * f.u[:, None, :]
        S_bar = S_bar - 0.5 * (outer + outer.transpose(0, 2, 1))
        m_bar = b_bar

        # S = sum v_i e_i e_i^T / W, m = sum v_i x_i / W, W = sum v_i (e_i = x_i - m)
        quad = M.quadratic(S_bar, f.m)
        trace = np.einsum("bde,bde->b", S_bar, f.S)
        Em = m_bar @ M.Xc.T - np.einsum("bd,bd->b", f.m, m_bar)[:, None]
        v_bar = W_bar[:, None] + (Em + quad - trace[:, None]) / f.W[:, None]

        diag_C0_bar = np.einsum("bdd->bd", C0_bar)
        parts = [
            v_bar * f.v,
            (alpha_bar * f.alpha)[:, None],
            (f.k * np.einsum("bd,bd->b", diag_C0_bar, f.sigma2))[:, None],
        ]
        if pb.sigma2_fixed is None:
            parts.append(f.k[:, None] * diag_C0_bar * f.sigma2)
        if pb.n_prev:
            parts.append(np.einsum("bjde,bde->bj", pb.Sigma_prev, C0_bar) * f.c)
        grad = np.concatenate(parts, axis=1)
    bad = ~(f.ok & np.isfinite(grad).all(axis=1))
    grad[bad] = 0.0
    return grad


def model(f: Forward, pb: BatchProblem) -> tuple[np.ndarray, np.ndarray]:
    """``(mu, Sigma)`` of every ``q`` of the batch, ``mu`` in the samples' coordinates."""
    return f.mu + pb.moments.xbar, f.Sigma
