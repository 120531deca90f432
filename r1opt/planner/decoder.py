"""Three-wheel swerve decoder: base twist → steering angles and rolling rates (paper §9.2–9.3).

For a base-frame twist ``(v_x, v_y, ω)`` and wheel contact point ``(x_i, y_i)`` in the base frame,
the contact-point velocity is ``v_i = (v_x − ω y_i, v_y + ω x_i)``; the wheel steers to
``φ_i = atan2(v_i,y, v_i,x)`` and rolls at ``φ̇_i = ‖v_i‖ / r_w``.

Per frame and per wheel (vectorised over the three wheels):

* **hysteresis** on the contact speed ``s_i = ‖v_i‖``: ``h_i = 1`` if ``s_i ≥ s_on``, ``0`` if
  ``s_i ≤ s_off``, else the previous ``h_i``. The paper gates on the base's linear speed; gating on
  each contact point's speed is the same for a pure translation and also steers the wheels when the
  base spins in place (zero linear speed, non-zero contact speeds).
* **equivalent representation**: among ``φ_i + kπ`` (rolling sign ``(−1)^k``) the one nearest the
  previous steering target ``φ⁻``, ``k = round((φ⁻ − φ_i)/π)``, moved by ±π back inside the steering
  joint limits if it left them; the joint is limited, so the distance is measured in joint space (it
  equals the wrapped distance away from the limits). With ``h_i = 0`` the previous target is held.
  That is the online rule (tracking decodes one frame at a time); a planned clip is decoded with
  ``lookahead``: the equivalents chosen over the whole clip (:mod:`r1opt.planner.steering`), so a wheel
  whose contact direction winds past its limit swings by π where it is slowest, not where it meets
  the limit, and a held wheel turns to its next heading.
* **bounds**: the steering command moves towards the target by at most ``φ̇_max Δt`` per frame and
  stays within the joint limits; the rolling rate is the contact velocity projected on the wheel's
  actual heading, ``(v_i · [cos φ_i, sin φ_i]) / r_w`` (``±‖v_i‖/r_w`` once aligned), moved by at
  most ``a_w,max Δt`` per frame and clipped to ``±φ̇_roll,max``.

The initial steering target is the direction of each wheel's first moving frame, so a clip starts
with aligned wheels.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from r1opt.errors import ModelError
from r1opt.kinematics import STEER_JOINTS, RobotModel
from r1opt.kinematics.planar import clamp, rate_limit, saturate
from r1opt.planner.config import DecoderConfig
from r1opt.planner.steering import planned_targets


@dataclass(frozen=True)
class WheelGeometry:
    """Contact points (3, 2) in the base frame, wheel radius and steering limits, from the robot model."""

    contacts: np.ndarray  # (3, 2) x_i, y_i (m)
    radius: float  # r_w (m)
    steer_lower: np.ndarray  # (3,) rad
    steer_upper: np.ndarray  # (3,) rad
    steer_rate_limit: np.ndarray  # (3,) rad/s, URDF velocity limit

    @classmethod
    def from_model(cls, robot: RobotModel) -> "WheelGeometry":
        """Wheel contacts at the neutral configuration (base at the world origin, so world = base frame)."""
        robot.update(robot.neutral())
        q_index = [robot.joint_q_index(name) for name in STEER_JOINTS]
        v_index = [robot.joint_v_index(name) for name in STEER_JOINTS]
        lower, upper = robot.position_limits()
        if np.any(upper[q_index] - lower[q_index] < np.pi):
            raise ModelError(f"{robot.urdf}: steering joints {STEER_JOINTS} must turn through at least π "
                             f"(limits {lower[q_index]} .. {upper[q_index]}) for every heading to be reachable")
        return cls(robot.wheel_contact_points()[:, :2].copy(), robot.wheel_radius,
                   lower[q_index], upper[q_index], robot.velocity_limits()[v_index])

    def contact_velocities(self, twist: np.ndarray) -> np.ndarray:
        """(..., 3, 2) contact-point velocities ``v_i = (v_x − ω y_i, v_y + ω x_i)`` of (..., 3) twists."""
        twist = np.asarray(twist)[..., None, :]
        x, y = self.contacts[:, 0], self.contacts[:, 1]
        return np.stack([twist[..., 0] - twist[..., 2] * y, twist[..., 1] + twist[..., 2] * x], axis=-1)

    def twist_from_wheels(self, steer: np.ndarray, rate: np.ndarray) -> np.ndarray:
        """(..., 3) least-squares twist from (..., 3) steering angles and rolling rates.

        Each wheel contributes ``r φ̇_i [cos φ_i, sin φ_i] = A_i ξ`` with ``A_i = [[1, 0, −y_i], [0, 1, x_i]]``;
        the stacked 6×3 system is solved with its pseudo-inverse.
        """
        velocity = self.radius * rate[..., None] * np.stack([np.cos(steer), np.sin(steer)], axis=-1)
        return velocity.reshape(*velocity.shape[:-2], 6) @ self._wheels_to_twist.T

    @cached_property
    def _wheels_to_twist(self) -> np.ndarray:
        """(3, 6) pseudo-inverse of the stacked contact rows ``A_i`` (:meth:`twist_from_wheels`), built once."""
        x, y = self.contacts[:, 0], self.contacts[:, 1]
        rows = np.stack([np.stack([np.ones(3), np.zeros(3), -y], -1), np.stack([np.zeros(3), np.ones(3), x], -1)], 1)
        return np.linalg.pinv(rows.reshape(6, 3))


def twist_errors(geometry: WheelGeometry, wheels: WheelCommands, twist: np.ndarray, moving_speed: float
                 ) -> tuple[np.ndarray, np.ndarray]:
    """How well (T, 3) wheel commands realise (T, 3) base twists: (T,) ``e_t = ‖(ξ(φ_t, φ̇_t) − ξ_t)_{v_x, v_y}‖`` with
    ``ξ(φ, φ̇)`` the least-squares twist of the wheels (:meth:`WheelGeometry.twist_from_wheels`), and (T,) whether the
    base moves there (some contact faster than ``moving_speed``)."""
    error = np.linalg.norm((geometry.twist_from_wheels(wheels.steer, wheels.rate) - twist)[:, :2], axis=1)
    return error, np.linalg.norm(geometry.contact_velocities(twist), axis=-1).max(axis=-1) > moving_speed


def recomposition_error(geometry: WheelGeometry, wheels: WheelCommands, twist: np.ndarray, moving_speed: float
                        ) -> dict[str, float]:
    """:func:`twist_errors` over the frames where the base moves: max and 99th percentile (m/s), the frame count."""
    error, moving = twist_errors(geometry, wheels, twist, moving_speed)
    if not moving.any():
        return {"max_m_s": 0.0, "p99_m_s": 0.0, "moving_frames": 0}
    return {"max_m_s": float(error[moving].max()), "p99_m_s": float(np.percentile(error[moving], 99)),
            "moving_frames": int(moving.sum())}


def speed_hysteresis(speed: np.ndarray, s_on: float, s_off: float, initial: np.ndarray | None = None) -> np.ndarray:
    """(T, ...) moving state ``h_t``: 1 where ``s_t ≥ s_on``, 0 where ``s_t ≤ s_off``, else ``h_{t−1}``
    (``h_{−1}`` = ``initial``, default 0).

    Vectorised as a forward fill of the frames where the state is decided.
    """
    decided = (speed >= s_on) | (speed <= s_off)
    frames = np.arange(len(speed)).reshape(-1, *([1] * (speed.ndim - 1)))
    last = np.maximum.accumulate(np.where(decided, frames, -1), axis=0)
    state = np.take_along_axis(speed >= s_on, np.maximum(last, 0), axis=0)
    before = np.zeros(speed.shape[1:], dtype=bool) if initial is None else np.asarray(initial, dtype=bool)
    return np.where(last >= 0, state, before)


@dataclass(frozen=True)
class DecoderState:
    """What the decoder carries from one frame to the next (each (3,)): steering target, steering command,
    rolling rate and hysteresis state. A clip split anywhere and decoded in two parts, the second from the
    first's last state, gets the same commands as decoded whole; online use decodes one frame at a time."""

    target: np.ndarray
    steer: np.ndarray
    rate: np.ndarray
    moving: np.ndarray


