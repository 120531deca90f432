"""Pinocchio kinematics of the R1 Pro and the joint orders every stage uses."""

from r1opt.kinematics.joints import (
    ACTIVE_JOINTS, BASE_COORDS, BASE_DECODE_ACTION, BODY_JOINTS, GRIPPER_JOINTS, IK_COORDS,
    LEFT_ARM_JOINTS, RIGHT_ARM_JOINTS, ROLL_JOINTS, STEER_JOINTS, TORSO_JOINTS, WHEEL_JOINTS, WHEEL_LINKS,
)
from r1opt.kinematics.robot import RobotModel

__all__ = [
    "ACTIVE_JOINTS", "BASE_COORDS", "BASE_DECODE_ACTION", "BODY_JOINTS", "GRIPPER_JOINTS", "IK_COORDS",
    "LEFT_ARM_JOINTS", "RIGHT_ARM_JOINTS", "ROLL_JOINTS", "STEER_JOINTS", "TORSO_JOINTS", "WHEEL_JOINTS",
    "WHEEL_LINKS", "RobotModel",
]
