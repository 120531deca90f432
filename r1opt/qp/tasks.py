"""Frame tasks: the pose residual of one robot frame and its Jacobian (paper §3, eq. of the IK objective).

Convention (the one every task and limit of :mod:`r1opt.qp` uses): the QP variable is the tangent step
``Δq = v·dt`` and a task is linearised as ``e(q ⊕ Δq) ≈ e(q) + J(q) Δq``, so the task term
``w ‖J Δq + e‖²`` drives the residual to zero in one full (Gauss–Newton) step.
"""

from __future__ import annotations

import math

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

    Jacobian, from the ``LOCAL_WORLD_ALIGNED`` frame Jacobian ``[ṗ; ω] = [J_p; J_ω] v`` of
    :meth:`RobotModel.frame_jacobian`: ``Ṙ = [ω]× R`` is a right perturbation of ``E = R*ᵀ R`` by the body
    rate ``Rᵀω``, and Pinocchio's ``Jlog3(E)`` is ``∂ log3(E exp(δ)) / ∂δ``, so::

        J = [ J_p ;  R* Jlog3(R*ᵀ R) Rᵀ J_ω ]      with  e(q ⊕ Δq) ≈ e(q) + J Δq.

    Weights are plain attributes the caller may switch between solves (stage-1 / stage-2 tables);
    a zero weight removes those rows from the QP.
    """

    def __init__(self, frame: str, position_weight: float, orientation_weight: float):
        self.frame = frame
        self.weights = np.zeros(TASK_ROWS)
        self.set_weights(position_weight, orientation_weight)
        self.set_target(pin.SE3.Identity())
        self._frame_ids: dict[int, int] = {}  # frame id per robot model (by id), resolved once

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
        self._target_rotation = self.target.rotation.copy()
        self._target_translation = self.target.translation.copy()

    def set_target_pose(self, position: np.ndarray, wxyz: np.ndarray) -> None:
        """Target from a world position (3,) and a wxyz unit quaternion (4,) (the project's convention)."""
        w, x, y, z = np.asarray(wxyz, dtype=float)
        rotation = pin.Quaternion(w, x, y, z).normalized().matrix()
        self.set_target(pin.SE3(rotation, np.asarray(position, dtype=float)))

    def evaluate(self, robot: RobotModel, error: np.ndarray, jacobian: np.ndarray) -> None:
        """Write ``e`` (6,) and ``J`` (6, nv) at the configuration of the last ``robot.update(q)``.

        Uses ``Rᵀ J_ω`` = the angular rows of the ``LOCAL`` frame Jacobian (the body rate), so
        ``J_rot = (R* Jlog3(E)) J_ω,local``.
        """
        model, data = robot.model, robot.data
        frame_id = self._frame_ids.get(id(model))
        if frame_id is None:
            frame_id = self._frame_ids[id(model)] = robot.frame_id(self.frame)
        placement = data.oMf[frame_id]
        target_rotation = self._target_rotation
        relative = target_rotation.T @ placement.rotation
        error[:3] = placement.translation - self._target_translation
        np.matmul(target_rotation, pin.log3(relative), out=error[3:])
        jacobian[:3] = pin.getFrameJacobian(model, data, frame_id, _WORLD_ALIGNED)[:3]
        body_rate = pin.getFrameJacobian(model, data, frame_id, _LOCAL)[3:]
        np.matmul(target_rotation @ pin.Jlog3(relative), body_rate, out=jacobian[3:])

    def residual(self, robot: RobotModel) -> np.ndarray:
        """``e`` (6,) at the last ``robot.update(q)`` (allocating; for inspection and tests)."""
        error, jacobian = np.zeros(TASK_ROWS), np.zeros((TASK_ROWS, robot.nv))
        self.evaluate(robot, error, jacobian)
        return error
