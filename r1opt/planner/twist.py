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

from r1opt.kinematics.planar import base_to_world, to_heading_frame, world_to_base


def unwrap_pose(base_pose: np.ndarray) -> np.ndarray:
    """(T, 3) poses with the yaw column unwrapped so that consecutive yaws differ by less than π."""
    pose = np.array(base_pose, dtype=float)
    pose[:, 2] = np.unwrap(pose[:, 2])
    return pose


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
    dx, dy = to_heading_frame(-yaw, vx, vy, math)  # R(ψ) v
    return [x + dt * dx, y + dt * dy, yaw + dt * omega]
