"""The full-model trajectory of a reference, computed once and shared by the COM and ZMP layers.

Per frame ``t``: ``q_t, v_t`` of the full Pinocchio model (planar base at the reference ``base_pose``,
world rates ``(ẋ, ẏ, ψ̇) = (R(ψ) v, ω)`` of ``base_twist``, the 24 active joints), the centre of mass
``c_t``, the centroidal angular momentum ``L_t`` (angular part of Pinocchio's ``computeCentroidalMomentum``,
about the COM) and the wheel-contact triangle. Time derivatives ``c̈`` and ``L̇`` are central finite
differences at the reference rate (``np.gradient``; one-sided at the ends; zero for a one-frame clip).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from r1opt.io import Reference
from r1opt.kinematics import WHEEL_LINKS, RobotModel
from r1opt.kinematics.robot import counter_clockwise
from r1opt.planner import full_model_state
from r1opt.planner.twist import world_velocity


def _derivative(values: np.ndarray, dt: float) -> np.ndarray:
    return np.gradient(values, dt, axis=0) if len(values) > 1 else np.zeros_like(values)


@dataclass(frozen=True)
class RobotTrajectory:
    """Per-frame full-model state of a reference: ``q`` (T, nq), ``v`` (T, nv), COM and support data."""

    fps: float
    q: np.ndarray
    v: np.ndarray
    com: np.ndarray  # (T, 3) m, world
    angular_momentum: np.ndarray  # (T, 3) kg m²/s about the COM, world axes
    support: np.ndarray  # (T, 3, 2) wheel-contact triangle, world xy, counter-clockwise
    mass: float

    @classmethod
    def from_reference(cls, robot: RobotModel, reference: Reference) -> "RobotTrajectory":
        """Assemble ``q, v`` from the reference and run Pinocchio once per frame: one forward pass (joint
        placements, COM, centroidal momentum) and the placements of the three wheel frames only (no Jacobians,
        no other frames: nothing the layers do not read)."""
        rate = world_velocity(reference.base_pose, reference.base_twist)
        q, v = full_model_state(robot, reference.base_pose, rate, reference.joint_pos, reference.joint_vel)
        model, data = robot.model, robot.data
        wheels = [robot.frame_id(name) for name in WHEEL_LINKS]
        T = len(q)
        com, momentum, contacts = np.empty((T, 3)), np.empty((T, 3)), np.empty((T, len(wheels), 2))
        for t in range(T):
            pin.computeCentroidalMomentum(model, data, q[t], v[t])  # forward kinematics of (q, v) included
            com[t] = data.com[0]
            momentum[t] = data.hg.angular
            for k, frame in enumerate(wheels):
                contacts[t, k] = pin.updateFramePlacement(model, data, frame).translation[:2]
        # wheel contact = wheel centre − radius · z: the same xy as the centre
        return cls(reference.fps, q, v, com, momentum, counter_clockwise(contacts), robot.total_mass)

    @property
    def num_frames(self) -> int:
        return len(self.q)

    def com_acceleration(self) -> np.ndarray:
        """(T, 3) ``c̈`` by central differences."""
        dt = 1.0 / self.fps
        return _derivative(_derivative(self.com, dt), dt)

    def angular_momentum_rate(self) -> np.ndarray:
        """(T, 3) ``L̇`` by central differences."""
        return _derivative(self.angular_momentum, 1.0 / self.fps)
