"""The dense QP the backends solve, and the preallocated stack of task rows it is assembled from.

A set of task rows ``(J, e, w)`` (weights per row) and damping ``λ`` give the objective of paper eq. (3)
on the step ``x = Δq``::

    Σ_rows w ‖J x + e‖² + λ ‖x‖²  =  xᵀ (AᵀA + λI) x + 2 bᵀA x + const,    A = √w J,  b = √w e,

so the QP has ``H = AᵀA + λI`` and ``g = Aᵀb`` (the common factor 2 does not change the minimiser).
"""

from __future__ import annotations

import operator
from dataclasses import dataclass
from typing import NamedTuple, Sequence

import numpy as np

from r1opt.kinematics import RobotModel
from r1opt.qp import kernels
from r1opt.qp.config import QPConfig
from r1opt.qp.tasks import TASK_ROWS, FrameTask, FrameTaskBatch, PostureTask, Task

_NO_STEP = np.zeros(0)  # task_norms / level_norms without a step
_TARGET_VERSION = operator.attrgetter("target_version")
_NO_ROWS = np.zeros((0, 0))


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
    """Every task of every level in one preallocated Jacobian and residual.

    Rows, level after level: the level's frame tasks (6 each), then its other :class:`~r1opt.qp.tasks.Task` s
    (``rows`` each); the posture tasks (``nv`` each) may only sit in the last level and come last, so that level
    ``k`` is the contiguous row block :attr:`level_rows[k] <level_rows>` and every row before the postures is a
    dense row. The frame tasks are evaluated in one compiled batch (:class:`FrameTaskBatch`): straight into the
    stack when their rows are contiguous (no other task before the last frame task), else into a scratch block
    copied into place; posture tasks enter the normal equations as a diagonal. :meth:`evaluate` refills the
    buffers in place.
    """

    def __init__(self, levels: Sequence[Sequence[Task]], nv: int):
        frames = [[t for t in level if isinstance(t, FrameTask)] for level in levels]
        others = [[t for t in level if not isinstance(t, (FrameTask, PostureTask))] for level in levels]
        self.postures: tuple[PostureTask, ...] = (tuple(t for t in levels[-1] if isinstance(t, PostureTask))
                                                  if levels else ())
        misplaced = [t for level in levels[:-1] for t in level if isinstance(t, PostureTask)]
        unknown = [t for level in others for t in level if not isinstance(t, Task)]
        if misplaced or unknown:
            raise ValueError("solve_ik: levels hold Tasks, PostureTasks in the last level only; "
                             f"got {misplaced + unknown}")
        self.tasks: tuple[FrameTask, ...] = tuple(task for level in frames for task in level)
        self.task_names: tuple[str, ...] = tuple(task.frame for task in self.tasks)
        self.others: tuple[Task, ...] = tuple(task for level in others for task in level)
        if not self.tasks and not self.others:
            raise ValueError("solve_ik: no tasks given (levels must hold at least one FrameTask or other Task)")
        sizes = [TASK_ROWS * len(f) + sum(t.rows for t in o) for f, o in zip(frames, others)]
        sizes[-1] += nv * len(self.postures)
        bounds = np.cumsum([0] + sizes)
        self.level_rows: tuple[slice, ...] = tuple(slice(a, b) for a, b in zip(bounds[:-1], bounds[1:]))
        rows = int(bounds[-1])
        self.jacobian = np.zeros((rows, nv))
        self.error = np.zeros(rows)
        self.weights = np.zeros(rows)
        self.all_rows = slice(0, rows)
        frame_rows, other_rows = [], []
        for start, f, o in zip(bounds[:-1], frames, others):
            frame_rows.append(np.arange(start, start + TASK_ROWS * len(f)))
            start += TASK_ROWS * len(f)
            for task in o:
                other_rows.append(slice(start, start + task.rows))
                start += task.rows
        self._frame_index = np.concatenate(frame_rows)
        self._other_rows = tuple(other_rows)
        dense = slice(0, rows - nv * len(self.postures))
        self._posture_rows = [slice(dense.stop + nv * i, dense.stop + nv * (i + 1)) for i in range(len(self.postures))]
        self._posture_block = slice(dense.stop, rows)  # every posture block, (P·nv,) rows
        self.all_columns = np.arange(nv)  # every coordinate's index
        # views the kernels take (the buffers are only ever written in place)
        self._dense_views = (self.jacobian[dense], self.weights[dense], self.error[dense])
        self._posture_views = (self.weights[self._posture_block].reshape(-1, nv),
                               self.error[self._posture_block].reshape(-1, nv))
        self._normal_rows = (*self._dense_views, *self._posture_views)
        if np.array_equal(self._frame_index, np.arange(len(self._frame_index))):  # the frame rows come first
            block = slice(0, len(self._frame_index))
            self._frame_views = (self.jacobian[block], self.weights[block], self.error[block])
            self._scattered = False
        else:
            n = len(self._frame_index)
            self._frame_views = (np.zeros((n, nv)), np.zeros(n), np.zeros(n))
            self._scattered = True
        for block in self._posture_rows:
            self.jacobian[block] = np.eye(nv)
        self._row_level = np.repeat(np.arange(len(self.level_rows)), sizes)
        self._task_level = np.repeat(np.arange(len(self.level_rows)), [len(level) for level in frames])
        self._other_level = np.repeat(np.arange(len(self.level_rows)), [len(level) for level in others])
        self._batch = FrameTaskBatch(self.tasks, nv)
        self.evaluated_q: np.ndarray | None = None  # configuration the rows were last evaluated at
        self._targets_seen: tuple[int, ...] = ()
        self._active: dict[tuple[int, int], tuple[np.ndarray, np.ndarray]] = {}

    def refresh(self) -> None:
        """Read every task's current weights and targets; forget the evaluation if a target moved."""
        self._active: dict[tuple[int, int], tuple[np.ndarray, np.ndarray]] = {}
        if self.tasks:
            self._batch.read_weights(self._frame_views[1])
            if self._scattered:
                self.weights[self._frame_index] = self._frame_views[1]
        for task, block in zip(self.others, self._other_rows):
            self.weights[block] = task.weights
        for posture, weights, error in zip(self.postures, *self._posture_views):
            weights[:] = posture.weights
            if self.evaluated_q is not None:  # the reference may have moved: e = q − q*
                np.subtract(self.evaluated_q, posture.reference, out=error)
        versions = tuple(map(_TARGET_VERSION, self.tasks))
        if versions != self._targets_seen:
            self._targets_seen = versions
            self._batch.read_targets()
            self.evaluated_q = None
        if self.others:  # their targets are theirs to track: evaluate again
            self.evaluated_q = None

    def evaluate(self, robot: RobotModel, q: np.ndarray) -> None:
        """Residuals and Jacobians of every task at ``q`` (``robot.update(q)`` must have run)."""
        if self.tasks:
            jacobian, _, error = self._frame_views
            self._batch.evaluate(robot, error, jacobian)
            if self._scattered:
                self.error[self._frame_index], self.jacobian[self._frame_index] = error, jacobian
        for task, block in zip(self.others, self._other_rows):
            task.fill(robot, q, self.error[block], self.jacobian[block])
        for posture, error in zip(self.postures, self._posture_views[1]):
            np.subtract(q, posture.reference, out=error)
        self.evaluated_q = q

    def is_evaluated_at(self, q: np.ndarray) -> bool:
        """The rows hold ``q``'s residuals and Jacobians (whether the robot's kinematics are at ``q`` too is the
        caller's to ask: ``same_configuration(robot.updated_q, q)``)."""
        return same_configuration(self.evaluated_q, q)

    @property
    def normal_rows(self) -> tuple[np.ndarray, ...]:
        """The arrays :func:`~r1opt.qp.kernels.normal_equations` reads: the dense rows' ``J, w, e``, then the posture
        blocks' weights and errors ``(P, nv)``."""
        return self._normal_rows

    def damping(self, config: QPConfig) -> float:
        """``λ_e = λ + μ Σ w e²`` of the whole stack (``qp.damping``, ``qp.error_damping``)."""
        if config.error_damping > 0.0:
            return config.damping + config.error_damping * float(np.dot(self.weights, self.error**2))
        return config.damping

    def normal_equations(self, damping: float, error_damping: float,
                         free: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        """``H = Jᵀ W J + λ_e I``, ``g = Jᵀ W e`` of every row of the stack (the weighted QP of paper eq. 3),
        columns restricted to ``free`` (indices), with ``λ_e = λ + μ Σ w e²``. The same as :meth:`rows` of
        :attr:`all_rows` then :meth:`TaskRows.objective`, without gathering rows: the dense rows (frame and
        other tasks) as ``Jᵀ W J``, a zero weight adds
        nothing, and a posture block ``√w (I Δq + e)`` adds just ``diag(w)`` to ``H`` and ``w e`` to ``g``
        (:func:`~r1opt.qp.kernels.normal_equations`)."""
        if error_damping > 0.0:
            damping += error_damping * float(np.dot(self.weights, self.error**2))
        return kernels.normal_equations(*self._normal_rows, damping, self.all_columns if free is None else free)

    def rows(self, block: slice, free: np.ndarray | None) -> TaskRows:
        """Positive-weight rows of a block, columns restricted to the ``free`` coordinate indices."""
        active, sqrt_weight = self._active_rows(block)
        jacobian = self.jacobian[active]
        if free is not None:
            jacobian = jacobian[:, free]
        return TaskRows(jacobian, self.error[active], sqrt_weight)

    def _active_rows(self, block: slice) -> tuple[np.ndarray, np.ndarray]:
        """Indices (into the whole stack) of the block's positive-weight rows and their √w, cached until
        :meth:`refresh` reads new weights."""
        cached = self._active.get((block.start, block.stop))
        if cached is None:
            weights = self.weights[block]
            local = np.flatnonzero(weights > 0.0)
            cached = self._active[(block.start, block.stop)] = (local + block.start, np.sqrt(weights[local]))
        return cached

    def level_errors(self, dq: np.ndarray | None = None) -> np.ndarray:
        """``sqrt(Σ w e²)`` per level (K,); with a step ``dq`` (nv,), the linear model's prediction
        ``sqrt(Σ w (e + J dq)²)`` after it."""
        return kernels.level_norms(self.weights, self.error, self.jacobian, _NO_STEP if dq is None else dq,
                                   self._row_level, len(self.level_rows))

    def progress(self, metric: str, dq: np.ndarray | None = None) -> np.ndarray:
        """Per-level measure the solver judges steps by (K,), optionally after the linear step ``dq``:
        ``"weighted"``: ``sqrt(Σ w (e + J dq)²)`` (:meth:`level_errors`); ``"task_norms"``: the sum of the
        tasks' full residual norms ``Σ_i ‖e_i + J_i dq‖`` (frame tasks and other tasks; postures are no task to
        reach), weights ignored — zero-weight rows included, as in GMR's loop: a table that ignores a link's
        position (stage 1) still stops when its steps drive that position away."""
        if metric == "weighted":
            return self.level_errors(dq)
        jacobian, _, error = self._frame_views
        norms = kernels.task_norms(error, jacobian, _NO_STEP if dq is None else dq, self._task_level,
                                   len(self.level_rows))
        for block, level in zip(self._other_rows, self._other_level):
            residual = self.error[block] if dq is None else self.error[block] + self.jacobian[block] @ dq
            norms[level] += np.linalg.norm(residual)
        return norms

    def snapshot(self) -> StackErrors:
        """The residuals and weights now (copies), for reading task and level errors later."""
        return StackErrors(self.error.copy(), self.weights.copy(), self._row_level, len(self.level_rows),
                           self._frame_index)


def same_configuration(a: np.ndarray | None, b: np.ndarray) -> bool:
    """``a`` is the configuration ``b``, bit for bit (asked several times a solve: comparing the bytes costs a tenth of
    ``np.array_equal``; where they differ only as −0.0 / 0.0 the caller just evaluates again)."""
    return a is not None and a.tobytes() == b.tobytes()


class StackErrors(NamedTuple):  # immutable, and built in a fifth of a frozen dataclass's time: one a solve
    """Residuals and weights of a task stack at one configuration (a copy that later steps do not touch)."""

    residual: np.ndarray  # (rows,) e of every row: the frame tasks' 6 each, then the posture rows
    weights: np.ndarray  # (rows,) w of every row
    row_level: np.ndarray  # (rows,) level of each row
    levels: int
    frame_rows: np.ndarray  # (6F,) the frame tasks' rows, task after task

    @property
    def task_errors(self) -> np.ndarray:
        """(T, 2): position error ‖p − p*‖ (m) and orientation error ‖log3(R*ᵀR)‖ (rad) per frame task."""
        per_task = self.residual[self.frame_rows].reshape(-1, 2, 3)
        return np.sqrt(np.square(per_task).sum(axis=2))

    @property
    def level_errors(self) -> np.ndarray:
        """(K,) ``sqrt(Σ w e²)`` per level."""
        return kernels.level_norms(self.weights, self.residual, _NO_ROWS, _NO_STEP, self.row_level, self.levels)
