"""The QP layer on the real R1 Pro IK model: FrameTask residual and Jacobian, solve_ik reaching reachable
poses in both modes, limits, the coordinate mask, runtime weight switches and QP-failure fallbacks."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
import tomli_w
import tomllib
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from r1opt.config import DEFAULT_CONFIG, ConfigError, load_config
from r1opt.kinematics import LEFT_ARM_JOINTS, RIGHT_ARM_JOINTS
from r1opt.qp import (
    ConfigurationLimit,
    CoordinateBand,
    FrameTask,
    IKSolver,
    PostureTask,
    QPSolution,
    StepBox,
    VelocityLimit,
    coordinate_mask,
    solve_ik,
)
from r1opt.qp.solve import _BETTER, _STALLED, _WORSE, _compare

LINKS = ("base_link", "torso_link4", "left_arm_link4", "left_arm_link7", "right_arm_link7")
SEEDS = st.integers(0, 2**32 - 1)
FRAME_DT = 1.0 / 30.0  # s: one frame at the retargeting rate


def _random_q(robot, rng, spread: float) -> np.ndarray:
    """A configuration inside the joint limits, within ``spread`` of half the range around the middle."""
    lower, upper = robot.position_limits()
    finite = np.isfinite(lower)
    lower, upper = np.where(finite, lower, -1.0), np.where(finite, upper, 1.0)
    middle, half = (lower + upper) / 2, (upper - lower) / 2
    return middle + spread * half * rng.uniform(-1, 1, robot.nv)


def _targets_at(robot, q, links) -> list[FrameTask]:
    robot.update(q)
    tasks = [FrameTask(link, 1.0, 1.0) for link in links]
    for task in tasks:
        task.set_target(robot.frame_placement(task.frame))
    return tasks


def _config(cfg, **changes):
    precise = {"damping": 1e-6, "max_iterations": 60, "convergence_tolerance": 1e-10}
    return cfg.qp.replace(**precise | changes)


@settings(max_examples=15, deadline=None)
@given(seed=SEEDS, link=st.sampled_from(LINKS))
def test_frame_task_jacobian_matches_finite_differences(ik_robot, seed, link):
    rng = np.random.default_rng(seed)
    q = _random_q(ik_robot, rng, 0.9)
    task = FrameTask(link, 1.0, 1.0)
    task.set_target(pin.SE3(pin.exp3(rng.uniform(-2, 2, 3)), rng.standard_normal(3)))
    ik_robot.update(q)
    error, jacobian = task.linearize(ik_robot)
    assume(np.linalg.norm(error[3:]) < 3.0)  # log3 is not differentiable at an angle of π
    h = 1e-6
    numeric = np.zeros_like(jacobian)
    for i in range(ik_robot.nv):
        step = np.zeros(ik_robot.nv)
        step[i] = h
        ik_robot.update(q + step)
        plus = task.residual(ik_robot)
        ik_robot.update(q - step)
        numeric[:, i] = (plus - task.residual(ik_robot)) / (2 * h)
    np.testing.assert_allclose(jacobian, numeric, atol=1e-6)


def test_frame_task_residual_is_world_position_and_rotation_error(ik_robot):
    rng = np.random.default_rng(0)
    q = _random_q(ik_robot, rng, 0.5)
    ik_robot.update(q)
    position, wxyz = ik_robot.frame_pose("left_arm_link7")
    task = FrameTask("left_arm_link7", 1.0, 1.0)
    task.set_target_pose(position, wxyz)
    np.testing.assert_allclose(task.residual(ik_robot), 0.0, atol=1e-12)
    offset, turn = np.array([0.01, -0.02, 0.03]), np.array([0.0, 0.0, 0.2])
    placement = ik_robot.frame_placement("left_arm_link7")
    # the frame is the target moved by +offset and turned by +0.2 rad about world z
    task.set_target(pin.SE3(pin.exp3(-turn) @ placement.rotation, placement.translation - offset))
    np.testing.assert_allclose(task.residual(ik_robot), np.concatenate([offset, turn]), atol=1e-12)


def test_placement_rows_are_the_frame_placements_in_place(ik_robot):
    """The (frames, 12) view the frame tasks read is ``data.oMf`` itself: after every update it holds each frame's
    rotation (column-major) and translation, with nothing to refresh."""
    rows = ik_robot.placement_rows()
    rng = np.random.default_rng(3)
    for _ in range(2):
        ik_robot.update(_random_q(ik_robot, rng, 0.8))
        for row, placement in zip(rows, ik_robot.data.oMf):
            np.testing.assert_array_equal(row[:9].reshape(3, 3).T, placement.rotation)
            np.testing.assert_array_equal(row[9:], placement.translation)


def test_frame_task_rejects_negative_weights():
    with pytest.raises(ValueError, match="'left_arm_link7'.*position_weight"):
        FrameTask("left_arm_link7", -1.0, 1.0)


@pytest.mark.parametrize("mode", ["weighted", "hierarchical"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_solve_ik_reaches_a_reachable_pose(cfg, ik_robot, mode, seed):
    rng = np.random.default_rng(seed)
    goal = _random_q(ik_robot, rng, 0.5)
    tasks = _targets_at(ik_robot, goal, ("base_link", "left_arm_link7", "right_arm_link7"))
    levels = [tasks[:1], tasks[1:]] if mode == "hierarchical" else [tasks]
    result = solve_ik(ik_robot, _random_q(ik_robot, rng, 0.0), levels, _config(cfg, mode=mode))
    assert result.fallbacks == 0 and result.converged
    assert result.task_errors[:, 0].max() < 1e-4  # metres
    assert result.task_errors[:, 1].max() < 1e-3  # radians
    assert result.task_names == ("base_link", "left_arm_link7", "right_arm_link7")
    assert result.level_errors.shape == (len(levels),)
    assert len(result.statuses) >= result.iterations


@pytest.mark.parametrize("mode", ["weighted", "hierarchical"])
def test_limits_hold_on_targets_beyond_the_joint_limits(cfg, ik_robot, mode):
    """Targets from FK of a configuration past the left arm's upper limits: every step keeps within the
    velocity bound and the joint limits, and the arm ends up against a limit."""
    rng = np.random.default_rng(3)
    lower, upper = ik_robot.position_limits()
    arm = coordinate_mask(ik_robot, LEFT_ARM_JOINTS)
    goal = _random_q(ik_robot, rng, 0.3)
    goal[arm] = upper[arm] + 0.3
    tasks = _targets_at(ik_robot, goal, ("left_arm_link4", "left_arm_link7"))
    config = _config(cfg, mode=mode, max_iterations=1)
    velocity = VelocityLimit(ik_robot, FRAME_DT)
    solver = IKSolver(ik_robot, config, limits=[ConfigurationLimit(ik_robot, config.limit_gain), velocity])
    max_step = velocity.max_step
    q = _random_q(ik_robot, rng, 0.0)
    for _ in range(60):
        new_q = solver.solve(q, [tasks[:1], tasks[1:]]).q
        assert np.all(np.abs(new_q - q) <= max_step + 1e-9)
        assert np.all(new_q >= lower - 1e-9) and np.all(new_q <= upper + 1e-9)
        q = new_q
    assert np.any(np.isclose(q, upper, atol=1e-3))


@pytest.mark.parametrize("mode", ["weighted", "hierarchical"])
def test_mask_freezes_base_and_torso(cfg, ik_robot, mode):
    rng = np.random.default_rng(4)
    arms = coordinate_mask(ik_robot, LEFT_ARM_JOINTS + RIGHT_ARM_JOINTS)
    assert arms.sum() == 14 and not arms[:7].any()
    goal = _random_q(ik_robot, rng, 0.4)
    start = goal.copy()
    start[arms] = _random_q(ik_robot, rng, 0.0)[arms]
    tasks = _targets_at(ik_robot, goal, ("left_arm_link7", "right_arm_link7"))
    result = IKSolver(ik_robot, _config(cfg, mode=mode)).solve(start, [tasks[:1], tasks[1:]], free=arms)
    np.testing.assert_array_equal(result.q[~arms], start[~arms])
    assert result.task_errors[:, 0].max() < 1e-4


def test_coordinate_mask_rejects_unknown_names(ik_robot):
    with pytest.raises(ValueError, match="left_arm_joint9"):
        coordinate_mask(ik_robot, ["left_arm_joint9"])


def test_weights_switch_at_runtime(cfg, ik_robot):
    """The same task objects with a weight set to zero no longer pull: the other task is met exactly."""
    rng = np.random.default_rng(5)
    goal = _random_q(ik_robot, rng, 0.4)
    wrist, elbow = _targets_at(ik_robot, goal, ("left_arm_link7", "left_arm_link4"))
    elbow.set_target(pin.SE3(elbow.target.rotation, elbow.target.translation + 0.3))  # conflicts
    solver = IKSolver(ik_robot, _config(cfg))
    start = _random_q(ik_robot, rng, 0.0)
    both = solver.solve(start, [[wrist, elbow]])
    elbow.set_weights(0.0, 0.0)
    wrist_only = solver.solve(start, [[wrist, elbow]])
    assert both.task_errors[0, 0] > 1e-3
    assert wrist_only.task_errors[0, 0] < 1e-4


def test_warm_started_solver_matches_a_fresh_one(cfg, ik_robot):
    rng = np.random.default_rng(6)
    solver = IKSolver(ik_robot, _config(cfg, max_iterations=3))
    q = _random_q(ik_robot, rng, 0.0)
    for _ in range(3):
        tasks = _targets_at(ik_robot, _random_q(ik_robot, rng, 0.3), LINKS)
        warm = solver.solve(q, [tasks])
        fresh = solve_ik(ik_robot, q, [tasks], solver.config)
        np.testing.assert_allclose(warm.q, fresh.q, atol=1e-7)
        q = warm.q


def test_a_solve_on_the_solvers_stack_is_the_solve_on_its_levels(cfg, ik_robot):
    """``solve(q, solver.stack(levels))`` is ``solve(q, levels)``: the stack is the one the levels map to, its targets
    and weights read again at every call."""
    rng = np.random.default_rng(8)
    config = _config(cfg, max_iterations=3)
    by_levels, by_stack = IKSolver(ik_robot, config), IKSolver(ik_robot, config)
    tasks = [FrameTask(link, 1.0, 1.0) for link in LINKS]
    stack = by_stack.stack([tasks])
    assert by_stack.stack([tasks]) is stack
    q = _random_q(ik_robot, rng, 0.0)
    for weight in (1.0, 0.3):
        ik_robot.update(_random_q(ik_robot, rng, 0.3))
        for task in tasks:
            task.set_target(ik_robot.frame_placement(task.frame))
            task.set_weights(weight, 1.0)
        expected, result = by_levels.solve(q, [tasks]), by_stack.solve(q, stack)
        np.testing.assert_array_equal(result.q, expected.q)
        assert result.iterations == expected.iterations
        q = result.q


class _FailingBackend:
    name = "failing"

    def solve(self, problem, slot=0):
        return QPSolution(None, False, "failed")


@pytest.mark.parametrize("mode", ["weighted", "hierarchical"])
def test_qp_failure_falls_back_and_is_counted(cfg, ik_robot, mode):
    rng = np.random.default_rng(7)
    tasks = _targets_at(ik_robot, _random_q(ik_robot, rng, 0.4), LINKS)
    config = _config(cfg, mode=mode, max_iterations=5, box_active_set_changes=0)
    limits = [ConfigurationLimit(ik_robot, config.limit_gain), VelocityLimit(ik_robot, FRAME_DT)]
    solver = IKSolver(ik_robot, config, limits)
    solver.step_solver.backend = _FailingBackend()  # asked for every QP (no exact solve without it)
    start = _random_q(ik_robot, rng, 0.0)
    result = solver.solve(start, [tasks[:2], tasks[2:]])
    assert result.fallbacks == len(result.statuses) > 0
    exact = solve_ik(ik_robot, start, [tasks[:2], tasks[2:]], solver.config, limits)
    assert result.level_errors.sum() < exact.level_errors.sum() * 10
    lower, upper = ik_robot.position_limits()
    assert np.all(result.q >= lower) and np.all(result.q <= upper)


def test_bad_inputs_raise_clear_errors(cfg, ik_robot):
    task = FrameTask("left_arm_link7", 1.0, 1.0)
    solver = IKSolver(ik_robot, cfg.qp)
    with pytest.raises(ValueError, match="q must be 21 finite"):
        solver.solve(np.full(21, np.nan), [[task]])
    with pytest.raises(ValueError, match="free must be a boolean mask"):
        solver.solve(ik_robot.neutral(), [[task]], free=np.ones(20, dtype=bool))
    with pytest.raises(ValueError, match="no tasks"):
        solver.solve(ik_robot.neutral(), [[]])


def test_an_empty_mask_leaves_q_unchanged(cfg, ik_robot):
    q = _random_q(ik_robot, np.random.default_rng(8), 0.3)
    task = FrameTask("left_arm_link7", 1.0, 1.0)
    result = IKSolver(ik_robot, cfg.qp).solve(q, [[task]], free=np.zeros(ik_robot.nv, dtype=bool))
    np.testing.assert_array_equal(result.q, q)
    assert result.iterations == 0


def test_qp_config_is_validated(tmp_path):
    data = tomllib.loads(DEFAULT_CONFIG.read_text())
    data["qp"]["mode"] = "lexicographic"
    path = tmp_path / "bad.toml"
    path.write_text(tomli_w.dumps(data))
    with pytest.raises(ConfigError, match=r"bad\.toml.*qp\.mode"):
        load_config(path)


def test_weighted_mode_judges_progress_on_the_total_it_minimises(cfg, ik_robot):
    """Levels only group tasks in weighted mode: a step that trades a little of the first level's error
    for much of the second's is progress (a lexicographic verdict would refuse it and stop at once)."""
    q = _random_q(ik_robot, np.random.default_rng(9), 0.3)
    elbow, wrist = _targets_at(ik_robot, q, ("left_arm_link4", "left_arm_link7"))
    elbow.set_weights(1.0, 0.0)
    wrist.set_target(pin.SE3(wrist.target.rotation, wrist.target.translation + np.array([0.0, 0.15, 0.15])))
    solver = IKSolver(ik_robot, _config(cfg, mode="weighted", damping=1e-3, progress_metric="weighted"))
    start = solver.solve(q, [[elbow], [wrist]], free=np.zeros(ik_robot.nv, dtype=bool)).level_errors
    result = solver.solve(q, [[elbow], [wrist]])
    assert start[0] == 0.0 and result.level_errors[0] > 1e-4  # the first level gave a little
    assert np.linalg.norm(result.level_errors) < 0.7 * np.linalg.norm(start)


