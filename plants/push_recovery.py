"""Shared core of the push-recovery robots of Section 5.1 (Neumann 2011).

A planar human, feet welded to the ground, is pushed at ``t = 0`` and must keep its balance
for 5 s. :mod:`plants.two_link` and :mod:`plants.four_link` only say how a context becomes
a set of impulses; everything else lives here: the Drake diagram, the movement plan, the
episode and the cost. Decisions the paper leaves open, with their reasons:

Push (Section 5.1: "an immediate jump in the joint velocities").
    An impulse ``F`` [N s] applied horizontally (+x, forward) at a point ``P`` of a body
    changes the generalised velocities by ``dv = M(q)^-1 J_P(q)^T F`` (impact dynamics with
    a rigid, instantaneous impulse; ``M`` from ``CalcMassMatrix``, ``J_P`` from
    ``CalcJacobianTranslationalVelocity``). The robot starts upright and at rest, so the
    episode starts at ``q = 0``, ``v = dv``. Several impulses add up (4-link).

Movement plan (the paper's representation is in unpublished supplementary material).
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

Controller and simulation (the issue: the loop runs in Drake's C++ systems).
    ``TrajectorySource`` (q_d, v_d) and the plant's state go through a ``Multiplexer`` into
    an ``AffineSystem`` ``u = D [x; x_d]`` holding the gains, then a ``Saturation`` with the
    (asymmetric) torque limits, into the plant's actuation input. Drake's PD-controlled
    actuators would integrate the PD term implicitly, but their gains cannot be set in a
    context from Python in Drake 1.51 (and they clamp symmetrically), so per-rollout gains
    go into ``AffineSystem.UpdateCoefficients`` and the plan into
    ``TrajectorySource.UpdateTrajectory``; one diagram and one ``Simulator`` per plant
    object, reused for every rollout (time and state reset, ``Initialize()``). The plant is
    a discrete ``MultibodyPlant`` without contact (its step is then a semi-implicit Euler
    step), ``dt = 10 ms`` for the 2-link and ``5 ms`` for the 4-link robot (whose shank is
    light: the knee's effective inertia is 0.26 kg m^2). The explicit PD is stable because
    the gain ranges keep ``Kp dt^2 / I`` and ``Kd dt / I`` small for each joint's effective
    inertia ``I``; tested against a 1 ms reference. The LQR uses the same diagram with
    ``D = [-K, 0]``.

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

import logging
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from plants.base import EvaluationResult, check_batch

log = logging.getLogger(__name__)

MODELS = Path(__file__).resolve().parent / "models"
VIP_NS = "{https://github.com/vip/plants}"

EPISODE_LENGTH = 5.0  # s, Section 5.1
FALL_WEIGHT = 2000.0  # the paper's C
EFFORT_WEIGHT = 0.01
DURATION_RANGE = (0.05, 1.0)  # s, each via-point segment
ONSET_RANGE = (0.0, 0.3)  # s, about a human's reaction delay at most
MAX_SPEED = 100.0  # rad/s; faster means the simulation diverged
CHUNK = 0.25  # s between fall checks


@dataclass(frozen=True)
class RobotSpec:
    """Joint data of a robot model: names, torque limits, fall limits, gain ranges."""

    urdf: Path
    joints: tuple[str, ...]
    torque_lower: np.ndarray
    torque_upper: np.ndarray
    fall_lower: np.ndarray
    fall_upper: np.ndarray
    kp_range: np.ndarray  # (n, 2), N m / rad
    kd_range: np.ndarray  # (n, 2), N m s / rad
    plan_lower: np.ndarray  # (n,): what parameter 0 of a via-point means (COM x [m], rad)
    plan_upper: np.ndarray  # (n,): ... and parameter 1
    # Planar chain geometry from the model, for the centre of mass (see com_xz):
    parent: tuple[int, ...]  # parent body of joint j (-1: the foot)
    offset: np.ndarray  # (n,) z of joint j's origin in its parent's frame [m]
    axis: np.ndarray  # (n,) +1 or -1: joint j turns about +y or -y
    mass: np.ndarray  # (n,) kg of body j (the child of joint j)
    com: np.ndarray  # (n,) z of body j's centre of mass in its frame [m]

    @property
    def n(self) -> int:
        return len(self.joints)


def load_spec(urdf_name: str, kp_range, kd_range, plan_range) -> RobotSpec:
    """Read the joints with their ``vip:torque`` and ``vip:fall`` limits from a model file.

    ``plan_range`` (n pairs) is the range of the planned via-points: for row 0 the centre of
    mass's horizontal position over the ankle [m], then the other joints' angles [rad],
    which must lie inside the fall limits. Each range contains the upright posture, 0.
    """
    urdf = MODELS / urdf_name
    root = ET.parse(urdf).getroot()
    links = {link.get("name"): link for link in root.iter("link")}
    names, tl, tu, fl, fu = [], [], [], [], []
    children, parent, offset, axis, mass, com = [], [], [], [], [], []
    for joint in root.iter("joint"):
        if joint.get("type") == "fixed":
            continue
        torque, fall = joint.find(VIP_NS + "torque"), joint.find(VIP_NS + "fall")
        if torque is None or fall is None:
            raise ValueError(f"{urdf}: joint {joint.get('name')!r} lacks vip:torque or vip:fall")
        names.append(joint.get("name"))
        tl.append(float(torque.get("lower")))
        tu.append(float(torque.get("upper")))
        fl.append(float(fall.get("lower")))
        fu.append(float(fall.get("upper")))
        parent_link = joint.find("parent").get("link")
        parent.append(children.index(parent_link) if parent_link in children else -1)
        children.append(joint.find("child").get("link"))
        x, _, z = (float(c) for c in joint.find("origin").get("xyz").split())
        ax, ay, az = (float(c) for c in joint.find("axis").get("xyz").split())
        if x != 0.0 or abs(ay) != 1.0:
            raise ValueError(f"{urdf}: joint {names[-1]!r} is not a planar chain joint")
        offset.append(z)
        axis.append(ay)
        inertial = links[children[-1]].find("inertial")
        mass.append(float(inertial.find("mass").get("value")))
        com.append(float(inertial.find("origin").get("xyz").split()[2]))
    plan = np.asarray(plan_range, dtype=float)
    if (
        plan.shape != (len(names), 2)
        or np.any(plan[1:, 0] < fl[1:])
        or np.any(plan[1:, 1] > fu[1:])
    ):
        raise ValueError(f"{urdf}: plan_range {plan.tolist()} must be inside the fall limits")
    if np.any(plan[:, 0] > 0) or np.any(plan[:, 1] < 0):
        raise ValueError(f"{urdf}: plan_range {plan.tolist()} must contain the upright posture 0")
    return RobotSpec(
        urdf=urdf,
        joints=tuple(names),
        torque_lower=np.array(tl),
        torque_upper=np.array(tu),
        fall_lower=np.array(fl),
        fall_upper=np.array(fu),
        kp_range=np.asarray(kp_range, dtype=float),
        kd_range=np.asarray(kd_range, dtype=float),
        plan_lower=plan[:, 0],
        plan_upper=plan[:, 1],
        parent=tuple(parent),
        offset=np.array(offset),
        axis=np.array(axis),
        mass=np.array(mass),
        com=np.array(com),
    )


# --------------------------------------------------------------------------- movement plan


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


def com_xz(spec: RobotSpec, q: np.ndarray) -> np.ndarray:
    """Centre of mass (x, z) relative to the ankle for postures ``q`` (n, m) -> (2, m).

    Planar forward kinematics of the chain in the model file (a closed form of what Drake's
    ``CalcCenterOfMassPositionInWorld`` computes; the tests compare the two).
    """
    q = np.atleast_2d(np.asarray(q, dtype=float).T).T
    n, m = q.shape
    theta, origin = np.zeros((n, m)), np.zeros((n, 2, m))
    weighted = np.zeros((2, m))
    for j in range(n):
        p = spec.parent[j]
        theta_p = theta[p] if p >= 0 else np.zeros(m)
        origin_p = origin[p] if p >= 0 else np.zeros((2, m))
        # The ankle's own offset (its height above the foot) is dropped: relative to it.
        z = spec.offset[j] if p >= 0 else 0.0
        origin[j] = origin_p + z * np.array([np.sin(theta_p), np.cos(theta_p)])
        theta[j] = theta_p + spec.axis[j] * q[j]
        c = origin[j] + spec.com[j] * np.array([np.sin(theta[j]), np.cos(theta[j])])
        weighted += spec.mass[j] * c
    return weighted / spec.mass.sum()


def ankle_for_com(spec: RobotSpec, q: np.ndarray, x_com: np.ndarray) -> np.ndarray:
    """The ankle angle that puts the centre of mass at ``x_com`` with the other joints of ``q``.

    The ankle turns the whole body about itself, so with ``(x0, z0)`` the centre of mass at
    ankle 0, ``x = r sin(a + phi)`` with ``r = |(x0, z0)|``, ``phi = atan2(x0, z0)``. The
    result is kept 0.05 rad inside the ankle's fall limits.
    """
    q0 = np.array(q, dtype=float)
    q0[0] = 0.0
    x0, z0 = com_xz(spec, q0)
    r, phi = np.hypot(x0, z0), np.arctan2(x0, z0)
    a = (np.arcsin(np.clip(x_com / r, -1.0, 1.0)) - phi) / spec.axis[0]
    return np.clip(a, spec.fall_lower[0] + 0.05, spec.fall_upper[0] - 0.05)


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


# --------------------------------------------------------------------------- episode (pure)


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


# --------------------------------------------------------------------------- Drake shell


def add_robot(plant, spec: RobotSpec):
    """Parse the model into ``plant`` and add one actuator per joint (limits: ``Saturation``)."""
    from pydrake.multibody.parsing import Parser

    Parser(plant).AddModels(str(spec.urdf))
    for name in spec.joints:
        plant.AddJointActuator(name, plant.GetJointByName(name))
    plant.Finalize()
    return plant


class EpisodeSimulator:
    """One Drake diagram and ``Simulator``, built once and reused for every rollout.

    ``meshcat`` (optional) adds a ``SceneGraph`` and a ``MeshcatVisualizer`` for rendering;
    the dynamics are the same (the models have no collision geometry).
    """

    def __init__(self, spec: RobotSpec, time_step: float, effort_dt: float, meshcat=None):
        from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, MultibodyPlant
        from pydrake.systems.analysis import Simulator
        from pydrake.systems.framework import DiagramBuilder
        from pydrake.systems.primitives import (
            LogVectorOutput,
            Multiplexer,
            Saturation,
            TrajectorySource,
        )
        from pydrake.trajectories import PiecewisePolynomial

        self.spec, self.time_step, self.effort_dt = spec, time_step, effort_dt
        n = spec.n
        builder = DiagramBuilder()
        if meshcat is None:
            # No SceneGraph: nothing to query, so each step is cheaper.
            plant = builder.AddSystem(MultibodyPlant(time_step))
        else:
            plant, _ = AddMultibodyPlantSceneGraph(builder, time_step)
        add_robot(plant, spec)
        self.plant = plant
        self.source = builder.AddSystem(TrajectorySource(PiecewisePolynomial(np.zeros(n)), 1, True))
        mux = builder.AddSystem(Multiplexer([2 * n, 2 * n]))
        # A non-zero D declares the output as fed through (UpdateCoefficients keeps that).
        self.controller = builder.AddSystem(self._affine(np.ones((n, 4 * n))))
        saturation = builder.AddSystem(Saturation(spec.torque_lower, spec.torque_upper))
        builder.Connect(plant.get_state_output_port(), mux.get_input_port(0))
        builder.Connect(self.source.get_output_port(), mux.get_input_port(1))
        builder.Connect(mux.get_output_port(), self.controller.get_input_port())
        builder.Connect(self.controller.get_output_port(), saturation.get_input_port())
        builder.Connect(saturation.get_output_port(), plant.get_actuation_input_port())
        # The state at every step (fall detection); the torque every effort_dt (the cost).
        self.x_logger = LogVectorOutput(plant.get_state_output_port(), builder, time_step)
        self.u_logger = LogVectorOutput(saturation.get_output_port(), builder, effort_dt)
        self.visualizer = None
        if meshcat is not None:
            from pydrake.geometry import MeshcatVisualizer

            self.visualizer = MeshcatVisualizer.AddToBuilder(
                builder, builder.GetSubsystemByName("scene_graph"), meshcat
            )
        self.diagram = builder.Build()
        self.simulator = Simulator(self.diagram)
        self.context = self.simulator.get_mutable_context()
        self.plant_context = plant.GetMyMutableContextFromRoot(self.context)

    @staticmethod
    def _affine(D: np.ndarray):
        from pydrake.systems.primitives import AffineSystem

        n = D.shape[0]
        return AffineSystem(
            np.zeros((0, 0)),
            np.zeros((0, D.shape[1])),
            np.zeros(0),
            np.zeros((n, 0)),
            D,
            np.zeros(n),
        )

    # -- kinematics and dynamics at the start posture

    def impulse_velocity(self, q0: np.ndarray, pushes) -> np.ndarray:
        """``dv = M(q0)^-1 sum_i J_i(q0)^T F_i`` for ``pushes = [(body, p_BP, F_W (3,)), ...]``."""
        from pydrake.multibody.tree import JacobianWrtVariable

        plant, ctx = self.plant, self.plant_context
        plant.SetPositions(ctx, q0)
        generalized = np.zeros(plant.num_velocities())
        for body_name, p_BP, F in pushes:
            frame = plant.GetBodyByName(body_name).body_frame()
            J = plant.CalcJacobianTranslationalVelocity(
                ctx,
                JacobianWrtVariable.kV,
                frame,
                np.asarray(p_BP, dtype=float),
                plant.world_frame(),
                plant.world_frame(),
            )
            generalized += J.T @ np.asarray(F, dtype=float)
        return np.linalg.solve(plant.CalcMassMatrix(ctx), generalized)

    # -- one episode

    def energy(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Kinetic plus potential energy [J] of each sample (columns of ``q``, ``v``)."""
        plant = self.plant
        ctx = plant.CreateDefaultContext()
        out = np.empty(q.shape[1])
        for k in range(q.shape[1]):
            plant.SetPositions(ctx, q[:, k])
            plant.SetVelocities(ctx, v[:, k])
            out[k] = plant.CalcKineticEnergy(ctx) + plant.CalcPotentialEnergy(ctx)
        return out

    def rollout(
        self, q0, v0, D: np.ndarray, trajectory=None, duration=EPISODE_LENGTH, stop_on_fall=True
    ) -> Rollout:
        """Simulate from ``(q0, v0)`` with ``u = sat(D [x; x_d])`` until a fall or ``duration``.

        ``stop_on_fall=False`` ignores the fall limits (still stops on divergence).
        """
        from pydrake.trajectories import PiecewisePolynomial

        spec, n = self.spec, self.spec.n
        if trajectory is None:
            trajectory = PiecewisePolynomial(np.zeros(n))
        if not np.any(D):
            # No torque. An all-zero D would make the AffineSystem's output independent of its
            # input, which UpdateCoefficients cannot undo later; acting on a zero x_d is exact.
            D = np.zeros((n, 4 * n))
            D[:, 2 * n : 3 * n] = np.eye(n)
            trajectory = PiecewisePolynomial(np.zeros(n))
        self.source.UpdateTrajectory(trajectory)
        self.controller.UpdateCoefficients(
            np.zeros((0, 0)), np.zeros((0, 4 * n)), np.zeros(0), np.zeros((n, 0)), D, np.zeros(n)
        )
        q0, v0 = np.asarray(q0, dtype=float), np.asarray(v0, dtype=float)
        if stop_on_fall:
            lower, upper = spec.fall_lower, spec.fall_upper
        else:
            lower, upper = np.full(n, -np.inf), np.full(n, np.inf)
        if fall_index(q0[:, None], v0[:, None], lower, upper) is not None:
            # Drake asserts (aborts the process) on a non-finite state: never hand it one.
            log.warning("start state q0=%s v0=%s already fallen or diverged: T = 0", q0, v0)
            empty = np.zeros((n, 0))
            return Rollout(0.0, 0.0, "diverged", np.zeros(0), q0[:, None], v0[:, None], empty)

        ctx = self.context
        ctx.SetTime(0.0)
        self.plant.SetPositions(self.plant_context, q0)
        self.plant.SetVelocities(self.plant_context, v0)
        x_log = self.x_logger.FindMutableLog(ctx)
        u_log = self.u_logger.FindMutableLog(ctx)
        x_log.Clear()
        u_log.Clear()

        status, t_end, checked = "balanced", duration, 0
        try:
            self.simulator.Initialize()
            t = 0.0
            while t < duration - 1e-12:
                t = min(t + CHUNK, duration)
                self.simulator.AdvanceTo(t)
                x = x_log.data()
                found = fall_index(x[:n, checked:], x[n:, checked:], lower, upper)
                if found is not None:
                    k, status = found
                    t_end = float(x_log.sample_times()[checked + k])
                    break
                checked = x.shape[1]
        except RuntimeError as error:  # e.g. NaN actuation: a fall, not a crash
            status, t_end = "error", float(ctx.get_time())
            x = x_log.data()
            found = fall_index(x[:n, checked:], x[n:, checked:], lower, upper)
            if found is not None:  # the state had gone bad before the exception
                t_end = min(t_end, float(x_log.sample_times()[checked + found[0]]))
            log.warning("simulation failed at t = %.3f s, counted as a fall: %s", t_end, error)
        if status == "diverged":
            log.warning("state diverged at t = %.3f s, counted as a fall", t_end)

        times, x = x_log.sample_times().copy(), x_log.data().copy()
        u_times, u = u_log.sample_times(), u_log.data().copy()
        # The paper sums u_t^T u_t for t = 1..T: samples strictly before the fall.
        used = u[:, u_times < t_end - 1e-9] if status != "balanced" else u
        effort = float(np.sum(np.nan_to_num(used, nan=0.0, posinf=0.0, neginf=0.0) ** 2))
        return Rollout(
            fall_time=t_end,
            effort=effort,
            status=status,
            times=times,
            q=x[:n],
            v=x[n:],
            u=u,
        )


