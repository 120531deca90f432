"""Retargeting that holds up on ordinary motion (issue #11): heading, arm seeding, continuity.

Each test would catch one of the defects seen on real clips: a heading that spins when the pelvis pitches, an arm
left in a joint-limit corner, a joint that jumps to another branch between frames.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from r1opt.human import HumanMotion, load_motion
from r1opt.human.synthetic import make_synthetic_motion
from r1opt.qp import VelocityLimit
from r1opt.retarget import Retargeter
from r1opt.retarget.heading import heading_confidence, heading_yaw, sequence_heading

from .conftest import CMU_BVH


@settings(max_examples=200, deadline=None)
@given(yaw=st.floats(-np.pi, np.pi), axis=st.floats(0.0, 2 * np.pi), tilt=st.floats(0.0, 0.95 * np.pi))
def test_heading_is_the_turn_whatever_the_tilt(yaw, axis, tilt):
    """``R = R_z(ψ) · R_tilt`` with the tilt about any horizontal axis, up to 171°: the heading is ψ (the x-axis
    projection, what r1opt used before, spins by up to π once a forward bend points that axis at the floor)."""
    tilt_rotation = Rotation.from_rotvec(tilt * np.array([np.cos(axis), np.sin(axis), 0.0]))
    R = (Rotation.from_euler("z", yaw) * tilt_rotation).as_matrix()
    assert abs(np.angle(np.exp(1j * (heading_yaw(R) - yaw)))) < 1e-9
    assert heading_confidence(R) == pytest.approx(np.cos(tilt / 2) ** 2, abs=1e-9)


def test_clip_heading_is_continuous_through_an_inversion():
    """A pelvis that turns by 1 rad while tumbling through upside down: the clip heading stays continuous (no
    step over the confidence gap) and ends on the turn."""
    t = np.linspace(0.0, 1.0, 200)
    pelvis = (Rotation.from_euler("z", t[:, None]) * Rotation.from_euler("y", 2 * np.pi * t[:, None])).as_matrix()
    heading = sequence_heading(pelvis)
    assert np.abs(np.diff(heading)).max() < 0.1
    assert heading[-1] == pytest.approx(1.0, abs=1e-6)


@pytest.fixture(scope="module")
def retargeter(cfg):
    return Retargeter(cfg)


def _max_step_ratio(retargeter: Retargeter, result, fps: float) -> float:
    """Largest one-frame body joint step over the frame bound ``s · v_max / fps``."""
    bound = retargeter.cfg.retarget.frame_velocity_scale * retargeter.robot.velocity_limits()[3:] / fps
    return float((np.abs(np.diff(result.joint_pos, axis=0)) / bound).max())


@pytest.mark.parametrize("name", ["bend", "overhead", "squat", "drink"])
def test_smooth_human_motion_gives_no_branch_switch(cfg, retargeter, name):
    """On smooth synthetic motion every one-frame joint step stays within the frame velocity bound (the squat's torso
    blend and the yaw safeguard included), hence below 0.3 rad at 30 Hz."""
    motion = make_synthetic_motion(name, config=cfg.human)
    result = retargeter.run(motion)
    assert _max_step_ratio(retargeter, result, motion.fps) <= 1.0 + 1e-6
    assert np.abs(np.diff(result.joint_pos, axis=0)).max() < 0.3


def test_a_bend_past_the_vertical_does_not_turn_the_base(cfg, retargeter):
    """The synthetic bend (the chest's and then the pelvis's own x-axis past the vertical, ±3° of sway): the base
    yaw stays within 0.2 rad of its start and torso_joint4 never jumps."""
    result = retargeter.run(make_synthetic_motion("bend", config=cfg.human))
    yaw = result.base_pose[:, 2]
    assert np.abs(yaw - yaw[0]).max() < 0.2
    assert np.abs(np.diff(result.joint_pos[:, 3])).max() < 0.1


def _frame_targets(robot, links, q):
    """Positions (L, 3) and rotations (L, 3, 3) of ``links`` at ``q``: targets the robot reaches exactly."""
    robot.update(q)
    placements = [robot.frame_placement(link) for link in links]
    return np.array([p.translation for p in placements]), np.array([p.rotation for p in placements])


def test_seeding_leaves_the_limit_corner(cfg):
    """The left arm in the corner of joints 3, 4 and 5 (at 2.36, 0.35, 2.36 rad) with a raised-arm target it can
    reach (a local IK from there does not move: measured, 0.229 m after 40 frames); the seeder finds the branch, and
    with the frame velocity bound the arm gets there over a few frames, no step beyond the bound."""
    retargeter = Retargeter(cfg)
    robot, seeder = retargeter.robot, retargeter.seeder
    links = [t.link for t in cfg.retarget.tasks]
    goal = robot.neutral()
    for joint, value in (("left_arm_joint1", -3.5), ("left_arm_joint2", 0.5), ("left_arm_joint4", -1.0)):
        goal[robot.coordinate_names.index(joint)] = value  # the arm raised up and out, elbow bent
    positions, rotations = _frame_targets(robot, links, goal)
    cornered = goal.copy()
    for joint in ("left_arm_joint3", "left_arm_joint4", "left_arm_joint5"):
        i = robot.coordinate_names.index(joint)
        lower, upper = robot.position_limits()
        cornered[i] = upper[i]
    left = 0  # the left arm is the first chain
    assert seeder.arm_error(left, cornered, positions) > 0.2
    rate = VelocityLimit(robot, cfg.retarget.frame_velocity_scale / 30.0)
    seeder.reset()
    q, won, steps = cornered.copy(), 0, []
    for _ in range(40):
        rate.anchor = q.copy()
        before = q.copy()
        won += seeder.apply(q, positions, rotations, rate)
        steps.append(np.abs(q - before).max())
        q = q.copy()
    assert won >= 1
    assert max(steps) <= rate.max_step.max() + 1e-9
    assert seeder.arm_error(left, q, positions) < 0.08


def test_seeding_is_silent_when_nothing_is_wrong(cfg, retargeter):
    """On the synthetic overhead reach the local IK does well: no seed search wins."""
    result = retargeter.run(make_synthetic_motion("overhead", config=cfg.human))
    assert not result.seeded_arms.any()


def _worst_side_shoulder_relative(retargeter: Retargeter, result, link: str) -> np.ndarray:
    """(T,) worst side's ``‖(p_j − p_s) − (p*_j − p*_s)‖`` of ``link`` (``arm_link4`` elbow, ``arm_link7`` wrist)."""
    robot, names, errors = retargeter.robot, result.targets.link_names, []
    for t in range(result.num_frames):
        robot.update(np.r_[result.base_pose[t], result.joint_pos[t]])
        sides = []
        for side in ("left", "right"):
            shoulder, joint = f"{side}_arm_link2", f"{side}_{link}"
            reached = robot.frame_placement(joint).translation - robot.frame_placement(shoulder).translation
            positions = result.targets.positions[t]
            wanted = positions[names.index(joint)] - positions[names.index(shoulder)]
            sides.append(np.linalg.norm(reached - wanted))
        errors.append(max(sides))
    return np.array(errors)


