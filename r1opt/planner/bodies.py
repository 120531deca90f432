"""World-frame body states of the full R1 Pro model along a reference (forward kinematics in Pinocchio).

For each frame, ``q`` and ``v`` of the full model are assembled from the planar base (``x, y, ψ``
and world rates ``ẋ, ẏ, ψ̇``, which are the base joint's own ``q`` and ``v``) and the 24 active
joints; Pinocchio's first-order FK gives each link's placement ``oMf`` and its
``LOCAL_WORLD_ALIGNED`` spatial velocity, i.e. the world-frame linear velocity of the link origin and
the world-frame angular velocity (the BeyondMimic ``body_*_w`` quantities).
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
    """FK of the full model at each (q_t, v_t) for the links ``names``."""
    model, data = robot.model, robot.data
    ids = [robot.frame_id(name) for name in names]
    T, B = len(q), len(ids)
    pos, rot = np.empty((T, B, 3)), np.empty((T, B, 3, 3))
    velocity = np.empty((T, B, 6))
    for t in range(T):
        pin.forwardKinematics(model, data, q[t], v[t])
        pin.updateFramePlacements(model, data)
        for b, fid in enumerate(ids):
            placement = data.oMf[fid]
            pos[t, b], rot[t, b] = placement.translation, placement.rotation
            velocity[t, b] = pin.getFrameVelocity(model, data, fid, pin.LOCAL_WORLD_ALIGNED).vector
    xyzw = Rotation.from_matrix(rot.reshape(-1, 3, 3)).as_quat().reshape(T, B, 4)
    return BodyStates(tuple(names), pos, xyzw[..., [3, 0, 1, 2]], velocity[..., :3], velocity[..., 3:])
