"""Balance and effort rows of the trajectory QP: the screen's polygon and ZMP, first-order models of the exact
COM / ZMP / torques, and the stage keeping a leaning motion's COM and ZMP inside the support triangle."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from r1opt.feasibility import RobotTrajectory, zero_moment_point
from r1opt.kinematics.robot import counter_clockwise
from r1opt.kinematics.support import scale_polygon, signed_distance
from r1opt.retarget.trajectory import TrajectoryStage
from r1opt.retarget.trajectory.balance import (
    BALANCE_SCALE,
    BalanceLinearization,
    SupportRegion,
    balance_rows,
    com_base,
    zmp_base,
)
from r1opt.retarget.trajectory.effort import EffortLimits, effort_rows, torques
from r1opt.retarget.trajectory.rows import stack
from tests.test_trajectory_stage import _motion, _output, _result, _within_limits

H = 1.0 / 30.0
GRAVITY = 9.81


def _smooth_motion(robot, frames: int, lean: float = 0.0) -> np.ndarray:
    """(T, 21): the base driving forward and turning, torso and arms swinging about the middle of their ranges
    (never at a limit: no kinks); torso joints 1–3 offset by ``lean`` (rad, folding forward)."""
    t = np.arange(frames)[:, None] * H
    lower, upper = robot.position_limits()
    q = np.tile(np.where(np.isfinite(lower), 0.5 * (np.where(np.isfinite(lower), lower, 0.0)
                                                     + np.where(np.isfinite(upper), upper, 0.0)), 0.0), (frames, 1))
    q[:, 3:6] = 0.0  # the torso upright
    q[:, 0] = 0.3 * t[:, 0] + 0.05 * np.sin(2 * np.pi * 0.5 * t[:, 0])
    q[:, 1] = 0.05 * np.sin(2 * np.pi * 0.3 * t[:, 0])
    q[:, 2] = 0.4 * np.sin(2 * np.pi * 0.25 * t[:, 0])
    phase = np.linspace(0.0, 2 * np.pi, 18, endpoint=False)
    q[:, 3:] += 0.25 * np.sin(2 * np.pi * 0.6 * t + phase) * np.linspace(0.6, 0.3, 18)
    q[:, 3:6] += lean * np.array([1.0, 1.0, 0.0])
    assert np.all(q[:, 3:] > lower[3:]) and np.all(q[:, 3:] < upper[3:])
    return q


def test_support_region_is_the_screens_polygon(ik_robot):
    region = SupportRegion.of(ik_robot, 0.8, 0.0, 0.0, GRAVITY)
    ik_robot.update(ik_robot.neutral())
    polygon = scale_polygon(ik_robot.support_polygon(), 0.8)
    points = np.random.default_rng(0).uniform(-0.5, 0.5, (200, 2))
    expected = signed_distance(points, np.repeat(polygon[None], len(points), axis=0))
    np.testing.assert_allclose(region.distance(points), expected, atol=1e-12)
    assert (expected > 0).any() and (expected < 0).any()


def test_zmp_is_the_screens_multibody_zmp(ik_robot):
    """The stage's ZMP (base frame, second differences, momentum at half steps) against the screen's
    :func:`zero_moment_point` (world, central differences of central differences, Pinocchio's centroidal momentum)
    on the same smooth motion: within 3 mm (the stencils differ by O(h²))."""
    q = _smooth_motion(ik_robot, 90)
    region = SupportRegion.of(ik_robot, 1.0, 0.0, 0.0, GRAVITY)
    ours = zmp_base(BalanceLinearization.at(ik_robot, q), H, region)  # frames 1 … T − 2
    v = np.gradient(q, H, axis=0)
    com, momentum, support = np.empty((len(q), 3)), np.empty((len(q), 3)), np.empty((len(q), 3, 2))
    for t in range(len(q)):
        pin.computeCentroidalMomentum(ik_robot.model, ik_robot.data, q[t], v[t])
        com[t], momentum[t] = ik_robot.data.com[0], ik_robot.data.hg.angular
        ik_robot.update(q[t])
        support[t] = ik_robot.support_polygon()
    trajectory = RobotTrajectory(30.0, q, v, com, momentum, counter_clockwise(support), ik_robot.total_mass)
    screen, _ = zero_moment_point(trajectory, GRAVITY)
    yaw = q[1:-1, 2]
    c, s = np.cos(yaw), np.sin(yaw)
    world = q[1:-1, :2] + np.stack([c * ours[:, 0] - s * ours[:, 1], s * ours[:, 0] + c * ours[:, 1]], axis=1)
    interior = slice(2, -2)  # the screen's one-sided ends
    dynamic = np.linalg.norm(screen[1:-1] - com[1:-1, :2], axis=1)[interior]
    assert dynamic.max() > 0.01  # the motion moves the ZMP off the COM: a test of the dynamic terms
    np.testing.assert_allclose(world[interior], screen[1:-1][interior], atol=3e-3)
    ours_margin = region.distance(ours)[interior]
    screen_margin = signed_distance(screen[1:-1], trajectory.support[1:-1])[interior]
    np.testing.assert_allclose(ours_margin, screen_margin, atol=3e-3)


def _linear_error(exact, linear, q, direction, eps):
    return np.abs(exact(q + eps * direction) - (exact(q) + linear(eps * direction))).max()


@pytest.mark.parametrize("fixed", [0, 3])
def test_balance_rows_are_the_first_order_model(ik_robot, fixed):
    """``G (q̄ + εd) − l`` against the exact COM / ZMP margins at ``q̄ + εd``: the error shrinks as ``ε²``."""
    q = _smooth_motion(ik_robot, 20)
    region = SupportRegion.of(ik_robot, 1.0, 0.0, 0.0, GRAVITY)
    direction = np.random.default_rng(1).normal(0.0, 1.0, q.shape)
    G, _, _, _ = stack(balance_rows(BalanceLinearization.at(ik_robot, q), H, region, fixed), q.size)
    K = len(region.offsets)

    def exact(x):
        lin = BalanceLinearization.at(ik_robot, x)
        com = (com_base(lin) @ region.normals.T)[fixed:].ravel()
        zmp = (zmp_base(lin, H, region) @ region.normals.T)[max(fixed - 2, 0):].ravel()
        return np.concatenate([com, zmp])

    def linear(dx):
        return BALANCE_SCALE * (G @ dx.ravel())

    com_rows = K * (len(q) - fixed)
    assert G.shape[0] == com_rows + K * (len(q) - 1 - max(fixed - 1, 1))
    eps = (1e-3, 5e-4)
    com = [_linear_error(lambda x: exact(x)[:com_rows], lambda dx: linear(dx)[:com_rows], q, direction, e)
           for e in eps]
    assert com[0] / com[1] > 3.0  # the COM rows: the exact first-order model (the error shrinks as ε²)
    zmp = [_linear_error(lambda x: exact(x)[com_rows:], lambda dx: linear(dx)[com_rows:], q, direction, e)
           for e in eps]
    change = np.abs(linear(eps[0] * direction)[com_rows:]).max()
    assert change > 1e-3 and zmp[0] < 0.05 * change  # the ZMP rows: κ, μ and A frozen at q̄ (Gauss–Newton)


def test_effort_rows_are_the_first_order_model(ik_robot):
    q = _smooth_motion(ik_robot, 12, lean=0.6)
    effort = EffortLimits.of(ik_robot, 0.0, 0.0)  # every bounded joint gets its rows
    G, low, high, _ = stack([effort_rows(ik_robot, q, H, effort, 0)], q.size)
    assert G.shape[0] == 18 * (len(q) - 2)
    direction = np.random.default_rng(2).normal(0.0, 1.0, q.shape)

    def exact(x):
        return torques(ik_robot, x, H)[:, 3:].ravel()

    def linear(dx):
        return (G @ dx.ravel()) * np.tile(effort.limit[3:], len(q) - 2)

    errors = [_linear_error(exact, linear, q, direction, eps) for eps in (1e-3, 5e-4)]
    assert errors[0] / errors[1] > 3.0
    # the bounds at q̄: |τ̄| ≤ τ_max ⇔ l ≤ G q̄ ≤ u, with G q̄ − l = 1 + τ̄ / τ_max (margin 0)
    ratio = exact(q) / np.tile(effort.limit[3:], len(q) - 2)
    np.testing.assert_allclose(G @ q.ravel() - low, 1.0 + ratio, atol=1e-9)
    np.testing.assert_allclose(high - G @ q.ravel(), 1.0 - ratio, atol=1e-9)
    assert np.abs(ratio).max() > 0.3  # the lean loads the torso: the rows carry real torques


def test_stage_keeps_a_leaning_motion_balanced(cfg, ik_robot):
    """A torso folded forward far enough to put the COM and ZMP past the front edge: the per-frame solution
    out of balance, the stage's within (its own model: the screen's, tested above) and within the limits."""
    settings = cfg.retarget.trajectory.replace(window_frames=40, window_overlap=10, effort=False)
    stage = TrajectoryStage(cfg, settings, ik_robot)
    q = _smooth_motion(ik_robot, 60, lean=0.9)
    region = stage.region
    before = BalanceLinearization.at(ik_robot, q)
    assert region.distance(com_base(before)).min() < -0.02
    out = stage.run(_result(stage, q))
    assert out.report.solver_failures == 0 and out.report.unbalanced_frames.size == 0
    result = _output(out.result)
    after = BalanceLinearization.at(ik_robot, result)
    assert region.distance(com_base(after)).min() >= 0.0
    assert region.distance(zmp_base(after, H, region)).min() >= 0.0
    _within_limits(stage, result)


def _skipping_stage(cfg, ik_robot, **changes) -> TrajectoryStage:
    settings = cfg.retarget.trajectory.replace(window_frames=40, window_overlap=10, effort=False, **changes)
    return TrajectoryStage(cfg, settings, ik_robot)


def test_balance_rows_no_body_can_meet_end_the_relinearisation(cfg, ik_robot):
    """COM rows inset past the triangle's middle (no COM can meet them): the (elastic) rows leave every QP a
    solution, the first re-linearisation's QP leaves them violated, so they are no longer a reason to re-linearise
    (2 QPs a window, instead of 1 + 8 with a new trust region each) and the output is within every limit."""
    stage = _skipping_stage(cfg, ik_robot, com_inset=0.5)
    out = stage.run(_result(stage, _smooth_motion(ik_robot, 70, lean=0.3)))
    report = out.report
    assert report.solver_failures == 0
    assert report.qp_solves <= 3 * report.windows
    _within_limits(stage, _output(out.result))
    assert max(report.limit_use.values()) <= 1.0


def test_a_window_whose_trust_region_is_given_up_still_meets_every_bound(cfg, ik_robot):
    """A body trust region too small for the balance rows' re-linearisations to be met within it (1 mrad) on the
    fast walk and turn that once broke the twist rate at a window junction: where the QP with it cannot meet its
    balance rows at two linearisations in a row (and is solved again without it), the window re-linearises only
    while the exact twist breaks its bounds (17 QPs in 5 windows) and the output is still within every limit."""
    stage = _skipping_stage(cfg, ik_robot, body_trust_region=1e-3)
    out = stage.run(_result(stage, _motion(stage, np.random.default_rng(3944300), 51, 6.0, 0)))
    report = out.report
    assert report.solver_failures == 0
    assert report.qp_solves <= 4 * report.windows
    _within_limits(stage, _output(out.result))
    assert max(report.limit_use.values()) <= 1.0
