"""Retargeting error metrics with the paper's definitions (§10.2, Table gmr_baseline).

Against the transformed human targets the IK solved for (the raw file's ``targets``), per frame:

* ground-referenced position error  ``‖p_link − p*_link‖``;
* ground-referenced rotation error  ``∠(R_linkᵀ R*_link) = ‖log(R_linkᵀ R*_link)‖`` (degrees);
* shoulder-relative position error  ``‖(p_j − p_shoulder) − (p*_j − p*_shoulder)‖`` for elbow, wrist.

Per motion each category is the mean over its frames and links (torso over the torso links, shoulder
over both shoulders, elbow/wrist over both sides); a set of motions is then macro-averaged: each
motion contributes its own mean, and mean / std / range are over the per-motion means.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from r1opt.errors import R1optError
from r1opt.eval.config import EvalConfig
from r1opt.human.skeleton import wxyz_to_matrices
from r1opt.io.errors import ContractError, require
from r1opt.io.raw import RawMotion
from r1opt.kinematics.robot import RobotModel

#: metric name -> unit, in the order of the paper's table
METRICS: dict[str, str] = {
    "torso_ground_pos": "m", "torso_ground_rot": "deg",
    "shoulder_ground_pos": "m", "shoulder_ground_rot": "deg",
    "elbow_shoulder_pos": "m", "elbow_ground_rot": "deg",
    "wrist_shoulder_pos": "m", "wrist_ground_rot": "deg",
}


@dataclass(frozen=True)
class LinkTrajectories:
    """Robot link poses and their targets over a clip: positions (T, L, 3), rotations (T, L, 3, 3)."""

    link_names: tuple[str, ...]
    robot_pos: np.ndarray
    robot_rot: np.ndarray
    target_pos: np.ndarray
    target_rot: np.ndarray

    def column(self, link: str) -> int:
        return self.link_names.index(link)


def link_trajectories(raw: RawMotion, robot: RobotModel) -> LinkTrajectories:
    """FK of every target link of ``raw`` at every frame, next to its targets."""
    if raw.targets is None:
        raise ContractError("raw motion has no 'targets': metrics need the targets the IK solved for")
    links = raw.targets.link_names
    T, L = raw.num_frames, len(links)
    pos, rot = np.empty((T, L, 3)), np.empty((T, L, 3, 3))
    for t in range(T):
        robot.update(robot.configuration(raw.base_pose[t], raw.joint_pos[t]))
        for k, link in enumerate(links):
            M = robot.frame_placement(link)
            pos[t, k], rot[t, k] = M.translation, M.rotation
    poses = raw.targets.poses
    target_rot = wxyz_to_matrices(poses[..., 3:])
    return LinkTrajectories(links, pos, rot, poses[..., :3], target_rot)


def with_targets(raw: RawMotion, source: RawMotion, start: int, name: str) -> RawMotion:
    """``raw`` scored against ``source``'s IK targets, frames ``start .. start + T − 1`` (same rate): how another
    retargeter's output of the same clip (GMR's pickle, which has none) is compared with ours."""
    T = raw.num_frames
    require(source.targets is not None, name, "targets", "the IK targets of an r1opt raw file", "none")
    require(abs(source.fps - raw.fps) <= 1e-9 and 0 <= start <= source.num_frames - T, name, "targets",
            f"frames {start}..{start + T - 1} at {raw.fps:g} fps", f"{source.num_frames} frames at {source.fps:g} fps")
    targets = dataclasses.replace(source.targets, poses=source.targets.poses[start:start + T])
    return dataclasses.replace(raw, targets=targets)


def register_planar(traj: LinkTrajectories) -> LinkTrajectories:
    """The robot trajectory moved by the planar rigid motion (yaw θ about z, then shift t) that best fits its link
    positions to the targets in the floor plane (2-D Kabsch over all frames and links)::

        θ = atan2(Σ a × b, Σ a · b),  a = p_xy − p̄_xy,  b = p*_xy − p̄*_xy;   t = p̄*_xy − R(θ) p̄_xy

    For files whose world frames differ by a planar offset (GMR keeps the capture's world, r1opt centres it).
    """
    a = traj.robot_pos[..., :2].reshape(-1, 2)
    b = traj.target_pos[..., :2].reshape(-1, 2)
    a_mean, b_mean = a.mean(axis=0), b.mean(axis=0)
    a, b = a - a_mean, b - b_mean
    theta = np.arctan2(np.sum(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]), np.sum(a * b))
    R = Rotation.from_rotvec([0.0, 0.0, theta]).as_matrix()
    shift = np.zeros(3)
    shift[:2] = b_mean - R[:2, :2] @ a_mean
    return dataclasses.replace(traj, robot_pos=traj.robot_pos @ R.T + shift, robot_rot=R @ traj.robot_rot)


def rotation_error_deg(R: np.ndarray, R_target: np.ndarray) -> np.ndarray:
    """Angle of ``Rᵀ R*`` in degrees, elementwise over leading axes."""
    rel = np.einsum("...ji,...jk->...ik", R, R_target)
    return np.degrees(Rotation.from_matrix(rel.reshape(-1, 3, 3)).magnitude()).reshape(R.shape[:-2])


def shoulder_relative_errors(traj: LinkTrajectories, shoulders: list[str], links: list[str]) -> np.ndarray:
    """(T, sides) ``‖(p_j − p_shoulder) − (p*_j − p*_shoulder)‖`` of ``links`` (sides ordered as ``shoulders``)."""
    s, c = [traj.column(link) for link in shoulders], [traj.column(link) for link in links]
    d_robot = traj.robot_pos[:, c] - traj.robot_pos[:, s]
    d_target = traj.target_pos[:, c] - traj.target_pos[:, s]
    return np.linalg.norm(d_robot - d_target, axis=-1)


def motion_metrics(traj: LinkTrajectories, cfg: EvalConfig) -> dict[str, float]:
    """The eight per-motion category means of :data:`METRICS`."""
    def cols(links):
        return [traj.column(link) for link in links]
    pos_err = np.linalg.norm(traj.robot_pos - traj.target_pos, axis=-1)  # (T, L)
    rot_err = rotation_error_deg(traj.robot_rot, traj.target_rot)  # (T, L)
    shoulders = cols(cfg.shoulder_links)
    def shoulder_relative(links):
        return float(shoulder_relative_errors(traj, cfg.shoulder_links, links).mean())
    return {
        "torso_ground_pos": float(pos_err[:, cols(cfg.torso_links)].mean()),
        "torso_ground_rot": float(rot_err[:, cols(cfg.torso_links)].mean()),
        "shoulder_ground_pos": float(pos_err[:, shoulders].mean()),
        "shoulder_ground_rot": float(rot_err[:, shoulders].mean()),
        "elbow_shoulder_pos": shoulder_relative(cfg.elbow_links),
        "elbow_ground_rot": float(rot_err[:, cols(cfg.elbow_links)].mean()),
        "wrist_shoulder_pos": shoulder_relative(cfg.wrist_links),
        "wrist_ground_rot": float(rot_err[:, cols(cfg.wrist_links)].mean()),
    }


@dataclass(frozen=True)
class MetricSummary:
    """Macro-average of one metric over motions."""

    name: str
    unit: str
    mean: float
    std: float
    low: float
    high: float


def macro_average(per_motion: list[dict[str, float]]) -> list[MetricSummary]:
    """Mean, population std and range over the per-motion means (each motion weighs the same)."""
    if not per_motion:
        raise R1optError("no motions to average")
    out = []
    for name, unit in METRICS.items():
        values = np.array([m[name] for m in per_motion])
        out.append(MetricSummary(name, unit, float(values.mean()), float(values.std()), float(values.min()),
                                 float(values.max())))
    return out
