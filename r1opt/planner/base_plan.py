"""What a base planner produces and the limits it works within."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from r1opt.kinematics.planar import pose_error
from r1opt.planner.config import PlannerConfig


@dataclass(frozen=True)
class TwistLimits:
    """Box bounds on the base-frame twist ``|ξ| ≤ ξ_max`` and its rate ``|Δξ|/Δt ≤ a_ξ,max``."""

    twist_max: np.ndarray  # (3,) v_x, v_y (m/s), ω (rad/s)
    accel_max: np.ndarray  # (3,) m/s², m/s², rad/s²

    @classmethod
    def from_config(cls, config: PlannerConfig) -> "TwistLimits":
        return cls(np.array(config.twist_max), np.array(config.accel_max))


@dataclass(frozen=True)
class BasePlan:
    """Commanded base-frame twists and the base poses they produce (Euler integration from the first pose)."""

    pose: np.ndarray  # (T, 3) world x, y, continuous yaw
    twist: np.ndarray  # (T, 3) base-frame v_x, v_y, ω applied during frame t
    step_seconds: np.ndarray  # (T,) wall time of each planning step
    planner: str  # "reactive" or "mpc:<solver>"

    def tracking_error(self, reference_pose: np.ndarray) -> dict[str, float]:
        """Distance of the planned base from the reference: max / RMS position error (m), max |yaw error| (rad)."""
        error = pose_error(reference_pose, self.pose)
        distance = np.linalg.norm(error[:, :2], axis=1)
        return {
            "max_position_error_m": float(distance.max()),
            "rms_position_error_m": float(np.sqrt(np.mean(distance**2))),
            "max_yaw_error_rad": float(np.abs(error[:, 2]).max()),
        }
