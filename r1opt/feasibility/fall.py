"""The fall test of every MuJoCo simulation of a reference: the rollout layer (paper §8, layer 4) and the tracking
environment's termination (paper §12) use this one rule.

A simulated state is **down** when the base tilt ``θ = arccos(1 − 2 (q_x² + q_y²))`` (the angle of the base z axis
from world z) exceeds ``max_tilt_deg``, when a robot geom other than a wheel penetrates the floor (depth
``−dist > 0``, :class:`~r1opt.feasibility.collision.RobotContacts`: a torso the servos cannot hold up, a gripper on
the floor), or when the state is not finite; it has **lost** the reference when the simulated base is farther than
``max_base_error`` (xy) from the reference base. Either one is a fall.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from r1opt.feasibility.config import RolloutConfig


@dataclass(frozen=True)
class FallTest:
    """The two bounds of ``[feasibility.rollout]``, the tilt in radians."""

    max_tilt: float  # rad
    max_base_error: float  # m

    @classmethod
    def from_config(cls, config: RolloutConfig) -> FallTest:
        return cls(math.radians(config.max_tilt_deg), config.max_base_error)

    def down(self, tilt, ground_depth, finite):
        """Fallen over or lying on the floor: ``θ > θ_max``, a non-wheel floor penetration ``> 0``, or non-finite
        (floats and bools, or elementwise on numpy / torch arrays: ``finite ^ True`` is the negation of both)."""
        return (tilt > self.max_tilt) | (ground_depth > 0.0) | (finite ^ True)

    def lost(self, base_error):
        """``‖p_xy − p_ref,xy‖ > max_base_error`` (a float, or elementwise on an array of errors)."""
        return base_error > self.max_base_error
