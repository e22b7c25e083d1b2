"""The reward-weighted target ``p_R`` of Algorithm 1, lines 4-10 (Section 4.3).

Everything is kept in the log domain: ``log p_R(i) = log v_i - (C_i - V(s_i)) / rho``.
"""

from __future__ import annotations

import logging

import numpy as np

log = logging.getLogger(__name__)

TEMPER_FACTOR = 0.9  # Alg. 1 line 9: p_R <- p_R^0.9


def gaussian_cost_model(
    s: np.ndarray, C: np.ndarray, v: np.ndarray, ridge: float = 1e-6
) -> tuple[np.ndarray, float]:
    """Baseline ``V(s_i)`` and scale ``rho`` from a ``v``-weighted Gaussian over ``(s, C)``.

    Section 4.3: fit a Gaussian to the tuples ``<s_i, C_i>`` with weights ``v_i``, condition
    it on ``s``; the conditional mean is ``V(s_i)``, the conditional standard deviation is
    ``rho``. Samples with an infinite cost (a failed episode) are left out of the fit: they
    get ``p_R = 0`` anyway. ``ridge`` (in the learner's standardised state units) keeps
    ``S_ss`` invertible when every sample comes from one situation (Fig. 4a); the
    conditional is then the weighted mean and standard deviation of the costs.

    Returns ``V`` for every sample (``inf`` where ``C`` is) and ``rho > 0``.
    """
    finite = np.isfinite(C)
    u = v * finite  # the weights of the finite-cost samples (w is the parameters)
    u_sum = u.sum()
    if not u_sum > 0:
        return np.zeros_like(C), 1.0
    Cf = np.where(finite, C, 0.0)
    m_s = u @ s / u_sum
    m_C = u @ Cf / u_sum
    es, eC = s - m_s, Cf - m_C
    S_ss = (es * u[:, None]).T @ es / u_sum + ridge * np.eye(s.shape[1])
    S_sC = (es * u[:, None]).T @ eC / u_sum
    S_CC = float(u @ (eC * eC) / u_sum)
    gain = np.linalg.solve(S_ss, S_sC) if s.shape[1] else np.zeros(0)
    V = m_C + (s - m_s) @ gain
    var = S_CC - float(S_sC @ gain)
    # rho must stay positive: all-equal costs give var = 0 (then C - V = 0 anyway).
    floor = 1e-12 * max(1.0, abs(m_C))
    rho = float(np.sqrt(max(var, floor**2)))
    return np.where(finite, V, np.inf), rho


def log_target(log_v: np.ndarray, C: np.ndarray, V: np.ndarray, rho: float) -> np.ndarray:
    """``log p_R(i) = log v_i - (C_i - V(s_i)) / rho`` (Alg. 1 line 6); ``-inf`` for ``C = inf``."""
    with np.errstate(invalid="ignore"):
        excess = np.where(np.isfinite(C), (C - np.where(np.isfinite(V), V, 0.0)) / rho, np.inf)
    return log_v - excess


def temper(log_p_R: np.ndarray, n_act: float, max_iter: int = 100_000) -> tuple[np.ndarray, int]:
    """Alg. 1 lines 7-10: ``p_R <- p_R^0.9`` while ``sum p_R / max p_R < n_act``.

    Works on ``log p_R`` normalised to ``max = 0`` (so ``sum p_R / max p_R = sum exp``),
    where the power is a multiplication by 0.9. Guarded so that it always ends: the
    effective number can never exceed the number of samples with ``p_R > 0``, so the target
    is ``min(n_act, that number)``; repeated tempering drives every finite log to 0, so the
    loop ends by itself, and ``max_iter`` is a last fence. If no sample has ``p_R > 0``
    (all weights underflowed or all costs infinite) the target is flat: every sample gets
    the same weight, and a warning is logged.

    Returns the tempered ``log p_R`` (max 0, ``-inf`` kept for ``p_R = 0``) and the number
    of times it was tempered.
    """
    log_p_R = np.asarray(log_p_R, dtype=float)
    finite = np.isfinite(log_p_R)
    if not finite.any():
        log.warning("p_R is zero for every sample; using a flat target")
        return np.zeros_like(log_p_R), 0
    lp = np.where(finite, log_p_R - log_p_R[finite].max(), -np.inf)
    target = min(float(n_act), float(finite.sum())) * (1.0 - 1e-12)
    n = 0
    while np.exp(lp).sum() < target and n < max_iter:
        lp = lp * TEMPER_FACTOR
        n += 1
    return lp, n


