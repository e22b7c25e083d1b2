"""The plant interface of :mod:`plants.base` for a pushed robot, and its LQR reference."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from plants.base import EvaluationResult, check_batch
from plants.push_recovery.episode import EPISODE_LENGTH, Rollout, episode_cost
from plants.push_recovery.plan import MovementPlan, ViaPointPlan
from plants.push_recovery.simulator import EpisodeSimulator, add_robot
from plants.push_recovery.spec import RobotSpec


class PushRecoveryPlant:
    """The plant interface of :mod:`plants.base` for a pushed robot.

    Subclasses set ``spec``, ``context_dim``, ``context_low``/``context_high``, ``n_via``,
    ``onset`` and implement ``pushes(context) -> [(body, p_BP, F_W), ...]`` and
    ``sample_contexts``. The movement representation is an object of its own, ``self.plan``
    (:meth:`movement_plan`; by default the via-point plan of :mod:`plants.push_recovery.plan`).
    The simulator is built on the first ``evaluate`` and dropped when pickled, so a plant is
    cheap to build and ship to Ray workers.
    """

    spec: RobotSpec
    n_via: int
    onset: bool
    context_dim: int
    # options added after results were stored: unset (None), they are left out of a sweep
    # point's key (plants.keyed_options), so older points keep their keys
    added_later = ("torque_scale",)

    def __init__(
        self,
        dt: float = 0.01,
        effort_dt: float = 0.1,
        start_kp: float | None = None,
        start_kd: float | None = None,
        torque_scale: float | list[float] | None = None,
    ):
        name = type(self).__name__
        self.torque_scale = torque_scale
        self.spec = scaled_torques(type(self).spec, torque_scale, name)
        for key, value, top in (("dt", dt, 0.02), ("effort_dt", effort_dt, 1.0)):
            if not (isinstance(value, int | float) and math.isfinite(value) and 0 < value <= top):
                raise ValueError(f"{name} option {key} must be in (0, {top}] s, got {value!r}")
        for key, value in (("start_kp", start_kp), ("start_kd", start_kd)):
            if value is not None and not (isinstance(value, int | float) and 0 <= value <= 1):
                raise ValueError(f"{name} option {key} must be None or in [0, 1], got {value!r}")
        self.start_kp, self.start_kd = start_kp, start_kd
        ratio = effort_dt / dt
        if abs(ratio - round(ratio)) > 1e-6:
            raise ValueError(f"{name} option effort_dt={effort_dt} must be a multiple of dt={dt}")
        self.dt, self.effort_dt = float(dt), float(effort_dt)
        self.plan = self.movement_plan()
        self.param_dim = self.plan.param_dim
        self.start_params = self._start_params()
        self._sim: EpisodeSimulator | None = None

    def _start_params(self) -> np.ndarray | None:
        """The nominal plan learners may start from (``mean0``), or None (their own start).

        Ours, not the paper's: the plan "stand upright" (every timing and via-point at 0.5)
        with every joint's ``Kp`` at ``start_kp`` and ``Kd`` at ``start_kd`` of their log
        ranges (0.5 where only the other is given). The all-0.5 plan's gains sit below what
        holding the 4-link robot upright against a push needs; with ``start_kp = 0.7``,
        ``start_kd = 1.0`` the upright hold balances every Figure 5b direction at 5 N s
        (``tests/test_four_link.py``).
        """
        if self.start_kp is None and self.start_kd is None:
            return None
        n = self.spec.n
        w = np.full(self.param_dim, 0.5)
        w[-2 * n : -n] = 0.5 if self.start_kp is None else self.start_kp
        w[-n:] = 0.5 if self.start_kd is None else self.start_kd
        return w

    # -- pickling: the Drake objects stay behind

    def __getstate__(self):
        state = self.__dict__.copy()
        state["_sim"] = None
        return state

    @property
    def simulator(self) -> EpisodeSimulator:
        if self._sim is None:
            self._sim = EpisodeSimulator(self.spec, self.dt, self.effort_dt)
        return self._sim

    # -- the interface

    def pushes(self, context: np.ndarray):
        raise NotImplementedError

    def movement_plan(self):
        """The movement representation (override to plug in another one, see
        :class:`~plants.push_recovery.plan.ViaPointPlan` for the interface)."""
        return ViaPointPlan(self.spec, self.n_via, self.onset)

    def decode(self, params: np.ndarray) -> MovementPlan:
        return self.plan.decode(params)

    def start_state(self, context: np.ndarray, simulator=None) -> tuple[np.ndarray, np.ndarray]:
        """Upright and at rest, then the push's velocity jump (on ``simulator``'s model, by
        default the plant's own)."""
        q0 = np.zeros(self.spec.n)
        sim = self.simulator if simulator is None else simulator
        return q0, sim.impulse_velocity(q0, self.pushes(context))

    def controller(self, context, params):
        """``(D, trajectory)`` for the simulator: the plan ``params`` (in [0, 1]), or the
        saturated LQR at the upright posture for ``params=None``."""
        if params is None:
            K = self.lqr_gain()
            return np.hstack([-K, np.zeros_like(K)]), None
        _, params = check_batch(context, params, self.context_dim, self.param_dim)
        return self.plan.controller(params[0])

    def rollout(self, context, params) -> Rollout:
        """One episode of the plan ``params`` (in [0, 1]) after the push ``context``."""
        context, params = check_batch(context, params, self.context_dim, self.param_dim)
        q0, v0 = self.start_state(context[0])
        return self.simulator.rollout(q0, v0, *self.controller(context, params))

    def evaluate(self, contexts, params) -> EvaluationResult:
        """Cost ``C`` per episode, with ``fall_time``, ``effort`` and ``success`` (T = 5 s)."""
        contexts, params = check_batch(contexts, params, self.context_dim, self.param_dim)
        n = contexts.shape[0]
        fall_time, effort = np.empty(n), np.empty(n)
        for i in range(n):
            r = self.rollout(contexts[i : i + 1], params[i : i + 1])
            fall_time[i], effort[i] = r.fall_time, r.effort
        return EvaluationResult(
            cost=episode_cost(fall_time, effort),
            metrics={
                "fall_time": fall_time,
                "effort": effort,
                "success": (fall_time >= EPISODE_LENGTH).astype(float),
            },
        )

    # -- an LQR at the upright posture, for tests and as a reference controller

    def lqr_gain(self, Q=None, R=None) -> np.ndarray:
        """Discrete LQR gain ``K`` (``u = -K x``) at the upright posture, at rest.

        Drake's ``Linearize`` of the continuous plant gives ``(A, B)``; a zero-order hold over
        ``dt`` (the simulator holds ``u`` over each step) gives the discrete model, and
        ``DiscreteTimeLinearQuadraticRegulator`` the gain. Default weights: 100 per rad^2,
        1 per (rad/s)^2, 1e-3 per (N m)^2.
        """
        from pydrake.multibody.plant import MultibodyPlant
        from pydrake.systems.controllers import DiscreteTimeLinearQuadraticRegulator
        from pydrake.systems.primitives import Linearize
        from scipy.linalg import expm

        n = self.spec.n
        plant = add_robot(MultibodyPlant(0.0), self.spec)
        ctx = plant.CreateDefaultContext()
        plant.get_actuation_input_port().FixValue(ctx, np.zeros(n))
        linear = Linearize(
            plant,
            ctx,
            input_port_index=plant.get_actuation_input_port().get_index(),
            output_port_index=plant.get_state_output_port().get_index(),
        )
        A, B = linear.A(), linear.B()
        block = np.zeros((3 * n, 3 * n))
        block[: 2 * n, : 2 * n], block[: 2 * n, 2 * n :] = A, B
        zoh = expm(block * self.dt)
        Ad, Bd = zoh[: 2 * n, : 2 * n], zoh[: 2 * n, 2 * n :]
        Q = np.diag(np.r_[np.full(n, 100.0), np.full(n, 1.0)]) if Q is None else Q
        R = np.diag(np.full(n, 1e-3)) if R is None else R
        K, _ = DiscreteTimeLinearQuadraticRegulator(Ad, Bd, Q, R)
        return K

    def lqr_rollout(self, context, K: np.ndarray | None = None) -> Rollout:
        """The push ``context`` met by the saturated LQR ``u = sat(-K x)``."""
        context = np.atleast_2d(np.asarray(context, dtype=float))
        q0, v0 = self.start_state(context[0])
        if K is None:
            return self.simulator.rollout(q0, v0, *self.controller(context, None))
        return self.simulator.rollout(q0, v0, np.hstack([-K, np.zeros_like(K)]))


