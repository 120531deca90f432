"""Reference frames as MuJoCo states of the project's MJCF (:class:`~r1opt.kinematics.mujoco_model.PlanarBaseStates`:
free base ``floating_base`` on the floor + the 24 active joints; grippers stay closed at 0). The free joint takes
the world linear velocity ``(ẋ, ẏ, 0)`` and the body-frame angular velocity ``(0, 0, ψ̇)`` of the reference twist.
"""

from __future__ import annotations

import numpy as np

from r1opt.io import Reference
from r1opt.kinematics.mujoco_model import PlanarBaseStates
from r1opt.planner.twist import world_velocity


class MujocoStates(PlanarBaseStates):
    """:class:`PlanarBaseStates` of the active joints, read from a :class:`Reference`."""

    def reference_qpos(self, reference: Reference) -> np.ndarray:
        """(T, nq) of every reference frame."""
        return self.qpos(reference.base_pose, reference.joint_pos)

    def reference_qvel(self, reference: Reference) -> np.ndarray:
        """(T, nv) of every reference frame (the base twist turned into world rates)."""
        return self.qvel(world_velocity(reference.base_pose, reference.base_twist), reference.joint_vel)
