"""The raw ``.pkl`` contract written by ``r1opt.retarget`` (``DESIGN.md``).

A pickled dict of plain data and numpy arrays:

``version`` (``"r1opt.raw/1"``), ``fps``, ``base_pose (T,3)`` [x, y, yaw], ``joint_names (18)``,
``joint_pos (T,18)``, ``source`` (dict), ``meta`` (dict), and optionally ``targets``:
``{"link_names": (L,), "poses": (T,L,7) position + wxyz}`` — the per-frame targets the IK solved for.

:func:`load_raw` also reads GMR's robot-motion pickle of the R1 Pro (:mod:`r1opt.io.gmr`), so that GMR's own
output can be planned, screened and compared with ours.
"""

from __future__ import annotations

import pickle
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from r1opt.io.atomic import atomic_write_bytes
from r1opt.io.errors import ContractError, require
from r1opt.io.gmr import is_gmr_motion, parse_gmr
from r1opt.io.pickles import safe_loads
from r1opt.kinematics.joints import BODY_JOINTS

RAW_VERSION = "r1opt.raw/1"


@dataclass(frozen=True)
class RawTargets:
    """Per-frame IK targets: link names (L) and poses (T, L, 7) = position (3) + wxyz quaternion (4)."""

    link_names: tuple[str, ...]
    poses: np.ndarray


@dataclass(frozen=True)
class RawMotion:
    """A retargeted clip: planar base pose and 18 body joints per frame."""

    fps: float
    base_pose: np.ndarray  # (T, 3)
    joint_pos: np.ndarray  # (T, 18), order BODY_JOINTS
    source: dict = field(default_factory=dict)
    meta: dict = field(default_factory=dict)
    targets: RawTargets | None = None
    joint_names: tuple[str, ...] = BODY_JOINTS

    @property
    def num_frames(self) -> int:
        return self.base_pose.shape[0]

    def to_dict(self) -> dict:
        data = {
            "version": RAW_VERSION, "fps": float(self.fps), "base_pose": self.base_pose,
            "joint_names": list(self.joint_names), "joint_pos": self.joint_pos,
            "source": self.source, "meta": self.meta,
        }
        if self.targets is not None:
            data["targets"] = {"link_names": list(self.targets.link_names), "poses": self.targets.poses}
        return data


def validate_raw(data: dict, path: Path | str = "<raw>") -> RawMotion:
    """Check a raw dict against the contract and build the :class:`RawMotion`."""
    require(isinstance(data, dict), path, "<root>", "a dict", type(data).__name__)
    for key in ("version", "fps", "base_pose", "joint_names", "joint_pos"):
        require(key in data, path, key, "present", "missing")
    require(data["version"] == RAW_VERSION, path, "version", repr(RAW_VERSION), repr(data["version"]))
    fps = data["fps"]
    require(isinstance(fps, (int, float)) and np.isfinite(fps) and fps > 0, path, "fps", "a positive number", fps)
    base = np.asarray(data["base_pose"], dtype=float)
    require(base.ndim == 2 and base.shape[1] == 3 and base.shape[0] >= 1, path, "base_pose", "shape (T>=1, 3)",
             base.shape)
    T = base.shape[0]
    names = tuple(data["joint_names"])
    require(names == BODY_JOINTS, path, "joint_names", f"the 18 body joints {BODY_JOINTS}", names)
    joints = np.asarray(data["joint_pos"], dtype=float)
    require(joints.shape == (T, 18), path, "joint_pos", f"shape ({T}, 18)", joints.shape)
    for key, arr in (("base_pose", base), ("joint_pos", joints)):
        require(bool(np.isfinite(arr).all()), path, key, "finite values", "NaN or inf")
    targets = None
    if data.get("targets") is not None:
        t = data["targets"]
        require(isinstance(t, dict) and "link_names" in t and "poses" in t, path, "targets",
                 "a dict with link_names and poses", type(t).__name__)
        poses = np.asarray(t["poses"], dtype=float)
        L = len(t["link_names"])
        require(poses.shape == (T, L, 7), path, "targets.poses", f"shape ({T}, {L}, 7)", poses.shape)
        targets = RawTargets(tuple(t["link_names"]), poses)
    return RawMotion(float(fps), base, joints, dict(data.get("source", {})), dict(data.get("meta", {})), targets)


def meta_summary(meta: dict) -> dict:
    """A raw ``meta`` without its per-frame arrays (``per_frame``: gate, task errors, iterations, …;
    ``trajectory.source_frames``): what a reference repeats of its raw clip as ``meta.raw_meta``. The arrays stay in
    the raw file, which the reference names (``meta.raw_file``): stored once, not in both (they were ≈ 23 % of a
    reference's bytes, as JSON in its 4-byte-per-character ``meta`` string)."""
    summary = {key: value for key, value in meta.items() if key != "per_frame"}
    if isinstance(summary.get("trajectory"), dict):
        summary["trajectory"] = {k: v for k, v in summary["trajectory"].items() if k != "source_frames"}
    return summary


def save_raw(path: str | Path, raw: RawMotion) -> None:
    """Write the raw contract atomically."""
    validate_raw(raw.to_dict(), path)
    atomic_write_bytes(path, pickle.dumps(raw.to_dict(), protocol=pickle.HIGHEST_PROTOCOL))


def from_gmr(data: dict, path: Path | str) -> RawMotion:
    """A GMR robot-motion dict of the R1 Pro as a raw motion: its base pose and body joints (wheels dropped)."""
    gmr = parse_gmr(data, path)
    return RawMotion(gmr.fps, gmr.base_pose, gmr.body_pos, source={"format": "gmr", "path": str(path)})


def load_raw(path: str | Path) -> RawMotion:
    """Read a raw ``.pkl`` (or a GMR robot-motion ``.pkl`` of the R1 Pro) with the restricted unpickler and
    validate it."""
    path = Path(path)
    try:
        data = safe_loads(path.read_bytes())
    except FileNotFoundError:
        raise ContractError(f"{path}: file not found") from None
    except Exception as exc:  # any unpickling failure is a contract failure of this file
        raise ContractError(f"{path}: not a readable raw pickle ({type(exc).__name__}: {exc})") from None
    return from_gmr(data, path) if is_gmr_motion(data) else validate_raw(data, path)
