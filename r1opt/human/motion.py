"""The ``HumanMotion`` contract: what every input format becomes (``DESIGN.md``).

Global joint positions (T, J, 3) in metres and global rotations (T, J, 4) as wxyz quaternions in the
canonical convention (zero pose standing facing +x, z up, left = +y: identity for every joint), with
SMPL-X joint names, the frame rate and the source's identity.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

#: SMPL-X body joints (the first 22 of the 55), in SMPL-X order
SMPLX_BODY_JOINTS: tuple[str, ...] = (
    "pelvis", "left_hip", "right_hip", "spine1", "left_knee", "right_knee", "spine2",
    "left_ankle", "right_ankle", "spine3", "left_foot", "right_foot", "neck", "left_collar",
    "right_collar", "head", "left_shoulder", "right_shoulder", "left_elbow", "right_elbow",
    "left_wrist", "right_wrist",
)


@dataclass(frozen=True)
class HumanMotion:
    """A human clip in world coordinates (z up), ready for retargeting."""

    fps: float
    joint_names: tuple[str, ...]
    positions: np.ndarray  # (T, J, 3) m
    rotations: np.ndarray  # (T, J, 4) wxyz, canonical convention
    source: dict = field(default_factory=dict)  # dataset, subject, action, path, format, original shape …

    def __post_init__(self) -> None:
        T = self.positions.shape[0] if self.positions.ndim == 3 else -1
        J = len(self.joint_names)
        if self.positions.shape != (T, J, 3) or T < 1:
            raise ValueError(f"HumanMotion.positions: expected (T>=1, {J}, 3), got {self.positions.shape}")
        if self.rotations.shape != (T, J, 4):
            raise ValueError(f"HumanMotion.rotations: expected ({T}, {J}, 4), got {self.rotations.shape}")
        if not (np.isfinite(self.fps) and self.fps > 0):
            raise ValueError(f"HumanMotion.fps: expected a positive frame rate, got {self.fps}")

    @cached_property
    def rotation_matrices(self) -> np.ndarray:
        """(T, J, 3, 3) global rotation matrices of ``rotations``, converted once per clip (every stage that
        needs matrices reads these: targets, the squat gate's pelvis tilt, headings)."""
        from r1opt.human.skeleton import wxyz_to_matrices  # skeleton imports SciPy; the contract alone does not
        return wxyz_to_matrices(self.rotations)

    @property
    def num_frames(self) -> int:
        return self.positions.shape[0]

    def index(self, joint: str) -> int:
        """Column of a joint in ``positions`` / ``rotations``."""
        try:
            return self.joint_names.index(joint)
        except ValueError:
            raise KeyError(f"HumanMotion has no joint {joint!r} (has {self.joint_names})") from None
