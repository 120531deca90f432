"""The IK's arm pass in the trajectory QP: re-rooted elbow / wrist rows are the shoulder-relative error and its
first-order model, the ramps of ``[retarget.reroot]`` pick ρ and σ, and a stage whose targets sit off the robot's
shoulder keeps the per-frame solution's shoulder-relative arm instead of dragging it to the absolute targets."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from r1opt.retarget.targets import TargetSequence
from r1opt.retarget.trajectory import TrajectoryStage
from r1opt.retarget.trajectory.arms import ArmRows, ArmState
from tests.test_trajectory_stage import _output, _result

SHIFT = np.array([0.0, 0.0, -0.2])  # m: the arm chains' targets below the robot's shoulders (a torso it cannot fold)


@pytest.fixture(scope="module")
def stage(cfg, ik_robot) -> TrajectoryStage:
    return TrajectoryStage(cfg, cfg.retarget.trajectory.replace(window_frames=40, window_overlap=10), ik_robot)


def _positions(stage: TrajectoryStage, q: np.ndarray) -> np.ndarray:
    """(L, 3) task link positions at ``q`` (FK)."""
    stage.robot.update(q)
    return np.array([stage.robot.frame_placement(link).translation for link in stage.links])


def test_rerooted_rows_are_the_shoulder_relative_error_to_first_order(stage):
    rng = np.random.default_rng(0)
    neutral = stage.robot.neutral()
    q, q_target = neutral + rng.normal(0.0, 0.2, 21), neutral + rng.normal(0.0, 0.2, 21)
    result = _result(stage, np.stack([q, q]), np.stack([q_target, q_target]))
    lin = stage.linearize(np.stack([q, q]), result.targets)
    chains = stage.arms.chains
    state = ArmState(chains, np.ones((2, len(chains))), np.full((2, len(chains)), 0.3))
    error, jacobian, weights = state.rows(lin.error, lin.jacobian, stage.row_weights)
    target = result.targets.positions[0]
    dq = rng.normal(0.0, 1e-3, 21)
    moved = _positions(stage, q + dq)
    for shoulder, *children in chains:
        for link in children:
            rows = slice(6 * link, 6 * link + 3)
            relative = (_positions(stage, q)[link] - _positions(stage, q)[shoulder]) - (target[link] - target[shoulder])
            np.testing.assert_allclose(error[0, rows], relative, atol=1e-12)
            predicted = error[0, rows] + jacobian[0, rows] @ dq
            exact = (moved[link] - moved[shoulder]) - (target[link] - target[shoulder])
            assert np.linalg.norm(predicted - exact) < 1e-2 * np.linalg.norm(exact - error[0, rows])
        for link in (shoulder, *children):  # orientation rows scaled, position rows not
            position, orientation = slice(6 * link, 6 * link + 3), slice(6 * link + 3, 6 * link + 6)
            np.testing.assert_allclose(weights[0, orientation], 0.3 * stage.row_weights[orientation])
            np.testing.assert_allclose(weights[0, position], stage.row_weights[position])
        own = slice(6 * shoulder, 6 * shoulder + 6)  # the shoulder keeps its absolute target
        np.testing.assert_array_equal(error[0, own], lin.error[0, own])
    others = [k for k in range(len(stage.links)) if not any(k in chain for chain in chains)]
    for k in others:
        np.testing.assert_array_equal(error[:, 6 * k:6 * k + 6], lin.error[:, 6 * k:6 * k + 6])
        np.testing.assert_array_equal(weights[:, 6 * k:6 * k + 6], np.tile(stage.row_weights[6 * k:6 * k + 6], (2, 1)))


def test_state_follows_the_reroot_ramps(cfg, stage):
    reroot, lead = cfg.retarget.reroot, cfg.retarget.trajectory.arm_yield_lead
    rows = ArmRows.of(cfg, stage.links, lead)
    shoulder, elbow, wrist = rows.chains[0]
    error = np.zeros((3, 6 * len(stage.links)))
    error[0, 6 * shoulder] = reroot.start + 0.5 * reroot.ramp  # a shoulder miss half-way up its ramp ...
    error[0, [6 * elbow, 6 * wrist]] = error[0, 6 * shoulder]  # ... with the arm on its shoulder-relative targets
    error[1, 6 * elbow + 1] = reroot.arm_start - lead + 0.25 * reroot.arm_ramp  # an elbow a quarter up the yield
    state = rows.state(error, np.array([0.0, 0.0, 0.8]))  # frame 2: the squat gate's ρ_t
    np.testing.assert_allclose(state.rho[:, 0], [0.5, 0.0, 0.8])
    expected = 1.0 - (1.0 - reroot.orientation_scale) * 0.25
    np.testing.assert_allclose(state.sigma[:, 0], [1.0, expected, 1.0])
    np.testing.assert_allclose(state.rho[:, 1], [0.0, 0.0, 0.8])
    np.testing.assert_allclose(state.sigma[:, 1], 1.0)
    assert ArmRows.of(cfg.replace(retarget=cfg.retarget.replace(reroot=reroot.replace(enabled=False))),
                      stage.links, lead) is None


def _shoulder_relative(stage: TrajectoryStage, q: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """(T,) worst shoulder-relative elbow / wrist error over both arms."""
    worst = np.zeros(len(q))
    for t in range(len(q)):
        p = _positions(stage, q[t])
        for shoulder, *children in stage.arms.chains:
            for link in children:
                miss = (p[link] - p[shoulder]) - (targets[t, link] - targets[t, shoulder])
                worst[t] = max(worst[t], np.linalg.norm(miss))
    return worst


def test_stage_keeps_the_arms_shoulder_relative_where_the_shoulders_miss(cfg, ik_robot, stage):
    """The per-frame solution tracks every target but the arm chains', which sit 0.2 m below the robot's
    shoulders (beyond ``[retarget.reroot] start + ramp``: ρ = 1): the arms are on their shoulder-relative targets.
    The stage keeps them there; without the arm rows it bends them toward the absolute targets."""
    rng = np.random.default_rng(3)
    T = 45
    q = np.tile(stage.robot.neutral(), (T, 1))
    q[:, 3:] += 0.2 * np.sin(np.linspace(0, np.pi, T))[:, None] * rng.uniform(-1, 1, 18)
    q = np.clip(q, stage.limits.lower, stage.limits.upper)
    result = _result(stage, q)
    arm_links = [link for chain in stage.arms.chains for link in chain]
    positions = result.targets.positions.copy()
    positions[:, arm_links] += SHIFT
    result = dataclasses.replace(result, targets=TargetSequence(result.targets.link_names, positions,
                                                                result.targets.rotations))
    assert np.max(_shoulder_relative(stage, q, positions)) < 1e-9
    kept = _output(stage.run(result).result)
    plain = TrajectoryStage(cfg, stage.settings.replace(arm_pass=False), ik_robot)
    dragged = _output(plain.run(result).result)
    kept_error, dragged_error = (np.mean(_shoulder_relative(stage, q, positions)) for q in (kept, dragged))
    assert kept_error < 0.005 and dragged_error > 4 * kept_error
