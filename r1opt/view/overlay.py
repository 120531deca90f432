"""What is drawn over the robot: the human skeleton and the IK target triads, both indexed by clip time.

* Skeleton: the HumanMotion's joints (as loaded: resampled and planar-centred like the IK input), lifted
  back onto the floor by the centering offset's height, ``x_j + (0, 0, c_z)``, and shifted by a constant
  ``d`` so the human walks beside the robot (the base tracks the pelvis, so the pair stays side by side;
  ``d = 0`` overlays them). Bones join each SMPL-X body joint to its parent.
* Triads: the targets the IK solved for (the raw file's ``targets``; for a reference, rebuilt from the
  human clip with :func:`r1opt.retarget.build_targets`, the same scaling the IK used): position and
  rotation per task link.

Frame of a clip time ``s``: ``k = clip(round(s · fps), 0, T − 1)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from r1opt.human.motion import SMPLX_BODY_JOINTS, HumanMotion
from r1opt.human.skeleton import SMPLX_BODY_PARENTS, wxyz_to_matrices
from r1opt.io.raw import RawTargets
from r1opt.retarget.config import RetargetConfig
from r1opt.retarget.targets import build_targets


def frame_at(clip_time: float, fps: float, num_frames: int) -> int:
    """Nearest frame of a sequence sampled at ``fps`` to ``clip_time`` seconds, clamped to the sequence."""
    return int(np.clip(np.rint(clip_time * fps), 0, num_frames - 1))


def skeleton_bones(joint_names: tuple[str, ...]) -> np.ndarray:
    """(B, 2) column pairs (parent, child) of the SMPL-X body tree among ``joint_names``."""
    parent_of = {SMPLX_BODY_JOINTS[j]: SMPLX_BODY_JOINTS[p] for j, p in enumerate(SMPLX_BODY_PARENTS) if p >= 0}
    column = {name: i for i, name in enumerate(joint_names)}
    return np.array([(column[parent_of[n]], column[n]) for n in joint_names
                     if n in parent_of and parent_of[n] in column], dtype=int).reshape(-1, 2)


@dataclass(frozen=True)
class HumanSkeleton:
    """Joint positions (T, J, 3) in the drawing's world frame, and the bones between them."""

    fps: float
    positions: np.ndarray
    bones: np.ndarray  # (B, 2)
    offset: np.ndarray  # (3,) the constant shift from the IK frame (0: overlaid on the robot)

    def at(self, clip_time: float) -> np.ndarray:
        return self.positions[frame_at(clip_time, self.fps, len(self.positions))]


def human_skeleton(motion: HumanMotion, offset: np.ndarray) -> HumanSkeleton:
    """The skeleton of ``motion`` on the floor (``source.centering_offset`` height added back), moved by ``offset``."""
    lift = np.array([0.0, 0.0, float(motion.source.get("centering_offset", (0.0, 0.0, 0.0))[2])])
    offset = np.asarray(offset, dtype=float)
    return HumanSkeleton(motion.fps, motion.positions + lift + offset, skeleton_bones(motion.joint_names), offset)


@dataclass(frozen=True)
class TargetTriads:
    """Target frames of the task links: positions (T, L, 3), rotation matrices (T, L, 3, 3)."""

    fps: float
    link_names: tuple[str, ...]
    positions: np.ndarray
    rotations: np.ndarray

    def at(self, clip_time: float) -> tuple[np.ndarray, np.ndarray]:
        k = frame_at(clip_time, self.fps, len(self.positions))
        return self.positions[k], self.rotations[k]


def triads_from_raw(targets: RawTargets, fps: float) -> TargetTriads:
    """The raw file's ``targets`` (position + wxyz) as triads."""
    poses = targets.poses
    return TargetTriads(fps, targets.link_names, poses[..., :3], wxyz_to_matrices(poses[..., 3:]))


def triads_from_human(motion: HumanMotion, cfg: RetargetConfig) -> TargetTriads:
    """Targets rebuilt from the human clip with the IK's own scaling (:func:`r1opt.retarget.build_targets`)."""
    targets = build_targets(motion, cfg)
    return TargetTriads(motion.fps, targets.link_names, targets.positions, targets.rotations)
