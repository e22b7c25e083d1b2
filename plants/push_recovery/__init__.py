"""Shared core of the push-recovery robots of Section 5.1 (Neumann 2011).

A planar human, feet welded to the ground, is pushed at ``t = 0`` and must keep its balance
for 5 s. :mod:`plants.two_link` and :mod:`plants.four_link` only say how a context becomes
a set of impulses; everything else lives in this package, a module per part, each with
the decisions the paper leaves open and their reasons:

- :mod:`~plants.push_recovery.spec`: the robot specification read from the model file
  (joints, torque and fall limits, gain and plan ranges, the chain's geometry);
- :mod:`~plants.push_recovery.plan`: the movement plan, an object of its own
  (:class:`ViaPointPlan`: via-points, timing, PD gains) that the plant composes, so that
  another representation can be plugged in (:meth:`PushRecoveryPlant.movement_plan`);
- :mod:`~plants.push_recovery.episode`: the push, the episode's end and its cost (pure);
- :mod:`~plants.push_recovery.simulator`: the Drake diagram and simulator;
- :mod:`~plants.push_recovery.plant`: the plant interface and the LQR reference.
"""

from plants.push_recovery.episode import (
    CHUNK,
    EFFORT_WEIGHT,
    EPISODE_LENGTH,
    FALL_WEIGHT,
    MAX_SPEED,
    Rollout,
    episode_cost,
    fall_index,
)
from plants.push_recovery.plan import (
    DURATION_RANGE,
    ONSET_RANGE,
    MovementPlan,
    ViaPointPlan,
    _log_scale,
    angles_from_unit,
    decode_params,
    param_dim,
    pd_matrix,
    plan_trajectory,
)
from plants.push_recovery.plant import PushRecoveryPlant
from plants.push_recovery.simulator import EpisodeSimulator, add_robot
from plants.push_recovery.spec import (
    MODELS,
    VIP_NS,
    RobotSpec,
    ankle_for_com,
    com_xz,
    load_spec,
)

__all__ = [
    "CHUNK",
    "DURATION_RANGE",
    "EFFORT_WEIGHT",
    "EPISODE_LENGTH",
    "FALL_WEIGHT",
    "MAX_SPEED",
    "MODELS",
    "ONSET_RANGE",
    "VIP_NS",
    "EpisodeSimulator",
    "MovementPlan",
    "PushRecoveryPlant",
    "RobotSpec",
    "Rollout",
    "ViaPointPlan",
    "_log_scale",
    "add_robot",
    "angles_from_unit",
    "ankle_for_com",
    "com_xz",
    "decode_params",
    "episode_cost",
    "fall_index",
    "load_spec",
    "param_dim",
    "pd_matrix",
    "plan_trajectory",
]