def test_task_norm_progress_counts_every_task_alike(cfg, ik_robot):
    """GMR's measure: a heavily weighted task that is already met does not stop the others converging."""
    q = _random_q(ik_robot, np.random.default_rng(4), 0.3)
    base, wrist = _targets_at(ik_robot, q, ("base_link", "left_arm_link7"))
    base.set_weights(1e4, 1e2)
    wrist.set_weights(1.0, 1.0)
    wrist.set_target(pin.SE3(wrist.target.rotation, wrist.target.translation + np.array([0.05, 0.05, 0.0])))
    config = _config(cfg, mode="weighted", convergence_tolerance=1e-3, progress_metric="task_norms")
    result = solve_ik(ik_robot, q, [[base, wrist]], config)
    assert result.converged and result.task_errors[1, 0] < 1e-3
    assert result.task_errors[0].max() < 1e-4


@pytest.mark.parametrize("mode", ["weighted", "hierarchical"])
def test_posture_task_holds_the_redundant_torso(cfg, ik_robot, mode):
    """Only the chest orientation is asked for: the torso's pitch null space follows the posture."""
    q = ik_robot.neutral()
    ik_robot.update(q)
    chest = FrameTask("torso_link4", 0.0, 1.0)
    chest.set_target(pin.SE3(pin.exp3(np.array([0.0, 0.3, 0.0])), np.zeros(3)))  # pitch the chest 0.3 rad
    reference = ik_robot.neutral()
    reference[3:6] = [0.5, -0.4, -0.2]  # a fold that pitches the chest by 0.5 − 0.4 + 0.2 = 0.3 rad
    weights = np.zeros(ik_robot.nv)
    weights[3:6] = 1e-3
    posture = PostureTask(weights, reference)
    config = _config(cfg, mode=mode)
    result = solve_ik(ik_robot, q, [[chest, posture]], config)
    assert result.task_errors[0, 1] < 1e-3
    np.testing.assert_allclose(result.q[3:6], reference[3:6], atol=0.02)
    free = solve_ik(ik_robot, q, [[chest]], config)  # without it: the minimum-norm fold, not the reference
    assert np.abs(free.q[3:6] - reference[3:6]).max() > 0.1


