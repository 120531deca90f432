"""Layer 2, dynamic stability (paper §8): the zero-moment point inside the support polygon.

With the total contact wrench on the floor plane ``z = 0`` from Newton–Euler about the COM,
``f = m (c̈ + g e_z)`` and ``τ_c = L̇`` (centroidal angular momentum rate), the point ``p`` of the floor
where the horizontal moment vanishes is

    p_x = c_x − (c_z c̈_x + L̇_y / m) / (g + c̈_z),
    p_y = c_y − (c_z c̈_y − L̇_x / m) / (g + c̈_z),

the multi-body ZMP; dropping ``L̇`` gives the cart-table model. Frame ``t`` passes when ``p_t`` lies inside
the same scaled triangle as the COM layer, and the floor is pushed, ``g + c̈_z > 0``.
"""

from __future__ import annotations

import numpy as np

from r1opt.feasibility.result import LayerResult
from r1opt.feasibility.trajectory import RobotTrajectory
from r1opt.kinematics.support import scale_polygon, signed_distance


def zero_moment_point(trajectory: RobotTrajectory, gravity: float) -> tuple[np.ndarray, np.ndarray]:
    """(T, 2) ZMP on the floor and (T,) vertical specific force ``g + c̈_z`` (m/s²), vectorised over frames."""
    c, acc = trajectory.com, trajectory.com_acceleration()
    rate = trajectory.angular_momentum_rate() / trajectory.mass
    vertical = gravity + acc[:, 2]
    safe = np.where(vertical > 0.0, vertical, np.inf)
    zmp = np.stack([c[:, 0] - (c[:, 2] * acc[:, 0] + rate[:, 1]) / safe,
                    c[:, 1] - (c[:, 2] * acc[:, 1] - rate[:, 0]) / safe], axis=-1)
    return zmp, vertical


class ZmpLayer:
    """ZMP inside the scaled support triangle, with the contact in compression."""

    name = "zmp"
    uses_trajectory = True  # checks a RobotTrajectory

    def __init__(self, support_scale: float, tolerance: float, gravity: float):
        self.support_scale = support_scale
        self.tolerance = tolerance
        self.gravity = gravity

    def check(self, trajectory: RobotTrajectory) -> LayerResult:
        zmp, vertical = zero_moment_point(trajectory, self.gravity)
        margin = signed_distance(zmp, scale_polygon(trajectory.support, self.support_scale))
        margin = np.where(vertical > 0.0, margin, -np.inf)
        worst = int(np.argmin(margin))
        reason = (f"ZMP leaves the support polygon (scale {self.support_scale:g}) by up to {-margin[worst]:.3f} m "
                  f"at frame {worst}" if np.isfinite(margin[worst]) else
                  f"the wheels lose contact (g + c̈_z ≤ 0) at frame {worst}")
        return LayerResult.from_mask(self.name, margin < 0.0, self.tolerance, reason,
                                     {"min_margin_m": float(margin[worst]), "worst_frame": worst,
                                      "max_com_acceleration": float(np.abs(trajectory.com_acceleration()).max())})
