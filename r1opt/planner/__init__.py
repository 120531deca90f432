"""Base planning and the three-wheel decoder (paper §9): raw clip → bounded wheel commands → reference.

``plan_reference(raw, config)`` runs the whole stage (``ReferencePlanner(config).plan(raw)`` for many
clips); the pieces are usable alone: :class:`ReactivePlanner` / :class:`MpcPlanner` (base twist),
:class:`WheelDecoder` (steer + roll), :class:`TimeScaler` (TOPP-RA), :class:`BodyKinematics` (FK of the
full model).
"""

from r1opt._lazy import lazy_exports

_EXPORTS = {
    "base_plan": ["BasePlan", "TwistLimits"],
    "bodies": ["BodyKinematics", "BodyStates", "full_model_state"],
    "decoder": ["DecoderState", "WheelCommands", "WheelDecoder", "WheelGeometry"],
    "mpc": ["MpcPlanner"],
    "pipeline": ["ReferencePlanner", "make_planner", "plan_reference"],
    "reactive": ["ReactivePlanner"],
    "timescale": ["TimeScaler", "TimeScaling"],
    "twist": ["integrate_twist", "reference_twist", "unwrap_pose"],
}
__all__ = [name for names in _EXPORTS.values() for name in names]
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
