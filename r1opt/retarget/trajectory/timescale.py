"""The stage's timing: the smallest uniform slowdown at which the smoothed motion is within the limits,
and the per-frame data resampled at that timing.

A uniform slowdown ``k`` plays path time ``s = t / k``: velocities scale by ``1/k`` and accelerations by
``1/k²``. So for the smoothed path ``q̃`` (the trajectory QP without its hard limits) at the human's
timing, the smallest ``k`` that brings every quantity within its bound is::

    k* = max( |Δq̃|/(h v_max),  sqrt(|Δ²q̃|/(h² a_max)),  |ξ|/ξ_max,  sqrt(|Δξ|/(h a_ξ,max)) )

over frames, body joints and the base twist (:func:`required_slowdown`). The stage keeps the human's
timing while ``k* ≤ 1 + excess`` (the hard limits of the QP cut the peaks that remain) and otherwise
slows down by ``k*/(1 + excess)``, at most ``max_slowdown``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from r1opt.retarget.trajectory.problem import RobotLimits, base_twist

BODY = slice(3, None)


@dataclass(frozen=True)
class Slowdown:
    """``k*`` of :func:`required_slowdown` and the limit that sets it (``"velocity"``, ``"acceleration"``,
    ``"twist"``, ``"twist_rate"``) with its coordinate and frame."""

    ratio: float
    binding: str
    coordinate: int
    frame: int


def required_slowdown(q: np.ndarray, h: float, limits: RobotLimits) -> Slowdown:
    """``k*`` (module docstring) of (T, 21) configurations sampled every ``h`` seconds."""
    candidates = []
    if len(q) > 1:
        candidates.append(("velocity", np.abs(np.diff(q[:, BODY], axis=0)) / (h * limits.velocity[BODY]), 3))
        twist = base_twist(q, h)
        candidates.append(("twist", np.abs(twist) / limits.twist, 0))
        if len(q) > 2:
            acc = np.abs(np.diff(q[:, BODY], 2, axis=0)) / (h * h * limits.acceleration[BODY])
            candidates.append(("acceleration", np.sqrt(acc), 3))
            candidates.append(("twist_rate", np.sqrt(np.abs(np.diff(twist, axis=0)) / (h * limits.twist_rate)), 0))
    best = Slowdown(0.0, "none", -1, -1)
    for name, ratio, first in candidates:
        frame, coordinate = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
        if ratio[frame, coordinate] > best.ratio:
            best = Slowdown(float(ratio[frame, coordinate]), name, int(coordinate + first), int(frame))
    return best


def chosen_slowdown(required: float, excess: float, max_slowdown: float) -> float:
    """1 while ``required ≤ 1 + excess``, else ``required / (1 + excess)`` capped at ``max_slowdown``."""
    return 1.0 if required <= 1.0 + excess else min(required / (1.0 + excess), max_slowdown)


def path_times(frames: int, slowdown: float) -> np.ndarray:
    """Path time (in source frames) of every output frame: ``s_j = j / k`` for ``j = 0 … ⌊(T − 1) k⌋``."""
    return np.arange(int(np.floor((frames - 1) * slowdown + 1e-9)) + 1) / slowdown


def interpolate(values: np.ndarray, s: np.ndarray) -> np.ndarray:
    """(T, ...) values linearly interpolated at fractional frames ``s`` (M,)."""
    lower = np.clip(np.floor(s).astype(int), 0, len(values) - 1)
    upper = np.minimum(lower + 1, len(values) - 1)
    weight = (s - lower).reshape(-1, *([1] * (values.ndim - 1)))
    return (1.0 - weight) * values[lower] + weight * values[upper]


def nearest(values: np.ndarray, s: np.ndarray) -> np.ndarray:
    """(T, ...) values at the nearest source frame of every fractional frame ``s``."""
    return values[np.clip(np.rint(s).astype(int), 0, len(values) - 1)]


def interpolate_rotations(rotations: np.ndarray, s: np.ndarray) -> np.ndarray:
    """(T, L, 3, 3) rotation matrices slerped at fractional frames ``s`` (M,), per link."""
    frames = np.arange(len(rotations))
    out = np.empty((len(s), *rotations.shape[1:]))
    for k in range(rotations.shape[1]):
        out[:, k] = Slerp(frames, Rotation.from_matrix(rotations[:, k]))(np.clip(s, 0, frames[-1])).as_matrix()
    return out
