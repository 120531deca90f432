"""The 21-D BaseDecode action (paper §9.3, §12): base 3 (virtual local base targets), then body 18.

The actor's output ``a`` is clipped, ``ā = clip(S a, −c, c)`` (``c = track.action_clip``, 1 in the paper), where
``S = diag(k, k, k, 1, …, 1)`` scales the three base dimensions by ``k = base_init_noise_std / init_noise_std``
(Table training: 0.02 / 0.25). Every dimension of the policy starts with the same std, so the base is explored
with the paper's std ``k σ = 0.02`` while a change of its mean weighs in PPO's KL (``Δμ² / 2σ²`` per dimension)
like a body dimension's: with an own std of 0.02 the three base dimensions dominated the KL that the adaptive
learning rate reacts to. Then

* **body** (18), by ``track.action_mode``:

  - ``absolute`` (the paper): directional joint-limit scaling around the default pose ``q_def`` (the MJCF's
    ``qpos0``), ``q_cmd,j = q_def,j + ā_j γ (q_max,j − q_def,j)`` if ``ā_j ≥ 0``, else
    ``q_def,j + ā_j γ (q_def,j − q_min,j)``, with the simulator's joint limits and ``γ = track.joint_limit_scale``;
  - ``residual`` (default): the reference plus a scaled residual, ``q_cmd = clip(q_ref + ā σ_r, q_min, q_max)``
    with ``σ_r = track.residual_scale`` (rad), so the zero action replays the reference (the PD replay);

  ``q_cmd`` is the position servos' target.
* **base** (3): a virtual target offset ``δ = ā_{x,y,ψ} ⊙ δ_max`` in the reference base frame gives the commanded
  pose ``p_cmd = p_ref + R(ψ_ref) δ_xy``, ``ψ_cmd = ψ_ref + δ_ψ`` (in both modes: an offset around the reference).
  The planner's reactive law (paper §9.1, :meth:`~r1opt.planner.ReactivePlanner.twist_step`) turns it into a
  base-frame twist, ``ξ = RateLimit(LPF(Sat(ξ_ref + Sat(K_p e, f_max), ξ_max)))`` with ``e`` the pose error of
  ``p_cmd`` seen from the simulated base, and the three-wheel decoder (:class:`~r1opt.planner.WheelDecoder`,
  hysteresis, equivalent steering, rate limits) turns ``ξ`` into steering targets and rolling rates.

The root is never teleported: the simulated base moves only through the wheels.

Every formula here is batched: the arrays carry any leading axes (one environment on the CPU, ``(N, ·)`` over the
worlds of :mod:`r1opt.track.warp_env`) and are numpy arrays or torch tensors alike (:func:`array_module`), so both
backends decode with this one implementation. The decoding of one step is the per-frame rule of the planner's
:class:`~r1opt.planner.WheelDecoder` (the planner runs it as a recurrence over a clip's frames, here it is one
frame over many environments; ``tests/test_track_warp.py`` holds the two equal).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from r1opt.kinematics.planar import (
    array_module,
    clamp,
    low_pass_step,
    pose_error,
    rate_limit,
    saturate,
    to_heading_frame,
)
from r1opt.planner import DecoderState, ReactivePlanner, WheelDecoder

Array = Any  # a numpy array or a torch tensor




@dataclass(frozen=True)
class DirectionalScaling:
    """``q_cmd = q_def + ā (γ (q_max − q_def) if ā ≥ 0 else γ (q_def − q_min))`` per joint (paper §12)."""

    default: Array  # (n,) q_def
    lower: Array  # (n,) q_min
    upper: Array  # (n,) q_max
    gamma: float

    def __post_init__(self):
        if bool((self.default < self.lower).any()) or bool((self.default > self.upper).any()):
            raise ValueError("the default pose must lie within the joint limits")
        object.__setattr__(self, "_up", self.gamma * (self.upper - self.default))  # spans computed once
        object.__setattr__(self, "_down", self.gamma * (self.default - self.lower))

    def __call__(self, action: Array, reference: Array | None = None) -> Array:
        """Joint targets of the clipped body action (..., n) (the reference is not used: absolute mode)."""
        return self.default + action * array_module(action).where(action >= 0.0, self._up, self._down)

    def to(self, convert: Callable[[np.ndarray], Array]) -> DirectionalScaling:
        return DirectionalScaling(convert(self.default), convert(self.lower), convert(self.upper), self.gamma)


@dataclass(frozen=True)
class ResidualJoints:
    """``q_cmd = clip(q_ref + ā σ_r, q_min, q_max)`` per joint: the reference plus a scaled residual."""

    scale: float  # σ_r (rad at ā = 1)
    lower: Array  # (n,) q_min
    upper: Array  # (n,) q_max

    def __call__(self, action: Array, reference: Array | None = None) -> Array:
        return clamp(reference + self.scale * action, self.lower, self.upper)

    def to(self, convert: Callable[[np.ndarray], Array]) -> ResidualJoints:
        return ResidualJoints(self.scale, convert(self.lower), convert(self.upper))


@dataclass(frozen=True)
class BaseState:
    """State of the base decoding, each (..., 3): the twist filter's two states (LPF output, rate-limited twist
    last commanded) and the wheel decoder's."""

    filtered: Array
    applied: Array
    wheels: DecoderState


