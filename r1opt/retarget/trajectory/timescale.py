"""The stage's timing: the smallest (uniform or piecewise) slowdown at which the smoothed motion is within
the limits, and the per-frame data resampled at that timing.

A slowdown ``k`` plays path time at ``ṡ = 1/k``: velocities scale by ``1/k`` and accelerations by ``1/k²``
(plus ``q' s̈``, small where ``k`` varies slowly). So for the smoothed path ``q̃`` (the trajectory QP
without its hard limits) at the human's timing, the slowdown each frame needs is::

    k*_t = max( |Δq̃|/(h v_max),  sqrt(|Δ²q̃|/(h² a_max)),  |ξ|/ξ_max,  sqrt(|Δξ|/(h a_ξ,max)) )

over body joints and the base twist at the differences touching frame ``t`` (:func:`required_slowdown`), of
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
from scipy.spatial.transform import Rotation

from r1opt.retarget.trajectory.problem import RobotLimits, base_twist

BODY = slice(3, None)
SECOND_ORDER = ("acceleration", "twist_rate")


@dataclass(frozen=True)
class Slowdown:
    """``k*`` of :func:`required_slowdown`: per frame (T,), and the largest with the limit that sets it
    (``"velocity"``, ``"acceleration"``, ``"twist"``, ``"twist_rate"``), its coordinate and frame."""

    per_frame: np.ndarray
    ratio: float
    binding: str
    coordinate: int
    frame: int


def limit_ratios(q: np.ndarray, h: float, limits: RobotLimits) -> dict[str, np.ndarray]:
    """``|value| / limit`` of (T, 21) configurations sampled every ``h`` seconds, per kind: ``"velocity"``
    ``|Δq|/(h v_max)`` (T − 1, 18 body joints), ``"twist"`` ``|ξ|/ξ_max`` (T − 1, 3), ``"acceleration"``
    ``|Δ²q|/(h² a_max)`` (T − 2, 18) and ``"twist_rate"`` ``|Δξ|/(h a_ξ,max)`` (T − 2, 3), the kinds a clip
    this short has (the one computation of the limits' use: the slowdown's need, the stage's report and its
    exact twist test)."""
    T, ratios = len(q), {}
    if T > 1:
        twist = base_twist(q, h)
        ratios["velocity"] = np.abs(np.diff(q[:, BODY], axis=0)) / (h * limits.velocity[BODY])
        ratios["twist"] = np.abs(twist) / limits.twist
        if T > 2:
            ratios["acceleration"] = np.abs(np.diff(q[:, BODY], 2, axis=0)) / (h * h * limits.acceleration[BODY])
            ratios["twist_rate"] = np.abs(np.diff(twist, axis=0)) / (h * limits.twist_rate)
    return ratios


def required_slowdown(q: np.ndarray, h: float, limits: RobotLimits) -> Slowdown:
    """``k*_t`` (module docstring) of (T, 21) configurations sampled every ``h`` seconds: the
    :func:`limit_ratios`, square roots of the second-order ones."""
    T = len(q)
    per_frame, best = np.zeros(T), ("none", 0.0, -1, -1)
    for name, ratio in limit_ratios(q, h, limits).items():
        order, first = (2 if name in SECOND_ORDER else 1), (0 if name.startswith("twist") else 3)
        ratio = np.sqrt(ratio) if order == 2 else ratio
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
    """(T, L, 3, 3) rotation matrices slerped at fractional frames ``s`` (M,): between the frames ``⌊s⌋`` and
    ``⌊s⌋ + 1`` around each, ``R_a exp(w log(R_aᵀ R_b))``, ``w = s − ⌊s⌋`` (scipy's ``Slerp`` on each link's
    key frames), for every output frame and link at once."""
    T, L = rotations.shape[:2]
    s = np.clip(s, 0, T - 1)
    lower = np.minimum(np.floor(s).astype(int), T - 1)
    upper = np.minimum(lower + 1, T - 1)
    start = Rotation.from_matrix(rotations[lower].reshape(-1, 3, 3))
    turn = (start.inv() * Rotation.from_matrix(rotations[upper].reshape(-1, 3, 3))).as_rotvec()
    weight = np.repeat(s - lower, L)[:, None]
    return (start * Rotation.from_rotvec(weight * turn)).as_matrix().reshape(len(s), L, 3, 3)
