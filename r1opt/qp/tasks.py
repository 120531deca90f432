"""Frame tasks: the pose residual of one robot frame and its Jacobian (paper §3, eq. of the IK objective).

Convention (the one every task and limit of :mod:`r1opt.qp` uses): the QP variable is the tangent step
``Δq = v·dt`` and a task is linearised as ``e(q ⊕ Δq) ≈ e(q) + J(q) Δq``, so the task term
``w ‖J Δq + e‖²`` drives the residual to zero in one full (Gauss–Newton) step.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np
import pinocchio as pin

from r1opt.kinematics import RobotModel

#: rows a frame task contributes: 3 position, then 3 orientation
TASK_ROWS = 6
_WORLD_ALIGNED = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_LOCAL = pin.ReferenceFrame.LOCAL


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
        for name, value in (("position_weight", position_weight), ("orientation_weight", orientation_weight)):
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"FrameTask {self.frame!r}: {name} must be finite and >= 0, got {value!r}")
        self.weights[:3] = position_weight
        self.weights[3:] = orientation_weight

    def set_target(self, target: pin.SE3) -> None:
        """Target placement of the frame in the world."""
        self.target = pin.SE3(target)
        self.target_rotation = self.target.rotation.copy()  # (3, 3) R*, as an array
        self.target_translation = self.target.translation.copy()  # (3,) p*

    def set_target_pose(self, position: np.ndarray, wxyz: np.ndarray) -> None:
        """Target from a world position (3,) and a wxyz unit quaternion (4,) (the project's convention)."""
        w, x, y, z = np.asarray(wxyz, dtype=float)
        rotation = pin.Quaternion(w, x, y, z).normalized().matrix()
        self.set_target(pin.SE3(rotation, np.asarray(position, dtype=float)))

    def linearize(self, robot: RobotModel) -> tuple[np.ndarray, np.ndarray]:
        """``(e (6,), J (6, nv))`` at the last ``robot.update(q)`` (allocating; for inspection and tests)."""
        error, jacobian = np.zeros(TASK_ROWS), np.zeros((TASK_ROWS, robot.nv))
        FrameTaskBatch([self], robot.nv).evaluate(robot, error, jacobian)
        return error, jacobian

    def residual(self, robot: RobotModel) -> np.ndarray:
        """``e`` (6,) at the last ``robot.update(q)``."""
        return self.linearize(robot)[0]


class FrameTaskBatch:
    """Residuals and Jacobians of a fixed list of frame tasks, with every buffer allocated once.

    Per task, from the frame placement ``(p, R)``, its ``LOCAL_WORLD_ALIGNED`` Jacobian
    ``[ṗ; ω] = [J_p; J_ω] v`` and the angular rows of its ``LOCAL`` Jacobian ``J_b = Rᵀ J_ω`` (the body
    rate): ``Ṙ = [ω]× R`` is a right perturbation of ``E = R*ᵀ R`` by ``Rᵀω``, and Pinocchio's
    ``Jlog3(E)`` is ``∂ log3(E exp(δ)) / ∂δ``, so::

        e = [ p − p* ;  R* log3(E) ]        J = [ J_p ;  R* Jlog3(E) J_b ]

    Pinocchio answers the per-frame queries (placements, Jacobians, ``log3``, ``Jlog3``); the products
    run batched over the tasks. Targets and weights are read from the tasks at every call.
    """

    def __init__(self, tasks: Sequence[FrameTask], nv: int):
        self.tasks = tuple(tasks)
        count = len(self.tasks)
        self._target_rotation = np.zeros((count, 3, 3))
        self._target_translation = np.zeros((count, 3))
        self._rotation = np.zeros((count, 3, 3))
        self._translation = np.zeros((count, 3))
        self._position_rows = np.zeros((count, 3, nv))
        self._body_rate_rows = np.zeros((count, 3, nv))
        self._log = np.zeros((count, 3, 1))
        self._jlog = np.zeros((count, 3, 3))
        self._frame_ids: dict[int, list[int]] = {}  # per robot model (by id), resolved once

    def _ids(self, robot: RobotModel) -> list[int]:
        ids = self._frame_ids.get(id(robot.model))
        if ids is None:
            ids = self._frame_ids[id(robot.model)] = [robot.frame_id(task.frame) for task in self.tasks]
        return ids

    def evaluate(self, robot: RobotModel, error: np.ndarray, jacobian: np.ndarray, weights: np.ndarray | None = None) -> None:
        """Write ``e`` (6T,) and ``J`` (6T, nv) (and the row weights (6T,) if given) at the last
        ``robot.update(q)``, task after task, 3 position rows then 3 orientation rows each."""
        model, data = robot.model, robot.data
        placements = data.oMf
        for i, (task, frame_id) in enumerate(zip(self.tasks, self._ids(robot))):
            placement = placements[frame_id]
            self._rotation[i] = placement.rotation
            self._translation[i] = placement.translation
            self._target_rotation[i] = task.target_rotation
            self._target_translation[i] = task.target_translation
            self._position_rows[i] = pin.getFrameJacobian(model, data, frame_id, _WORLD_ALIGNED)[:3]
            self._body_rate_rows[i] = pin.getFrameJacobian(model, data, frame_id, _LOCAL)[3:]
            if weights is not None:
                weights[TASK_ROWS * i : TASK_ROWS * (i + 1)] = task.weights
        relative = np.matmul(self._target_rotation.transpose(0, 2, 1), self._rotation)
        for i, rotation in enumerate(relative):
            self._log[i, :, 0] = pin.log3(rotation)
            self._jlog[i] = pin.Jlog3(rotation)
        per_task_error = error.reshape(-1, 2, 3)
        per_task_jacobian = jacobian.reshape(-1, 2, 3, jacobian.shape[1])
        np.subtract(self._translation, self._target_translation, out=per_task_error[:, 0])
        per_task_error[:, 1] = np.matmul(self._target_rotation, self._log)[:, :, 0]
        per_task_jacobian[:, 0] = self._position_rows
        np.matmul(np.matmul(self._target_rotation, self._jlog), self._body_rate_rows, out=per_task_jacobian[:, 1])