@dataclass(frozen=True)
class Command:
    """One decoded action: the clipped action (..., 21), body joint targets (..., 18), base twist, steering targets
    and rolling rates (..., 3)."""

    action: Array
    body: Array
    twist: Array
    steer: Array
    rate: Array


@dataclass(frozen=True)
class BaseLaw:
    """The constants of the reactive law (:class:`~r1opt.planner.ReactivePlanner`) and of the wheel decoder
    (:class:`~r1opt.planner.WheelDecoder`), as arrays of one kind (numpy, or torch on a device)."""

    kp: Array  # (3,) K_p
    feedback_max: Array  # (3,) f_max
    twist_max: Array  # (3,) ξ_max
    step_max: Array  # (3,) a_ξ,max Δt
    alpha: float  # LPF gain
    contact_x: Array  # (3,) wheel contact points in the base frame (m)
    contact_y: Array
    radius: float  # r_w
    steer_lower: Array  # (3,) steering joint limits
    steer_upper: Array
    steer_step: Array  # (3,) steering rate bound × Δt
    rate_step: Array  # (3,) rolling acceleration bound × Δt
    rate_max: Array  # (3,) rolling rate bound
    s_on: float  # hysteresis thresholds on the contact speed
    s_off: float

    @classmethod
    def of(cls, planner: ReactivePlanner, decoder: WheelDecoder) -> BaseLaw:
        geometry, config = decoder.geometry, decoder.config
        return cls(planner.kp, planner.feedback_max, planner.limits.twist_max, planner.limits.accel_max * planner.dt,
                   planner.alpha, geometry.contacts[:, 0], geometry.contacts[:, 1], geometry.radius,
                   geometry.steer_lower, geometry.steer_upper, decoder.steer_step, decoder.rate_step,
                   np.full(3, config.wheel_rate_max), config.s_on, config.s_off)

    def to(self, convert: Callable[[np.ndarray], Array]) -> BaseLaw:
        arrays = {f.name: convert(getattr(self, f.name)) for f in dataclasses.fields(self)
                  if isinstance(getattr(self, f.name), np.ndarray)}
        return dataclasses.replace(self, **arrays)

    def contact_velocities(self, twist: Array) -> tuple[Array, Array]:
        """``v_i = (v_x − ω y_i, v_y + ω x_i)``: the two (..., 3) components of the wheel contact velocities."""
        vx, vy, omega = twist[..., 0:1], twist[..., 1:2], twist[..., 2:3]
        return vx - omega * self.contact_y, vy + omega * self.contact_x

    def twist_step(self, error: Array, reference: Array, state: BaseState) -> tuple[Array, Array]:
        """``ξ = RateLimit(LPF(Sat(ξ_ref + Sat(K_p e, f_max), ξ_max)), a_ξ,max Δt)`` (paper §9.1): the new (filtered,
        applied) twists, (..., 3)."""
        saturated = saturate(reference + saturate(self.kp * error, self.feedback_max), self.twist_max)
        filtered = low_pass_step(state.filtered, saturated, self.alpha)
        return filtered, rate_limit(state.applied, filtered, self.step_max)

    def wheel_step(self, twist: Array, state: DecoderState) -> DecoderState:
        """One frame of the decoder for (..., 3) twists: hysteresis ``h`` on the contact speed; the steering
        target the equivalent ``φ + kπ`` of the contact heading nearest the previous target,
        ``k = round((φ⁻ − φ)/π)``, moved by ±π back inside the joint limits (held while ``h = 0``); the steering
        command rate-limited towards it within the limits; the rolling rate ``(v_i · [cos φ, sin φ]) / r_w`` on
        the commanded heading, rate-limited and clipped to ``±φ̇_roll,max``."""
        xp = array_module(twist)
        vx, vy = self.contact_velocities(twist)
        speed = xp.hypot(vx, vy)
        moving = xp.where(speed >= self.s_on, True, xp.where(speed <= self.s_off, False, state.moving))
        heading = xp.arctan2(vy, vx)
        angle = heading + math.pi * xp.round((state.target - heading) / math.pi)
        angle = xp.where(angle > self.steer_upper, angle - math.pi, angle)
        angle = xp.where(angle < self.steer_lower, angle + math.pi, angle)
        target = xp.where(moving, angle, state.target)
        steer = clamp(rate_limit(state.steer, target, self.steer_step), self.steer_lower, self.steer_upper)
        rolling = (vx * xp.cos(steer) + vy * xp.sin(steer)) / self.radius
        rate = clamp(rate_limit(state.rate, rolling, self.rate_step), -self.rate_max, self.rate_max)
        return DecoderState(target, steer, rate, moving)


