"""Frame-rate alignment and planar centering of a :class:`HumanMotion` (paper §5.2)."""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy.spatial.transform import Rotation

from r1opt.human.motion import HumanMotion


def resample(motion: HumanMotion, fps: float) -> HumanMotion:
    """Exact-time resampling to ``fps`` on the clip's real timestamps ``t_i = i / fps_src``.

    Output times are ``t_k = k / fps`` for every ``t_k`` within the clip. Between the bracketing source
    frames ``i, i+1`` at fraction ``u``: positions ``(1-u)·p_i + u·p_{i+1}``; rotations by slerp,
    ``q_i · exp(u · log(q_i⁻¹ q_{i+1}))`` (shortest arc, via scipy). The achieved rate is the new ``fps``;
    ``source["resampling"]`` records it with the original source rate and frame count (kept across
    repeated resampling, e.g. when a saved human file is loaded again).
    """
    if not (np.isfinite(fps) and fps > 0):
        raise ValueError(f"resample: expected a positive target frame rate, got {fps}")
    T = motion.num_frames
    duration = (T - 1) / motion.fps
    count = int(np.floor(duration * fps + 1e-9)) + 1
    src = np.arange(count) / fps * motion.fps  # output times in source-frame units
    i0 = np.minimum(np.floor(src + 1e-9).astype(int), max(T - 2, 0))
    u = np.clip(src - i0, 0.0, 1.0) if T > 1 else np.zeros(count)
    i1 = np.minimum(i0 + 1, T - 1)
    positions = (1.0 - u)[:, None, None] * motion.positions[i0] + u[:, None, None] * motion.positions[i1]
    J = len(motion.joint_names)
    q0 = Rotation.from_quat(motion.rotations[i0].reshape(-1, 4), scalar_first=True)
    q1 = Rotation.from_quat(motion.rotations[i1].reshape(-1, 4), scalar_first=True)
    step = (q0.inv() * q1).as_rotvec() * np.repeat(u, J)[:, None]
    rotations = (q0 * Rotation.from_rotvec(step)).as_quat(scalar_first=True).reshape(count, J, 4)
    first = motion.source.get("resampling", {"source_fps": float(motion.fps), "source_frames": T})
    source = dict(motion.source, resampling={
        "source_fps": first["source_fps"], "fps": float(fps), "source_frames": first["source_frames"],
        "frames": count})
    return dataclasses.replace(motion, fps=float(fps), positions=positions, rotations=rotations, source=source)


def center_planar(motion: HumanMotion) -> HumanMotion:
    """Planar centering (paper eq. 2): ``p̃_{j,t} = p_{j,t} − p_{pelvis,1}`` for every joint and frame.

    ``source["centering_offset"]`` accumulates the subtracted positions, so ``p + centering_offset``
    is always the position in the source's own world frame (re-centring a centred clip adds zero).
    """
    origin = motion.positions[0, motion.index("pelvis")].copy()
    total = origin + np.asarray(motion.source.get("centering_offset", np.zeros(3)), dtype=float)
    source = dict(motion.source, centering_offset=total.tolist())
    return dataclasses.replace(motion, positions=motion.positions - origin, source=source)
