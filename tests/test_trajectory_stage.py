"""The trajectory stage on synthetic per-frame IK results: its output within every limit for smooth and
non-smooth inputs, a clip within the limits (balance included) kept at its timing and nearly unchanged, a
too-fast clip slowed down, a standing person's jittering base kept still."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st

from r1opt.retarget.retargeter import RetargetResult
from r1opt.retarget.squat import SquatGate
from r1opt.retarget.targets import TargetSequence
from r1opt.retarget.trajectory import TrajectoryStage
from r1opt.retarget.trajectory.balance import BalanceLinearization, com_base, zmp_base
from r1opt.retarget.trajectory.effort import torques
from r1opt.retarget.trajectory.problem import base_twist

FPS = 30.0
H = 1.0 / FPS
SEEDS = st.integers(0, 2**32 - 1)


@pytest.fixture(scope="module")
def stage(cfg, ik_robot) -> TrajectoryStage:
    """Without the effort rows: the random motions below ask for arbitrary torques, and a clip within every
    kinematic limit must come back with its motion (the effort rows: ``test_executable_squat.py``)."""
    settings = cfg.retarget.trajectory.replace(window_frames=40, window_overlap=10, effort=False)
    return TrajectoryStage(cfg, settings, ik_robot)


@pytest.fixture(scope="module")
def unbalanced_stage(cfg, ik_robot) -> TrajectoryStage:
    """Without the balance rows: the random motions below put the COM outside the wheel triangle, so a stage
    with them cannot reach their targets (the property tested here is the retiming)."""
    settings = cfg.retarget.trajectory.replace(window_frames=40, window_overlap=10, balance=False,
                                                 effort=False)
    return TrajectoryStage(cfg, settings, ik_robot)


def _result(stage: TrajectoryStage, q: np.ndarray, targets_q: np.ndarray | None = None) -> RetargetResult:
    """A per-frame result ``q`` (T, 21) whose targets are the task links' poses at ``targets_q`` (default
    ``q``: the IK tracked them exactly)."""
    targets_q = q if targets_q is None else targets_q
    T, robot = len(q), stage.robot
    positions, rotations = np.zeros((T, len(stage.links), 3)), np.zeros((T, len(stage.links), 3, 3))
    for t in range(T):
        robot.update(targets_q[t])
        for k, link in enumerate(stage.links):
            placement = robot.frame_placement(link)
            positions[t, k], rotations[t, k] = placement.translation, placement.rotation
    zeros = np.zeros(T)
    return RetargetResult(FPS, q[:, :3].copy(), q[:, 3:].copy(), TargetSequence(stage.links, positions, rotations),
                          SquatGate(zeros, zeros, zeros, zeros), np.zeros((T, len(stage.links), 2)), np.zeros(T, int),
                          np.zeros(T, int), zeros, np.zeros(T, int), {})


def _motion(stage: TrajectoryStage, rng: np.random.Generator, frames: int, speed: float, jumps: int) -> np.ndarray:
    """(T, 21): a sum of sinusoids around the neutral pose within the joint ranges, ``speed`` × the joint
    speed limits at its fastest, the base walking and turning, plus one-frame jumps of up to 1 rad."""
    lower, upper = stage.limits.lower.copy(), stage.limits.upper.copy()
    bounded = np.isfinite(lower) & np.isfinite(upper)
    centre = np.where(bounded, 0.5 * (np.where(bounded, lower, 0.0) + np.where(bounded, upper, 0.0)), 0.0)
    half = np.where(bounded, 0.3 * (np.where(bounded, upper, 0.0) - np.where(bounded, lower, 0.0)), 0.0)
    t = np.arange(frames)[:, None] * H
    frequency = rng.uniform(0.3, 1.5, 21)
    phase = rng.uniform(0, 2 * np.pi, 21)
    amplitude = half * rng.uniform(0.2, 1.0, 21)
    peak = amplitude * 2 * np.pi * frequency
    velocity = stage.limits.velocity
    amplitude[3:] *= np.minimum(speed * velocity[3:] / np.maximum(peak[3:], 1e-9), 1.0 / 0.3)
    q = centre + amplitude * np.sin(2 * np.pi * frequency * t + phase)
    q = np.clip(q, lower, upper)
    q[:, 0] = speed * (0.8 * t[:, 0] + 0.05 * np.sin(2 * np.pi * t[:, 0]))
    q[:, 1] = 0.1 * np.sin(0.7 * t[:, 0])
    q[:, 2] = speed * 0.6 * np.sin(0.8 * t[:, 0])
    for frame, joint in zip(rng.integers(1, frames, jumps), rng.integers(3, 21, jumps)):
        q[frame:, joint] = np.clip(q[frame:, joint] + rng.uniform(-1.0, 1.0), lower[joint], upper[joint])
    return q


def _within_limits(stage: TrajectoryStage, q: np.ndarray) -> None:
    lim, body = stage.limits, slice(3, None)
    assert np.all(q[:, body] >= lim.lower[body]) and np.all(q[:, body] <= lim.upper[body])
    assert np.all(np.abs(np.diff(q[:, body], axis=0)) <= lim.velocity[body] * H)
    assert np.all(np.abs(np.diff(q[:, body], 2, axis=0)) <= lim.acceleration[body] * H * H)
    twist = base_twist(q, H)
    assert np.all(np.abs(twist) <= lim.twist)
    assert np.all(np.abs(np.diff(twist, axis=0)) <= lim.twist_rate * H)


def _output(result: RetargetResult) -> np.ndarray:
    return np.hstack([result.base_pose, result.joint_pos])


@settings(max_examples=6, deadline=None)
@given(SEEDS, st.integers(20, 90), st.sampled_from([0.5, 2.0, 6.0]), st.integers(0, 3))
@example(seed=3944300, frames=51, speed=6.0, jumps=0)  # broke the twist rate at a window junction by 1.089
@example(seed=1548, frames=50, speed=0.5, jumps=0)  # balance rows moving the base: twist rate 1.035
@example(seed=58615687, frames=50, speed=2.0, jumps=0)  # elastic balance rows, a junction at 0.953 of the twist: 1.025
def test_output_is_within_every_limit(stage, seed, frames, speed, jumps):
    q = _motion(stage, np.random.default_rng(seed), frames, speed, jumps)
    out = stage.run(_result(stage, q))
    assume(out.report.feasible)  # beyond max_slowdown: marked and refused (test_clip_beyond_max_slowdown_...)
    assert out.report.solver_failures == 0
    _within_limits(stage, _output(out.result))
    assert max(out.report.limit_use.values()) <= 1.0


def test_clip_beyond_max_slowdown_is_slowed_by_the_most_and_marked(stage, cfg):
    """A draw needing 6.2x (> max_slowdown 3): the stage slows it by 3 and says it is infeasible (the pipeline
    refuses it: ``test_pipeline.py``)."""
    q = _motion(stage, np.random.default_rng(0), 32, 6.0, 0)
    report = stage.run(_result(stage, q)).report
    assert not report.feasible and report.slowdown == pytest.approx(cfg.planner.toppra.max_slowdown)
    assert report.required_slowdown > (1.0 + stage.settings.speed_excess) * cfg.planner.toppra.max_slowdown


def test_clip_within_limits_keeps_its_timing_and_motion(stage):
    q = _motion(stage, np.random.default_rng(1), 60, 0.05, 0)
    assert max(stage.limit_use(q, H).values()) < 0.8
    balance = BalanceLinearization.at(stage.robot, q)  # balanced too: COM and ZMP well inside (0.2x: ZMP out)
    assert stage.region.distance(com_base(balance)).min() > stage.region.com_inset + 0.02
    assert stage.region.distance(zmp_base(balance, H, stage.region)).min() > stage.region.zmp_inset + 0.02
    out = stage.run(_result(stage, q))
    assert out.report.slowdown == 1.0 and out.result.num_frames == 60
    assert np.max(np.abs(_output(out.result) - q)) < 0.02
    assert np.mean(out.result.task_errors[..., 0]) < 0.005


def test_too_fast_clip_is_slowed_down_within_limits(unbalanced_stage):
    stage = unbalanced_stage
    q = _motion(stage, np.random.default_rng(2), 60, 3.0, 0)
    out = stage.run(_result(stage, q))
    assert out.report.slowdown > 1.5 and out.result.num_frames > 90
    assert out.report.binding.startswith(("velocity", "acceleration"))
    _within_limits(stage, _output(out.result))
    assert np.mean(out.result.task_errors[..., 0]) < 0.03  # slowed down, it still reaches the targets


def test_standing_still_gives_a_still_base_and_no_retiming(stage, cfg):
    """A standing person: the pelvis jitters by millimetres and hundredths of a radian every frame (the base
    target follows it); the base must neither move the wheels nor slow the clip down."""
    rng = np.random.default_rng(4)
    T = 90
    q = np.tile(stage.robot.neutral(), (T, 1))
    q[:, 3:] = np.clip(0.3, stage.limits.lower[3:], stage.limits.upper[3:])
    q[:, :2] += rng.normal(0.0, 0.004, (T, 2))
    q[:, 2] += rng.normal(0.0, 0.02, T)
    out = stage.run(_result(stage, q))
    assert out.report.slowdown == 1.0 and out.result.num_frames == T
    base = out.result.base_pose
    twist = base_twist(_output(out.result), H)
    reach = 0.4  # m: beyond every wheel's contact point from the base origin
    contact_speed = np.linalg.norm(twist[:, :2], axis=1) + reach * np.abs(twist[:, 2])
    assert np.max(contact_speed) < cfg.planner.decoder.s_on  # no wheel ever leaves its held steering
    assert np.ptp(base[:, 0]) < 0.01 and np.ptp(base[:, 1]) < 0.01 and np.ptp(base[:, 2]) < 0.02
    assert out.report.held_frames == T - 1  # held still throughout: the wheels get no command at all
    assert np.ptp(base, axis=0).max() < 1e-6
    assert np.mean(out.result.task_errors[..., 0]) < 0.02  # the body takes up the pelvis's jitter


def test_elastic_torque_rows_leave_no_qp_unsolved_and_report_the_frames_over(cfg, ik_robot, stage):
    """The 6x-too-fast draw whose torque rows once made a QP unsolvable (its output then broke the limits): with
    the rows elastic every QP has a solution, the output is within the limits, the frames whose exact torques stay
    over are the ones reported, and there are fewer of them than without the rows."""
    settings = cfg.retarget.trajectory.replace(window_frames=40, window_overlap=10, effort=True)
    elastic = TrajectoryStage(cfg, settings, ik_robot)
    motion = _motion(elastic, np.random.default_rng(3944300), 51, 6.0, 0)
    out = elastic.run(_result(elastic, motion))
    assert out.report.solver_failures == 0
    q = _output(out.result)
    _within_limits(elastic, q)
    over = np.flatnonzero(np.any(np.abs(torques(ik_robot, q, H)) > elastic.effort.limit, axis=1)) + 1
    np.testing.assert_array_equal(out.report.over_effort_frames, over)
    without = _output(stage.run(_result(stage, motion)).result)
    assert over.size < np.count_nonzero(np.any(np.abs(torques(ik_robot, without, H)) > elastic.effort.limit, axis=1))
