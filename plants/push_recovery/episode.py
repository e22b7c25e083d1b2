"""One push-recovery episode, the pure part: the push, the end of the episode, the cost.

Push (Section 5.1: "an immediate jump in the joint velocities").
An impulse ``F`` [N s] applied horizontally (+x, forward) at a point ``P`` of a body
changes the generalised velocities by ``dv = M(q)^-1 J_P(q)^T F`` (impact dynamics with
a rigid, instantaneous impulse; ``M`` from ``CalcMassMatrix``, ``J_P`` from
``CalcJacobianTranslationalVelocity``). The robot starts upright and at rest, so the
episode starts at ``q = 0``, ``v = dv``. Several impulses add up (4-link).

Episode and cost (Section 5.1).
``C = 2000 (T - 5)^2 + 0.01 sum_t u_t^T u_t`` (the paper's reward negated), ``T`` the fall
time and ``u`` the saturated torque sampled with the control period ``effort_dt = 0.1``
s (a ``VectorLogSink``) for ``t < T``; the PD itself acts at every plant step. Why 0.1 s:
the effort term scales with the sampling rate, and at 100 Hz the LQR's recovery from
20 N s costs 0.01 sum u^T u = 5,970, as much as falling 1.7 s early, so that slowly
falling plans would beat balancing ones; at 10 Hz it costs 700 (falling 0.6 s early),
and the fall term dominates as the paper's weights suggest. The robot
has fallen at the first plant step at which a joint is outside its fall limits (in the
URDF). The simulation advances in chunks of 0.25 s and stops at a fall, so falling is
cheap. A non-finite or diverging state (a joint speed above 100 rad/s) or an exception
from the simulator counts as a fall at that time; it is logged (``logging``), never
raised.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

EPISODE_LENGTH = 5.0  # s, Section 5.1
FALL_WEIGHT = 2000.0  # the paper's C
EFFORT_WEIGHT = 0.01
MAX_SPEED = 100.0  # rad/s; faster means the simulation diverged
CHUNK = 0.25  # s between fall checks


def fall_index(q: np.ndarray, v: np.ndarray, lower: np.ndarray, upper: np.ndarray):
    """First sample (column) where the robot has fallen or diverged, and why; or ``None``.

    ``q``, ``v``: (n, samples). Diverged = non-finite or a joint speed above ``MAX_SPEED``.
    """
    # Comparisons with NaN are False, so "not (|v| <= max)" also catches NaN speeds.
    bad_num = ~(np.isfinite(q).all(axis=0) & (np.abs(v) <= MAX_SPEED).all(axis=0))
    out = ((q < lower[:, None]) | (q > upper[:, None])).any(axis=0)
    bad = bad_num | out
    if not bad.any():
        return None
    k = int(bad.argmax())
    return k, ("diverged" if bad_num[k] else "fell")


def episode_cost(fall_time: np.ndarray, effort: np.ndarray) -> np.ndarray:
    """The paper's ``C`` as a positive cost: ``2000 (T - 5)^2 + 0.01 sum u^T u``."""
    return FALL_WEIGHT * (np.asarray(fall_time) - EPISODE_LENGTH) ** 2 + EFFORT_WEIGHT * np.asarray(
        effort
    )


@dataclass(frozen=True)
class Rollout:
    """One episode: fall time ``T``, ``effort = sum u^T u``, the status and the samples."""

    fall_time: float
    effort: float
    status: str  # "balanced", "fell", "diverged" or "error"
    times: np.ndarray  # (samples,), control period
    q: np.ndarray  # (n, samples)
    v: np.ndarray
    u: np.ndarray  # (n, samples)