def test_posture_task_only_in_the_last_level(cfg, ik_robot):
    posture = PostureTask(np.ones(ik_robot.nv), ik_robot.neutral())
    with pytest.raises(ValueError, match="PostureTasks in the last level only"):
        solve_ik(ik_robot, ik_robot.neutral(), [[posture], [FrameTask("base_link", 1.0, 1.0)]],
                 _config(cfg, mode="hierarchical"))


def test_a_step_better_by_no_more_than_the_stall_factor_ends_the_solve():
    """κ = qp.stall_factor: a measure better by more than δ but no more than κδ stalls (kept, solve ends);
    worse by more than δ is worse whatever κ; lexicographically the first level that changed decides."""
    delta, before = 1e-3, np.array([1.0, 2.0])
    a_little_better = before - np.array([0.0, 1.5 * delta])
    assert _compare(before, a_little_better, delta, False, "task_norms", better_by=1.0) == _BETTER
    assert _compare(before, a_little_better, delta, False, "task_norms", better_by=2.0) == _STALLED
    assert _compare(before, before + np.array([0.0, 1.5 * delta]), delta, False, "task_norms", better_by=2.0) == _WORSE
    first_a_little_better_then_worse = before + np.array([-1.5 * delta, 10 * delta])
    assert _compare(before, first_a_little_better_then_worse, delta, True, "task_norms", better_by=2.0) == _STALLED
    assert _compare(before, first_a_little_better_then_worse, delta, True, "task_norms", better_by=1.0) == _BETTER


