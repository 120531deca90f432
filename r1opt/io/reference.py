"""The reference ``.npz`` contract written by ``r1opt.plan`` (``DESIGN.md``), BeyondMimic-compatible.

Keys (T frames, B bodies; quaternions wxyz; world frame z up):

============== =========== ==========================================================
``fps``         (1,)        frames per second (BeyondMimic stores it as a 1-element array)
``joint_names`` (24,) str   ``ACTIVE_JOINTS``: body 18, steer 3, roll 3
``joint_pos``   (T, 24)     rad (rolling joints: integrated angle)
``joint_vel``   (T, 24)     rad/s
``body_names``  (B,) str    links, model order
``body_pos_w``  (T, B, 3)   m
``body_quat_w`` (T, B, 4)   wxyz, unit norm
``body_lin_vel_w`` / ``body_ang_vel_w`` (T, B, 3)   m/s, rad/s
``base_pose``   (T, 3)      x, y (m), continuous yaw (rad)
``base_twist``  (T, 3)      base-frame v_x, v_y (m/s), ω (rad/s)
``steer_angle`` (T, 3)      rad;  ``wheel_rate`` (T, 3) rad/s
``time_scale``  (T,)        ṡ: original-clip seconds per output second (1 = original speed)
``meta``        () str      JSON: ``contract`` (``"r1opt.reference/1"``), code version, config hash,
                            planner, timings, source, time scaling, tracking error, ``raw_meta`` (the raw
                            clip's meta without its per-frame arrays) and, when written beside its raw file,
                            ``raw_file`` (its path from the reference's folder: where those arrays are)
============== =========== ==========================================================

Read with ``allow_pickle=False``: every array is numeric or fixed-width unicode.
"""

from __future__ import annotations

import dataclasses
import io
import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from r1opt.io.atomic import atomic_write_bytes
from r1opt.io.errors import ContractError, require
from r1opt.io.npz import NPZ_READ_ERRORS, open_npz
from r1opt.kinematics.joints import ACTIVE_JOINTS

REFERENCE_VERSION = "r1opt.reference/1"
_PER_FRAME = {  # key -> trailing shape, "B" = number of bodies
    "joint_pos": (24,), "joint_vel": (24,), "body_pos_w": ("B", 3), "body_quat_w": ("B", 4),
    "body_lin_vel_w": ("B", 3), "body_ang_vel_w": ("B", 3), "base_pose": (3,), "base_twist": (3,),
    "steer_angle": (3,), "wheel_rate": (3,), "time_scale": (),
}
KEYS = ("fps", "joint_names", "body_names", *_PER_FRAME, "meta")


@dataclass(frozen=True)
class Reference:
    """A planned reference: what simulation and training replay."""

    fps: float
    joint_pos: np.ndarray
    joint_vel: np.ndarray
    body_names: tuple[str, ...]
    body_pos_w: np.ndarray
    body_quat_w: np.ndarray
    body_lin_vel_w: np.ndarray
    body_ang_vel_w: np.ndarray
    base_pose: np.ndarray
    base_twist: np.ndarray
    steer_angle: np.ndarray
    wheel_rate: np.ndarray
    time_scale: np.ndarray
    meta: dict = field(default_factory=dict)
    joint_names: tuple[str, ...] = ACTIVE_JOINTS

    @property
    def num_frames(self) -> int:
        return self.joint_pos.shape[0]

    def to_arrays(self) -> dict[str, np.ndarray]:
        arrays = {key: np.asarray(getattr(self, key), dtype=float) for key in _PER_FRAME}
        return {
            "fps": np.array([self.fps], dtype=float), "joint_names": np.array(self.joint_names),
            "body_names": np.array(self.body_names), **arrays,
            "meta": np.array(json.dumps({"contract": REFERENCE_VERSION, **self.meta}, sort_keys=True,
                                        default=json_value)),
        }


def json_value(value):
    """``json.dumps`` default: numpy arrays and scalars (e.g. per-frame errors in a ``meta``) as JSON lists / numbers,
    paths as strings; anything else is an error rather than a silent ``str``."""
    if isinstance(value, (np.ndarray, np.generic)):
        return value.tolist()
    if isinstance(value, Path):
        return str(value)
    raise TypeError(f"meta value of type {type(value).__name__} is not JSON serialisable")


