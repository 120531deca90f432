"""The retargeter (paper Algorithm 1): targets, squat gate, torso substitution, limits, yaw, CLI contract."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from r1opt.human import HumanMotion, make_demo_motion
from r1opt.io import load_raw
from r1opt.retarget import Retargeter, SquatGate, build_targets
from r1opt.retarget.__main__ import main as retarget_main
from r1opt.retarget.__main__ import trajectory_summary
from r1opt.retarget.retargeter import TORSO_YAW, _output_ema, chest_relative_yaw


@pytest.fixture(scope="module")
def demo(cfg) -> HumanMotion:
    return make_demo_motion(config=cfg.human)


@pytest.fixture(scope="module")
def demo_result(cfg, demo):
    return Retargeter(cfg).run(demo)


def _column(targets, link):
    return targets.link_names.index(link)


def _rotate_about_z(motion: HumanMotion, angle: float) -> HumanMotion:
    R = Rotation.from_euler("z", angle)
    T, J = motion.positions.shape[:2]
    positions = R.apply(motion.positions.reshape(-1, 3)).reshape(T, J, 3)
    rotations = (R * Rotation.from_quat(np.roll(motion.rotations.reshape(-1, 4), -1, axis=-1))).as_quat()
    return HumanMotion(motion.fps, motion.joint_names, positions, np.roll(rotations, 1, axis=-1).reshape(T, J, 4),
                       motion.source)


def _synthetic_squat(standing: HumanMotion, frames: int = 60, drop: float = 0.4) -> HumanMotion:
    """Frame 0 of a clip held still while the upper body sinks by ``drop`` and the knees stay put."""
    P = np.repeat(standing.positions[:1], frames, axis=0)
    Q = np.repeat(standing.rotations[:1], frames, axis=0)
    legs = [standing.index(j) for j in standing.joint_names if j.split("_")[-1] in ("knee", "ankle", "foot")]
    upper = np.setdiff1d(np.arange(P.shape[1]), legs)
    depth = drop * np.clip(np.linspace(-0.2, 1.2, frames), 0, 1)
    P[:, upper, 2] -= depth[:, None]
    return HumanMotion(standing.fps, standing.joint_names, P, Q, {"name": "synthetic squat"})


def test_targets_follow_the_shoulder_rooted_chain(cfg, demo):
    targets = build_targets(demo, cfg.retarget)
    P = demo.positions
    for side in ("left", "right"):
        shoulder, elbow, wrist = (_column(targets, f"{side}_arm_link{i}") for i in (2, 4, 7))
        human = {j: P[:, demo.index(f"{side}_{j}")] for j in ("shoulder", "elbow", "wrist")}
        np.testing.assert_allclose(targets.positions[:, elbow] - targets.positions[:, shoulder],
                                   1.24 * (human["elbow"] - human["shoulder"]), atol=1e-12)
        np.testing.assert_allclose(targets.positions[:, wrist] - targets.positions[:, elbow],
                                   1.09 * (human["wrist"] - human["elbow"]), atol=1e-12)
    np.testing.assert_allclose(targets.positions[:, _column(targets, "base_link")], P[:, demo.index("pelvis")],
                               atol=1e-12)
    # orientation targets: R_human · R_rest; in frame 0 the arms hang down, so the targets are the robot's rest
    np.testing.assert_allclose(targets.rotations[0, _column(targets, "left_arm_link7")], np.eye(3), atol=0.2)


def test_uniform_variant_scales_every_target_from_the_pelvis(cfg, demo):
    uniform = cfg.retarget.replace(arm_scaling="uniform")
    targets = build_targets(demo, uniform)
    pelvis = demo.positions[:, demo.index("pelvis")]
    wrist = demo.positions[:, demo.index("left_wrist")]
    np.testing.assert_allclose(targets.positions[:, _column(targets, "left_arm_link7")],
                               pelvis + 3.0 * (wrist - pelvis), atol=1e-12)


def test_targets_turn_with_the_human(cfg, demo):
    """Scaling in the pelvis heading frame: yawing the whole human yaws every target the same way."""
    angle = 1.1
    a = build_targets(demo, cfg.retarget)
    b = build_targets(_rotate_about_z(demo, angle), cfg.retarget)
    R = Rotation.from_euler("z", angle).as_matrix()
    np.testing.assert_allclose(b.positions, a.positions @ R.T, atol=1e-9)
    np.testing.assert_allclose(b.rotations, R @ a.rotations, atol=1e-9)


def test_gate_is_continuous_and_saturates(cfg, demo):
    squat = cfg.retarget.squat
    abrupt = _synthetic_squat(demo)
    P = abrupt.positions.copy()
    P[30:, :, 2] = P[-1, :, 2]  # the whole squat in one frame: the worst case for continuity
    P[:30, :, 2] = P[0, :, 2]
    gate = SquatGate.from_motion(HumanMotion(abrupt.fps, abrupt.joint_names, P, abrupt.rotations), squat)
    assert gate.override[0] == 0.0 and gate.override[-1] > 0.99
    assert np.abs(np.diff(gate.override)).max() <= squat.ema_beta / squat.ramp + 1e-12
    assert np.abs(np.diff(gate.activation)).max() <= squat.ema_beta + 1e-12
    walking = SquatGate.from_motion(demo, squat)
    assert not walking.active[: int(3 * demo.fps)].any()  # no false trigger while walking


def test_gate_ignores_a_tilted_pelvis(cfg, demo):
    """The same folding heights with the pelvis pitched past ``max_pelvis_tilt`` (a cartwheel, a roll) are no squat."""
    squat = _synthetic_squat(demo)
    assert SquatGate.from_motion(squat, cfg.retarget.squat).override.max() > 0.99
    tilt = cfg.retarget.squat.max_pelvis_tilt + 0.1
    pelvis = Rotation.from_quat(np.roll(squat.rotations[:, squat.index("pelvis")], -1, axis=-1))
    pitched = (Rotation.from_euler("y", tilt) * pelvis).as_quat()
    rotations = squat.rotations.copy()
    rotations[:, squat.index("pelvis")] = np.roll(pitched, 1, axis=-1)
    tilted = HumanMotion(squat.fps, squat.joint_names, squat.positions, rotations, squat.source)
    gate = SquatGate.from_motion(tilted, cfg.retarget.squat)
    assert gate.raw.max() == 0.0 and not gate.active.any()


def test_synthetic_squat_folds_the_torso_and_keeps_the_wrists(cfg, demo):
    """The torso folds into the squat posture no faster than its joint speed limits allow, then holds it."""
    squat = _synthetic_squat(demo, frames=90)
    retargeter = Retargeter(cfg)
    result = retargeter.run(squat)
    posture = np.asarray(cfg.retarget.squat.torso_posture)
    torso_speed = retargeter.robot.velocity_limits()[3:6]
    fold_frames = int(np.ceil((np.abs(posture) / (torso_speed / squat.fps)).max()))
    assert (np.abs(np.diff(result.joint_pos[:, :3], axis=0)) <= torso_speed / squat.fps + 1e-9).all()
    deep = result.gate.override > 0.95
    settled = deep & (np.arange(len(deep)) >= np.argmax(deep) + fold_frames)
    assert settled.sum() >= 10
    assert np.abs(result.joint_pos[settled, :3] - posture).max() < 0.1
    assert np.abs(result.joint_pos[:5, :3] - posture).min() > 0.5  # standing still before the drop: not folded
    robot = Retargeter(cfg).robot

    def wrist_shoulder_error(t: int) -> float:
        """Worst side's ‖(p_wrist − p_shoulder) − (p*_wrist − p*_shoulder)‖ at frame t."""
        robot.update(np.r_[result.base_pose[t], result.joint_pos[t]])
        errors = []
        for side in ("left", "right"):
            s, w = _column(result.targets, f"{side}_arm_link2"), _column(result.targets, f"{side}_arm_link7")
            robot_rel = (robot.frame_placement(f"{side}_arm_link7").translation
                         - robot.frame_placement(f"{side}_arm_link2").translation)
            errors.append(np.linalg.norm(robot_rel - (result.targets.positions[t, w] - result.targets.positions[t, s])))
        return max(errors)

    standing = wrist_shoulder_error(0)  # the arm is a little shorter than its scaled target even standing
    assert standing < 0.06
    assert max(wrist_shoulder_error(t) for t in np.flatnonzero(settled)) < standing + 0.01