@pytest.mark.parametrize("mode", ["weighted", "hierarchical"])
def test_stall_factor_stops_earlier_near_the_same_pose(cfg, ik_robot, mode):
    """With the shipped damping and velocity limits the steps shrink linearly: κ = 3 stops sooner than κ = 1
    and still ends within a centimetre of the targets (reachable: FK of a nearby configuration)."""
    rng = np.random.default_rng(3)
    goal = _random_q(ik_robot, rng, 0.3)
    tasks = _targets_at(ik_robot, goal, LINKS)
    start = goal + 0.1 * rng.standard_normal(ik_robot.nv)
    shipped = {"damping": cfg.qp.damping, "convergence_tolerance": cfg.qp.convergence_tolerance}
    limits = [ConfigurationLimit(ik_robot, cfg.qp.limit_gain), VelocityLimit(ik_robot, FRAME_DT)]
    runs = {k: solve_ik(ik_robot, start, [tasks], _config(cfg, mode=mode, stall_factor=k, **shipped), limits)
            for k in (1.0, 3.0)}
    assert runs[3.0].iterations < runs[1.0].iterations
    assert runs[3.0].task_errors[:, 0].max() < 0.01


def test_velocity_limit_moves_joints_together_within_the_box(ik_robot):
    """``VelocityLimit.toward``: every joint within its step of the anchor, the move along the straight line to the
    target (one scale for all), and the target itself once it is within reach."""
    limit = VelocityLimit(ik_robot, FRAME_DT)
    limit.anchor = ik_robot.neutral()
    columns = [3, 4, 5]
    target = limit.anchor.copy()
    target[columns] = [0.5, -2.0, 0.1]
    q = limit.toward(limit.anchor, target, columns)
    step = q[columns] - limit.anchor[columns]
    assert np.all(np.abs(step) <= limit.max_step[columns] + 1e-12)
    np.testing.assert_allclose(step / np.linalg.norm(step), (target - limit.anchor)[columns] / np.linalg.norm(
        (target - limit.anchor)[columns]), atol=1e-12)
    near = limit.anchor.copy()
    near[columns] += 0.5 * limit.max_step[columns]
    np.testing.assert_array_equal(limit.toward(limit.anchor, near, columns), near)


