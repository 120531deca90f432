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
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from r1opt.kinematics.planar import clamp, pose_error, saturate, to_heading_frame
from r1opt.planner import DecoderState, ReactivePlanner, WheelDecoder


@dataclass(frozen=True)
class DirectionalScaling:
    """``q_cmd = q_def + ā (γ (q_max − q_def) if ā ≥ 0 else γ (q_def − q_min))`` per joint (paper §12)."""

    default: np.ndarray  # (n,) q_def
    lower: np.ndarray  # (n,) q_min
    upper: np.ndarray  # (n,) q_max
    gamma: float

    def __post_init__(self):
        if np.any(self.default < self.lower) or np.any(self.default > self.upper):
            raise ValueError("the default pose must lie within the joint limits")
        object.__setattr__(self, "_up", self.gamma * (self.upper - self.default))  # spans computed once
        object.__setattr__(self, "_down", self.gamma * (self.default - self.lower))

    def __call__(self, action: np.ndarray, reference: np.ndarray | None = None) -> np.ndarray:
        """Joint targets of the clipped body action (the reference is not used: absolute mode)."""
        return self.default + action * np.where(action >= 0.0, self._up, self._down)


@dataclass(frozen=True)
class ResidualJoints:
    """``q_cmd = clip(q_ref + ā σ_r, q_min, q_max)`` per joint: the reference plus a scaled residual."""

    scale: float  # σ_r (rad at ā = 1)
    lower: np.ndarray  # (n,) q_min
    upper: np.ndarray  # (n,) q_max

    def __call__(self, action: np.ndarray, reference: np.ndarray | None = None) -> np.ndarray:
        return clamp(reference + self.scale * action, self.lower, self.upper)


@dataclass
class BaseState:
    """Per-environment state of the base decoding: the twist filter's two states and the wheel decoder's."""

    filtered: list[float]  # LPF output (v_x, v_y, ω)
    applied: list[float]  # rate-limited twist last commanded
    wheels: DecoderState


@dataclass(frozen=True)
class Command:
    """One decoded action: the clipped action (21,), body joint targets (18,), base twist (3,), steering targets (3,),
    rolling rates (3,)."""

    action: np.ndarray
    body: np.ndarray
    twist: np.ndarray
    steer: np.ndarray
    rate: np.ndarray


class BaseDecode:
    """Decodes a 21-D policy action into actuator targets; the planner and decoder run at the policy rate.
    ``body``: :class:`DirectionalScaling` (absolute mode) or :class:`ResidualJoints` (residual mode)."""

    def __init__(self, body: DirectionalScaling | ResidualJoints, offset_max: np.ndarray, clip: float,
                 base_scale: float, planner: ReactivePlanner, decoder: WheelDecoder):
        self.body = body
        self.offset_max = np.asarray(offset_max, dtype=float)
        self.clip = clip
        self.scale = np.r_[np.full(3, base_scale), np.ones(18)]  # S: the base dimensions scaled by k
        self.planner = planner
        self.decoder = decoder

    def initial_state(self, twist: np.ndarray, steer: np.ndarray, rate: np.ndarray) -> BaseState:
        """State on a reference frame: filters at ``Sat(ξ_ref)``, wheels at the reference commands, hysteresis from
        the reference contact speeds."""
        saturated = saturate(np.asarray(twist, dtype=float), self.planner.limits.twist_max).tolist()
        speed = np.linalg.norm(self.decoder.geometry.contact_velocities(twist), axis=-1)
        wheels = DecoderState(np.array(steer, dtype=float), np.array(steer, dtype=float), np.array(rate, dtype=float),
                              speed >= self.decoder.config.s_on)
        return BaseState(list(saturated), list(saturated), wheels)

    def commanded_pose(self, base_action: np.ndarray, reference_pose: np.ndarray) -> list[float]:
        """``p_cmd = p_ref + R(ψ_ref) (δ_x, δ_y)``, ``ψ_cmd = ψ_ref + δ_ψ`` with ``δ = ā_base ⊙ δ_max`` (on floats: one
        pose per step)."""
        (dx, dy, dyaw), (x, y, yaw) = (base_action * self.offset_max).tolist(), reference_pose.tolist()
        wx, wy = to_heading_frame(-yaw, dx, dy, math)  # R(ψ_ref) δ
        return [x + wx, y + wy, yaw + dyaw]

    def __call__(self, action: np.ndarray, reference_pose: np.ndarray, reference_twist: np.ndarray,
                 reference_joints: np.ndarray, base_pose: np.ndarray, state: BaseState) -> tuple[Command, BaseState]:
        """Decode the policy's ``action`` (21,) for a base at ``base_pose`` tracking ``reference_pose`` /
        ``reference_twist`` and the body tracking ``reference_joints`` (18,)."""
        action = saturate(self.scale * action, self.clip)
        error = pose_error(self.commanded_pose(action[:3], reference_pose), base_pose.tolist(), math)
        filtered, applied = self.planner.twist_step(error, reference_twist.tolist(), state.filtered, state.applied)
        twist = np.array(applied)
        wheels = self.decoder.decode(twist[None], state.wheels)
        command = Command(action, self.body(action[3:], reference_joints), twist, wheels.steer[0], wheels.rate[0])
        return command, BaseState(filtered, applied, wheels.state())