def test_limits_hold_and_yaw_stays_in_the_base(cfg, demo, demo_result):
    robot = Retargeter(cfg).robot
    lower, upper = robot.position_limits()
    q = np.c_[demo_result.base_pose, demo_result.joint_pos]
    assert (q >= lower - 1e-6).all() and (q <= upper + 1e-6).all()
    chest = chest_relative_yaw(demo)
    assert np.abs(q[:, TORSO_YAW] - chest).max() <= cfg.retarget.yaw.max_torso_yaw + 1e-9
    pelvis = Rotation.from_quat(np.roll(demo.rotations[:, demo.index("pelvis")], -1, axis=-1)).as_matrix()
    heading = np.unwrap(np.arctan2(pelvis[:, 1, 0], pelvis[:, 0, 0]))
    assert np.abs(demo_result.base_pose[:, 2] - heading).mean() < 0.1  # the base carries the global yaw
    assert np.abs(np.diff(demo_result.base_pose[:, 2])).max() < 0.5  # no 2π jumps
    assert demo_result.fallbacks.sum() == 0


def test_yaw_band_inside_the_ik_leaves_little_to_correct(cfg, demo, demo_result):
    """With ``yaw.in_ik`` the band bounds torso_joint4 in the QP, so the base turns inside the IK (the arms
    follow) instead of after it: the post-IK correction only mops up the limit gain's last 5 %."""
    post = Retargeter(cfg.override("retarget.yaw.in_ik", False)).run(demo)
    corrected, corrected_post = np.abs(demo_result.yaw_corrections), np.abs(post.yaw_corrections)
    assert corrected_post.max() > 0.05  # the demo's chest turns more than the band allows
    assert corrected.sum() < 0.2 * corrected_post.sum()


