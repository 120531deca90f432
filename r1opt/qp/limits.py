"""Joint limits as box rows on the step ``Δq = v·dt`` (mink's ``ConfigurationLimit`` / ``VelocityLimit``).

Each limit bounds the step affinely in the configuration over the ``nv`` coordinates (±inf where unbounded)::

    a_lo − g ⊙ q  ≤  Δq  ≤  a_hi − g ⊙ q        (:meth:`Limit.affine` gives ``a_lo, a_hi, g``)

:class:`StepBox` stacks the limits' ``(a_lo, a_hi, g)`` once per solve (they change between solves: anchors,
bands) and intersects them at every step in one compiled call (:func:`r1opt.qp.kernels.step_box`).
They hold in every QP of every level.
"""

from __future__ import annotations

import math
from typing import Protocol, Sequence

import numpy as np

from r1opt.kinematics import RobotModel
from r1opt.qp import kernels
from r1opt.qp.config import QPConfig


class Limit(Protocol):
    """Anything that bounds the step affinely in the configuration: ``a_lo − g ⊙ q ≤ Δq ≤ a_hi − g ⊙ q``."""

    def affine(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]: ...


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
        self._affine = (gain * self.lower, gain * self.upper, np.full(robot.nv, gain))

    def affine(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return self._affine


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
        self._free, self._anchored = np.zeros_like(self.max_step), np.ones_like(self.max_step)
        self.anchor = None

    @property
    def anchor(self) -> np.ndarray | None:
        """The configuration the box is centred on (None: the step alone is bounded)."""
        return self._anchor

    @anchor.setter
    def anchor(self, anchor: np.ndarray | None) -> None:
        self._anchor = anchor
        if anchor is None:
            self._affine = (-self.max_step, self.max_step, self._free)
        else:  # the box, computed once per anchor (every solve of a frame reads it)
            self._affine = (anchor - self.max_step, anchor + self.max_step, self._anchored)

    def affine(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return self._affine

    def interval(self, index: int) -> tuple[float, float]:
        """The anchor's box on coordinate ``index``, ``q_anchor ± v_max dt`` (±inf without an anchor)."""
        if self.anchor is None:
            return -math.inf, math.inf
        low, high, _ = self._affine
        return float(low[index]), float(high[index])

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
        self._affine = (np.full(nv, -np.inf), np.full(nv, np.inf), np.zeros(nv))

    def set(self, low: float, high: float) -> None:
        if not low <= high:
            raise ValueError(f"CoordinateBand: expected low <= high, got {low!r}, {high!r}")
        a_lo, a_hi, gain = self._affine
        a_lo[self.index], a_hi[self.index], gain[self.index] = self.gain * low, self.gain * high, self.gain

    def clear(self) -> None:
        a_lo, a_hi, gain = self._affine
        a_lo[self.index], a_hi[self.index], gain[self.index] = -np.inf, np.inf, 0.0

    def affine(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return self._affine


def default_limits(robot: RobotModel, config: QPConfig) -> list[Limit]:
    """Configuration limits with ``qp.limit_gain``: what an :class:`~r1opt.qp.IKSolver` bounds without ``limits``
    (velocity limits need the caller's step duration: ``VelocityLimit(robot, dt)``, the retargeter's is one frame)."""
    return [ConfigurationLimit(robot, config.limit_gain)]


class StepBox:
    """The intersection of ``limits``, their ``(a_lo, a_hi, g)`` stacked into ``(k, nv)`` arrays by :meth:`refresh`
    (once per solve: anchors and bands move between solves) and evaluated at each step in one compiled call::

        max_k (a_lo,k − g_k ⊙ q)  ≤  Δq  ≤  min_k (a_hi,k − g_k ⊙ q)

    Where it is empty (a ``q`` outside its position bounds by more than one velocity-limited step can fix) both
    bounds become the one nearer zero, so the box stays feasible and the step moves back as fast as the velocity
    limit allows."""

    def __init__(self, limits: Sequence[Limit], nv: int):
        self.limits = tuple(limits)
        self.a_lo, self.a_hi, self.gain = (np.zeros((len(self.limits), nv)) for _ in range(3))
        self.refresh()

    def refresh(self) -> None:
        """Read every limit's current affine parts."""
        for k, limit in enumerate(self.limits):
            self.a_lo[k], self.a_hi[k], self.gain[k] = limit.affine()

    def bounds(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return kernels.step_box(q, self.a_lo, self.a_hi, self.gain)
