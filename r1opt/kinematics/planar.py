"""Planar maths of the wheeled base, written once: angle wrapping, rotation into a heading frame, the base pose
error, saturation, rate limiting and the first-order low-pass (paper §9.1).

Poses are world-frame ``(x, y, ψ)``; ``R(ψ)`` is the planar rotation by ψ. Each formula works on Python floats
(the planners' frame-by-frame recurrences run on floats: an order of magnitude cheaper per step than on small
numpy arrays) and, where it says so, on numpy arrays or CasADi expressions (``trig``: the module whose ``cos`` /
``sin`` to use: ``numpy``, ``math`` or ``casadi``).
"""

from __future__ import annotations

import functools
import math
from types import ModuleType

import numpy as np

TWO_PI = 2.0 * math.pi


def wrap_angle(angle):
    """``wrap(a) = ((a + π) mod 2π) − π`` ∈ [−π, π), elementwise (floats or arrays)."""
    return (angle + math.pi) % TWO_PI - math.pi


def to_heading_frame(yaw, dx, dy, trig: ModuleType = np):
    """``R(ψ)ᵀ (dx, dy) = (cos ψ dx + sin ψ dy, −sin ψ dx + cos ψ dy)``: a world vector seen in the frame of heading ψ
    (``R(ψ) v`` is ``to_heading_frame(−ψ, …)``). Returns the two components."""
    c, s = trig.cos(yaw), trig.sin(yaw)
    return c * dx + s * dy, -s * dx + c * dy


def world_to_base(yaw: np.ndarray, vec_xy: np.ndarray) -> np.ndarray:
    """``R(ψ)ᵀ v`` for (..., 2) world vectors and (...) yaws."""
    return np.stack(to_heading_frame(yaw, vec_xy[..., 0], vec_xy[..., 1]), axis=-1)


def base_to_world(yaw: np.ndarray, vec_xy: np.ndarray) -> np.ndarray:
    """``R(ψ) v`` for (..., 2) base-frame vectors and (...) yaws."""
    return world_to_base(-np.asarray(yaw), vec_xy)


def array_module(value) -> ModuleType:
    """The module whose functions apply to ``value``: ``torch`` for a tensor, else ``numpy`` (whose names the code
    written for both shares with torch: ``where``, ``stack``, ``round``, ``arctan2``, ``hypot``, ``exp``, ...)."""
    if type(value).__module__.startswith("torch"):
        import torch

        return torch
    return np


def _is_array(value) -> bool:
    """A numpy array or a torch tensor (batched along leading axes)."""
    return isinstance(value, np.ndarray) or array_module(value) is not np


def _components(pose):
    """``(x, y, ψ)`` of a (..., 3) array or tensor (last axis) or of a 3-sequence / CasADi 3-vector."""
    if _is_array(pose):
        return pose[..., 0], pose[..., 1], pose[..., 2]
    return pose[0], pose[1], pose[2]


def pose_error(reference, pose, trig: ModuleType = np):
    """Base pose error in the robot's heading frame, ``e = [R(ψ)ᵀ (p_ref − p); wrap(ψ_ref − ψ)]`` (paper §9.1, first
    equation): what the reactive planner, the tracking env and the plan reports measure.

    Numpy (..., 3) arrays give a (..., 3) array, torch tensors (``trig=torch``) a tensor; 3-sequences of floats
    (``trig=math``) a 3-tuple.
    """
    (xr, yr, yaw_r), (x, y, yaw) = _components(reference), _components(pose)
    ex, ey = to_heading_frame(yaw, xr - x, yr - y, trig)
    error = (ex, ey, wrap_angle(yaw_r - yaw))
    if not (_is_array(reference) or _is_array(pose)):
        return error
    return (trig if trig is not math else np).stack(error, -1)


def reference_heading_error(reference, pose, trig: ModuleType = np):
    """The MPC's convention: the pose error in the *reference's* heading frame, yaw not wrapped,
    ``e_ref = [R(ψ_ref)ᵀ (p_ref − p); ψ_ref − ψ]``.

    Its rotation depends only on the (given) reference, so in the MPC's condensed least squares it is smooth in the
    decision variables and the Gauss-Newton Jacobian has no ``∂R(ψ)/∂ψ`` term; continuous yaws keep ``ψ_ref − ψ``
    small without the discontinuous wrap. It equals :func:`pose_error` rotated by ``ψ − ψ_ref`` (the position part)
    wherever ``|ψ_ref − ψ| < π``. Returns the three components (CasADi expressions with ``trig=casadi``).
    """
    (xr, yr, yaw_r), (x, y, yaw) = _components(reference), _components(pose)
    ex, ey = to_heading_frame(yaw_r, xr - x, yr - y, trig)
    return ex, ey, yaw_r - yaw


