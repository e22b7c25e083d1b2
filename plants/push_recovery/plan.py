"""The movement plan of the push-recovery robots: via-points, timing and PD gains.

Desired postures pass through ``K`` via-points: ``q_d(0) = 0`` (upright), then
``q_d(t_k) = q_k`` at ``t_k = t_on + d_1 + ... + d_k``; the last via-point is held to
the end of the episode. A via-point is given as the horizontal position of the centre
of mass over the ankle and the angles of the other joints; the ankle angle is solved
from them (:func:`ankle_for_com`), so every planned posture is statically balanced
(with uniform random joint via-points almost every plan starts by planning a posture
whose centre of mass is beyond the toes, and learning has nothing to start from).
Between via-points a shape-preserving cubic (pchip, Drake's
``PiecewisePolynomial.CubicShapePreserving``) with zero end velocities: it does not
overshoot the via-points, so the plan stays inside the fall limits. The desired
velocity is the spline's derivative. A PD law per joint tracks the plan,
``u = Kp (q_d - q) + Kd (v_d - v)``, saturated at the torque limits.
Parameters, each in [0, 1] (layout in :func:`decode_params`): the ``K`` durations
``d_k`` (linear in ``[0.05, 1.0]`` s), optionally an onset delay ``t_on`` (linear in
[0, 0.3] s; the plan holds the upright posture until then), the ``K x n`` via-point
values and ``Kp``, ``Kd`` per joint (log-uniform in per-joint ranges, as gains matter by
ratio). Via-point values map piecewise-linearly, 0 -> the lower end of the robot's plan
range, 0.5 -> upright (centre of mass over the ankle, joints at 0), 1 -> the upper end,
so the all-0.5 plan is "stand upright with medium gains". 2-link: ``K = 5`` -> 5 + 10 +
4 = 19 parameters; 4-link: ``K = 6`` and the onset -> 6 + 1 + 24 + 8 = 39 (the paper's
counts).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from plants.push_recovery.spec import RobotSpec, ankle_for_com

DURATION_RANGE = (0.05, 1.0)  # s, each via-point segment
ONSET_RANGE = (0.0, 0.3)  # s, about a human's reaction delay at most


@dataclass(frozen=True)
class MovementPlan:
    """Via-points ``knots[:, k]`` at times ``breaks[k]`` and PD gains, in natural units."""

    breaks: np.ndarray  # (m,), starts at 0
    knots: np.ndarray  # (n, m), knots[:, 0] = 0 (upright)
    kp: np.ndarray  # (n,)
    kd: np.ndarray  # (n,)


def param_dim(n_joints: int, n_via: int, onset: bool) -> int:
    """Number of plan parameters: durations, (onset), via-point angles, Kp and Kd."""
    return n_via + int(onset) + n_via * n_joints + 2 * n_joints


def _log_scale(w: np.ndarray, ranges: np.ndarray) -> np.ndarray:
    lo, hi = np.log(ranges[:, 0]), np.log(ranges[:, 1])
    return np.exp(lo + w * (hi - lo))


def angles_from_unit(w: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """0 -> ``lower``, 0.5 -> 0 (upright), 1 -> ``upper``, piecewise linear (per joint row)."""
    w = np.asarray(w, dtype=float)
    lower, upper = (
        lower.reshape(-1, *([1] * (w.ndim - 1))),
        upper.reshape(-1, *([1] * (w.ndim - 1))),
    )
    return np.where(w < 0.5, lower * (1.0 - 2.0 * w), upper * (2.0 * w - 1.0))


def decode_params(w: np.ndarray, spec: RobotSpec, n_via: int, onset: bool) -> MovementPlan:
    """Map one parameter vector in [0, 1] to a :class:`MovementPlan`.

    Layout: ``[d_1..d_K, (t_on), q_1 (n angles), ..., q_K, Kp (n), Kd (n)]``.
    """
    n = spec.n
    w = np.asarray(w, dtype=float)
    if w.shape != (param_dim(n, n_via, onset),):
        raise ValueError(f"expected {param_dim(n, n_via, onset)} parameters, got shape {w.shape}")
    i = 0
    durations = DURATION_RANGE[0] + w[i : i + n_via] * (DURATION_RANGE[1] - DURATION_RANGE[0])
    i += n_via
    t_on = 0.0
    if onset:
        t_on = ONSET_RANGE[0] + w[i] * (ONSET_RANGE[1] - ONSET_RANGE[0])
        i += 1
    via = w[i : i + n_via * n].reshape(n_via, n).T  # (n, K)
    i += n_via * n
    kp = _log_scale(w[i : i + n], spec.kp_range)
    kd = _log_scale(w[i + n : i + 2 * n], spec.kd_range)
    # Row 0 of a via-point is the horizontal position of the centre of mass over the foot;
    # the ankle angle follows from it and the other joints, so every planned posture is
    # statically balanced (its centre of mass is over the foot).
    angles = angles_from_unit(via, spec.plan_lower, spec.plan_upper)
    angles[0] = ankle_for_com(spec, angles, angles[0])
    # A zero-length hold segment would give repeated breaks, so the onset is skipped at ~0.
    times = t_on + np.cumsum(durations)
    if t_on > 1e-6:
        breaks = np.concatenate([[0.0, t_on], times])
        knots = np.hstack([np.zeros((n, 2)), angles])
    else:
        breaks = np.concatenate([[0.0], times])
        knots = np.hstack([np.zeros((n, 1)), angles])
    return MovementPlan(breaks=breaks, knots=knots, kp=kp, kd=kd)


def pd_matrix(kp: np.ndarray, kd: np.ndarray) -> np.ndarray:
    """``D`` of ``u = D [q; v; q_d; v_d]`` for the PD law ``Kp (q_d - q) + Kd (v_d - v)``."""
    Kp, Kd = np.diag(kp), np.diag(kd)
    return np.hstack([-Kp, -Kd, Kp, Kd])


def plan_trajectory(plan: MovementPlan):
    """The desired joint trajectory of ``plan`` (pchip, zero velocity at both ends)."""
    from pydrake.trajectories import PiecewisePolynomial

    return PiecewisePolynomial.CubicShapePreserving(plan.breaks, plan.knots, True)


@dataclass(frozen=True, eq=False)
class ViaPointPlan:
    """The movement representation a push-recovery plant composes (this module's docstring).

    Any object with the same three members can take its place
    (:meth:`plants.push_recovery.PushRecoveryPlant.movement_plan`): ``param_dim``,
    ``decode(params)`` (a vector in ``[0, 1]`` to something plottable, here a
    :class:`MovementPlan`) and ``controller(params) -> (D, trajectory)``, the feedback
    matrix of ``u = D [q; v; q_d; v_d]`` and the desired trajectory for the simulator.
    """

    spec: RobotSpec
    n_via: int
    onset: bool

    @property
    def param_dim(self) -> int:
        return param_dim(self.spec.n, self.n_via, self.onset)

    def decode(self, params: np.ndarray) -> MovementPlan:
        return decode_params(params, self.spec, self.n_via, self.onset)

    def controller(self, params: np.ndarray):
        plan = self.decode(params)
        return pd_matrix(plan.kp, plan.kd), plan_trajectory(plan)
