"""The stage's timing: the smallest (uniform or piecewise) slowdown at which the smoothed motion is within
the limits, and the per-frame data resampled at that timing.

A slowdown ``k`` plays path time at ``ṡ = 1/k``: velocities scale by ``1/k`` and accelerations by ``1/k²``
(plus ``q' s̈``, small where ``k`` varies slowly). So for the smoothed path ``q̃`` (the trajectory QP
without its hard limits) at the human's timing, the slowdown each frame needs is::

    k*_t = max( |Δq̃|/(h v_max),  sqrt(|Δ²q̃|/(h² a_max)),  |ξ|/ξ_max,  sqrt(|Δξ|/(h a_ξ,max)) )

over body joints and the base twist at the differences touching frame ``t`` (:func:`limit_ratios`), of
``q̃`` low-passed without lag (:func:`~r1opt.kinematics.planar.zero_phase_low_pass`: the body at
``retiming_cutoff_hz``, the base at the planner's ``base_cutoff_hz`` and ``base_filter_order``): jitter
above the cutoffs — a standing pelvis's, mocap noise — is for the QP's hard limits to cut, not a reason to
slow the clip down. The stage keeps the human's timing where ``k*_t ≤ 1 + excess`` (the hard limits of
the QP cut the peaks that remain) and slows down by ``k_t = k*_t/(1 + excess)`` elsewhere, at most ``max_slowdown``:

* ``uniform``: ``k = max_t k_t`` over the clip;
* ``piecewise``: ``k_t`` spread by a running maximum over ``w`` frames and then a running mean over ``w``
  frames (still ``≥`` the need of every frame, which lies within ``w/2`` of each frame the mean reads), so
  ``ṡ`` ramps over ``w`` frames instead of jumping. Output time advances ``k(s)`` frames per source frame,
  ``τ(s) = ∫₀ˢ k``; output frame ``j`` shows path time ``s_j = τ⁻¹(j)`` (:func:`path_times`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import maximum_filter1d, uniform_filter1d
from scipy.spatial.transform import Rotation, Slerp

from r1opt.retarget.trajectory.problem import RobotLimits, base_twist

BODY = slice(3, None)


@dataclass(frozen=True)
class Slowdown:
    """``k*`` of :func:`limit_ratios`: per frame (T,), and the largest with the limit that sets it
    (``"velocity"``, ``"acceleration"``, ``"twist"``, ``"twist_rate"``), its coordinate and frame."""

    per_frame: np.ndarray
    ratio: float
    binding: str
    coordinate: int
    frame: int


def limit_ratios(q: np.ndarray, h: float, limits: RobotLimits) -> Slowdown:
    """``k*_t`` (module docstring) of (T, 21) configurations sampled every ``h`` seconds."""
    T = len(q)
    candidates = []  # (name, (T − order, n) ratio, first coordinate, order)
    if T > 1:
        twist = base_twist(q, h)
        candidates.append(("velocity", np.abs(np.diff(q[:, BODY], axis=0)) / (h * limits.velocity[BODY]), 3, 1))
        candidates.append(("twist", np.abs(twist) / limits.twist, 0, 1))
        if T > 2:
            acc = np.abs(np.diff(q[:, BODY], 2, axis=0)) / (h * h * limits.acceleration[BODY])
            candidates.append(("acceleration", np.sqrt(acc), 3, 2))
            candidates.append(("twist_rate", np.sqrt(np.abs(np.diff(twist, axis=0)) / (h * limits.twist_rate)), 0, 2))
    per_frame, best = np.zeros(T), ("none", 0.0, -1, -1)
    for name, ratio, first, order in candidates:
        worst = ratio.max(axis=1)
        for shift in range(order + 1):  # a difference of order n touches frames t … t + n
            per_frame[shift:shift + len(worst)] = np.maximum(per_frame[shift:shift + len(worst)], worst)
        frame, coordinate = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
        if ratio[frame, coordinate] > best[1]:
            best = (name, float(ratio[frame, coordinate]), int(coordinate + first), int(frame))
    return Slowdown(per_frame, best[1], best[0], best[2], best[3])


def local_slowdown(need: np.ndarray, excess: float, max_slowdown: float, mode: str, width: int) -> np.ndarray:
    """(T,) slowdown per source frame from the need ``k*_t`` (module docstring)."""
    k = np.clip(need / (1.0 + excess), 1.0, max_slowdown)  # 1 wherever need ≤ 1 + excess
    if mode == "uniform" or len(k) == 0:
        return np.full(len(k), float(k.max(initial=1.0)))
    spread = maximum_filter1d(k, size=2 * width + 1, mode="nearest")
    return np.maximum(uniform_filter1d(spread, size=width + 1, mode="nearest"), 1.0)


def path_times(slowdown: np.ndarray) -> np.ndarray:
    """Path time (in source frames) of every output frame, ``s_j = τ⁻¹(j)`` with ``τ`` the trapezoidal
    integral of the (T,) slowdown per source frame; ``j = 0 … ⌊τ(T − 1)⌋``."""
    if np.all(slowdown == 1.0):
        return np.arange(len(slowdown), dtype=float)
    tau = np.concatenate([[0.0], np.cumsum(0.5 * (slowdown[1:] + slowdown[:-1]))])
    return np.interp(np.arange(int(np.floor(tau[-1] + 1e-9)) + 1), tau, np.arange(len(slowdown), dtype=float))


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
