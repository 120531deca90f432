"""The tracking env's observation vector and reference-frame clock, batched over leading axes on numpy
arrays or torch tensors alike: one implementation for the CPU environments (:mod:`r1opt.track.env`) and the MuJoCo
Warp worlds (:mod:`r1opt.track.warp_env`)."""

from __future__ import annotations

import math

from r1opt.kinematics.planar import array_module, clamp
from r1opt.track.action import Array


def observation_vector(phase: Array, joints: Array, joints_ref: Array, joint_vel: Array, joint_vel_ref: Array,
                       steer: Array, roll_rate: Array, pose_error: Array, twist: Array, gravity: Array,
                       action: Array) -> Array:
    """``[phase (1); q, q_ref, q̇, q̇_ref (18 each); steering angles, rolling rates (3 each); base-frame pose error
    to the reference (3); base-frame twist (3); gravity in the base frame (3); previous clipped action (21)]``
    along the last axis (``phase`` (..., 1))."""
    parts = [phase, joints, joints_ref, joint_vel, joint_vel_ref, steer, roll_rate, pose_error, twist, gravity, action]
    return array_module(joints).concatenate(parts, -1)


def reference_frame(start, steps, frames_per_step: float, last: int):
    """``min(f_0 + ⌊n · fps / policy_hz + ½⌋, T − 1)``: the reference frame nearest the time of ``steps`` policy
    steps after the reset frame ``start``, ties to the later one (Python's round() goes to even: 1.5 frames per
    step gave 0, 2, 3, 4, 6, ...); ints, or integer arrays / tensors."""
    floor = math.floor if isinstance(steps, int) else array_module(steps).floor
    return clamp(start + floor(steps * frames_per_step + 0.5), 0, last)
