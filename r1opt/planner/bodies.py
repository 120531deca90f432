"""World-frame body states of the full R1 Pro along a reference (forward kinematics of the project's MJCF).

The reference's ``body_*_w`` are the states BeyondMimic-style trackers compare the simulated robot with,
so they are computed on the model the simulation runs: the project's MJCF, whose every body agrees with
the Pinocchio model of the URDF (``tests/test_model_mujoco.py``; ``tests/test_reference.py`` checks
these states against Pinocchio's frame queries). Per frame the planar base ``(x, y, ψ)`` and its world
rates ``(ẋ, ẏ, ψ̇)`` become the free joint's

    qpos = (x, y, 0, cos ψ/2, 0, 0, sin ψ/2),     qvel = (ẋ, ẏ, 0, 0, 0, ψ̇)

(wxyz; the free joint's angular velocity is in its body frame, ``(0, 0, ψ̇)`` for a yaw-only base), the
24 active joints go to their named hinges, grippers stay at ``qpos0``. One ``mj_kinematics`` +
``mj_comPos`` + ``mj_comVel`` per frame gives every body's position ``p``, orientation (wxyz) and
``cvel = (ω, v_c)``, the spatial velocity at its tree's centre of mass ``c``; vectorised over the clip,
the velocity of the body origin (``LOCAL_WORLD_ALIGNED``) is

    ṗ = v_c + ω × (p − c),     ω_w = ω.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from r1opt.kinematics import ACTIVE_JOINTS, ROLL_JOINTS, RobotModel
from r1opt.kinematics.mujoco_model import PlanarBaseStates, load_mujoco_model


@dataclass(frozen=True)
class BodyStates:
    """Per-frame world states of named links: positions (T, B, 3), wxyz quaternions (T, B, 4), velocities."""

    names: tuple[str, ...]
    pos_w: np.ndarray
    quat_w: np.ndarray
    lin_vel_w: np.ndarray
    ang_vel_w: np.ndarray


def full_model_state(robot: RobotModel, base_pose: np.ndarray, base_rate: np.ndarray,
                     joint_pos: np.ndarray, joint_vel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(T, nq) and (T, nv) of the full Pinocchio model from base pose/rates (T, 3) and active joints (T, 24)."""
    T = len(base_pose)
    rolling = np.isin(ACTIVE_JOINTS, ROLL_JOINTS)
    q_index = np.array([robot.joint_q_index(name) for name in ACTIVE_JOINTS])
    v_index = np.array([robot.joint_v_index(name) for name in ACTIVE_JOINTS])
    q = np.tile(robot.neutral(), (T, 1))
    q[:, :3] = base_pose
    q[:, q_index[~rolling]] = joint_pos[:, ~rolling]
    q[:, q_index[rolling]] = np.cos(joint_pos[:, rolling])
    q[:, q_index[rolling] + 1] = np.sin(joint_pos[:, rolling])
    v = np.zeros((T, robot.nv))
    v[:, :3] = base_rate
    v[:, v_index] = joint_vel
    return q, v


class BodyKinematics:
    """FK of named links of one MJCF, frame by frame in MuJoCo, velocities vectorised over the clip."""

    def __init__(self, model: mujoco.MjModel, names: tuple[str, ...]):
        self.model, self.data, self.names = model, mujoco.MjData(model), tuple(names)
        self.body = np.array([model.body(name).id for name in self.names])
        self.root = model.body_rootid[self.body]
        self.mujoco_states = PlanarBaseStates(model)

    @classmethod
    def from_mjcf(cls, mjcf: str | Path, names: tuple[str, ...]) -> "BodyKinematics":
        return cls(load_mujoco_model(mjcf), names)

    def states(self, base_pose: np.ndarray, base_rate: np.ndarray, joint_pos: np.ndarray,
               joint_vel: np.ndarray) -> BodyStates:
        """:class:`BodyStates` of the links along (T, 3) base poses / world rates and (T, 24) active joints."""
        model, data = self.model, self.data
        qpos = self.mujoco_states.qpos(base_pose, joint_pos)
        qvel = self.mujoco_states.qvel(base_rate, joint_vel)
        T = len(qpos)
        pos, quat = np.empty((T, model.nbody, 3)), np.empty((T, model.nbody, 4))
        cvel, com = np.empty((T, model.nbody, 6)), np.empty((T, model.nbody, 3))
        # MjData's arrays are views, fetched once: each attribute access builds a new one
        data_qpos, data_qvel, xpos, xquat, data_cvel, subtree_com = (
            data.qpos, data.qvel, data.xpos, data.xquat, data.cvel, data.subtree_com)
        for t in range(T):
            data_qpos[:], data_qvel[:] = qpos[t], qvel[t]
            mujoco.mj_kinematics(model, data)
            mujoco.mj_comPos(model, data)
            mujoco.mj_comVel(model, data)
            pos[t], quat[t], cvel[t], com[t] = xpos, xquat, data_cvel, subtree_com
        p, ang, lin = pos[:, self.body], cvel[:, self.body, :3], cvel[:, self.body, 3:]
        r = p - com[:, self.root]
        lin = lin + np.stack([ang[..., 1] * r[..., 2] - ang[..., 2] * r[..., 1],
                              ang[..., 2] * r[..., 0] - ang[..., 0] * r[..., 2],
                              ang[..., 0] * r[..., 1] - ang[..., 1] * r[..., 0]], axis=-1)  # + ω × (p − c)
        return BodyStates(self.names, p, quat[:, self.body], lin, ang)
