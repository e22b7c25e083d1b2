"""The Cannon toy task of Section 5 (Neumann 2011).

A 1 kg point mass leaves the ground at launch angle ``alpha`` in ``[0, pi/2]`` with speed
``v`` in ``[0, 10]`` m/s. Gravity (9.81 m/s^2) and a constant horizontal wind force ``f``
in ``[0, 1]`` N act on it. The situation is ``s0 = [d, f]`` with the target distance ``d``
in ``[0, 10]`` m; the cost is ``20 * (x_impact - d)^2``, the paper's reward negated.

Decision (the paper does not say which way the wind blows): the wind pushes along the
firing direction (+x). With a head wind the targets near 10 m would be out of reach
(the windless range is ``v^2/g = 10.19`` m), and the paper reports a final distance of
0.08 m, which needs every target to be reachable.

The flight has a closed form: with ``a = f / m``,
``x(t) = v cos(alpha) t + a t^2 / 2`` and ``y(t) = v sin(alpha) t - g t^2 / 2``, so the
ball is back at height 0 at ``T = 2 v sin(alpha) / g`` and lands at ``x(T)``. There are
in general two angles that hit the same target (a flat and a steep shot): the cost is
multi-modal in the action.
"""

from __future__ import annotations

import numpy as np

from plants.base import EvaluationResult, check_batch

GRAVITY = 9.81
MASS = 1.0


class Cannon:
    """Hit a target at distance ``d`` under a wind ``f``; ``params = [alpha, v]`` in [0, 1]."""

    context_dim = 2
    param_dim = 2
    context_names = ("distance", "wind")
    param_names = ("angle", "speed")

    def __init__(
        self,
        max_distance: float = 10.0,
        max_wind: float = 1.0,
        max_angle: float = np.pi / 2,
        max_speed: float = 10.0,
        cost_scale: float = 20.0,
    ):
        for key, value in {
            "max_distance": max_distance,
            "max_wind": max_wind,
            "max_angle": max_angle,
            "max_speed": max_speed,
            "cost_scale": cost_scale,
        }.items():
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"Cannon option {key} must be a positive number, got {value!r}")
        self.max_distance = float(max_distance)
        self.max_wind = float(max_wind)
        self.max_angle = float(max_angle)
        self.max_speed = float(max_speed)
        self.cost_scale = float(cost_scale)
        self.context_low = np.zeros(2)
        self.context_high = np.array([self.max_distance, self.max_wind])

    def sample_contexts(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """``n`` situations ``[d, f]`` drawn uniformly from the box."""
        return rng.uniform(self.context_low, self.context_high, size=(int(n), 2))

    def unscale(self, params: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Map params in [0, 1] to (angle [rad], speed [m/s])."""
        params = np.atleast_2d(params)
        return params[:, 0] * self.max_angle, params[:, 1] * self.max_speed

    def impact_position(self, contexts, params) -> np.ndarray:
        """Closed-form landing position ``x(T)`` of each shot, shape ``(n,)``."""
        contexts, params = check_batch(contexts, params, 2, 2)
        alpha, v = self.unscale(params)
        accel = contexts[:, 1] / MASS
        t_land = 2.0 * v * np.sin(alpha) / GRAVITY
        return v * np.cos(alpha) * t_land + 0.5 * accel * t_land**2

    def evaluate(self, contexts, params) -> EvaluationResult:
        """Cost ``20 (x_impact - d)^2`` and the miss ``|x_impact - d|`` as ``distance``."""
        contexts, params = check_batch(contexts, params, 2, 2)
        miss = self.impact_position(contexts, params) - contexts[:, 0]
        return EvaluationResult(
            cost=self.cost_scale * miss**2,
            metrics={"distance": np.abs(miss)},
        )