@settings(max_examples=25, deadline=None)
@given(seed=SEEDS, anchored=st.booleans(), banded=st.booleans())
def test_step_box_is_the_intersection_of_the_limits(ik_robot, seed, anchored, banded):
    """The compiled :class:`StepBox` equals the limits' own definitions: the configuration limit
    ``gain (q_min − q) ≤ Δq ≤ gain (q_max − q)``, the anchored velocity box ``|q + Δq − q_anchor| ≤ v dt`` and the
    band ``gain (low − q_i) ≤ Δq_i ≤ gain (high − q_i)``, intersected; where they do not meet (a ``q`` far outside
    its bounds) both ends sit on the one nearer zero. A band that is cleared bounds nothing."""
    rng = np.random.default_rng(seed)
    gain = 0.9
    position = ConfigurationLimit(ik_robot, gain)
    velocity = VelocityLimit(ik_robot, FRAME_DT)
    band = CoordinateBand(ik_robot.nv, 6, gain)
    band.set(-0.2, 0.3)
    if not banded:
        band.clear()
    q = _random_q(ik_robot, rng, 1.3)  # some coordinates outside their bounds
    if anchored:
        velocity.anchor = q + 0.5 * rng.standard_normal(ik_robot.nv)
    lower, upper = StepBox([position, velocity, band], ik_robot.nv).bounds(q)
    lo = np.maximum(gain * (position.lower - q), -velocity.max_step if not anchored else
                    velocity.anchor - q - velocity.max_step)
    hi = np.minimum(gain * (position.upper - q), velocity.max_step if not anchored else
                    velocity.anchor - q + velocity.max_step)
    if banded:
        lo[6], hi[6] = max(lo[6], gain * (-0.2 - q[6])), min(hi[6], gain * (0.3 - q[6]))
    empty = lo > hi
    nearer = np.where(np.abs(lo) < np.abs(hi), lo, hi)
    lo[empty] = hi[empty] = nearer[empty]
    np.testing.assert_allclose(lower, lo, rtol=0, atol=1e-12)
    np.testing.assert_allclose(upper, hi, rtol=0, atol=1e-12)
    assert np.all(lower <= upper)


