"""Planar base kinematics shared by the planners (paper §9.1).

Poses are world-frame ``(x, y, ψ)`` with ψ unwrapped (continuous); twists are base-frame
``ξ = (v_x, v_y, ω)``. With ``R(ψ)`` the planar rotation, the base moves by explicit Euler steps

    p_{t+1} = p_t + Δt · R(ψ_t) v_t,      ψ_{t+1} = ψ_t + Δt · ω_t,

and :func:`reference_twist` is the exact inverse of :func:`integrate_twist`: integrating the
reference twist from the first reference pose reproduces the reference poses.
"""

from __future__ import annotations

import math

import numpy as np


def wrap_angle(angle: np.ndarray) -> np.ndarray:
    """``wrap(a)`` into [-π, π)."""
    return (np.asarray(angle) + np.pi) % (2.0 * np.pi) - np.pi


def unwrap_pose(base_pose: np.ndarray) -> np.ndarray:
    """(T, 3) poses with the yaw column unwrapped so that consecutive yaws differ by less than π."""
    pose = np.array(base_pose, dtype=float)
    pose[:, 2] = np.unwrap(pose[:, 2])
    return pose


def world_to_base(yaw: np.ndarray, vec_xy: np.ndarray) -> np.ndarray:
    """``R(ψ)ᵀ v`` for (..., 2) world vectors and (...) yaws."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.stack([c * vec_xy[..., 0] + s * vec_xy[..., 1], -s * vec_xy[..., 0] + c * vec_xy[..., 1]], axis=-1)


def base_to_world(yaw: np.ndarray, vec_xy: np.ndarray) -> np.ndarray:
    """``R(ψ) v`` for (..., 2) base-frame vectors and (...) yaws."""
    return world_to_base(-np.asarray(yaw), vec_xy)


def reference_twist(base_pose: np.ndarray, dt: float) -> np.ndarray:
    """(T, 3) base-frame reference twist by forward differences of unwrapped poses.

    ``ξ_t = [R(ψ_t)ᵀ (p_{t+1} − p_t); ψ_{t+1} − ψ_t] / Δt``; the last frame repeats the one before
    (a single-frame clip has zero twist).
    """
    pose = unwrap_pose(base_pose)
    twist = np.zeros_like(pose)
    if len(pose) > 1:
        delta = np.diff(pose, axis=0) / dt
        twist[:-1, :2] = world_to_base(pose[:-1, 2], delta[:, :2])
        twist[:-1, 2] = delta[:, 2]
        twist[-1] = twist[-2]
    return twist


def world_velocity(base_pose: np.ndarray, twist: np.ndarray) -> np.ndarray:
    """(T, 3) world-frame coordinate rates ``(ẋ, ẏ, ψ̇) = (R(ψ) v, ω)`` of base-frame twists."""
    return np.concatenate([base_to_world(base_pose[:, 2], twist[:, :2]), twist[:, 2:]], axis=1)


def integrate_twist(pose: np.ndarray, twist: np.ndarray, dt: float) -> np.ndarray:
    """One explicit Euler step of the planar base: ``(p + Δt R(ψ) v, ψ + Δt ω)``."""
    step = world_velocity(pose[None], twist[None])[0]
    return pose + dt * step


def euler_step(pose, twist, dt: float) -> list[float]:
    """:func:`integrate_twist` of one (x, y, ψ) pose and one (v_x, v_y, ω) twist on Python floats, for the
    planners' frame-by-frame loops."""
    x, y, yaw = pose
    vx, vy, omega = twist
    c, s = math.cos(yaw), math.sin(yaw)
    return [x + dt * (c * vx - s * vy), y + dt * (s * vx + c * vy), yaw + dt * omega]


def pose_error(reference: np.ndarray, pose: np.ndarray) -> np.ndarray:
    """Base-frame pose error ``[R(ψ)ᵀ (p_ref − p); wrap(ψ_ref − ψ)]`` (paper §9.1, first equation)."""
    position = world_to_base(pose[..., 2], reference[..., :2] - pose[..., :2])
    return np.concatenate([position, wrap_angle(reference[..., 2:] - pose[..., 2:])], axis=-1)