@dataclass(frozen=True)
class WheelCommands:
    """Per-frame steering commands (T, 3) rad, rolling rates (T, 3) rad/s, hysteresis state (T, 3) and the
    steering targets (T, 3) the commands move towards."""

    steer: np.ndarray
    rate: np.ndarray
    moving: np.ndarray
    target: np.ndarray

    def state(self, t: int = -1) -> DecoderState:
        """The decoder state after frame ``t`` (default the last): the start of the next :meth:`WheelDecoder.decode`."""
        return DecoderState(self.target[t].copy(), self.steer[t].copy(), self.rate[t].copy(), self.moving[t].copy())

    def roll_angle(self, dt: float) -> np.ndarray:
        """(T, 3) rolling joint angles: the integral of the rate, zero at the first frame."""
        return np.vstack([np.zeros((1, 3)), np.cumsum(self.rate[:-1] * dt, axis=0)])


def rate_limited(target: np.ndarray, start: np.ndarray, step: np.ndarray, lower: np.ndarray,
                 upper: np.ndarray) -> np.ndarray:
    """(T, n) follower of (T, n) targets: ``y_t = clip(RateLimit(u_t; y_{t−1}, Δ), lo, hi)``, ``y_{−1} = start``
    (:func:`~r1opt.kinematics.planar.rate_limit`).

    A sequential recurrence, run per column on Python floats (an order of magnitude cheaper per step
    than on small numpy arrays).
    """
    out = np.empty_like(target, dtype=float)
    for i in range(target.shape[1]):
        y, d, lo, hi = float(start[i]), float(step[i]), float(lower[i]), float(upper[i])
        column = []
        for u in target[:, i].tolist():
            y = clamp(rate_limit(y, u, d), lo, hi)
            column.append(y)
        out[:, i] = column
    return out


