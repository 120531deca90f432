"""Joint limits as box rows on the step ``Δq = v·dt`` (mink's ``ConfigurationLimit`` / ``VelocityLimit``).

Each limit gives lower and upper bounds ``lo(q) ≤ Δq ≤ hi(q)`` over the ``nv`` coordinates (±inf where
unbounded); :func:`step_bounds` intersects them. Both are enforced in every QP of every level.
"""

from __future__ import annotations

from typing import Protocol, Sequence

import numpy as np

from r1opt.kinematics import RobotModel
from r1opt.qp.config import QPConfig


class Limit(Protocol):
    """Anything that bounds the step at a configuration."""

    def bounds(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]: ...


class ConfigurationLimit:
    """Keep ``q ⊕ Δq`` inside ``[q_min, q_max]``, approaching a bound by at most a fraction ``gain`` per step::

        gain·(q_min − q) ≤ Δq ≤ gain·(q_max − q)

    (for models with ``nq == nv``, where ``⊕`` is addition: the IK model). A ``q`` outside its bounds gets
    a step that moves it back in.
    """

    def __init__(self, robot: RobotModel, gain: float):
        if robot.nq != robot.nv:
            raise ValueError(f"{robot.urdf}: ConfigurationLimit needs a model with nq == nv (the IK model), "
                             f"got nq={robot.nq}, nv={robot.nv}")
        if not 0.0 < gain <= 1.0:
            raise ValueError(f"ConfigurationLimit: gain must be in (0, 1], got {gain!r}")
        self.lower, self.upper = robot.position_limits()
        self.gain = gain

    def bounds(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self.gain * (self.lower - q), self.gain * (self.upper - q)


class VelocityLimit:
    """``|v| ≤ v_max`` from the URDF over a step of ``dt``: ``|Δq| ≤ v_max·dt`` (inf for the base).

    With an :attr:`anchor` (the previous frame's solution, when ``dt`` is one frame of a clip) the bound holds
    for the frame's total motion however many IK iterations it takes, ``|q ⊕ Δq − q_anchor| ≤ v_max·dt``::

        q_anchor − q − v_max·dt  ≤  Δq  ≤  q_anchor − q + v_max·dt
    """

    def __init__(self, robot: RobotModel, dt: float):
        if not dt > 0.0:
            raise ValueError(f"VelocityLimit: dt must be > 0, got {dt!r}")
        self.max_step = robot.velocity_limits() * dt
        self.anchor: np.ndarray | None = None

    def bounds(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if self.anchor is None:
            return -self.max_step, self.max_step
        return self.anchor - q - self.max_step, self.anchor - q + self.max_step

    def clip(self, q: np.ndarray) -> np.ndarray:
        """``q`` clipped into the anchor's box (for values set directly rather than by a step)."""
        if self.anchor is None:
            return q
        return np.clip(q, self.anchor - self.max_step, self.anchor + self.max_step)

    def toward(self, q: np.ndarray, target: np.ndarray, columns) -> np.ndarray:
        """``q`` with the ``columns`` moved from the anchor toward ``target`` along a straight line, as far as the box
        allows: ``q_anchor + s Δ`` with the largest ``s ≤ 1`` that keeps every ``|s Δ_j| ≤ v_j dt``, so the joints
        move together (clipping each alone lets the nearest arrive first). Without an anchor: ``target`` itself."""
        q = q.copy()
        if self.anchor is None:
            q[columns] = target[columns]
            return q
        delta = target[columns] - self.anchor[columns]
        reach = np.divide(self.max_step[columns], np.abs(delta), out=np.full(delta.shape, np.inf), where=delta != 0)
        scale = float(reach.min(initial=np.inf))
        q[columns] = target[columns] if scale >= 1.0 else self.anchor[columns] + scale * delta  # exact on arrival
        return q


class CoordinateBand:
    """A per-call position band on one coordinate ``i``, approached like :class:`ConfigurationLimit`::

        gain·(low − q_i) ≤ Δq_i ≤ gain·(high − q_i)

    (the other coordinates unbounded). :meth:`set` moves the band, :meth:`clear` lifts it. The retargeter's
    yaw safeguard is one: torso_joint4 within ``chest_yaw ± max_torso_yaw`` (paper §6.3).
    """

    def __init__(self, nv: int, index: int, gain: float):
        if not 0.0 < gain <= 1.0:
            raise ValueError(f"CoordinateBand: gain must be in (0, 1], got {gain!r}")
        self.index, self.gain = index, gain
        self._lower, self._upper = np.full(nv, -np.inf), np.full(nv, np.inf)
        self.band: tuple[float, float] | None = None

    def set(self, low: float, high: float) -> None:
        if not low <= high:
            raise ValueError(f"CoordinateBand: expected low <= high, got {low!r}, {high!r}")
        self.band = (low, high)

    def clear(self) -> None:
        self.band = None

    def bounds(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        i = self.index
        if self.band is None:
            self._lower[i], self._upper[i] = -np.inf, np.inf
        else:
            self._lower[i] = self.gain * (self.band[0] - q[i])
            self._upper[i] = self.gain * (self.band[1] - q[i])
        return self._lower, self._upper


def default_limits(robot: RobotModel, config: QPConfig) -> list[Limit]:
    """Configuration limits with ``qp.limit_gain``: what an :class:`~r1opt.qp.IKSolver` bounds without ``limits``
    (velocity limits need the caller's step duration: ``VelocityLimit(robot, dt)``, the retargeter's is one frame)."""
    return [ConfigurationLimit(robot, config.limit_gain)]


def step_bounds(limits: Sequence[Limit], q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Intersection ``max_i lo_i ≤ Δq ≤ min_i hi_i``. Where it is empty (a ``q`` outside its position
    bounds by more than one velocity-limited step can fix) both bounds become the one nearer zero, so the
    box stays feasible and the step moves back as fast as the velocity limit allows."""
    lower, upper = limits[0].bounds(q)
    if len(limits) == 1:
        return lower, upper
    lower, upper = lower.copy(), upper.copy()
    for limit in limits[1:]:
        lo, hi = limit.bounds(q)
        np.maximum(lower, lo, out=lower)
        np.minimum(upper, hi, out=upper)
    empty = lower > upper
    if empty.any():
        slower = np.where(np.abs(lower) < np.abs(upper), lower, upper)
        lower[empty] = upper[empty] = slower[empty]
    return lower, upper
