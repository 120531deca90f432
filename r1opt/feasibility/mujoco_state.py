"""Reference frames as MuJoCo states of the project's MJCF (free base ``floating_base`` + named hinges).

The planar base ``(x, y, ψ)`` sits on the floor: ``qpos[base] = (x, y, 0, cos ψ/2, 0, 0, sin ψ/2)``
(wxyz), the 24 active joints go to their named hinges, grippers stay closed at 0. Velocities: the free
joint takes the world linear velocity ``(ẋ, ẏ, 0)`` and the body-frame angular velocity ``(0, 0, ψ̇)``.
"""

from __future__ import annotations

import mujoco
import numpy as np

from r1opt.io import Reference
from r1opt.kinematics import ACTIVE_JOINTS
from r1opt.planner.twist import world_velocity

BASE_JOINT = "floating_base"


class MujocoStates:
    """Vectorised map from a :class:`Reference` to ``qpos`` (T, nq) / ``qvel`` (T, nv) of one MjModel."""

    def __init__(self, model: mujoco.MjModel):
        self.model = model
        base = model.joint(BASE_JOINT)
        self.base_qpos = int(base.qposadr[0])
        self.base_dof = int(base.dofadr[0])
        self.joint_qpos = np.array([model.joint(name).qposadr[0] for name in ACTIVE_JOINTS])
        self.joint_dof = np.array([model.joint(name).dofadr[0] for name in ACTIVE_JOINTS])

    def qpos(self, reference: Reference) -> np.ndarray:
        pose = reference.base_pose
        qpos = np.tile(self.model.qpos0, (len(pose), 1))
        half = 0.5 * pose[:, 2]
        qpos[:, self.base_qpos : self.base_qpos + 7] = np.column_stack(
            [pose[:, 0], pose[:, 1], np.zeros(len(pose)), np.cos(half), np.zeros((len(pose), 2)), np.sin(half)])
        qpos[:, self.joint_qpos] = reference.joint_pos
        return qpos

    def qvel(self, reference: Reference) -> np.ndarray:
        rate = world_velocity(reference.base_pose, reference.base_twist)
        qvel = np.zeros((len(rate), self.model.nv))
        qvel[:, self.base_dof : self.base_dof + 2] = rate[:, :2]
        qvel[:, self.base_dof + 5] = rate[:, 2]
        qvel[:, self.joint_dof] = reference.joint_vel
        return qvel
