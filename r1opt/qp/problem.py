"""The dense QP the backends solve, and the preallocated stack of task rows it is assembled from.

A set of task rows ``(J, e, w)`` (weights per row) and damping ``λ`` give the objective of paper eq. (3)
on the step ``x = Δq``::

    Σ_rows w ‖J x + e‖² + λ ‖x‖²  =  xᵀ (AᵀA + λI) x + 2 bᵀA x + const,    A = √w J,  b = √w e,

so the QP has ``H = AᵀA + λI`` and ``g = Aᵀb`` (the common factor 2 does not change the minimiser).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from r1opt.kinematics import RobotModel
from r1opt.qp.tasks import TASK_ROWS, FrameTask, FrameTaskBatch


@dataclass
class QPProblem:
    """``min ½ xᵀHx + gᵀx  s.t.  l ≤ C x ≤ u,  lb ≤ x ≤ ub`` (``C`` may have zero rows)."""

    H: np.ndarray
    g: np.ndarray
    C: np.ndarray
    l: np.ndarray
    u: np.ndarray
    lb: np.ndarray
    ub: np.ndarray

    @property
    def n(self) -> int:
        return self.g.shape[0]

    @property
    def n_in(self) -> int:
        return self.C.shape[0]


@dataclass(frozen=True)
class TaskRows:
    """The active (positive-weight) rows of a block of tasks, restricted to the free coordinates."""

    jacobian: np.ndarray  # (m, n_free) J
    error: np.ndarray  # (m,) e
    sqrt_weight: np.ndarray  # (m,) √w

    @property
    def weighted_error_sq(self) -> float:
        """``Σ w e²`` over the rows."""
        return float(np.dot(self.sqrt_weight * self.error, self.sqrt_weight * self.error))

    def weighted(self) -> tuple[np.ndarray, np.ndarray]:
        """``A = √w J`` and ``b = √w e``."""
        return self.sqrt_weight[:, None] * self.jacobian, self.sqrt_weight * self.error

    def objective(self, damping: float) -> tuple[np.ndarray, np.ndarray]:
        """``H = AᵀA + λI``, ``g = Aᵀb``."""
        A, b = self.weighted()
        H = A.T @ A
        H.flat[:: H.shape[0] + 1] += damping
        return H, A.T @ b


class TaskStack:
    """Every task of every level in one preallocated ``(6T, nv)`` Jacobian and ``(6T,)`` residual.

    Level ``k`` is the contiguous row block :attr:`level_rows[k] <level_rows>`; tasks keep their order.
    :meth:`evaluate` refills the buffers in place from the robot's current kinematics.
    """

    def __init__(self, levels: Sequence[Sequence[FrameTask]], nv: int):
        self.tasks: tuple[FrameTask, ...] = tuple(task for level in levels for task in level)
        if not self.tasks:
            raise ValueError("solve_ik: no tasks given (levels must hold at least one FrameTask)")
        sizes = np.cumsum([0] + [len(level) for level in levels]) * TASK_ROWS
        self.level_rows: tuple[slice, ...] = tuple(slice(a, b) for a, b in zip(sizes[:-1], sizes[1:]))
        rows = TASK_ROWS * len(self.tasks)
        self.jacobian = np.zeros((rows, nv))
        self.error = np.zeros(rows)
        self.weights = np.zeros(rows)
        self.all_rows = slice(0, rows)
        self._row_level = np.repeat(np.arange(len(self.level_rows)), [b.stop - b.start for b in self.level_rows])
        self._batch = FrameTaskBatch(self.tasks, nv)

    def evaluate(self, robot: RobotModel) -> None:
        """Residuals, Jacobians and current weights of every task (after ``robot.update(q)``)."""
        self._batch.evaluate(robot, self.error, self.jacobian, self.weights)

    def rows(self, block: slice, free: np.ndarray | None) -> TaskRows:
        """Positive-weight rows of a block, columns restricted to the ``free`` coordinate indices."""
        weights = self.weights[block]
        active = np.flatnonzero(weights > 0.0)
        jacobian = self.jacobian[block][active]
        if free is not None:
            jacobian = jacobian[:, free]
        return TaskRows(jacobian, self.error[block][active], np.sqrt(weights[active]))

    def level_errors(self, dq: np.ndarray | None = None) -> np.ndarray:
        """``sqrt(Σ w e²)`` per level (K,); with a step ``dq`` (nv,), the linear model's prediction
        ``sqrt(Σ w (e + J dq)²)`` after it."""
        residual = self.error if dq is None else self.error + self.jacobian @ dq
        weighted_sq = self.weights * residual**2
        return np.sqrt(np.bincount(self._row_level, weights=weighted_sq, minlength=len(self.level_rows)))

    def task_errors(self) -> np.ndarray:
        """(T, 2): position error ‖p − p*‖ (m) and orientation error ‖log3(R*ᵀR)‖ (rad) per task."""
        per_task = self.error.reshape(-1, 2, 3)
        return np.linalg.norm(per_task, axis=2)
