"""Reading the R1 Pro's state out of an ``MjData``: planar base pose and twist, tilt, body joints, wheel forces."""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import ModuleType

import mujoco
import numpy as np

from r1opt.feasibility.collision import RobotContacts
from r1opt.feasibility.mujoco_state import MujocoStates
from r1opt.kinematics import ACTIVE_JOINTS, WHEEL_LINKS
from r1opt.kinematics.planar import clamp, to_heading_frame, wrap_angle


def base_motion(trig: ModuleType, w, x, y, z, velocity_x, velocity_y, near_yaw):
    """Planar motion and attitude of the base from its free joint's quaternion ``(w, x, y, z)`` and world planar
    velocity, on floats (``trig=math``) or tensors of any shape (``trig=torch``):

    * heading ``ψ = atan2(2 (w z + x y), 1 − 2 (y² + z²))``, unwrapped to within π of ``near_yaw``;
    * the velocity in the heading frame, ``R(ψ)ᵀ v``;
    * gravity in the base frame, ``Rᵀ (0, 0, −1) = −(2 (x z − w y), 2 (y z + w x), 1 − 2 (x² + y²))``;
    * tilt, the angle between the base's z-axis and the vertical, ``acos(−g_z)``.

    Returns ``(ψ, v_x, v_y, (g_x, g_y, g_z), tilt)``.
    """
    yaw = trig.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    yaw = near_yaw + wrap_angle(yaw - near_yaw)
    vx, vy = to_heading_frame(yaw, velocity_x, velocity_y, trig)
    up = 1.0 - 2.0 * (x * x + y * y)
    gravity = (-2.0 * (x * z - w * y), -2.0 * (y * z + w * x), -up)
    return yaw, vx, vy, gravity, trig.acos(clamp(up, -1.0, 1.0))


@dataclass(frozen=True)
class BaseReading:
    """Planar pose (x, y, ψ) with ψ continuous near a given yaw, base-frame twist (v_x, v_y, ω), tilt (rad) and the
    gravity direction in the base frame (3,)."""

    pose: np.ndarray
    twist: np.ndarray
    tilt: float
    gravity: np.ndarray


class RobotSensors:
    """Index maps of one MjModel (free base, 24 active joints, actuators, wheel geoms) and the readings built on
    them."""

    def __init__(self, model: mujoco.MjModel):
        self.model = model
        states = MujocoStates(model)
        self.states = states
        self.base_qpos, self.base_dof = states.base_qpos, states.base_dof
        self.joint_qpos, self.joint_dof = states.joint_qpos, states.joint_dof  # ACTIVE_JOINTS order
        self.actuator = np.array([model.actuator(name).id for name in ACTIVE_JOINTS])
        self.contacts = RobotContacts(model)
        wheel_of_geom = np.full(model.ngeom, -1)  # the wheel (0-2) a geom belongs to, -1: not a wheel
        for i, name in enumerate(WHEEL_LINKS):
            wheel_of_geom[model.geom_bodyid == model.body(name).id] = i
        self.wheel_of_geom = wheel_of_geom.tolist()
        self._force = np.zeros(6)

    def base(self, data: mujoco.MjData, near_yaw: float) -> BaseReading:
        """The base reading (:func:`base_motion` on floats); ψ is the measured heading unwrapped to within π of
        ``near_yaw``. Everything comes from the current ``qpos`` / ``qvel`` (``xmat`` still holds the pose before
        the last ``mj_step``)."""
        b, d = self.base_qpos, self.base_dof
        yaw, vx, vy, gravity, tilt = base_motion(math, *data.qpos[b + 3 : b + 7].tolist(), float(data.qvel[d]),
                                                 float(data.qvel[d + 1]), near_yaw)
        return BaseReading(np.array([data.qpos[b], data.qpos[b + 1], yaw]), np.array([vx, vy, data.qvel[d + 5]]),
                           tilt, np.array(gravity))

    def floor_contacts(self, data: mujoco.MjData) -> tuple[np.ndarray, float]:
        """(3,) norm of the floor's contact force on each wheel (N), summed over its contacts, and the deepest floor
        penetration by any other robot geom (m, ≥ 0): :meth:`~r1opt.feasibility.collision.RobotContacts.classify`'s
        ground contacts, the :class:`~r1opt.feasibility.fall.FallTest` input (BeyondMimic's termination on an
        undesired contact). A loop on Python ints: a step has a handful of contacts, too few for numpy to pay."""
        force, depth, floor = [0.0, 0.0, 0.0], 0.0, self.contacts.floor
        for i, (a, b) in enumerate(data.contact.geom[: data.ncon].tolist()):
            if floor != a and floor != b:
                continue  # a self-collision
            wheel = self.wheel_of_geom[b if a == floor else a]
            if wheel < 0:  # ground contact of another geom
                depth = max(depth, -float(data.contact.dist[i]))
                continue
            mujoco.mj_contactForce(self.model, data, i, self._force)
            fx, fy, fz = self._force[:3].tolist()
            force[wheel] += math.sqrt(fx * fx + fy * fy + fz * fz)
        return np.array(force), depth

    def set_state(self, data: mujoco.MjData, qpos: np.ndarray, qvel: np.ndarray) -> None:
        """Reset ``data`` to a state (e.g. a reference frame's row) and run ``mj_forward``."""
        self.states.set_state(data, qpos, qvel)
