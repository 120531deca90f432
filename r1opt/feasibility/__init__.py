"""Feasibility screening (paper §8): a short-circuit chain of layers over a planned reference.

``FeasibilityFilter(config).screen(reference)`` runs COM → ZMP → self-collision/ground → optional MuJoCo
rollout and returns the :class:`~r1opt.io.FeasibilityReport`; each layer is usable alone
(:class:`ComLayer`, :class:`ZmpLayer` on a :class:`RobotTrajectory`; :class:`CollisionLayer`,
:class:`RolloutLayer` on the reference) and returns a :class:`LayerResult`.
"""

from r1opt._lazy import lazy_exports

_EXPORTS = {
    "chain": ["FeasibilityFilter"],
    "config": ["with_rollout"],
    "collision": ["CollisionLayer"],
    "com": ["ComLayer"],
    "mujoco_state": ["MujocoStates"],
    "result": ["LayerResult"],
    "rollout": ["RolloutLayer"],
    "trajectory": ["RobotTrajectory"],
    "zmp": ["ZmpLayer", "zero_moment_point"],
}
__all__ = [name for names in _EXPORTS.values() for name in names]
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