class BaseDecode:
    """Decodes 21-D policy actions (..., 21) into actuator targets; the planner and decoder run at the policy rate.
    ``body``: :class:`DirectionalScaling` (absolute mode) or :class:`ResidualJoints` (residual mode)."""

    def __init__(self, body: DirectionalScaling | ResidualJoints, offset_max: Array, clip: float,
                 base_scale: float, planner: ReactivePlanner, decoder: WheelDecoder):
        self.body = body
        self.offset_max = np.asarray(offset_max, dtype=float)
        self.clip = clip
        self.scale = np.r_[np.full(3, base_scale), np.ones(18)]  # S: the base dimensions scaled by k
        self.planner = planner
        self.decoder = decoder
        self.law = BaseLaw.of(planner, decoder)

    def to(self, convert: Callable[[np.ndarray], Array]) -> BaseDecode:
        """The same decoding with its constant arrays converted (e.g. to torch tensors on a device)."""
        out = object.__new__(BaseDecode)
        out.__dict__.update(self.__dict__, body=self.body.to(convert), offset_max=convert(self.offset_max),
                            scale=convert(self.scale), law=self.law.to(convert))
        return out

    def initial_state(self, twist: Array, steer: Array, rate: Array) -> BaseState:
        """State on reference frames (..., 3): filters at ``Sat(ξ_ref)``, wheels at the reference commands,
        hysteresis from the reference contact speeds."""
        xp, law = array_module(twist), self.law
        saturated = saturate(twist, law.twist_max)
        speed = xp.hypot(*law.contact_velocities(twist))
        return BaseState(saturated, saturated, DecoderState(steer, steer, rate, speed >= law.s_on))

    def commanded_pose(self, base_action: Array, reference_pose: Array) -> Array:
        """``p_cmd = p_ref + R(ψ_ref) (δ_x, δ_y)``, ``ψ_cmd = ψ_ref + δ_ψ`` with ``δ = ā_base ⊙ δ_max`` (..., 3)."""
        xp, offset = array_module(base_action), base_action * self.offset_max
        x, y, yaw = reference_pose[..., 0], reference_pose[..., 1], reference_pose[..., 2]
        wx, wy = to_heading_frame(-yaw, offset[..., 0], offset[..., 1], xp)  # R(ψ_ref) δ
        return xp.stack([x + wx, y + wy, yaw + offset[..., 2]], -1)

    def __call__(self, action: Array, reference_pose: Array, reference_twist: Array, reference_joints: Array,
                 base_pose: Array, state: BaseState) -> tuple[Command, BaseState]:
        """Decode the policy's ``action`` (..., 21) for bases at ``base_pose`` tracking ``reference_pose`` /
        ``reference_twist`` and bodies tracking ``reference_joints`` (..., 18)."""
        xp = array_module(action)
        action = saturate(self.scale * action, self.clip)
        error = pose_error(self.commanded_pose(action[..., :3], reference_pose), base_pose, xp)
        filtered, applied = self.law.twist_step(error, reference_twist, state)
        wheels = self.law.wheel_step(applied, state.wheels)
        command = Command(action, self.body(action[..., 3:], reference_joints), applied, wheels.steer, wheels.rate)
        return command, BaseState(filtered, applied, wheels)