def test_frame_velocity_limit_bounds_joint_speed(cfg, demo):
    limited = cfg.override("retarget.frame_velocity_limit", True)
    short = HumanMotion(demo.fps, demo.joint_names, demo.positions[150:260], demo.rotations[150:260])
    result = Retargeter(limited).run(short)
    vmax = Retargeter(limited).robot.velocity_limits()[3:]
    speed = np.abs(np.diff(result.joint_pos, axis=0)) * short.fps
    assert (speed <= vmax * (1 + 1e-6)).all()


def test_output_ema_is_a_causal_first_order_filter():
    step = np.r_[np.zeros((3, 2)), np.ones((3, 2))]
    out = _output_ema(step, 0.5)
    np.testing.assert_allclose(out[:, 0], [0, 0, 0, 0.5, 0.75, 0.875])
    assert _output_ema(step, 1.0) is step


def test_output_ema_smooths_and_reports_the_saved_errors(cfg, demo):
    smoothed = cfg.override("retarget.output_ema", 0.5)
    short = HumanMotion(demo.fps, demo.joint_names, demo.positions[:60], demo.rotations[:60])
    raw, ema = Retargeter(cfg).run(short), Retargeter(smoothed).run(short)
    np.testing.assert_allclose(ema.joint_pos[0], raw.joint_pos[0])
    assert np.abs(np.diff(ema.joint_pos, axis=0)).max() <= np.abs(np.diff(raw.joint_pos, axis=0)).max() + 1e-12
    robot = Retargeter(cfg).robot
    t = 40
    robot.update(np.r_[ema.base_pose[t], ema.joint_pos[t]])
    wrist = ema.targets.link_names.index("left_arm_link7")
    error = np.linalg.norm(robot.frame_placement("left_arm_link7").translation - ema.targets.positions[t, wrist])
    assert ema.task_errors[t, wrist, 0] == pytest.approx(error, abs=1e-12)  # the errors of the smoothed q


def test_cli_writes_the_raw_contract(tmp_path, capsys):
    out = tmp_path / "demo.pkl"
    assert retarget_main(["--demo", "-o", str(out), "--no-progress"]) == 0
    raw = load_raw(out)
    T = raw.num_frames
    assert raw.joint_pos.shape == (T, 18) and raw.base_pose.shape == (T, 3)
    assert raw.targets.poses.shape == (T, 8, 7) and raw.targets.link_names[0] == "base_link"
    np.testing.assert_allclose(np.linalg.norm(raw.targets.poses[..., 3:], axis=-1), 1.0, atol=1e-9)
    for key in ("config_hash", "code_version", "solver", "stage_seconds", "frames_per_second", "squat_frames"):
        assert key in raw.meta
    assert raw.meta["per_frame"]["gate_override"].shape == (T,)
    assert raw.meta["per_frame"]["task_errors"].shape == (T, 8, 2)
    assert "frames/s" in capsys.readouterr().out


def test_cli_overrides_enter_the_config_hash(tmp_path):
    paths = {name: tmp_path / f"{name}.pkl" for name in ("default", "no_canonical", "uniform")}
    flags = {"default": [], "no_canonical": ["--no-canonical-shape"], "uniform": ["--arm-scaling", "uniform"]}
    for name, path in paths.items():
        assert retarget_main(["--demo", "-o", str(path), "--no-progress", *flags[name]]) == 0
    hashes = {name: load_raw(path).meta["config_hash"] for name, path in paths.items()}
    assert len(set(hashes.values())) == 3
    assert load_raw(paths["uniform"]).meta["arm_scaling"] == "uniform"


def test_cli_bad_input_is_a_clear_error_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "x.pkl"
    assert retarget_main(["--demo", "--solver", "nosuch", "-o", str(out)]) == 2
    assert "field 'qp.backend': unknown backend 'nosuch'" in capsys.readouterr().err
    assert retarget_main([str(tmp_path / "missing.bvh"), "-o", str(out)]) == 2
    assert "missing.bvh" in capsys.readouterr().err
    assert not out.exists()


def test_the_summary_line_counts_the_frames_the_elastic_rows_left_outside():
    meta = {"enabled": True, "slowdown": 1.1, "required_slowdown": 1.3, "binding": "velocity", "seconds": 0.5,
            "unbalanced_frames": np.array([4, 5]), "over_effort_frames": np.array([7, 8, 9])}
    line = trajectory_summary(meta)
    assert "slowdown 1.10" in line and "2 frames unbalanced" in line and "3 over effort" in line
    meta["unbalanced_frames"] = meta["over_effort_frames"] = np.zeros(0, int)
    assert "unbalanced" not in trajectory_summary(meta) and "effort" not in trajectory_summary(meta)
    assert trajectory_summary({"enabled": False}) == ""