def clamp_log_target(log_p_R: np.ndarray, P_z: float) -> np.ndarray:
    """Section 4: ``-P_z`` stands in for ``log p_R`` where ``p_R`` is (numerically) zero.

    Decision: "numerically zero" means below ``exp(-P_z)`` relative to the largest
    ``p_R`` (which tempering has normalised to 1), so ``log p_R`` is clamped at ``-P_z``.
    This is continuous in ``p_R`` and makes ``P_z`` the paper's penalty for including
    samples of (almost) zero target probability in ``q``.

    Since the clamp follows the tempering (Alg. 1 lines 7-10), which raises ``p_R`` to
    powers below 1 until ``n_act`` samples count, large ``P_z`` rarely bind: on the 4-link
    task the tempered ``log p_R`` reached only about -36 (README), so the paper's 1e5 acts
    as no clamp there.
    """
    return np.maximum(log_p_R, -float(P_z))


# -- the same for a batch of situations (rows), used by vip.batch_policy -------------------


def gaussian_cost_model_batch(
    s: np.ndarray, C: np.ndarray, v: np.ndarray, ridge: float = 1e-6
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`gaussian_cost_model` for every row of ``v`` ``(B, N)``: ``V (B, N)``, ``rho (B,)``."""
    finite = np.isfinite(C)
    u = v * finite
    u_sum = u.sum(axis=1)
    empty = ~(u_sum > 0)
    u_sum = np.where(empty, 1.0, u_sum)
    Cf = np.where(finite, C, 0.0)
    m_s = u @ s / u_sum[:, None]
    m_C = u @ Cf / u_sum
    es = s[None, :, :] - m_s[:, None, :]
    eC = Cf[None, :] - m_C[:, None]
    S_ss = (es * u[:, :, None]).transpose(0, 2, 1) @ es / u_sum[:, None, None] + ridge * np.eye(
        s.shape[1]
    )
    S_sC = np.einsum("bnd,bn->bd", es * u[:, :, None], eC) / u_sum[:, None]
    S_CC = np.einsum("bn,bn->b", u, eC * eC) / u_sum
    if s.shape[1]:
        gain = np.linalg.solve(S_ss, S_sC[:, :, None])[:, :, 0]
    else:
        gain = np.zeros((v.shape[0], 0))
    V = m_C[:, None] + np.einsum("bnd,bd->bn", es, gain)
    var = S_CC - np.einsum("bd,bd->b", S_sC, gain)
    floor = 1e-12 * np.maximum(1.0, np.abs(m_C))
    rho = np.sqrt(np.maximum(var, floor**2))
    V = np.where(finite[None, :], V, np.inf)
    V[empty], rho[empty] = 0.0, 1.0
    return V, rho


def temper_batch(
    log_p_R: np.ndarray, n_act: float, max_iter: int = 100_000
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`temper` on every row of ``log_p_R`` ``(B, N)``; returns the rows and counts."""
    log_p_R = np.asarray(log_p_R, dtype=float)
    finite = np.isfinite(log_p_R)
    any_finite = finite.any(axis=1)
    if not any_finite.all():
        log.warning("p_R is zero for every sample in %d situations; using a flat target",
                    int((~any_finite).sum()))  # fmt: skip
    top = np.where(finite, log_p_R, -np.inf).max(axis=1)
    top = np.where(any_finite, top, 0.0)
    lp = np.where(finite, log_p_R - top[:, None], -np.inf)
    lp[~any_finite] = 0.0
    target = np.minimum(float(n_act), finite.sum(axis=1).astype(float)) * (1.0 - 1e-12)
    target[~any_finite] = 0.0
    n = np.zeros(log_p_R.shape[0], dtype=int)
    low = np.exp(lp).sum(axis=1) < target
    while low.any():
        lp[low] = lp[low] * TEMPER_FACTOR
        n[low] += 1
        low = (np.exp(lp).sum(axis=1) < target) & (n < max_iter)
    return lp, n
