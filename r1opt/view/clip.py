"""What a viewer shows of a retargeted clip, from a raw ``.pkl`` or a reference ``.npz``.

Both contracts become one :class:`ViewClip`: MuJoCo ``qpos`` rows for the project's MJCF (free base
``floating_base`` at ``(x, y, 0)`` with yaw quaternion ``(cos ψ/2, 0, 0, sin ψ/2)``, then every named
joint the file carries), the squat gate ρ per frame, the IK targets where the file has them, and the
original-clip time of each frame (a reference re-timed by TOPP-RA plays the clip at ``ṡ``:
``s_k = ∫₀^{t_k} ṡ dt``, trapezoidal), which is what the human clip is indexed by.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
from scipy.integrate import cumulative_trapezoid

from r1opt.io.errors import ContractError, require
from r1opt.io.raw import RawMotion, RawTargets, load_raw
from r1opt.io.reference import Reference, load_reference
from r1opt.kinematics.mujoco_model import PlanarBaseStates


@dataclass(frozen=True)
class ViewClip:
    """A clip ready to draw: T frames at ``fps``."""

    fps: float
    qpos: np.ndarray  # (T, nq) MuJoCo configurations
    base_pose: np.ndarray  # (T, 3) x, y, yaw
    squat_gate: np.ndarray  # (T,) ρ; > 0 while the squat override is active
    clip_time: np.ndarray  # (T,) s of the original (human) clip shown at each frame
    targets: RawTargets | None  # the IK targets (raw files only)
    label: str  # the source's identity, for titles
    source: dict  # the source record of the file (format, path, dataset, ...): where its human clip is
    # (T,) the human clip's frame (fractional) each frame shows, where the trajectory stage re-timed a raw file
    source_frames: np.ndarray | None = None

    @property
    def num_frames(self) -> int:
        return self.qpos.shape[0]


def joint_qpos(model: mujoco.MjModel, base_pose: np.ndarray, joint_names: tuple[str, ...],
               joint_pos: np.ndarray) -> np.ndarray:
    """(T, nq): the model's default ``qpos0`` with the free base and the named hinge joints set."""
    try:
        states = PlanarBaseStates(model, joint_names)
    except ValueError as exc:
        raise ContractError(f"{exc} (the clip's joints)") from None
    return states.qpos(base_pose, joint_pos)


def _label(source: dict, path: Path) -> str:
    parts = [str(source[k]) for k in ("dataset", "subject", "action") if source.get(k)]
    return " / ".join(parts) if parts else path.stem


def clip_from_raw(raw: RawMotion, model: mujoco.MjModel, path: Path) -> ViewClip:
    """A raw file: wheels at their default angles, the gate from ``meta.per_frame.gate_override``."""
    gate = np.asarray(raw.meta.get("per_frame", {}).get("gate_override", np.zeros(raw.num_frames)), dtype=float)
    require(gate.shape == (raw.num_frames,), path, "meta.per_frame.gate_override", f"shape ({raw.num_frames},)",
            gate.shape)
    return ViewClip(
        fps=raw.fps, qpos=joint_qpos(model, raw.base_pose, raw.joint_names, raw.joint_pos), base_pose=raw.base_pose,
        squat_gate=gate, clip_time=np.arange(raw.num_frames) / raw.fps, targets=raw.targets,
        label=_label(raw.source, path), source=raw.source, source_frames=_source_frames(raw, path),
    )


def _source_frames(raw: RawMotion, path: Path) -> np.ndarray | None:
    """``meta.trajectory.source_frames`` of a raw file the trajectory stage re-timed (None: frame k shows frame k)."""
    frames = raw.meta.get("trajectory", {}).get("source_frames")
    if frames is None:
        return None
    frames = np.asarray(frames, dtype=float)
    require(frames.shape == (raw.num_frames,), path, "meta.trajectory.source_frames", f"shape ({raw.num_frames},)",
            frames.shape)
    return frames


def _raw_gate(ref: Reference, path: Path) -> np.ndarray:
    """The raw clip's squat gate per raw frame: from the raw file the reference names (``meta.raw_file``, relative
    to its folder), or from ``meta.raw_meta.per_frame`` in references written before the per-frame arrays stayed in
    the raw file; empty (no gate drawn) when neither is there."""
    per_frame = ref.meta.get("raw_meta", {}).get("per_frame")
    raw_file = ref.meta.get("raw_file")
    if per_frame is None and raw_file is not None and (path.parent / raw_file).is_file():
        per_frame = load_raw(path.parent / raw_file).meta.get("per_frame")
    return np.asarray((per_frame or {}).get("gate_override", []), dtype=float)


def clip_from_reference(ref: Reference, model: mujoco.MjModel, path: Path) -> ViewClip:
    """A reference: body, steering and rolling joints; the raw gate mapped through the re-timing."""
    clip_time = cumulative_trapezoid(ref.time_scale, dx=1.0 / ref.fps, initial=0.0)
    raw_gate = _raw_gate(ref, path)
    gate = np.zeros(ref.num_frames)
    if raw_gate.size:  # the planner keeps the raw frame rate: raw frame = s_k · fps
        gate = raw_gate[np.clip(np.rint(clip_time * ref.fps).astype(int), 0, raw_gate.size - 1)]
    return ViewClip(
        fps=ref.fps, qpos=joint_qpos(model, ref.base_pose, ref.joint_names, ref.joint_pos), base_pose=ref.base_pose,
        squat_gate=gate, clip_time=clip_time, targets=None, label=_label(ref.meta.get("source", {}), path),
        source=dict(ref.meta.get("source", {})),
    )


def load_clip(path: str | Path, model: mujoco.MjModel) -> ViewClip:
    """Dispatch on the suffix: ``.pkl`` raw contract, ``.npz`` reference contract."""
    path = Path(path)
    if not path.is_file():
        raise ContractError(f"{path}: file not found")
    suffix = path.suffix.lower()
    if suffix == ".pkl":
        return clip_from_raw(load_raw(path), model, path)
    if suffix == ".npz":
        return clip_from_reference(load_reference(path), model, path)
    raise ContractError(f"{path}: '<file>': expected a raw .pkl or a reference .npz, got suffix {suffix or '(none)'!r}")
