"""The 2-link push-recovery robot of Section 5.1 (Neumann 2011, Figure 4, Figure 5a).

Ankle and hip joints (Atkeson & Stephens 2007); masses, lengths and torque limits in
``plants/models/two_link.urdf`` (Winter's anthropometric table, 70 kg, 1.75 m). The
context is the push ``F`` in N s, ``0 <= F <= 25``. Shared machinery (diagram, plan,
episode, cost) is in :mod:`plants.push_recovery`; decisions made here:

Push point: horizontally forward at the top of the trunk link (shoulder height, 1.43 m
    above the ground), a push on the upper back. It mostly flexes the hip (25 N s: ankle
    +0.02, hip +1.59 rad/s), so the trunk pitches forward and the centre of mass follows.
    With the torque limits of the model file, a saturated LQR at the upright posture
    recovers pushes up to 20 N s and falls from 22.5 N s on (tested): the large pushes need
    a strategy. They have one: :mod:`plants.oracle` finds recovering torque trajectories up
    to 28.75 N s (30.6 N s without its safety margins), ``docs/FEASIBILITY.md``.
Contexts: ``force=None`` (default) draws ``F`` uniformly from ``force_range`` (Figure 5a's
    multi-force setup). ``force=25`` fixes it (Figure 4a); ``force_noise=(lo, hi)`` then adds
    a uniform noise (Figure 4b: ``(-2.5, 0)``; the single-force runs of Figure 5a:
    ``(-1.25, 1.25)``). ``context_low``/``high`` is the box the contexts can come from.
Movement plan: 5 via-points -> 19 parameters (see :mod:`plants.push_recovery`).
"""

from __future__ import annotations

import math

import numpy as np

from plants.push_recovery import PushRecoveryPlant, load_spec

# Gain ranges (log-uniform). Lower ends below each joint's gravitational stiffness m g c
# upright (ankle 655, hip 147 N m / rad); upper ends where the explicit PD of the discrete
# plant (see plants.push_recovery) stays stable at dt = 10 ms with a margin:
# Kp dt^2 / I <= 0.25 and Kd dt / I <= 0.5 with each joint's effective inertia upright,
# I = 1 / (M^-1)_jj = (20.6, 2.10) kg m^2 (tested against a 1 ms reference).
# Planned via-points: the centre of mass's horizontal position over the foot in
# [-0.04, 0.11] m (inside the support [-0.05, 0.13] m that the ankle torque limits give,
# with a margin) and the hip in [-0.05, 1.2] rad (inside its fall limits [-0.1, 1.6]).
PLAN_RANGE = [(-0.04, 0.11), (-0.05, 1.2)]
SPEC = load_spec(
    "two_link.urdf",
    kp_range=[(100.0, 10000.0), (30.0, 3000.0)],
    kd_range=[(10.0, 1000.0), (2.0, 100.0)],
    plan_range=PLAN_RANGE,
)
# the shoulder, the top of the trunk segment, in the trunk's frame (from the model file)
PUSH_BODY, PUSH_POINT = "trunk", (0.0, 0.0, SPEC.segment_end("trunk"))


class TwoLinkPushRecovery(PushRecoveryPlant):
    """Keep balance for 5 s after a push ``F`` [N s] at the shoulder; 19 plan parameters."""

    spec = SPEC
    context_dim = 1
    context_names = ("force",)
    n_via = 5
    onset = False

    def __init__(
        self,
        force: float | None = None,
        force_noise: tuple[float, float] = (0.0, 0.0),
        force_range: tuple[float, float] = (0.0, 25.0),
        dt: float = 0.01,
        effort_dt: float = 0.1,
        start_kp: float | None = None,
        start_kd: float | None = None,
        torque_scale: float | list[float] | None = None,
    ):
        lo, hi = _pair("force_range", force_range)
        if not lo <= hi:
            raise ValueError(
                f"TwoLinkPushRecovery option force_range must have lo <= hi, got {force_range!r}"
            )
        nlo, nhi = _pair("force_noise", force_noise)
        if not nlo <= nhi:
            raise ValueError(
                f"TwoLinkPushRecovery option force_noise must have lo <= hi, got {force_noise!r}"
            )
        if force is not None and not (isinstance(force, int | float) and math.isfinite(force)):
            raise ValueError(
                f"TwoLinkPushRecovery option force must be a number or None, got {force!r}"
            )
        super().__init__(
            dt=dt,
            effort_dt=effort_dt,
            start_kp=start_kp,
            start_kd=start_kd,
            torque_scale=torque_scale,
        )
        self.force = None if force is None else float(force)
        self.force_noise = (nlo, nhi)
        self.force_range = (lo, hi)
        centre = (lo, hi) if self.force is None else (self.force, self.force)
        self.context_low = np.array([centre[0] + nlo])
        self.context_high = np.array([centre[1] + nhi])

    def sample_contexts(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """``n`` pushes: ``force`` (or uniform in ``force_range``) plus the uniform noise."""
        n = int(n)
        base = (
            rng.uniform(*self.force_range, size=n) if self.force is None else np.full(n, self.force)
        )
        return (base + rng.uniform(*self.force_noise, size=n))[:, None]

    def pushes(self, context: np.ndarray):
        return [(PUSH_BODY, PUSH_POINT, (float(context[0]), 0.0, 0.0))]


def _pair(name: str, value) -> tuple[float, float]:
    try:
        lo, hi = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(
            f"TwoLinkPushRecovery option {name} must be a pair (lo, hi), got {value!r}"
        ) from None
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise ValueError(f"TwoLinkPushRecovery option {name} must be finite, got {value!r}")
    return lo, hi
