"""Layer 1, static stability (paper §8): the ground projection of the COM inside the support polygon.

Frame ``t`` passes when ``d(c_xy,t ; P'_t) ≥ 0``: the COM's xy lies inside the wheel-contact triangle
scaled by ``support_scale`` about its centroid (see :mod:`r1opt.kinematics.support`).
"""

from __future__ import annotations

import numpy as np

from r1opt.feasibility.result import LayerResult
from r1opt.feasibility.trajectory import RobotTrajectory
from r1opt.kinematics.support import scale_polygon, signed_distance


class ComLayer:
    """COM projection inside the scaled support triangle."""

    name = "com"
    uses_trajectory = True  # checks a RobotTrajectory

    def __init__(self, support_scale: float, tolerance: float):
        self.support_scale = support_scale
        self.tolerance = tolerance

    def check(self, trajectory: RobotTrajectory) -> LayerResult:
        margin = signed_distance(trajectory.com[:, :2], scale_polygon(trajectory.support, self.support_scale))
        worst = int(np.argmin(margin))
        reason = (f"COM projection leaves the support polygon (scale {self.support_scale:g}) by up to "
                  f"{-margin[worst]:.3f} m at frame {worst}")
        return LayerResult.from_mask(self.name, margin < 0.0, self.tolerance, reason,
                                     {"min_margin_m": float(margin[worst]), "worst_frame": worst})