def plan_trajectory(plan: MovementPlan):
    """The desired joint trajectory of ``plan`` (pchip, zero velocity at both ends)."""
    from pydrake.trajectories import PiecewisePolynomial

    return PiecewisePolynomial.CubicShapePreserving(plan.breaks, plan.knots, True)


# --------------------------------------------------------------------------- the plant class


class PushRecoveryPlant:
    """The plant interface of :mod:`plants.base` for a pushed robot.

    Subclasses set ``spec``, ``context_dim``, ``context_low``/``context_high``, ``n_via``,
    ``onset`` and implement ``pushes(context) -> [(body, p_BP, F_W), ...]`` and
    ``sample_contexts``. The simulator is built on the first ``evaluate`` and dropped when
    pickled, so a plant is cheap to build and ship to Ray workers.
    """

    spec: RobotSpec
    n_via: int
    onset: bool
    context_dim: int

    def __init__(self, dt: float = 0.01, effort_dt: float = 0.1):
        name = type(self).__name__
        for key, value, top in (("dt", dt, 0.02), ("effort_dt", effort_dt, 1.0)):
            if not (isinstance(value, int | float) and math.isfinite(value) and 0 < value <= top):
                raise ValueError(f"{name} option {key} must be in (0, {top}] s, got {value!r}")
        ratio = effort_dt / dt
        if abs(ratio - round(ratio)) > 1e-6:
            raise ValueError(f"{name} option effort_dt={effort_dt} must be a multiple of dt={dt}")
        self.dt, self.effort_dt = float(dt), float(effort_dt)
        self.param_dim = param_dim(self.spec.n, self.n_via, self.onset)
        self._sim: EpisodeSimulator | None = None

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

    def decode(self, params: np.ndarray) -> MovementPlan:
        return decode_params(params, self.spec, self.n_via, self.onset)

    def start_state(self, context: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Upright and at rest, then the push's velocity jump."""
        q0 = np.zeros(self.spec.n)
        return q0, self.simulator.impulse_velocity(q0, self.pushes(context))

    def rollout(self, context, params) -> Rollout:
        """One episode of the plan ``params`` (in [0, 1]) after the push ``context``."""
        context, params = check_batch(context, params, self.context_dim, self.param_dim)
        plan = self.decode(params[0])
        q0, v0 = self.start_state(context[0])
        return self.simulator.rollout(q0, v0, pd_matrix(plan.kp, plan.kd), plan_trajectory(plan))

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
        K = self.lqr_gain() if K is None else K
        q0, v0 = self.start_state(context[0])
        D = np.hstack([-K, np.zeros_like(K)])
        return self.simulator.rollout(q0, v0, D)