def nearest_equivalent(heading: float, previous: float, lower: float, upper: float) -> float:
    """The angle among ``heading + kπ`` nearest ``previous``, ``k = round((previous − heading)/π)``, moved by
    ±π back inside ``[lower, upper]`` if it left them."""
    angle = heading + math.pi * round((previous - heading) / math.pi)
    if angle > upper:
        angle -= math.pi
    if angle < lower:
        angle += math.pi
    return angle


class WheelDecoder:
    """Decoding of base twists into the six wheel commands: three sequential recurrences per wheel
    (steering target, rate-limited steering command, rate-limited rolling rate), the rest vectorised."""

    def __init__(self, geometry: WheelGeometry, config: DecoderConfig, dt: float):
        self.geometry = geometry
        self.config = config
        self.dt = dt
        self.steer_step = np.minimum(config.steer_rate_max, geometry.steer_rate_limit) * dt
        self.rate_step = np.full(3, config.wheel_acc_max * dt)

    def _initial_target(self, velocity: np.ndarray, speed: np.ndarray) -> np.ndarray:
        """Each wheel's heading at its first frame with ``s_i ≥ s_on`` (0 for a wheel that never moves)."""
        moving = speed >= self.config.s_on
        first = np.argmax(moving, axis=0)
        heading = np.arctan2(velocity[first, np.arange(3), 1], velocity[first, np.arange(3), 0])
        heading = np.where(moving.any(axis=0), heading, 0.0)
        lower, upper = self.geometry.steer_lower, self.geometry.steer_upper
        return np.array([nearest_equivalent(heading[i], 0.0, lower[i], upper[i]) for i in range(3)])

    def _steering_targets(self, heading: np.ndarray, moving: np.ndarray, start: np.ndarray) -> np.ndarray:
        """(T, 3) targets: the equivalent of ``heading_t`` nearest the previous target where moving, else held."""
        out = np.empty_like(heading)
        lower, upper = self.geometry.steer_lower.tolist(), self.geometry.steer_upper.tolist()
        for i in range(3):
            target, column = float(start[i]), []
            for angle, move in zip(heading[:, i].tolist(), moving[:, i].tolist()):
                if move:
                    target = nearest_equivalent(angle, target, lower[i], upper[i])
                column.append(target)
            out[:, i] = column
        return out

    def _rolling_rate(self, velocity: np.ndarray, steer: np.ndarray) -> np.ndarray:
        """Contact velocity (..., 3, 2) projected on the wheel heading, over the radius:
        ``(v_i · [cos φ, sin φ]) / r_w``."""
        return (velocity[..., 0] * np.cos(steer) + velocity[..., 1] * np.sin(steer)) / self.geometry.radius

    def initial_state(self, velocity: np.ndarray, speed: np.ndarray) -> DecoderState:
        """Start of a clip: steering target and command on each wheel's first moving heading, rolling rate the
        first frame's contact velocity along it, hysteresis at rest."""
        return self._aligned_state(velocity[0], self._initial_target(velocity, speed))

    def _aligned_state(self, velocity: np.ndarray, steer: np.ndarray) -> DecoderState:
        """At rest, target and command on ``steer``, rolling at the (3, 2) first contact velocities along it."""
        rolling = saturate(self._rolling_rate(velocity, steer), self.config.wheel_rate_max)
        return DecoderState(steer, steer, rolling, np.zeros(3, dtype=bool))

    def decode(self, twist: np.ndarray, state: DecoderState | None = None, lookahead: bool = False) -> WheelCommands:
        """Decode (T, 3) base-frame twists into :class:`WheelCommands`, continuing from ``state`` (the previous
        frame's, see :meth:`WheelCommands.state`) or from :meth:`initial_state` of the clip.

        ``lookahead``: the steering targets are chosen over the whole of ``twist``
        (:func:`~r1opt.planner.steering.planned_targets`: no swing by π at speed where a slower frame or a stop
        allows it, held wheels turned to their next heading) rather than frame by frame; for planned clips.
        """
        cfg, geometry = self.config, self.geometry
        velocity = geometry.contact_velocities(twist)  # (T, 3, 2)
        speed = np.linalg.norm(velocity, axis=-1)
        heading = np.arctan2(velocity[..., 1], velocity[..., 0])
        if lookahead:
            moving = speed_hysteresis(speed, cfg.s_on, cfg.s_off, None if state is None else state.moving)
            target = planned_targets(heading, speed, moving, None if state is None else state.target,
                                     geometry.steer_lower, geometry.steer_upper, self.steer_step)
            if state is None:
                state = self._aligned_state(velocity[0], target[0])
        else:
            state = self.initial_state(velocity, speed) if state is None else state
            moving = speed_hysteresis(speed, cfg.s_on, cfg.s_off, state.moving)
            target = self._steering_targets(heading, moving, state.target)
        steer = rate_limited(target, state.steer, self.steer_step, geometry.steer_lower, geometry.steer_upper)
        rate_max = np.full(3, cfg.wheel_rate_max)
        rate = rate_limited(self._rolling_rate(velocity, steer), state.rate, self.rate_step, -rate_max, rate_max)
        return WheelCommands(steer, rate, moving, target)