def test_a_per_call_iteration_cap_bounds_that_call_only(cfg, ik_robot):
    """``solve(max_iterations=k)`` takes at most ``k`` steps (the retargeter's first table on later frames), and the
    next call without it has ``qp.max_iterations`` again."""
    rng = np.random.default_rng(5)
    goal = _random_q(ik_robot, rng, 0.3)
    tasks = _targets_at(ik_robot, goal, LINKS)
    solver = IKSolver(ik_robot, _config(cfg, max_iterations=30))
    start = goal + 0.3 * rng.standard_normal(ik_robot.nv)
    capped = solver.solve(start, [tasks], max_iterations=1)
    assert capped.iterations == 1 and not capped.converged
    free = solver.solve(start, [tasks])
    assert free.iterations > 1 and free.task_errors[:, 0].max() < capped.task_errors[:, 0].max()


def test_a_solve_from_the_robots_q_reuses_its_kinematics(cfg, ik_robot, monkeypatch):
    """A solve that starts where the previous one (on other tasks) left the robot skips that first FK pass and takes
    the same steps as with fresh kinematics; from another ``q`` it runs the FK pass as before."""
    rng = np.random.default_rng(11)
    goal = _random_q(ik_robot, rng, 0.3)
    body = _targets_at(ik_robot, goal, ("base_link", "torso_link4"))
    arm = _targets_at(ik_robot, goal + 0.2 * rng.standard_normal(ik_robot.nv), ("left_arm_link4", "left_arm_link7"))
    free = coordinate_mask(ik_robot, LEFT_ARM_JOINTS)
    solver = IKSolver(ik_robot, _config(cfg, max_iterations=3))
    q = solver.solve(goal + 0.1 * rng.standard_normal(ik_robot.nv), [body]).q
    updates = []
    update = type(ik_robot).update
    monkeypatch.setattr(type(ik_robot), "update", lambda robot, q_: (updates.append(q_.copy()), update(robot, q_)))
    reused = solver.solve(q, [arm], free=free)
    assert updates and not any(np.array_equal(u, q) for u in updates)  # the steps' FK only
    update(ik_robot, goal)  # the kinematics elsewhere: the solve must evaluate q itself
    updates.clear()
    fresh = IKSolver(ik_robot, _config(cfg, max_iterations=3)).solve(q, [arm], free=free)
    assert np.array_equal(updates[0], q)
    np.testing.assert_array_equal(reused.q, fresh.q)
    np.testing.assert_array_equal(reused.task_errors, fresh.task_errors)