def test_arm_pass_reaches_the_shoulder_relative_targets_on_01_03(cfg, retargeter):
    """CMU 01_03, 4 s standing with the arms raised: the shoulder-relative elbow / wrist targets are reachable, but at
    the stage-2 weights the shoulder link's orientation held the left arm 0.2–0.39 m off (worst-side means 0.235 /
    0.224 m before the arm pass's orientation weights yielded to its positions; 0.083 / 0.079 after)."""
    path = CMU_BVH / "01_03.bvh"
    if not path.is_file():
        pytest.skip(f"CMU clip not found at {path} (../shared is absent)")
    motion = load_motion(path, cfg.human)
    segment = HumanMotion(motion.fps, motion.joint_names, motion.positions[400:520], motion.rotations[400:520])
    result = retargeter.run(segment)
    assert _worst_side_shoulder_relative(retargeter, result, "arm_link4").mean() < 0.10
    assert _worst_side_shoulder_relative(retargeter, result, "arm_link7").mean() < 0.10
    assert np.abs(np.diff(result.joint_pos, axis=0)).max() < 0.3


@pytest.mark.parametrize("name", ["squat", "drink"])
def test_saved_task_errors_are_those_of_the_saved_configuration(cfg, retargeter, name):
    """``task_errors`` come from the solves (the arm pass's against its shifted targets, plus the shift) or by FK
    after a blend / safeguard / seed: on every frame they equal the FK errors of the saved configuration against
    the targets as built."""
    motion = make_synthetic_motion(name, config=cfg.human)
    result = retargeter.run(motion)
    robot, targets = retargeter.robot, result.targets
    for t in range(result.num_frames):
        robot.update(np.r_[result.base_pose[t], result.joint_pos[t]])
        for k, link in enumerate(targets.link_names):
            placement = robot.frame_placement(link)
            position = np.linalg.norm(placement.translation - targets.positions[t, k])
            rotation = np.linalg.norm(Rotation.from_matrix(targets.rotations[t, k].T @ placement.rotation).as_rotvec())
            assert result.task_errors[t, k] == pytest.approx([position, rotation], abs=1e-9)


def test_each_arm_pass_frees_exactly_its_arms(retargeter):
    """The arm pass of a set of chains solves those chains' shoulder / elbow / wrist tasks with only those arms'
    joints free: a one-arm pass cannot move the other arm, the base or the torso."""
    robot = retargeter.robot
    names = np.array(robot.coordinate_names)
    assert len(retargeter.arm_passes) == 3  # left, right, both
    for roots, ([level], free) in retargeter.arm_passes.items():
        links = [link for root in roots for link in retargeter.arm_chains[root]]
        assert sorted(task.frame for task in level) == sorted(links)
        sides = {root.split("_")[0] for root in roots}
        assert set(names[free]) == {name for name in names if name.split("_")[0] in sides and "_arm_" in name}
