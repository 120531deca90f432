"""Frame tasks: the pose residual of one robot frame and its Jacobian (paper §3, eq. of the IK objective).

Convention (the one every task and limit of :mod:`r1opt.qp` uses): the QP variable is the tangent step
``Δq = v·dt`` and a task is linearised as ``e(q ⊕ Δq) ≈ e(q) + J(q) Δq``, so the task term
``w ‖J Δq + e‖²`` drives the residual to zero in one full (Gauss–Newton) step.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Protocol, Sequence, runtime_checkable

import numpy as np
import pinocchio as pin

from r1opt.kinematics import RobotModel
from r1opt.qp import kernels

#: rows a frame task contributes: 3 position, then 3 orientation
TASK_ROWS = 6
_TARGET_VERSIONS = itertools.count()


def row_weights(owner: str, weights: np.ndarray, rows: int | None = None) -> np.ndarray:
    """``weights`` as a float vector (of ``rows`` entries when given), every entry finite and ``≥ 0``."""
    weights = np.array(weights, dtype=float)
    if weights.ndim != 1 or (rows is not None and weights.shape != (rows,)) or not (
            np.isfinite(weights).all() and (weights >= 0).all()):
        size = f"{rows} " if rows is not None else ""
        raise ValueError(f"{owner}: weights must be a vector of {size}finite, non-negative numbers, got {weights}")
    return weights


@runtime_checkable
class Task(Protocol):
    """A block of weighted residual rows of the QP objective, ``Σ_rows w (J Δq + e)²`` (paper eq. 3).

    ``rows`` residuals with per-row ``weights`` (rows,) that the caller may change between solves; :meth:`fill`
    writes the residual ``e`` (rows,) and Jacobian ``J`` (rows, nv) at ``q`` after ``robot.update(q)``, with
    ``e(q ⊕ Δq) ≈ e + J Δq``. :class:`FrameTask` and :class:`PostureTask` have fast paths in
    :class:`~r1opt.qp.problem.TaskStack` (one compiled batch, a diagonal); any other task is one class with
    these three members (:class:`~r1opt.qp.com_task.ComTask`).
    """

    weights: np.ndarray

    @property
    def rows(self) -> int: ...

    def fill(self, robot: RobotModel, q: np.ndarray, error: np.ndarray, jacobian: np.ndarray) -> None: ...


class FrameTask:
    """Pose task on one frame: position weight ``w_p`` on 3 rows, orientation weight ``w_R`` on 3 rows.

    Residual, both parts in the world frame, with ``(p, R)`` the frame's placement and ``(p*, R*)`` the
    target::

        e = [ p − p* ;  R* log3(R*ᵀ R) ]        (R* log3(R*ᵀ R) = log3(R R*ᵀ): the world-frame rotation
                                                 vector that takes R* to R)

    Jacobian ``J`` with ``e(q ⊕ Δq) ≈ e(q) + J Δq``: see :class:`FrameTaskBatch`, which evaluates
    ``(e, J)`` for many tasks at once (:meth:`linearize` does it for this one task alone).

    Weights are plain attributes the caller may switch between solves (stage-1 / stage-2 tables);
    a zero weight removes those rows from the QP.
    """

    def __init__(self, frame: str, position_weight: float, orientation_weight: float):
        self.frame = frame
        self.weights = np.zeros(TASK_ROWS)
        self.set_weights(position_weight, orientation_weight)
        self.set_target(pin.SE3.Identity())

    def __repr__(self) -> str:
        return f"FrameTask({self.frame!r}, position_weight={self.weights[0]}, orientation_weight={self.weights[3]})"

    @property
    def position_weight(self) -> float:
        return float(self.weights[0])

    @property
    def orientation_weight(self) -> float:
        return float(self.weights[3])

    def set_weights(self, position_weight: float, orientation_weight: float) -> None:
        """Set ``(w_p, w_R)``; both must be finite and non-negative."""
        if not (0.0 <= position_weight < math.inf and 0.0 <= orientation_weight < math.inf):  # NaN fails too
            raise ValueError(f"FrameTask {self.frame!r}: position_weight and orientation_weight must be finite and "
                             f">= 0, got {position_weight!r}, {orientation_weight!r}")
        self.weights[:3] = position_weight
        self.weights[3:] = orientation_weight

    def set_target(self, target: pin.SE3) -> None:
        """Target placement of the frame in the world."""
        self.set_target_arrays(target.rotation, target.translation)

    def set_target_arrays(self, rotation: np.ndarray, translation: np.ndarray) -> None:
        """Target from a rotation matrix (3, 3) and a world position (3,), without building an SE3."""
        self.target_rotation = np.array(rotation, dtype=float)  # (3, 3) R*
        self.target_translation = np.array(translation, dtype=float)  # (3,) p*
        self.target_version = next(_TARGET_VERSIONS)  # a new number for every new target

    @property
    def target(self) -> pin.SE3:
        """The target placement as an SE3."""
        return pin.SE3(self.target_rotation, self.target_translation)

    def set_target_pose(self, position: np.ndarray, wxyz: np.ndarray) -> None:
        """Target from a world position (3,) and a wxyz unit quaternion (4,) (the project's convention)."""
        w, x, y, z = np.asarray(wxyz, dtype=float)
        rotation = pin.Quaternion(w, x, y, z).normalized().matrix()
        self.set_target(pin.SE3(rotation, np.asarray(position, dtype=float)))

    rows = TASK_ROWS

    def fill(self, robot: RobotModel, q: np.ndarray, error: np.ndarray, jacobian: np.ndarray) -> None:
        """The :class:`Task` protocol, one task alone (a stack evaluates its frame tasks in one batch)."""
        error[:], jacobian[:] = self.linearize(robot)

    def linearize(self, robot: RobotModel) -> tuple[np.ndarray, np.ndarray]:
        """``(e (6,), J (6, nv))`` at the last ``robot.update(q)`` (allocating; for inspection and tests)."""
        error, jacobian = np.zeros(TASK_ROWS), np.zeros((TASK_ROWS, robot.nv))
        batch = FrameTaskBatch([self], robot.nv)
        batch.read_targets()
        batch.evaluate(robot, error, jacobian)
        return error, jacobian

    def residual(self, robot: RobotModel) -> np.ndarray:
        """``e`` (6,) at the last ``robot.update(q)``."""
        return self.linearize(robot)[0]


class PostureTask:
    """Joint-space regularisation toward a reference configuration, per-coordinate weights ``w`` (nv,)::

        Σ_j w_j (q_j + Δq_j − q*_j)²   =   ‖ √W (I Δq + e) ‖²,   e = q − q*   (for nq = nv models)

    It keeps redundant directions (the torso's three pitch joints, say) where they are when no frame
    task needs them. A zero weight leaves that coordinate free. Allowed in the lowest level only: it
    is a preference, never a priority.
    """

    def __init__(self, weights: np.ndarray, reference: np.ndarray):
        self.set_weights(weights)
        self.set_reference(reference)

    def __repr__(self) -> str:
        return f"PostureTask(weights={self.weights.tolist()})"

    def set_weights(self, weights: np.ndarray) -> None:
        self.weights = row_weights("PostureTask", weights)

    @property
    def rows(self) -> int:
        return self.weights.shape[0]

    def fill(self, robot: RobotModel, q: np.ndarray, error: np.ndarray, jacobian: np.ndarray) -> None:
        """``e = q − q*``, ``J = I`` (the :class:`Task` protocol; a stack adds a posture task as a diagonal)."""
        np.subtract(q, self.reference, out=error)
        jacobian[:] = np.eye(self.rows)

    def set_reference(self, reference: np.ndarray) -> None:
        """The configuration ``q*`` the coordinates are pulled toward."""
        reference = np.array(reference, dtype=float)
        if reference.shape != self.weights.shape or not math.isfinite(np.add.reduce(reference)):  # inf/NaN: the sum
            raise ValueError(f"PostureTask: reference must be {self.weights.shape[0]} finite numbers, got {reference}")
        self.reference = reference


class FrameTaskBatch:
    """Residuals and Jacobians of a fixed list of frame tasks, with every buffer allocated once.

    From Pinocchio's joint Jacobians in the world frame (``data.J``, the columns ``[v_o; ω]`` of every
    joint's motion at the world origin, filled by ``computeJointJacobians``) and each frame's placement
    ``(p, R)`` (``data.oMf``, filled by ``updateFramePlacements``): the frame's columns are those of the joints that
    support it (mask ``S``), its point velocity is ``ṗ = v_o + ω × p``, and ``Ṙ = [ω]× R`` is a right perturbation
    of ``E = R*ᵀ R`` by the body rate ``Rᵀω``, while Pinocchio's ``Jlog3(E)`` is ``∂ log3(E exp(δ)) / ∂δ``,
    so::

        e = [ p − p* ;  R* log3(E) ]        J = [ (J_v + J_ω × p) S ;  R* Jlog3(E) Rᵀ J_ω S ]

    Pinocchio answers the kinematic queries (frame placements, joint Jacobians; the placements are read in place,
    through one array view of ``data.oMf``, :meth:`~r1opt.kinematics.RobotModel.placement_rows`: building SE3
    objects and their 4×4 matrices every evaluation cost more than the kernel); ``log3``, ``Jlog3`` and the products
    are one compiled kernel over the tasks. Targets are read by :meth:`read_targets` when they change.
    """

    def __init__(self, tasks: Sequence[FrameTask], nv: int):
        self.tasks = tuple(tasks)
        count = len(self.tasks)
        self._target_rotation = np.zeros((count, 3, 3))
        self._target_translation = np.zeros((count, 3))
        self._layout: _FrameLayout | None = None  # for one robot's data, resolved when first evaluated there

    def _layout_of(self, robot: RobotModel) -> _FrameLayout:
        layout = self._layout
        if layout is None or layout.data is not robot.data:
            layout = self._layout = _FrameLayout.of(robot, [task.frame for task in self.tasks])
        return layout

    def read_targets(self) -> None:
        """Copy every task's current target into the batch (call once after targets change)."""
        self._target_rotation[:] = [task.target_rotation for task in self.tasks]
        self._target_translation[:] = [task.target_translation for task in self.tasks]

    def read_weights(self, weights: np.ndarray) -> None:
        """Every task's current row weights into ``weights`` (6T,)."""
        np.concatenate([task.weights for task in self.tasks], out=weights)

    def evaluate(self, robot: RobotModel, error: np.ndarray, jacobian: np.ndarray) -> None:
        """Write ``e`` (6T,) and ``J`` (6T, nv) at the last ``robot.update(q)`` (targets as last read by
        :meth:`read_targets`), task after task, 3 position rows then 3 orientation rows each
        (:func:`~r1opt.qp.kernels.frame_task_rows`)."""
        layout = self._layout_of(robot)
        kernels.frame_task_rows(layout.placements, layout.frames, robot.data.J, layout.support,
                                self._target_rotation, self._target_translation, error, jacobian)


@dataclass(frozen=True)
class _FrameLayout:
    """Where each task frame's placement lives in one robot's data (a row of
    :meth:`~r1opt.kinematics.RobotModel.placement_rows`) and the (T, nv) mask of the coordinates that move
    each frame."""

    data: pin.Data  # the placements' owner (a robot's data is created once, with the robot)
    placements: np.ndarray  # (frames, 12) view of data.oMf
    frames: np.ndarray  # (T,) frame index of each task
    support: np.ndarray  # (T, nv) bool

    @classmethod
    def of(cls, robot: RobotModel, frames: Sequence[str]) -> _FrameLayout:
        ids = np.array([robot.frame_id(name) for name in frames], dtype=np.int64)
        support = np.array([robot.frame_support(name) for name in frames]).reshape(len(frames), robot.nv)
        return cls(robot.data, robot.placement_rows(), ids, support)
