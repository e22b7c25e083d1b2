"""The robot specification of a push-recovery robot, read from its model file.

Joints with their ``vip:torque`` and ``vip:fall`` limits, the gain and plan ranges, and the
planar chain's geometry (for the centre of mass, :func:`com_xz`, and for drawing:
``segments``, ``head``, ``ankle_height``): every number about the robot comes from the URDF
in ``plants/models`` or from the robot's module, once.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

MODELS = Path(__file__).resolve().parent.parent / "models"
VIP_NS = "{https://github.com/vip/plants}"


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
    # For drawing (sweep.render) and the push points, from the same file:
    bodies: tuple[str, ...] = ()  # body j, the child link of joint j
    segments: tuple[tuple[str, float, float], ...] = ()  # (body, z from, z to) of its visual
    head: tuple[str, float, float] | None = None  # (body, z of the centre, radius): a sphere

    @property
    def n(self) -> int:
        return len(self.joints)

    @property
    def ankle_height(self) -> float:
        """Height of the ankle above the ground [m] (the first joint's origin)."""
        return float(self.offset[0])

    def segment_end(self, body: str) -> float:
        """z of the far end of ``body``'s segment in its own frame (the shoulder of a trunk)."""
        return next(z1 for b, _, z1 in self.segments if b == body)


def _drawing(link) -> tuple[tuple[str, float, float] | None, tuple[str, float, float] | None]:
    """The link's segment (its cylinder or box along z) and head (a sphere), if any."""
    name, segment, head = link.get("name"), None, None
    for visual in link.iter("visual"):
        z = float(visual.find("origin").get("xyz").split()[2])
        geometry = visual.find("geometry")
        if geometry.find("cylinder") is not None and segment is None:
            length = float(geometry.find("cylinder").get("length"))
            segment = (name, 0.0, float(np.copysign(length, z)))
        elif geometry.find("box") is not None and segment is None:
            length = float(geometry.find("box").get("size").split()[2])
            segment = (name, 0.0, float(np.copysign(length, z)))
        elif geometry.find("sphere") is not None:
            head = (name, z, float(geometry.find("sphere").get("radius")))
    return segment, head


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
        bodies=tuple(children),
        segments=tuple(d for c in children if (d := _drawing(links[c])[0]) is not None),
        head=next((h for c in children if (h := _drawing(links[c])[1]) is not None), None),
    )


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