def scaled_torques(spec: RobotSpec, torque_scale, name: str) -> RobotSpec:
    """``spec`` with its torque limits (the model's ``vip:torque``) times ``torque_scale``.

    Ours, a diagnostic, not the paper's: the paper's robot "crudely" matches a human and
    gives no limits, and on ours the 25 N s recoveries keep the ankle torque at its limit
    (``docs/FEASIBILITY.md``). Scaling the limits asks how much of a task's difficulty is
    the robot's. For the ankle the limit is the centre of pressure's range on the foot
    (``plants/models/*.urdf``), so a scale there is a longer foot (x1.25: the toe edge at
    0.1625 instead of 0.13 m in front of the ankle, the heel at 0.0625 m); at the other
    joints it is stronger muscles. ``torque_scale``: one factor for every joint or one per
    joint (the model's joint order), each in (0, 10]; None leaves the model's limits.
    """
    if torque_scale is None:
        return spec
    scale = np.asarray(torque_scale, dtype=float) if _numbers(torque_scale) else None
    if (
        scale is None
        or scale.shape not in ((), (spec.n,))
        or not np.all((scale > 0) & (scale <= 10))
    ):
        raise ValueError(
            f"{name} option torque_scale must be None, a number in (0, 10] or a list of "
            f"{spec.n} such numbers (one per joint: {', '.join(spec.joints)}), "
            f"got {torque_scale!r}"
        )
    return dataclasses.replace(
        spec, torque_lower=spec.torque_lower * scale, torque_upper=spec.torque_upper * scale
    )


def _numbers(value) -> bool:
    items = value if isinstance(value, list | tuple) else [value]
    return all(
        isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v) for v in items
    )
