"""The :class:`~r1opt.qp.tasks.Task` protocol: a new task is one class (here :class:`ComTask`) that the stack,
the normal equations and the solver take as they take frame and posture tasks."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from r1opt.qp import ComTask, FrameTask, IKSolver, PostureTask, Task, TaskStack


def _random_q(robot, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    lower, upper = robot.position_limits()
    q = robot.neutral()
    q[:3] = rng.uniform(-1.0, 1.0, 3)
    q[3:] = rng.uniform(lower[3:], upper[3:])
    return q


def test_every_task_kind_satisfies_the_protocol():
    assert isinstance(ComTask(np.ones(3), np.zeros(3)), Task)
    assert isinstance(FrameTask("base_link", 1.0, 1.0), Task)
    assert isinstance(PostureTask(np.ones(21), np.zeros(21)), Task)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_com_jacobian_matches_finite_differences(ik_robot, seed):
    q = _random_q(ik_robot, seed)
    task = ComTask(np.ones(3), np.array([0.1, -0.2, 0.8]))
    error, jacobian = np.zeros(3), np.zeros((3, ik_robot.nv))
    ik_robot.update(q)
    task.fill(ik_robot, q, error, jacobian)
    np.testing.assert_allclose(error, pin.centerOfMass(ik_robot.model, ik_robot.data, q) - task.target, atol=1e-12)
    h = 1e-6
    numeric = np.empty_like(jacobian)
    for i in range(ik_robot.nv):
        dq = np.zeros(ik_robot.nv)
        dq[i] = h
        plus = pin.centerOfMass(ik_robot.model, ik_robot.data, pin.integrate(ik_robot.model, q, dq)).copy()
        minus = pin.centerOfMass(ik_robot.model, ik_robot.data, pin.integrate(ik_robot.model, q, -dq)).copy()
        numeric[:, i] = (plus - minus) / (2 * h)
    np.testing.assert_allclose(jacobian, numeric, atol=1e-6)


def test_a_stack_with_a_task_between_frame_tasks_holds_each_tasks_own_rows(ik_robot):
    """A ComTask in level 1 between the frame tasks of two levels (the frame rows are then not contiguous): every
    task's rows hold its own residual and Jacobian, and the normal equations equal the dense reference."""
    q = _random_q(ik_robot, 3)
    base, hand = FrameTask("base_link", 2.0, 1.0), FrameTask("left_arm_link7", 3.0, 0.5)
    com = ComTask(np.array([4.0, 4.0, 0.0]), np.array([0.05, 0.0, 0.9]))
    posture = PostureTask(np.full(ik_robot.nv, 0.1), ik_robot.neutral())
    stack = TaskStack([[base, com], [hand, posture]], ik_robot.nv)
    stack.refresh()
    ik_robot.update(q)
    stack.evaluate(ik_robot, q)
    for task, rows in ((base, slice(0, 6)), (com, slice(6, 9)), (hand, slice(9, 15))):
        error, jacobian = np.zeros(task.rows), np.zeros((task.rows, ik_robot.nv))
        task.fill(ik_robot, q, error, jacobian)
        np.testing.assert_allclose(stack.error[rows], error, atol=1e-12)
        np.testing.assert_allclose(stack.jacobian[rows], jacobian, atol=1e-12)
        np.testing.assert_array_equal(stack.weights[rows], task.weights)
    H, g = stack.normal_equations(1e-3, 0.0, None)
    H_ref, g_ref = stack.rows(stack.all_rows, None).objective(1e-3)
    np.testing.assert_allclose(H, H_ref, atol=1e-9)
    np.testing.assert_allclose(g, g_ref, atol=1e-9)
    np.testing.assert_allclose(stack.snapshot().task_errors[1], np.linalg.norm(stack.error[9:15].reshape(2, 3), axis=1))


def test_the_solver_moves_the_com_to_its_target(cfg, ik_robot):
    """End to end: a ComTask over the floor point 6 cm ahead, the base held by a frame task, the body free."""
    q = ik_robot.neutral()
    start = ik_robot.com(q)
    target = start + np.array([0.06, 0.0, 0.0])
    base = FrameTask("base_link", 100.0, 100.0)
    ik_robot.update(q)
    base.set_target(ik_robot.data.oMf[ik_robot.frame_id("base_link")])
    com = ComTask(np.array([10.0, 10.0, 0.0]), target)
    posture = PostureTask(np.full(ik_robot.nv, 1e-3), q)
    solver = IKSolver(ik_robot, cfg.qp.replace(max_iterations=20))
    for _ in range(5):
        q = solver.solve(q, [[base], [com, posture]]).q
    reached = ik_robot.com(q)
    assert np.linalg.norm(reached[:2] - target[:2]) < 0.01
    assert np.linalg.norm(q[:2]) < 0.01  # the base stayed: the body leaned
