"""The I-projection ``KL(q || p_R)`` on the samples (Eq. 4) and its exact gradient.

Section 4.2 parameterises ``q = N(mu, Sigma)`` not by ``mu`` and ``Sigma`` but by
meta-parameters: a weight ``v_i`` per sample and the prior parameters ``alpha``, ``k``,
``sigma^2_{1..D}`` and ``c_{1..l-1}``:

- ``m``, ``S``: the ``v``-weighted ML mean and covariance of the samples ``x_i = [s_i; w_i]``;
- ``mu = (S_0^-1 + S^-1)^-1 (S_0^-1 mu_0 + S^-1 m)``, computed in the equivalent form
  ``mu = mu_0 + S_0 (S_0 + S)^-1 (m - mu_0)`` that needs no inverse of ``S`` (which is
  singular whenever fewer samples than dimensions carry weight);
- ``Sigma = (sum_i v_i S + alpha C_0) / (sum_i v_i + alpha)``,
  ``C_0 = k diag(sigma^2) + sum_j c_j Sigma_j``;
- ``KL = sum_i q~_i (log q~_i - log p~_i)`` with ``q~ = q / Z_q`` and ``p~ = p_R / Z_p``
  normalised over the samples (Eq. 4); ``log p_R`` arrives already clamped at ``-P_z``.

Decisions (the paper used finite differences and says no more):

- Every meta-parameter is optimised in log space (``theta = log v, log alpha, ...``), which
  keeps them positive without bounds.
- The objective is invariant to scaling all ``v_i`` and ``alpha`` together (``m``, ``S``
  and ``Sigma`` depend only on ``alpha / sum v``); we evaluate it with ``log v`` shifted to
  ``max = 0``, the paper's normalisation ``max_i v_i = 1``, which is the same function, so
  the gradient needs no correction for the shift.
- ``log q~_i`` does not contain ``log det Sigma``: it cancels in the normalisation over
  the samples, so only the Mahalanobis distances enter.

The gradient is derived by hand (reverse mode) and costs about twice the objective, all
of it ``O(N D^2)`` matrix products; ``numerical_gradient`` is the finite-difference oracle
for tests and benchmarks.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from vip.gaussian import weighted_moments


def logsumexp(z: np.ndarray) -> float:
    """``log sum exp z`` (scipy's is generic and ~10x slower on this hot path)."""
    top = z.max()
    return float(top + np.log(np.exp(z - top).sum()))


def c0_sigma2(var_0: np.ndarray, d_s: int, sigma2_action=None) -> np.ndarray:
    """``C_0``'s starting (VIP-diag: fixed) ``sigma^2``: ``Sigma_0``'s diagonal (a flat,
    infinite entry becomes 1), its action part replaced by ``sigma2_action`` if given."""
    sigma2 = np.where(np.isinf(var_0), 1.0, var_0)
    if sigma2_action is not None:
        sigma2[d_s:] = np.broadcast_to(np.asarray(sigma2_action, float), sigma2[d_s:].shape)
    return sigma2


@dataclass(frozen=True)
class ProjectionProblem:
    """The fixed data of one I-projection (one ``l`` of Algorithm 1).

    ``X``: ``(N, D)`` samples ``[s; w]``; ``log_p``: ``(N,)`` clamped ``log p_R``;
    ``mu_0``, ``S_0``: the mean prior (``S_0`` as its diagonal); ``Sigma_prev``:
    ``(l-1, D, D)`` covariances of the earlier iterations; ``sigma2_fixed``: ``None`` to
    learn ``sigma^2``, else the fixed diagonal (the paper's "VIP-diag"); ``k_max``, ``c_max``:
    None, or the largest ``k`` and ``c_j`` (ours, not the paper's: :func:`theta_bounds`).
    """

    X: np.ndarray
    log_p: np.ndarray
    mu_0: np.ndarray
    S_0: np.ndarray
    Sigma_prev: np.ndarray
    sigma2_fixed: np.ndarray | None = None
    k_max: float | None = None
    c_max: float | None = None

    @property
    def N(self) -> int:
        return self.X.shape[0]

    @property
    def D(self) -> int:
        return self.X.shape[1]

    @property
    def n_prev(self) -> int:
        return self.Sigma_prev.shape[0]

    @cached_property
    def log_p_normalised(self) -> np.ndarray:
        """``log p~_i = log p_R(i) - log Z_p``."""
        return self.log_p - logsumexp(self.log_p)

    @property
    def n_params(self) -> int:
        return self.N + 2 + (0 if self.sigma2_fixed is not None else self.D) + self.n_prev


@dataclass
class MetaParameters:
    """``v`` (normalised to ``max = 1``), ``alpha``, ``k``, ``sigma2`` and ``c``."""

    v: np.ndarray
    alpha: float
    k: float
    sigma2: np.ndarray
    c: np.ndarray


def pack(p: MetaParameters, problem: ProjectionProblem) -> np.ndarray:
    parts = [np.log(p.v), [np.log(p.alpha), np.log(p.k)]]
    if problem.sigma2_fixed is None:
        parts.append(np.log(p.sigma2))
    parts.append(np.log(p.c))
    return np.concatenate(parts)


def unpack(theta: np.ndarray, problem: ProjectionProblem) -> MetaParameters:
    """Meta-parameters from ``theta``, with ``v`` and ``alpha`` rescaled so ``max v = 1``."""
    N, D = problem.N, problem.D
    log_v = theta[:N]
    shift = log_v.max()
    i = N + 2
    if problem.sigma2_fixed is None:
        sigma2 = np.exp(theta[i : i + D])
        i += D
    else:
        sigma2 = problem.sigma2_fixed
    return MetaParameters(
        v=np.exp(log_v - shift),
        alpha=float(np.exp(theta[N] - shift)),
        k=float(np.exp(theta[N + 1])),
        sigma2=sigma2,
        c=np.exp(theta[i:]),
    )


def _forward(theta: np.ndarray, problem: ProjectionProblem) -> dict:
    """All intermediate quantities of the objective, for the value and the gradient."""
    p = unpack(theta, problem)
    X, mu_0, S_0 = problem.X, problem.mu_0, problem.S_0
    v = p.v
    W = v.sum()
    m = v @ X / W
    E = X - m
    S = (E * v[:, None]).T @ E / W
    S = 0.5 * (S + S.T)
    # mu = mu_0 + S_0 (S_0 + S)^-1 (m - mu_0)
    A = S + np.diag(S_0)
    u = np.linalg.solve(A, m - mu_0)
    mu = mu_0 + S_0 * u
    C_0 = p.k * np.diag(p.sigma2)
    if problem.n_prev:
        C_0 = C_0 + np.tensordot(p.c, problem.Sigma_prev, axes=1)
    denom = W + p.alpha
    Sigma = (W * S + p.alpha * C_0) / denom
    if not np.isfinite(Sigma).all():  # numpy's Cholesky passes NaN through silently
        raise np.linalg.LinAlgError("Sigma is not finite")
    L_inv = np.linalg.inv(np.linalg.cholesky(Sigma))  # raises if Sigma is not PD
    R = X - mu
    Z = R @ L_inv.T
    z = -0.5 * np.einsum("nd,nd->n", Z, Z)
    log_q = z - logsumexp(z)
    q = np.exp(log_q)
    g = log_q - problem.log_p_normalised
    kl = float(q @ g)
    return dict(
        p=p,
        W=W,
        m=m,
        E=E,
        S=S,
        A=A,
        u=u,
        mu=mu,
        C_0=C_0,
        denom=denom,
        Sigma=Sigma,
        L_inv=L_inv,
        R=R,
        q=q,
        g=g,
        kl=kl,
    )


def kl(theta: np.ndarray, problem: ProjectionProblem) -> float:
    """Eq. 4 at ``theta``; ``inf`` where ``Sigma`` is not positive definite or overflows.

    The optimisers read ``inf`` as "step too long" and shorten it.
    """
    try:
        with np.errstate(over="ignore", invalid="ignore"):
            value = _forward(theta, problem)["kl"]
    except np.linalg.LinAlgError:
        return np.inf
    return value if np.isfinite(value) else np.inf


# Box for theta (log space) that keeps every exp() finite: v_i >= e^-300 relative to the
# largest, and the prior parameters within e^+-30.
LOG_V_BOUNDS = (-300.0, 30.0)
LOG_PRIOR_BOUNDS = (-30.0, 30.0)


def theta_bounds(problem: ProjectionProblem) -> tuple[np.ndarray, np.ndarray]:
    """``(low, high)`` arrays for ``theta``.

    ``problem.k_max`` and ``problem.c_max`` (ours, not the paper's) lower the bounds of
    ``log k`` and of every ``log c_j``. Why: Eq. 4 normalises ``q`` over the samples, so
    once ``Sigma`` is wider than the cloud of samples every ``q~_i`` is alike and the
    objective no longer sees its scale; where ``p~`` is broad the optimiser widens ``C_0``
    freely, through ``k`` or, with ``k`` bounded, through the ``c_j`` of the earlier
    ``Sigma_j``. Measured on the 4-link robot (push hidden, x1.25, VIP-diag ``sigma^2 =
    0.002``): ``k`` reached about 40 and ``c_2`` about 1 within one policy computation,
    and the policy's spread 0.35, eight times ``sqrt(sigma^2)``.
    """
    n_prior = problem.n_params - problem.N
    low = np.r_[np.full(problem.N, LOG_V_BOUNDS[0]), np.full(n_prior, LOG_PRIOR_BOUNDS[0])]
    high = np.r_[np.full(problem.N, LOG_V_BOUNDS[1]), np.full(n_prior, LOG_PRIOR_BOUNDS[1])]
    if problem.k_max is not None:
        high[problem.N + 1] = min(high[problem.N + 1], np.log(problem.k_max))
    if problem.c_max is not None and problem.n_prev:
        high[-problem.n_prev :] = np.minimum(high[-problem.n_prev :], np.log(problem.c_max))
    return low, high


ALPHA_STEP = 1.0  # log alpha is raised by this until the start of a projection is feasible


def feasible_start(theta: np.ndarray, problem: ProjectionProblem) -> tuple[np.ndarray, int]:
    """``theta`` with ``log alpha`` raised until ``Sigma`` is positive definite there.

    Decision (the paper does not meet the case): the meta-parameters carry over from one
    iteration of Algorithm 1 to the next, but the weights restart at the new target, so
    ``alpha`` (relative to ``sum v``) can arrive far too small for the new ``v``. With
    fewer weighted samples than dimensions (the 4-link robot early on: 25 samples in
    43 dimensions) ``S`` is singular and ``Sigma = (W S + alpha C_0) / (W + alpha)`` is not
    positive definite in floating point; the optimiser could not move from there. More
    prior weight ``alpha`` is the smallest change that makes ``Sigma`` positive definite
    (``C_0`` is), so ``log alpha`` is raised by ``ALPHA_STEP`` until it is, or until its
    bound. Returns the start and how many steps it took (0: unchanged).
    """
    i_alpha = problem.N
    high = LOG_PRIOR_BOUNDS[1]
    steps = 0
    theta = theta.copy()
    while not np.isfinite(kl(theta, problem)) and theta[i_alpha] < high:
        theta[i_alpha] = min(theta[i_alpha] + ALPHA_STEP, high)
        steps += 1
    return theta, steps


def safe_kl_and_gradient(theta: np.ndarray, problem: ProjectionProblem):
    """:func:`kl_and_gradient`, with ``(inf, 0)`` where the objective is not finite."""
    try:
        with np.errstate(over="ignore", invalid="ignore"):
            value, grad = kl_and_gradient(theta, problem)
    except np.linalg.LinAlgError:
        return np.inf, np.zeros_like(theta)
    if not (np.isfinite(value) and np.all(np.isfinite(grad))):
        return np.inf, np.zeros_like(theta)
    return value, grad


def kl_and_gradient(theta: np.ndarray, problem: ProjectionProblem) -> tuple[float, np.ndarray]:
    """Eq. 4 and its exact gradient with respect to ``theta``.

    Reverse mode through ``KL -> z_i -> (mu, Sigma) -> (m, S, W, alpha, C_0) -> theta``:
    ``dKL/dz_i = q~_i (g_i - KL)``; ``dz_i/dmu = P r_i``; ``dKL/dSigma = 1/2 P R^T diag(zbar)
    R P`` (``P = Sigma^-1``); ``dS/dv_i = (e_i e_i^T - S) / W``; ``dm/dv_i = e_i / W``.
    """
    f = _forward(theta, problem)
    p, W, E, S, q, g = f["p"], f["W"], f["E"], f["S"], f["q"], f["g"]
    v, alpha, denom = p.v, p.alpha, f["denom"]

    z_bar = q * (g - f["kl"])
    P = f["L_inv"].T @ f["L_inv"]  # Sigma^-1
    PR = f["R"] @ P  # P r_i for every sample
    mu_bar = PR.T @ z_bar
    Sigma_bar = 0.5 * (PR.T * z_bar) @ PR

    # Sigma = (W S + alpha C_0) / (W + alpha)
    S_bar = Sigma_bar * (W / denom)
    C0_bar = Sigma_bar * (alpha / denom)
    alpha_bar = float(np.sum(Sigma_bar * (f["C_0"] - f["Sigma"]))) / denom
    W_bar = float(np.sum(Sigma_bar * (S - f["Sigma"]))) / denom

    # mu = mu_0 + S_0 u, u = (S_0 + S)^-1 (m - mu_0)
    u_bar = problem.S_0 * mu_bar
    b_bar = np.linalg.solve(f["A"], u_bar)
    S_bar = S_bar - 0.5 * (np.outer(b_bar, f["u"]) + np.outer(f["u"], b_bar))
    m_bar = b_bar

    # S = sum v_i e_i e_i^T / W, m = sum v_i x_i / W, W = sum v_i
    quad = np.einsum("nd,nd->n", E @ S_bar, E)
    v_bar = W_bar + (E @ m_bar) / W + (quad - np.sum(S_bar * S)) / W

    diag_C0_bar = np.diag(C0_bar)
    grads = [v_bar * v, [alpha_bar * alpha, p.k * float(diag_C0_bar @ p.sigma2)]]
    if problem.sigma2_fixed is None:
        grads.append(p.k * diag_C0_bar * p.sigma2)
    if problem.n_prev:
        grads.append(np.tensordot(problem.Sigma_prev, C0_bar, axes=([1, 2], [0, 1])) * p.c)
    else:
        grads.append(np.zeros(0))
    return f["kl"], np.concatenate(grads)


def model(theta: np.ndarray, problem: ProjectionProblem) -> tuple[np.ndarray, np.ndarray]:
    """``(mu, Sigma)`` of ``q`` at ``theta``; ``Sigma`` as computed, positive definite or not."""
    p = unpack(theta, problem)
    X, mu_0, S_0 = problem.X, problem.mu_0, problem.S_0
    m, S = weighted_moments(X, p.v)
    mu = mu_0 + S_0 * np.linalg.solve(S + np.diag(S_0), m - mu_0)
    C_0 = p.k * np.diag(p.sigma2)
    if problem.n_prev:
        C_0 = C_0 + np.tensordot(p.c, problem.Sigma_prev, axes=1)
    W = p.v.sum()
    return mu, (W * S + p.alpha * C_0) / (W + p.alpha)


def numerical_gradient(
    theta: np.ndarray, problem: ProjectionProblem, h: float = 1e-6
) -> np.ndarray:
    """Central finite differences of :func:`kl`, the paper's method (test oracle, baseline)."""
    grad = np.empty_like(theta)
    step = np.zeros_like(theta)
    for j in range(theta.size):
        step[j] = h
        grad[j] = (kl(theta + step, problem) - kl(theta - step, problem)) / (2 * h)
        step[j] = 0.0
    return grad
