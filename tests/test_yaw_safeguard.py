"""The yaw safeguard (paper §6.3) judged on the robot it produces: the chest's world heading, by forward kinematics.

Moving the part of torso_joint4 beyond ``chest_yaw ± max_torso_yaw`` into the base yaw must leave the chest where
it points (the base turns by what the torso gives back); a safeguard that moved the excess the wrong way would turn
the chest by twice the excess while its own return value looked the same.
"""

from __future__ import annotations

import numpy as np
import pytest

from r1opt.human import make_demo_motion
from r1opt.qp import VelocityLimit
from r1opt.retarget import Retargeter
from r1opt.retarget.heading import heading_yaw
from r1opt.retarget.retargeter import TORSO_YAW, chest_relative_yaw

CHEST = "torso_link4"
BAND = 0.05  # rad: a band narrower than the demo's torso yaw


def _heading(robot, q: np.ndarray, frame: str = CHEST) -> float:
    """World yaw of ``frame``'s x axis projected on the floor."""
    robot.update(q)
    R = robot.frame_placement(frame).rotation
    return float(np.arctan2(R[1, 0], R[0, 0]))


def _wrapped(a: float) -> float:
    return float(np.angle(np.exp(1j * a)))


@pytest.fixture(scope="module")
def retargeter(cfg):
    return Retargeter(cfg)


@pytest.mark.parametrize("chest_yaw, torso_yaw, base_yaw", [(0.0, 0.8, 0.3), (0.2, -0.6, -1.0), (-0.4, 0.3, 2.5)])
def test_the_excess_moves_into_the_base_and_the_chest_keeps_its_heading(retargeter, cfg, chest_yaw, torso_yaw,
                                                                        base_yaw):
    robot, band = retargeter.robot, cfg.retarget.yaw.max_torso_yaw
    q = robot.neutral()
    q[2], q[TORSO_YAW] = base_yaw, torso_yaw
    assert abs(torso_yaw - chest_yaw) > band + 0.1  # outside the band: the safeguard acts
    before = _heading(robot, q)
    guarded = q.copy()
    retargeter._yaw_safeguard(guarded, chest_yaw, VelocityLimit(robot, 1.0))
    assert abs(guarded[TORSO_YAW] - chest_yaw) == pytest.approx(band)  # torso back on the band's edge
    assert _wrapped(_heading(robot, guarded) - before) == pytest.approx(0.0, abs=1e-9)  # the chest did not turn
    # the base turned towards where the chest points, by the torso's excess
    assert _wrapped(_heading(robot, guarded, "base_link") - _heading(robot, q, "base_link")) == pytest.approx(
        (torso_yaw - chest_yaw) - np.sign(torso_yaw - chest_yaw) * band, abs=1e-9)
    np.testing.assert_array_equal(np.delete(guarded, [2, TORSO_YAW]), np.delete(q, [2, TORSO_YAW]))


def test_in_the_ik_a_narrow_band_turns_the_base_and_the_chest_keeps_its_target_heading(cfg):
    """The shipped safeguard (``yaw.in_ik``): with a band too narrow for the demo's torso yaw, torso_joint4 stays in
    it on every guarded frame and the base turns instead, so the chest still follows its target's heading."""
    motion = make_demo_motion(config=cfg.human)
    short = type(motion)(motion.fps, motion.joint_names, motion.positions[:240], motion.rotations[:240], motion.source)
    retargeter = Retargeter(cfg.override("retarget.yaw.max_torso_yaw", BAND))
    result = retargeter.run(short)
    q = np.c_[result.base_pose, result.joint_pos]
    assert np.abs(q[:, TORSO_YAW] - chest_relative_yaw(short)).max() <= BAND + 0.01  # the limit gain's remainder
    chest_target = heading_yaw(result.targets.rotations[:, result.targets.link_names.index(CHEST)])
    chest_error = np.array([_wrapped(_heading(retargeter.robot, qt) - h) for qt, h in zip(q, chest_target)])
    assert np.abs(chest_error).mean() < 0.1
