"""Frame-rate alignment and planar centering of a :class:`HumanMotion` (paper §5.2)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from r1opt.human.motion import HumanMotion
from r1opt.human.skeleton import quaternion_product

_CONJUGATE = np.array([1.0, -1.0, -1.0, -1.0])


def slerp(q0: np.ndarray, q1: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Shortest-arc slerp of (..., 4) wxyz unit quaternions at fractions ``u`` (...): with ``r = q0⁻¹ ⊗ q1``
    (sign chosen so ``r_w ≥ 0``), ``θ = 2 atan2(‖r_v‖, r_w)``, the result is ``q0 ⊗ (cos uθ/2, sin(uθ/2) r_v/‖r_v‖)``
    (``u r_v`` as ``‖r_v‖ → 0``), normalised."""
    r = quaternion_product(q0 * _CONJUGATE, q1)
    r *= np.where(r[..., :1] < 0, -1.0, 1.0)
    norm = np.linalg.norm(r[..., 1:], axis=-1)
    half = u * np.arctan2(norm, r[..., 0])  # u·θ/2
    scale = np.where(norm > 1e-12, np.sin(half) / np.maximum(norm, 1e-12), u)
    step = np.concatenate([np.cos(half)[..., None], scale[..., None] * r[..., 1:]], axis=-1)
    out = quaternion_product(q0, step)
    return out / np.linalg.norm(out, axis=-1, keepdims=True)


@dataclass(frozen=True)
class ResamplePlan:
    """Exact-time resampling to ``fps`` on a clip's real timestamps ``t_i = i / fps_src``.

    Output times are ``t_k = k / fps`` for every ``t_k`` within the clip; output frame ``k`` lies at fraction
    ``u_k`` between the bracketing source frames ``i0_k, i1_k = i0_k + 1``: positions ``(1-u)·p_i + u·p_{i+1}``,
    rotations by slerp ``q_i · exp(u · log(q_i⁻¹ q_{i+1}))`` (shortest arc, :func:`slerp`).
    """

    fps: float
    i0: np.ndarray  # (K,) source frame before each output frame
    i1: np.ndarray  # (K,) source frame after it (= i0 at the clip's end)
    u: np.ndarray   # (K,) fraction in [0, 1]

    @classmethod
    def of(cls, num_frames: int, source_fps: float, fps: float) -> ResamplePlan:
        if not (np.isfinite(fps) and fps > 0):
            raise ValueError(f"resample: expected a positive target frame rate, got {fps}")
        duration = (num_frames - 1) / source_fps
        count = int(np.floor(duration * fps + 1e-9)) + 1
        src = np.arange(count) / fps * source_fps  # output times in source-frame units
        i0 = np.minimum(np.floor(src + 1e-9).astype(int), max(num_frames - 2, 0))
        u = np.clip(src - i0, 0.0, 1.0) if num_frames > 1 else np.zeros(count)
        return cls(float(fps), i0, np.minimum(i0 + 1, num_frames - 1), u)

    def frames(self) -> np.ndarray:
        """The source frames the plan reads (sorted): a loader need only compute these."""
        return np.union1d(self.i0, self.i1[self.u > 0])

    def on(self, frames: np.ndarray) -> ResamplePlan:
        """The same plan on arrays that hold only the source ``frames`` (sorted, a superset of :meth:`frames`)."""
        i1 = np.where(self.u > 0, self.i1, self.i0)  # a frame weighted 0 need not be there
        return dataclasses.replace(self, i0=np.searchsorted(frames, self.i0), i1=np.searchsorted(frames, i1))

    def apply(self, positions: np.ndarray, rotations: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Resampled positions (K, J, 3) and wxyz rotations (K, J, 4) of source arrays (T, J, 3) / (T, J, 4)."""
        u = self.u[:, None, None]
        out_positions = (1.0 - u) * positions[self.i0] + u * positions[self.i1]
        return out_positions, slerp(rotations[self.i0], rotations[self.i1], u[..., 0])


def resampling_record(source: dict, source_fps: float, source_frames: int, fps: float, frames: int) -> dict:
    """``source`` with ``["resampling"]`` recording the achieved rate and the *original* source rate and frame
    count (kept across repeated resampling, e.g. when a saved human file is loaded again)."""
    first = source.get("resampling", {"source_fps": float(source_fps), "source_frames": source_frames})
    return dict(source, resampling={"source_fps": first["source_fps"], "fps": float(fps),
                                    "source_frames": first["source_frames"], "frames": frames})


def resample(motion: HumanMotion, fps: float) -> HumanMotion:
    """``motion`` at ``fps`` (:class:`ResamplePlan`); ``source["resampling"]`` records the rates."""
    plan = ResamplePlan.of(motion.num_frames, motion.fps, fps)
    positions, rotations = plan.apply(motion.positions, motion.rotations)
    source = resampling_record(motion.source, motion.fps, motion.num_frames, fps, len(plan.u))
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
