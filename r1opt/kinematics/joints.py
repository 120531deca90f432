"""Joint orders of ``DESIGN.md``: defined once here and used by every file and stage."""

from __future__ import annotations

TORSO_JOINTS: tuple[str, ...] = tuple(f"torso_joint{i}" for i in range(1, 5))
LEFT_ARM_JOINTS: tuple[str, ...] = tuple(f"left_arm_joint{i}" for i in range(1, 8))
RIGHT_ARM_JOINTS: tuple[str, ...] = tuple(f"right_arm_joint{i}" for i in range(1, 8))

#: the 18 body joints: torso 1..4, left arm 1..7, right arm 1..7
BODY_JOINTS: tuple[str, ...] = TORSO_JOINTS + LEFT_ARM_JOINTS + RIGHT_ARM_JOINTS
#: the planar base coordinates (world frame)
BASE_COORDS: tuple[str, ...] = ("x", "y", "yaw")
STEER_JOINTS: tuple[str, ...] = tuple(f"steer_motor_joint{i}" for i in range(1, 4))
ROLL_JOINTS: tuple[str, ...] = tuple(f"wheel_motor_joint{i}" for i in range(1, 4))
#: the 6 wheel joints: steering 1..3 then rolling 1..3
WHEEL_JOINTS: tuple[str, ...] = STEER_JOINTS + ROLL_JOINTS
#: the 24 active joints of a reference: body 18, steer 3, roll 3
ACTIVE_JOINTS: tuple[str, ...] = BODY_JOINTS + WHEEL_JOINTS
#: the 21 dimensions of the BaseDecode action: base 3, body 18
BASE_DECODE_ACTION: tuple[str, ...] = BASE_COORDS + BODY_JOINTS
#: the 21 coordinates of the IK configuration (nq = nv = 21): base 3, body 18
IK_COORDS: tuple[str, ...] = BASE_COORDS + BODY_JOINTS

GRIPPER_JOINTS: tuple[str, ...] = (
    "left_gripper_finger_joint1", "left_gripper_finger_joint2",
    "right_gripper_finger_joint1", "right_gripper_finger_joint2",
)
#: wheel link whose origin is the wheel centre, per module
WHEEL_LINKS: tuple[str, ...] = tuple(f"wheel_motor_link{i}" for i in range(1, 4))