def clamp(value, lower, upper):
    """``min(max(u, lo), hi)``: floats with Python's min / max, arrays (numpy, or torch with bounds of its own kind)
    with their ``clip``."""
    if isinstance(value, (float, int)):
        return min(max(value, lower), upper)
    return value.clip(lower, upper)


def saturate(value, bound):
    """``Sat(u, b) = clip(u, −b, b)`` (b ≥ 0), elementwise."""
    return clamp(value, -bound, bound)


def rate_limit(previous, target, step):
    """``RateLimit(u; y⁻, Δ) = y⁻ + Sat(u − y⁻, Δ)``: moves from ``previous`` towards ``target`` by at most ``step``
    (= rate bound × Δt), elementwise."""
    return previous + saturate(target - previous, step)


def low_pass_gain(cutoff_hz: float, dt: float) -> float:
    """``α = 1 − exp(−2π f_c Δt)``: the gain of the first-order low-pass with cutoff ``f_c`` sampled every ``Δt``
    (the exact discretisation of ``ẏ = 2π f_c (u − y)`` for a piecewise-constant input)."""
    return 1.0 - math.exp(-TWO_PI * cutoff_hz * dt)


def low_pass_step(previous, target, alpha: float):
    """One step of the first-order low-pass ``y_t = y_{t−1} + α (u_t − y_{t−1})``, elementwise."""
    return previous + alpha * (target - previous)


def low_pass(signal: np.ndarray, alpha: float, initial=None, axis: int = 0) -> np.ndarray:
    """The first-order low-pass over a whole signal along ``axis``: ``y_t = y_{t−1} + α (u_t − y_{t−1})`` with
    ``y_{−1} = initial`` (default the first sample, so a constant signal passes unchanged), i.e. the IIR filter
    ``b = [α]``, ``a = [1, α − 1]``. Solved as the lower-bidiagonal system ``y_t − (1 − α) y_{t−1} = α u_t``
    (``t = 0``: right side ``α u_0 + (1 − α) y_{−1}``) by LAPACK's banded solver (:func:`scipy.linalg.solve_banded`,
    forward substitution: no pivoting, as ``|1 − α| < 1``); not ``scipy.signal.lfilter``, whose package costs
    ~0.7 s to import and would sit before a clip's first retargeted frame (the squat gate runs it)."""
    from scipy.linalg import solve_banded

    signal = np.moveaxis(np.asarray(signal, dtype=float), axis, 0)
    start = signal[0] if initial is None else np.broadcast_to(np.asarray(initial, dtype=float), signal.shape[1:])
    rhs = alpha * signal.reshape(len(signal), -1)
    rhs[0] += (1.0 - alpha) * np.ravel(start)
    bands = np.ones((2, len(signal)))
    bands[1] = alpha - 1.0  # the sub-diagonal (its last entry is unused)
    out = solve_banded((1, 0), bands, rhs, overwrite_b=True, check_finite=False)
    return np.moveaxis(out.reshape(signal.shape), 0, axis)


@functools.lru_cache(maxsize=16)
def _butterworth(order: int, cutoff_hz: float, fps: float) -> np.ndarray:
    """Second-order sections of a Butterworth low-pass (designed once per order, cutoff and rate)."""
    from scipy.signal import butter  # here: scipy.signal costs ~1 s to import

    return butter(order, cutoff_hz, fs=fps, output="sos")


def zero_phase_low_pass(values: np.ndarray, fps: float, cutoff_hz: float, order: int) -> np.ndarray:
    """(T, n) zero-phase Butterworth low-pass of order ``order`` along time (forwards and backwards). The ends are
    extended by point reflection over three cutoff periods (``3 fps / f_c`` frames, at most ``T − 1``), which keeps a
    constant-velocity end unchanged; returned as is when the cutoff is at or above Nyquist or the clip is no longer
    than ``sosfiltfilt``'s own minimum ``3 (2 n_sections + 1)`` frames."""
    from scipy.signal import sosfiltfilt

    if cutoff_hz >= 0.5 * fps:
        return values  # nothing below the Nyquist frequency to remove
    sos = _butterworth(order, cutoff_hz, fps)
    if len(values) <= 3 * (2 * len(sos) + 1):
        return values
    padding = min(int(np.ceil(3 * fps / cutoff_hz)), len(values) - 1)
    return sosfiltfilt(sos, values, axis=0, padtype="odd", padlen=padding)
