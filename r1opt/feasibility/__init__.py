"""Feasibility screening (paper §8): a short-circuit chain of layers over a planned reference.

``FeasibilityFilter(config).screen(reference)`` runs COM → ZMP → self-collision/ground → optional MuJoCo
rollout and returns the :class:`~r1opt.io.FeasibilityReport`; each layer is usable alone
(:class:`ComLayer`, :class:`ZmpLayer` on a :class:`RobotTrajectory`; :class:`CollisionLayer`,
:class:`RolloutLayer` on the reference) and returns a :class:`LayerResult`.
"""

from r1opt.feasibility.chain import FeasibilityFilter, with_rollout
from r1opt.feasibility.collision import CollisionLayer
from r1opt.feasibility.com import ComLayer
from r1opt.feasibility.mujoco_state import MujocoStates
from r1opt.feasibility.result import LayerResult
from r1opt.feasibility.rollout import RolloutLayer
from r1opt.feasibility.support import scale_polygon, signed_distance
from r1opt.feasibility.trajectory import RobotTrajectory
from r1opt.feasibility.zmp import ZmpLayer, zero_moment_point

__all__ = [
    "FeasibilityFilter", "with_rollout", "CollisionLayer", "ComLayer", "MujocoStates", "LayerResult", "RolloutLayer",
    "scale_polygon", "signed_distance", "RobotTrajectory", "ZmpLayer", "zero_moment_point",
]
