"""Centre-of-mass task: the robot's COM toward a target point (one :class:`~r1opt.qp.tasks.Task`, one file).

Residual and Jacobian (world frame; mink's ``ComTask``, on Pinocchio's ``centerOfMass`` / ``jacobianCenterOfMass``)::

    e = c(q) − c*,        J = ∂c/∂q = J_c        (ċ = J_c v, so e(q ⊕ Δq) ≈ e + J_c Δq)

with per-axis weights ``w`` (3,): a zero weight frees that axis (``[w, w, 0]`` keeps the COM over a ground point,
whatever its height).
"""

from __future__ import annotations

import numpy as np

from r1opt.kinematics import RobotModel
from r1opt.qp.tasks import row_weights


class ComTask:
    """``Σ_axes w_a (J_c Δq + c − c*)_a²`` (the :class:`~r1opt.qp.tasks.Task` protocol)."""

    rows = 3

    def __init__(self, weights: np.ndarray, target: np.ndarray):
        self.set_weights(weights)
        self.set_target(target)

    def __repr__(self) -> str:
        return f"ComTask(weights={self.weights.tolist()}, target={self.target.tolist()})"

    def set_weights(self, weights: np.ndarray) -> None:
        self.weights = row_weights("ComTask", weights, self.rows)

    def set_target(self, target: np.ndarray) -> None:
        """The world point ``c*`` (3,) the COM is pulled toward."""
        target = np.array(target, dtype=float)
        if target.shape != (3,) or not np.isfinite(target).all():
            raise ValueError(f"ComTask: target must be 3 finite numbers, got {target}")
        self.target = target

    def fill(self, robot: RobotModel, q: np.ndarray, error: np.ndarray, jacobian: np.ndarray) -> None:
        """``e = c(q) − c*`` and ``J = J_c(q)`` (Pinocchio's COM and its Jacobian at ``q``)."""
        jacobian[:] = robot.com_jacobian(q)
        error[:] = robot.data.com[0] - self.target
