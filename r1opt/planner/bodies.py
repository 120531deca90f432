"""World-frame body states of the full R1 Pro model along a reference (forward kinematics in Pinocchio).

For each frame, ``q`` and ``v`` of the full model are assembled from the planar base (``x, y, ψ``
and world rates ``ẋ, ẏ, ψ̇``, which are the base joint's own ``q`` and ``v``) and the 24 active
joints. Pinocchio's first-order FK gives every joint's placement ``oMi = (R_j, p_j)`` and its spatial
velocity ``(v_j, ω_j)`` in the joint frame; a link rigidly attached to joint ``j`` at ``(R_f, t_f)``
then has, vectorised over frames and links,

    R = R_j R_f,   p = p_j + R_j t_f,   ṗ = R_j (v_j + ω_j × t_f),   ω = R_j ω_j,

the world-frame (``LOCAL_WORLD_ALIGNED``) quantities BeyondMimic calls ``body_*_w``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from scipy.spatial.transform import Rotation

from r1opt.kinematics import ACTIVE_JOINTS, ROLL_JOINTS, RobotModel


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
    """(T, nq) and (T, nv) of the full model from base pose/rates (T, 3) and active joints (T, 24) in ``ACTIVE_JOINTS`` order."""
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


def body_states(robot: RobotModel, q: np.ndarray, v: np.ndarray, names: tuple[str, ...]) -> BodyStates:
    """FK of the full model at each (q_t, v_t) for the links ``names`` (joint pass per frame, links vectorised)."""
    model, data = robot.model, robot.data
    frames = [model.frames[robot.frame_id(name)] for name in names]
    parent = np.array([frame.parentJoint for frame in frames])
    local_rot = np.array([frame.placement.rotation for frame in frames])
    local_pos = np.array([frame.placement.translation for frame in frames])
    T, J = len(q), model.njoints
    joint_pose, joint_vel = np.empty((T, J, 4, 4)), np.empty((T, J, 6))
    for t in range(T):
        pin.forwardKinematics(model, data, q[t], v[t])
        joint_pose[t] = [placement.homogeneous for placement in data.oMi]
        joint_vel[t] = [motion.vector for motion in data.v]
    pose_j, vel_j = joint_pose[:, parent], joint_vel[:, parent]
    rot_j = pose_j[..., :3, :3]
    rot = rot_j @ local_rot
    pos = pose_j[..., :3, 3] + np.einsum("tbij,bj->tbi", rot_j, local_pos)
    lin = np.einsum("tbij,tbj->tbi", rot_j, vel_j[..., :3] + np.cross(vel_j[..., 3:], local_pos))
    ang = np.einsum("tbij,tbj->tbi", rot_j, vel_j[..., 3:])
    xyzw = Rotation.from_matrix(rot.reshape(-1, 3, 3)).as_quat().reshape(T, len(frames), 4)
    return BodyStates(tuple(names), pos, xyzw[..., [3, 0, 1, 2]], lin, ang)
