"""The 4-link push-recovery robot of Section 5.1 (Neumann 2011, Figure 5b, Figure 6).

Ankle, knee, hip and shoulder joints moving a shank, a thigh, a trunk-head and the arms;
masses, lengths, torque limits and fall limits in ``plants/models/four_link.urdf``
(Winter's anthropometric table, 70 kg, 1.75 m). Shared machinery (diagram, plan,
episode, cost) is in :mod:`plants.push_recovery`; decisions made here:

Push: "a 4-dimensional vector, denoting the force value applied to each body part",
    normalised to ``|F| = 25`` N s. Component ``i`` is a horizontal (+x, forward) impulse
    at the centre of mass of body ``i`` (shank, thigh, trunk, arms); the velocity jumps add
    up, ``dv = M^-1 sum_i J_i^T F_i``. The context is that 4-vector.
Contexts: ``n_forces = 16`` fixed directions (drawn once with ``force_seed``) as in the
    paper, each a uniform direction on the positive orthant of the 4-sphere (``|N(0, I)|``
    normalised) scaled to ``force_norm = 25`` N s, plus a uniform noise in
    ``+-force_noise = 2.5`` N s per component, added after the normalisation ("additionally
    perturbed"). Positive only, as for the 2-link robot (``0 <= F``): backward pushes would
    meet the heel's 0.05 m of support, which no strategy can use against 25 N s.
    ``n_forces=None`` draws a fresh direction for every episode.
    ``renormalise=True`` is the other reading of "we always normalized the force vector
    F, such that |F| = 25 Ns": the noise is added first and the sum scaled back to
    ``force_norm``, so that the noise turns the direction and every push is 25 N s.
    Decision: off by default (every stored result); with it off, ``|F|`` of a noisy push
    ranges over about 20-30 N s, and the pushes above 25 N s are the hardest on this robot.
Torque limits: the model's, or scaled by the option ``torque_scale`` (ours, a diagnostic
    of the robot; :func:`plants.push_recovery.plant.scaled_torques`). At 1.25 times the
    limits the saturated LQR holds 5 of the 16 default directions at 25 N s (ours: 1), at
    twice them all 16 (tested).
Movement plan: 6 via-points and an onset delay -> 39 parameters (the paper's count; see
    :mod:`plants.push_recovery`).
Time step: 5 ms (the 2-link robot's 10 ms would need gains too low for the light shank:
    the knee's effective inertia upright is 0.26 kg m^2).
Difficulty: a saturated LQR at the upright posture recovers all 16 default directions at
    |F| = 5 and 15 N s and fails 15 of 16 at 25 N s (tested). CMA-ES (39 parameters,
    6000 episodes, one seed) found a balancing plan for direction 3 (mostly on the shank)
    but not for direction 0 (mostly on the trunk). Whether the directions can be recovered
    at all is answered by :mod:`plants.oracle` (``docs/FEASIBILITY.md``): a trajectory
    within the limits was found for every default direction, with the ankle torque at its
    limit most of the time and several fall limits touched, so the solutions are narrow.
"""

from __future__ import annotations

import math

import numpy as np

from plants.push_recovery import PushRecoveryPlant, load_spec

# Gain ranges (log-uniform). Lower ends below each joint's gravitational stiffness m g c
# upright (ankle 660, knee 330, hip 140 N m / rad); upper ends where the explicit PD of the
# discrete plant (see plants.push_recovery) stays stable at dt = 5 ms with a margin:
# Kp dt^2 / I <= 0.25 and Kd dt / I <= 0.4 with each joint's effective inertia upright,
# I = 1 / (M^-1)_jj = (1.22, 0.258, 0.47, 0.82) kg m^2 (tested against a 1 ms reference).
# Planned via-points: the centre of mass's horizontal position over the foot in
# [-0.04, 0.11] m (as for the 2-link robot), the knee and the hip in [-0.05, 1.2] rad and
# the shoulder in [-0.8, 2.5] rad (each inside its fall limits, with a margin).
PLAN_RANGE = [(-0.04, 0.11), (-0.05, 1.2), (-0.05, 1.2), (-0.8, 2.5)]
SPEC = load_spec(
    "four_link.urdf",
    kp_range=[(100.0, 10000.0), (100.0, 2500.0), (30.0, 3000.0), (3.0, 300.0)],
    kd_range=[(2.0, 100.0), (1.0, 20.0), (1.0, 40.0), (0.3, 30.0)],
    plan_range=PLAN_RANGE,
)
# Centre of mass of each body in its own frame (the URDF's inertial origins).
PUSH_POINTS = tuple(
    (body, (0.0, 0.0, float(z))) for body, z in zip(SPEC.bodies, SPEC.com, strict=True)
)


def random_directions(n: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` unit 4-vectors, uniform on the positive orthant of the sphere."""
    d = np.abs(rng.standard_normal((n, 4)))
    return d / np.linalg.norm(d, axis=1, keepdims=True)


class FourLinkPushRecovery(PushRecoveryPlant):
    """Keep balance for 5 s after a push on every body part; 39 plan parameters."""

    spec = SPEC
    context_dim = 4
    context_names = ("shank", "thigh", "trunk", "arms")
    n_via = 6
    onset = True

    def __init__(
        self,
        n_forces: int | None = 16,
        force_norm: float = 25.0,
        force_noise: float = 2.5,
        force_seed: int = 0,
        dt: float = 0.005,
        effort_dt: float = 0.1,
        start_kp: float | None = None,
        start_kd: float | None = None,
        renormalise: bool = False,
        torque_scale: float | list[float] | None = None,
    ):
        name = type(self).__name__
        if n_forces is not None and not (isinstance(n_forces, int) and n_forces >= 1):
            raise ValueError(
                f"{name} option n_forces must be a positive int or None, got {n_forces!r}"
            )
        for key, value in (("force_norm", force_norm), ("force_noise", force_noise)):
            if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} option {key} must be a number >= 0, got {value!r}")
        if not isinstance(renormalise, bool):
            raise ValueError(
                f"{name} option renormalise must be true or false, got {renormalise!r}"
            )
        super().__init__(
            dt=dt,
            effort_dt=effort_dt,
            start_kp=start_kp,
            start_kd=start_kd,
            torque_scale=torque_scale,
        )
        self.renormalise = renormalise
        self.n_forces, self.force_seed = n_forces, int(force_seed)
        self.force_norm, self.force_noise = float(force_norm), float(force_noise)
        self.forces = (
            None
            if n_forces is None
            else self.force_norm * random_directions(n_forces, np.random.default_rng(force_seed))
        )
        self.context_low = np.full(4, -self.force_noise)
        self.context_high = np.full(4, self.force_norm + self.force_noise)

    def sample_contexts(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """``n`` push vectors: one of the fixed forces (or a fresh one) plus the noise
        (scaled back to ``force_norm`` if ``renormalise``)."""
        n = int(n)
        if self.forces is None:
            base = self.force_norm * random_directions(n, rng)
        else:
            base = self.forces[rng.integers(len(self.forces), size=n)]
        pushes = base + rng.uniform(-self.force_noise, self.force_noise, size=(n, 4))
        if self.renormalise:
            norm = np.linalg.norm(pushes, axis=1, keepdims=True)
            pushes = self.force_norm * pushes / np.maximum(norm, 1e-12)
        return pushes

    def pushes(self, context: np.ndarray):
        return [
            (body, point, (float(f), 0.0, 0.0))
            for (body, point), f in zip(PUSH_POINTS, context, strict=True)
        ]
