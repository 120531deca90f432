"""RobotModel: Jacobians against finite differences of FK, COM, support polygon, configurations."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from r1opt.errors import ModelError
from r1opt.kinematics import BODY_JOINTS, ROLL_JOINTS, STEER_JOINTS

FRAMES = ("base_link", "torso_link4", "left_arm_link2", "left_arm_link4", "left_arm_link7",
          "right_arm_link7", "left_gripper_link", "wheel_motor_link2")


def _random_q(robot, rng):
    lower, upper = robot.position_limits()
    body = rng.uniform(lower[3:], upper[3:]) if robot.nq == 21 else None
    return robot.configuration(rng.uniform(-2, 2, 3), body if body is not None else rng.uniform(-1, 1, 18),
                               rng.uniform(-3, 3, 3), rng.uniform(-3, 3, 3))


@pytest.mark.parametrize("variant", ["ik_robot", "full_robot"])
def test_frame_jacobians_match_finite_differences(variant, request):
    robot = request.getfixturevalue(variant)
    rng = np.random.default_rng(3)
    eps = 1e-6
    for _ in range(5):
        q = _random_q(robot, rng)
        robot.update(q)
        placements = {f: robot.frame_placement(f).copy() for f in FRAMES if f in robot.link_names}
        jacobians = {f: robot.frame_jacobian(f).copy() for f in placements}
        for k in range(robot.nv):
            dv = np.zeros(robot.nv)
            dv[k] = eps
            robot.update(pin.integrate(robot.model, q, dv))
            for f, M0 in placements.items():
                M1 = robot.frame_placement(f)
                lin = (M1.translation - M0.translation) / eps
                ang = pin.log3(M1.rotation @ M0.rotation.T) / eps  # world-frame angular velocity
                np.testing.assert_allclose(jacobians[f][:, k], np.r_[lin, ang], atol=2e-5, err_msg=f"{f} column {k}")


def test_com_and_its_jacobian(ik_robot):
    rng = np.random.default_rng(4)
    q = _random_q(ik_robot, rng)
    c0, J = ik_robot.com(q), ik_robot.com_jacobian(q)
    eps = 1e-6
    fd = np.array([(ik_robot.com(q + eps * e) - c0) / eps for e in np.eye(ik_robot.nv)]).T
    np.testing.assert_allclose(J, fd, atol=2e-5)
    # the COM is the mass-weighted mean of the link COMs
    ik_robot.update(q)
    data, model = ik_robot.data, ik_robot.model
    pin.forwardKinematics(model, data, q)
    weighted = sum(model.inertias[j].mass * (data.oMi[j].act(model.inertias[j].lever)) for j in range(model.njoints))
    np.testing.assert_allclose(c0, weighted / ik_robot.total_mass, atol=1e-12)


def test_support_polygon_moves_with_the_base_only(ik_robot):
    rng = np.random.default_rng(5)
    ik_robot.update(ik_robot.neutral())
    polygon0 = ik_robot.support_polygon()
    assert ik_robot.wheel_radius == pytest.approx(0.07)
    np.testing.assert_allclose(ik_robot.wheel_contact_points()[:, 2], 0.0, atol=1e-12)  # on the floor
    for _ in range(10):
        x, y, yaw = rng.uniform(-3, 3, 3)
        lower, upper = ik_robot.position_limits()
        ik_robot.update(ik_robot.configuration([x, y, yaw], rng.uniform(lower[3:], upper[3:])))
        R = np.array([[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]])
        expected = polygon0 @ R.T + [x, y]
        got = ik_robot.support_polygon()
        assert min(np.abs(np.roll(got, s, axis=0) - expected).max() for s in range(3)) < 1e-12
        np.testing.assert_allclose(ik_robot.wheel_contact_points()[:, 2], 0.0, atol=1e-12)


def test_configuration_places_values_by_name(full_robot):
    body = np.arange(18) * 0.01
    q = full_robot.configuration([1.0, 2.0, 0.5], body, [0.1, 0.2, 0.3], [0.4, 0.5, 0.6])
    assert q[:3].tolist() == [1.0, 2.0, 0.5]
    for name, value in zip(BODY_JOINTS, body):
        assert q[full_robot.joint_q_index(name)] == value
    for name, value in zip(STEER_JOINTS, [0.1, 0.2, 0.3]):
        assert q[full_robot.joint_q_index(name)] == value
    for name, angle in zip(ROLL_JOINTS, [0.4, 0.5, 0.6]):
        i = full_robot.joint_q_index(name)
        assert np.arctan2(q[i + 1], q[i]) == pytest.approx(angle)


def test_unknown_frame_is_a_clear_error(ik_robot):
    with pytest.raises(ModelError, match="no link or frame named 'left_foot'"):
        ik_robot.frame_id("left_foot")
