"""Gaussian helpers: weighted moments, robust Cholesky, conditioning (Section 4.4)."""

from __future__ import annotations

import logging

import numpy as np

log = logging.getLogger(__name__)

LOG_2PI = np.log(2.0 * np.pi)


def weighted_moments(x: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Weighted ML mean ``m`` and covariance ``S`` of the rows of ``x`` (Section 4.2).

    ``S = sum_i v_i (x_i - m)(x_i - m)^T / sum_i v_i``: the ML estimate, not the unbiased one,
    because the paper combines it with a prior (no sample-size correction is stated).
    """
    W = v.sum()
    if not W > 0:
        raise FloatingPointError("all sample weights are zero")
    m = v @ x / W
    e = x - m
    S = (e * v[:, None]).T @ e / W
    return m, 0.5 * (S + S.T)


def safe_cholesky(Sigma: np.ndarray, what: str = "covariance") -> np.ndarray:
    """Lower Cholesky factor of ``Sigma``; adds growing jitter if it is not positive definite.

    Logged, never silent: a singular covariance means the data did not pin it down.
    """
    try:
        return np.linalg.cholesky(Sigma)
    except np.linalg.LinAlgError:
        pass
    if not np.all(np.isfinite(Sigma)):
        raise FloatingPointError(f"{what} contains NaN or inf")
    scale = max(float(np.max(np.abs(np.diag(Sigma)))), 1e-12)
    eye = np.eye(Sigma.shape[0])
    for exponent in range(-12, 1):
        jitter = scale * 10.0**exponent
        try:
            L = np.linalg.cholesky(Sigma + jitter * eye)
        except np.linalg.LinAlgError:
            continue
        log.warning("%s not positive definite; added jitter %.3g to its diagonal", what, jitter)
        return L
    raise FloatingPointError(f"{what} is not positive definite even with jitter {scale:.3g}")


def positive_definite(Sigma: np.ndarray, what: str) -> np.ndarray:
    """``Sigma``, or ``Sigma`` plus the smallest logged jitter of :func:`safe_cholesky` that
    makes it positive definite (a covariance the projection left singular: the weights on
    one or two samples, ``alpha`` at its bound; seen with ``target_weights="v"``)."""
    L = safe_cholesky(Sigma, f"{what}: Sigma")
    return L @ L.T


def condition(
    mu: np.ndarray, Sigma: np.ndarray, n_state: int, s0: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``pi(w | s0)`` from the joint ``N([s; w] | mu, Sigma)`` (Section 4.4, Alg. 1 line 17).

    Returns the conditional mean ``mu_w + Sigma_ws Sigma_ss^-1 (s0 - mu_s)`` and covariance
    ``Sigma_ww - Sigma_ws Sigma_ss^-1 Sigma_sw`` (the Schur complement).
    """
    if n_state == 0:
        return mu.copy(), Sigma.copy()
    Sss = Sigma[:n_state, :n_state]
    Sws = Sigma[n_state:, :n_state]
    L = safe_cholesky(Sss, "state block of Sigma")
    gain = np.linalg.solve(L.T, np.linalg.solve(L, Sws.T)).T
    mean = mu[n_state:] + gain @ (s0 - mu[:n_state])
    cov = Sigma[n_state:, n_state:] - gain @ Sws.T
    return mean, 0.5 * (cov + cov.T)


def log_gaussian_kernel(X: np.ndarray, mean: np.ndarray, var: np.ndarray) -> np.ndarray:
    """``log N(x_i | mean, diag(var))``; an infinite variance makes a dimension flat."""
    precision = np.where(np.isinf(var), 0.0, 1.0 / var)
    log_det = np.sum(np.log(var[np.isfinite(var)]))
    d = np.isfinite(var).sum()
    return -0.5 * (((X - mean) ** 2) @ precision + log_det + d * LOG_2PI)


def log_gaussian_density(X, mu, Sigma) -> np.ndarray:
    """``log N(x_i | mu, Sigma)`` up to a constant."""
    L = np.linalg.cholesky(Sigma)
    Z = np.linalg.solve(L, (X - mu).T)
    return -0.5 * np.sum(Z * Z, axis=0)


def clip_eigenvalues(
    cov: np.ndarray, var_min: float | None = None, var_max: float | None = None
) -> np.ndarray:
    """``cov`` (``(d, d)`` or a stack ``(n, d, d)``) with every eigenvalue below ``var_min``
    raised to it and every one above ``var_max`` lowered to it (None: no bound on that
    side); the eigenvectors, and the eigenvalues inside the bounds, are kept, so a
    covariance inside them in every direction comes back unchanged (bitwise)."""
    lo = -np.inf if var_min is None else var_min
    hi = np.inf if var_max is None else var_max
    if lo > hi:
        raise ValueError(f"clip_eigenvalues: var_min {var_min} is above var_max {var_max}")
    lam, V = np.linalg.eigh(cov)
    out = (lam < lo) | (lam > hi)
    if not out.any():
        return cov
    clipped = V @ (np.clip(lam, lo, hi)[..., :, None] * np.swapaxes(V, -1, -2))
    clipped = 0.5 * (clipped + np.swapaxes(clipped, -1, -2))
    keep = ~out.any(axis=-1)
    return np.where(keep[..., None, None], cov, clipped)


def sample_gaussian(
    rng: np.random.Generator, mean: np.ndarray, cov: np.ndarray, n: int
) -> np.ndarray:
    """``n`` draws from ``N(mean, cov)`` through a jitter-safe Cholesky factor."""
    L = safe_cholesky(cov, "policy covariance")
    return mean + rng.standard_normal((n, mean.shape[0])) @ L.T
