"""Pinocchio kinematics of the R1 Pro and the joint orders every stage uses."""

from r1opt._lazy import lazy_exports

_EXPORTS = {
    "joints": ["ACTIVE_JOINTS", "BASE_COORDS", "BASE_DECODE_ACTION", "BODY_JOINTS", "GRIPPER_JOINTS", "IK_COORDS",
        "LEFT_ARM_JOINTS", "RIGHT_ARM_JOINTS", "ROLL_JOINTS", "STEER_JOINTS", "TORSO_JOINTS", "WHEEL_JOINTS",
        "WHEEL_LINKS"],
    "robot": ["RobotModel"],
}
__all__ = [name for names in _EXPORTS.values() for name in names]
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
