"""The Drake side of a push-recovery episode: one diagram and one simulator per plant.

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
"""

from __future__ import annotations

import logging

import numpy as np

from plants.push_recovery.episode import CHUNK, EPISODE_LENGTH, Rollout, fall_index
from plants.push_recovery.spec import RobotSpec

log = logging.getLogger(__name__)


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