def validate_reference(arrays, path: Path | str = "<reference>") -> Reference:
    """Check a mapping of arrays (``np.load``'s result or :meth:`Reference.to_arrays`); build the :class:`Reference`."""
    for key in KEYS:
        require(key in arrays, path, key, "present", "missing")
    try:
        meta = json.loads(str(arrays["meta"][()]))
    except (json.JSONDecodeError, TypeError, ValueError) as exc:
        raise ContractError(f"{path}: key 'meta': expected a JSON string, got {exc}") from None
    require(isinstance(meta, dict) and meta.get("contract") == REFERENCE_VERSION, path, "meta.contract",
             repr(REFERENCE_VERSION), repr(meta.get("contract") if isinstance(meta, dict) else meta))
    fps = np.asarray(arrays["fps"], dtype=float).ravel()
    require(fps.shape == (1,) and np.isfinite(fps[0]) and fps[0] > 0, path, "fps", "one positive number", fps)
    names = tuple(str(n) for n in np.asarray(arrays["joint_names"]).ravel())
    require(names == ACTIVE_JOINTS, path, "joint_names", f"the 24 active joints {ACTIVE_JOINTS}", names)
    bodies = tuple(str(n) for n in np.asarray(arrays["body_names"]).ravel())
    require(len(bodies) > 0, path, "body_names", "at least one body", bodies)
    T = np.asarray(arrays["joint_pos"]).shape[0] if np.asarray(arrays["joint_pos"]).ndim else 0
    require(T >= 1, path, "joint_pos", "shape (T>=1, 24)", np.asarray(arrays["joint_pos"]).shape)
    values = {}
    for key, trailing in _PER_FRAME.items():
        arr = np.asarray(arrays[key])
        shape = (T, *(len(bodies) if d == "B" else d for d in trailing))
        require(arr.shape == shape and arr.dtype.kind == "f", path, key, f"float array of shape {shape}",
                 f"{arr.dtype} {arr.shape}")
        require(bool(np.isfinite(arr).all()), path, key, "finite values", "NaN or inf")
        values[key] = arr
    norms = np.linalg.norm(values["body_quat_w"], axis=-1)
    require(bool(np.all(np.abs(norms - 1.0) < 1e-6)), path, "body_quat_w", "unit wxyz quaternions",
             f"norms in [{norms.min():.6g}, {norms.max():.6g}]")
    meta.pop("contract")
    return Reference(fps=float(fps[0]), body_names=bodies, meta=meta, **values)


def save_reference(path: str | Path, reference: Reference, raw_file: str | Path | None = None) -> None:
    """Validate and write the reference ``.npz`` atomically (uncompressed, ``allow_pickle``-free). ``raw_file``: the
    raw ``.pkl`` it was planned from, recorded as ``meta.raw_file`` relative to the reference's folder (the raw
    clip's per-frame arrays are there, not repeated in ``meta.raw_meta``)."""
    if raw_file is not None:
        relative = Path(os.path.relpath(Path(raw_file).resolve(), Path(path).resolve().parent)).as_posix()
        reference = dataclasses.replace(reference, meta={**reference.meta, "raw_file": relative})
    arrays = reference.to_arrays()
    validate_reference(arrays, path)
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    atomic_write_bytes(path, buffer.getvalue())


def load_reference(path: str | Path) -> Reference:
    """Read a reference ``.npz`` with ``allow_pickle=False`` and validate it."""
    path = Path(path)
    try:
        with open_npz(path) as data:
            arrays = {key: data[key] for key in data.files}
    except FileNotFoundError:
        raise ContractError(f"{path}: file not found") from None
    except NPZ_READ_ERRORS as exc:  # not a zip, a bare .npy, an object array, a truncated file, a corrupt header
        raise ContractError(f"{path}: not a readable reference npz ({type(exc).__name__}: {exc})") from None
    return validate_reference(arrays, path)
