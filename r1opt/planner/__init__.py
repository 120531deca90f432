"""Base planning and the three-wheel decoder (paper §9): raw clip → bounded wheel commands → reference.

``plan_reference(raw, config)`` runs the whole stage (``ReferencePlanner(config).plan(raw)`` for many
clips); the pieces are usable alone: :class:`ReactivePlanner` / :class:`MpcPlanner` (base twist),
:class:`WheelDecoder` (steer + roll), :class:`TimeScaler` (TOPP-RA), :class:`BodyKinematics` (FK of the
full model).
"""

from r1opt.planner.base_plan import BasePlan, TwistLimits
from r1opt.planner.bodies import BodyKinematics, BodyStates, full_model_state
from r1opt.planner.decoder import DecoderState, WheelCommands, WheelDecoder, WheelGeometry
from r1opt.planner.mpc import MpcPlanner
from r1opt.planner.pipeline import ReferencePlanner, make_planner, plan_reference
from r1opt.planner.reactive import ReactivePlanner
from r1opt.planner.timescale import TimeScaler, TimeScaling
from r1opt.planner.twist import integrate_twist, reference_twist, unwrap_pose

__all__ = [
    "BasePlan", "TwistLimits", "BodyKinematics", "BodyStates", "full_model_state", "DecoderState", "WheelCommands",
    "WheelDecoder", "WheelGeometry", "MpcPlanner", "make_planner", "plan_reference", "ReferencePlanner",
    "ReactivePlanner", "TimeScaler", "TimeScaling",
    "integrate_twist", "reference_twist", "unwrap_pose",
]
