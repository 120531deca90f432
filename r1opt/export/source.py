"""What every export reads: a raw ``.pkl`` or a reference ``.npz`` as one base + joint trajectory."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from r1opt.io.raw import ContractError, load_raw
from r1opt.io.reference import Reference, load_reference
from r1opt.kinematics.joints import BODY_JOINTS, WHEEL_JOINTS


@dataclass(frozen=True)
class ExportMotion:
    """T frames at ``fps``: the planar base (T, 3) [x, y, yaw] and the 24 active joints (T, 24, ``ACTIVE_JOINTS``).

    A raw file has no wheel joints: they are 0 (their default). ``reference`` is the planned file when the
    input was one (formats with body states need it).
    """

    path: Path
    fps: float
    base_pose: np.ndarray
    joint_pos: np.ndarray
    reference: Reference | None = None

    @property
    def body_pos(self) -> np.ndarray:
        return self.joint_pos[:, :len(BODY_JOINTS)]

    @property
    def wheel_pos(self) -> np.ndarray:
        return self.joint_pos[:, len(BODY_JOINTS):]


def load_export_input(path: str | Path) -> ExportMotion:
    """``.pkl`` → :func:`~r1opt.io.load_raw` (r1opt's raw contract or GMR's pickle), ``.npz`` → reference."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".pkl":
        raw = load_raw(path)
        joints = np.hstack([raw.joint_pos, np.zeros((raw.num_frames, len(WHEEL_JOINTS)))])
        return ExportMotion(path, raw.fps, raw.base_pose, joints)
    if suffix == ".npz":
        ref = load_reference(path)
        return ExportMotion(path, ref.fps, ref.base_pose, ref.joint_pos, ref)
    raise ContractError(f"{path}: '<file>': expected a raw .pkl or a reference .npz, got suffix {suffix or '(none)'!r}")
