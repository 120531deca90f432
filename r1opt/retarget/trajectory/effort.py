"""Joint torques within the URDF's effort limits as rows of the trajectory QP (inverse dynamics, linearised).

A bend the kinematics allow can still be beyond the torso's motors: the MuJoCo rollout (paper §8, layer 4)
tracks the reference with servos whose force range is the URDF's ``effort``, and a torso folded far forward
needs more than its 100 N m just to hold itself (the demo: 188 N m on torso joint 1). The inverse dynamics of the
planar-base model, ``τ_t = M(q_t) a_t + h(q_t, v_t)`` (Pinocchio's RNEA: the base's acceleration and turn
included), with ``v_t = (q_{t+1} − q_{t−1}) / 2h`` and ``a_t = (q_{t+1} − 2q_t + q_{t−1}) / h²``, is linearised at
``q̄`` (``∂τ/∂q``, ``∂τ/∂v``, ``M`` from ``computeRNEADerivatives``)::

    τ_t ≈ τ̄_t + ∂τ/∂q (q_t − q̄_t) + ∂τ/∂v (v_t − v̄_t) + M (a_t − ā_t),     |τ_tj| ≤ (1 − m_τ) τ_max,j

(``m_τ``: ``effort_margin``, the servos' headroom for tracking errors). Rows touch frames ``t − 1 … t + 1``
(banded as the rest). Only body joints whose torque at ``q̄`` exceeds ``effort_select`` of their limit get
rows (the stage checks the exact torques after each solve and re-linearises where one is over). The rows are
elastic with ``effort_penalty`` per limit of excess (:class:`~r1opt.retarget.trajectory.admm.SparseQP`): torques the
motion cannot avoid are minimised, not a QP without a solution.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from r1opt.kinematics import RobotModel
from r1opt.retarget.trajectory.rows import Rows

FD_STEP = 1e-6  # rad/s or m/s: the base-velocity columns' finite-difference step


@dataclass(frozen=True)
class EffortLimits:
    """Body-joint torque bounds (21,) (inf for the base), the headroom ``margin`` and the row selection."""

    limit: np.ndarray
    margin: float
    select: float
    penalty: float = 0.0  # ρ of the rows per joint limit of violation (elastic rows; 0: hard)

    @classmethod
    def of(cls, robot: RobotModel, margin: float, select: float, penalty: float = 0.0) -> "EffortLimits":
        limit = np.array(robot.model.effortLimit, dtype=float)
        limit[:3] = np.inf
        limit[~(limit < 1e300)] = np.inf
        return cls(limit, margin, select, penalty)


def differences(q: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """(N − 2, 21) central velocity and acceleration of frames 1 … N − 2."""
    return (q[2:] - q[:-2]) / (2.0 * h), (q[2:] - 2.0 * q[1:-1] + q[:-2]) / (h * h)


def torques(robot: RobotModel, q: np.ndarray, h: float) -> np.ndarray:
    """(N − 2, 21) inverse-dynamics torques of frames 1 … N − 2 (module docstring)."""
    v, a = differences(q, h)
    return np.array([pin.rnea(robot.model, robot.data, q[t + 1], v[t], a[t]) for t in range(len(v))])


def effort_within(robot: RobotModel, q: np.ndarray, h: float, effort: EffortLimits, fixed: int = 0,
                  tau: np.ndarray | None = None) -> bool:
    """Every body joint's exact torque within its limit on the frames the rows constrain (``tau``: the
    :func:`torques` of ``q`` when already computed)."""
    if len(q) < 3:
        return True
    tau = torques(robot, q, h) if tau is None else tau
    return bool(np.all(np.abs(tau[max(fixed - 2, 0):]) <= effort.limit))


def _derivatives(robot: RobotModel, q: np.ndarray, v: np.ndarray, a: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """(3, 21, 21) ``∂τ/∂q``, ``∂τ/∂v``, ``M`` by ``computeRNEADerivatives``, with the planar base's columns replaced:
    its composite joint's are wrong there (pinocchio 3, checked against finite differences). The torques do
    not depend on the base pose (gravity is along z: planar motions leave it alone), and their base-velocity
    columns are forward differences of the RNEA from ``tau`` (its value at ``(q, v, a)``): ``τ`` is quadratic in
    ``v``, so a step of ``ε`` is off by ``ε ∂²τ/∂v²`` (1e-6 of the Coriolis terms)."""
    model, data = robot.model, robot.data
    out = np.array(pin.computeRNEADerivatives(model, data, q, v, a))
    out[0, :, :3] = 0.0
    for k in range(3):
        step = v.copy()
        step[k] += FD_STEP
        out[1, :, k] = (pin.rnea(model, data, q, step, a) - tau) / FD_STEP
    return out


def effort_rows(robot: RobotModel, q: np.ndarray, h: float, effort: EffortLimits, fixed: int,
                tau: np.ndarray | None = None) -> Rows:
    """Rows ``l ≤ G x ≤ u`` (63 columns: frames ``t − 1 … t + 1``) of the selected torques of frames
    ``t ≥ max(fixed − 1, 1)`` (module docstring), frame by frame and joint by joint, each divided by its joint's
    limit (``tau``: the :func:`torques` of ``q`` when already computed)."""
    N, nv = q.shape
    first = max(fixed - 1, 1)
    selected = np.zeros((max(N - 2, 0), nv), dtype=bool)  # frames 1 … N − 2
    if N >= 3 and first <= N - 2:
        tau = torques(robot, q, h) if tau is None else tau
        bounded = np.isfinite(effort.limit)
        selected[first - 1:] = bounded & (np.abs(tau[first - 1:]) > effort.select * np.where(bounded, effort.limit, 0))
    frames = np.flatnonzero(selected.any(axis=1)) + 1
    if not frames.size:
        return Rows(np.zeros((0, 3 * nv), int), np.zeros((0, 3 * nv)), np.zeros(0), np.zeros(0), effort.penalty)
    v, a = differences(q, h)
    derivatives = np.array([_derivatives(robot, q[t], v[t - 1], a[t - 1], tau[t - 1]) for t in frames])
    dq, dv, M = derivatives.transpose(1, 0, 2, 3)
    blocks = np.concatenate([-dv / (2 * h) + M / (h * h), dq - 2.0 * M / (h * h), dv / (2 * h) + M / (h * h)],
                            axis=2)  # (T', 21, 63): frames t − 1, t, t + 1
    which, joint = np.nonzero(selected[frames - 1])  # frame-major, joints ascending
    rows, frame = blocks[which, joint], frames[which]
    constant = tau[frame - 1, joint] - np.einsum("rc,rc->r", rows, np.hstack([q[frame - 1], q[frame], q[frame + 1]]))
    keep = (1.0 - effort.margin) * effort.limit[joint]
    return Rows((frame - 1)[:, None] * nv + np.arange(3 * nv), rows, -keep - constant,
                keep - constant).scaled(effort.limit[joint]).elastic(effort.penalty)
