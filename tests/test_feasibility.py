"""Feasibility layers on constructed references that must pass and must fail, the chain and its report; the
rollout's inverse-dynamics feed-forward (PD + τ_ff) against MuJoCo's own actuator and gravity model."""

from __future__ import annotations

import dataclasses
import json

import mujoco
import numpy as np
import pytest

from r1opt.errors import ModelError
from r1opt.feasibility import CollisionLayer, ComLayer, FeasibilityFilter, RobotTrajectory, RolloutLayer, ZmpLayer
from r1opt.feasibility.feedforward import PositionServos, feedforward_targets
from r1opt.filter import main as filter_main
from r1opt.io import ContractError, RawMotion, Reference, load_report, save_reference, save_report
from r1opt.kinematics import BODY_JOINTS
from r1opt.kinematics.mujoco_model import load_mujoco_model
from r1opt.kinematics.planar import world_to_base
from r1opt.kinematics.support import scale_polygon, signed_distance
from r1opt.planner import plan_reference

FPS = 30.0
#: torso folded forward (joint 1) and leaning (joint 2): COM ≈ 6 cm in front of the wheel triangle, nothing touches
LEAN = {"torso_joint1": 1.0, "torso_joint2": 0.5}
#: torso folded into the floor
FLOOR = {"torso_joint1": 1.5, "torso_joint2": 1.5}
#: left arm swept across the chest: forearm (link 5) ≈ 10 cm inside torso_link2
ARM_IN_TORSO = dict(zip(BODY_JOINTS[4:11], (0.06, -0.02, -1.3, -1.09, -0.78, -0.88, 1.36)))


def body_pose(**joints: float) -> np.ndarray:
    body = np.zeros(18)
    for name, value in joints.items():
        body[BODY_JOINTS.index(name)] = value
    return body


def make_reference(base_pose: np.ndarray, body: np.ndarray) -> Reference:
    """A reference with consistent velocities (finite differences) and zero wheel commands; no body states needed."""
    T = len(base_pose)
    joint_pos = np.zeros((T, 24))
    joint_pos[:, :18] = body
    dt = 1.0 / FPS
    def gradient(values):
        return np.gradient(values, dt, axis=0) if T > 1 else np.zeros_like(values)

    joint_vel, rate = gradient(joint_pos), gradient(base_pose)
    twist = np.column_stack([world_to_base(base_pose[:, 2], rate[:, :2]), rate[:, 2]])
    zeros3, unit = np.zeros((T, 1, 3)), np.tile([1.0, 0.0, 0.0, 0.0], (T, 1, 1))
    return Reference(fps=FPS, joint_pos=joint_pos, joint_vel=joint_vel, body_names=("base_link",),
                     body_pos_w=zeros3, body_quat_w=unit, body_lin_vel_w=zeros3, body_ang_vel_w=zeros3,
                     base_pose=base_pose, base_twist=twist, steer_angle=np.zeros((T, 3)),
                     wheel_rate=np.zeros((T, 3)), time_scale=np.ones(T), meta={"source": {"dataset": "test"}})


def still(body: np.ndarray, frames: int = 20) -> Reference:
    return make_reference(np.zeros((frames, 3)), np.tile(body, (frames, 1)))


@pytest.fixture(scope="module")
def mj_model(cfg):
    return load_mujoco_model(cfg.robot.mjcf)


def trajectory(robot, reference):
    return RobotTrajectory.from_reference(robot, reference)


# ----- support polygon -------------------------------------------------------------------------------
def test_signed_distance_is_the_distance_to_the_nearest_edge():
    square = np.array([[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]])
    points = np.array([[0.5, 0.5], [0.9, 0.5], [1.3, 0.5], [0.5, -0.2]])
    d = signed_distance(points, np.repeat(square, 4, axis=0))
    np.testing.assert_allclose(d, [0.5, 0.1, -0.3, -0.2])


def test_scaling_shrinks_the_polygon_about_its_centroid():
    triangle = np.array([[[0.0, 0.0], [3.0, 0.0], [0.0, 3.0]]])
    half = scale_polygon(triangle, 0.5)
    np.testing.assert_allclose(half.mean(axis=1), triangle.mean(axis=1))
    np.testing.assert_allclose(half[0, 1] - half[0, 0], 0.5 * (triangle[0, 1] - triangle[0, 0]))
    near_edge = np.array([[1.0, 0.1]])
    assert signed_distance(near_edge, triangle)[0] > 0 > signed_distance(near_edge, half)[0]


# ----- COM -------------------------------------------------------------------------------------------------
def test_com_layer_passes_standing_and_fails_a_lean(full_robot):
    layer = ComLayer(support_scale=1.0, tolerance=0.0)
    standing = layer.check(trajectory(full_robot, still(body_pose())))
    assert standing.passed and standing.failed_frames == 0 and standing.metrics["min_margin_m"] > 0.05
    leaning = layer.check(trajectory(full_robot, still(body_pose(**LEAN))))
    assert not leaning.passed and leaning.failed_frames == 20 and leaning.failure_indices == tuple(range(20))
    assert leaning.metrics["min_margin_m"] < -0.03 and "COM" in leaning.reason


def test_com_margin_rejects_a_stance_the_full_polygon_accepts(full_robot):
    standing = trajectory(full_robot, still(body_pose()))
    assert ComLayer(1.0, 0.0).check(standing).passed
    assert not ComLayer(0.05, 0.0).check(standing).passed  # COM ≈ 6 cm behind the centroid


def test_com_support_follows_the_base(full_robot):
    """The polygon moves and turns with the base: a pose that passes at the origin passes anywhere."""
    pose = np.tile([2.0, -1.0, 2.5], (10, 1))
    result = ComLayer(1.0, 0.0).check(trajectory(full_robot, make_reference(pose, np.zeros((10, 18)))))
    assert result.passed and result.metrics["min_margin_m"] > 0.05


def test_failure_tolerance_is_a_fraction_of_frames(full_robot):
    body = np.tile(body_pose(), (20, 1))
    body[7] = body_pose(**LEAN)
    one_bad = trajectory(full_robot, make_reference(np.zeros((20, 3)), body))
    strict, lenient = ComLayer(1.0, 0.0).check(one_bad), ComLayer(1.0, 0.1).check(one_bad)
    assert strict.failure_indices == lenient.failure_indices == (7,)
    assert not strict.passed and lenient.passed and lenient.passed_frames == 19


# ----- ZMP -------------------------------------------------------------------------------------------------
def base_motion(accel: float, frames: int = 30, start: int = 10, duration: int = 3) -> np.ndarray:
    """x(t) at rest, then accelerating at ``accel`` for ``duration`` frames, then at constant speed."""
    acc = np.zeros(frames)
    acc[start : start + duration] = accel
    vel = np.cumsum(acc) / FPS
    pose = np.zeros((frames, 3))
    pose[:, 0] = np.cumsum(vel) / FPS
    return pose


def test_zmp_layer_passes_rest_and_constant_speed(full_robot, cfg):
    layer = ZmpLayer(1.0, 0.0, cfg.feasibility.gravity)
    assert layer.check(trajectory(full_robot, still(body_pose()))).passed
    cruise = np.zeros((30, 3))
    cruise[:, 0] = 0.8 * np.arange(30) / FPS
    assert layer.check(trajectory(full_robot, make_reference(cruise, np.zeros((30, 18))))).passed


def test_zmp_leaves_the_polygon_under_a_sharp_acceleration(full_robot, cfg):
    reference = make_reference(base_motion(accel=12.0), np.zeros((30, 18)))
    traj = trajectory(full_robot, reference)
    assert ComLayer(1.0, 0.0).check(traj).passed  # statically fine …
    result = ZmpLayer(1.0, 0.0, cfg.feasibility.gravity).check(traj)
    assert not result.passed  # … dynamically not: the ZMP shifts ≈ c_z a / g ≈ 0.6 m backwards
    assert set(result.failure_indices) <= set(range(8, 15)) and result.failed_frames >= 2
    assert "ZMP" in result.reason
    gentle = make_reference(base_motion(accel=1.0), np.zeros((30, 18)))
    assert ZmpLayer(1.0, 0.0, cfg.feasibility.gravity).check(trajectory(full_robot, gentle)).passed


def test_zmp_fails_when_the_wheels_would_leave_the_floor(full_robot, cfg):
    reference = still(body_pose(), frames=10)
    traj = trajectory(full_robot, reference)
    drop = np.array([0, 0, -6.0]) * (np.arange(10)[:, None] / FPS) ** 2  # c̈_z = −12 m/s² < −g
    falling = RobotTrajectory(traj.fps, traj.q, traj.v, traj.com + drop, traj.angular_momentum, traj.support, traj.mass)
    result = ZmpLayer(1.0, 0.0, cfg.feasibility.gravity).check(falling)
    assert not result.passed and "lose contact" in result.reason


# ----- collision ---------------------------------------------------------------------------------------
def test_collision_layer_separates_self_collision_and_ground(mj_model):
    layer = CollisionLayer(mj_model, penetration_tolerance=0.002, tolerance=0.0)
    standing = layer.check(still(body_pose()))
    assert standing.passed and standing.metrics["max_self_depth_m"] == 0.0

    arm = layer.check(still(body_pose(**ARM_IN_TORSO), frames=5))
    assert not arm.passed and arm.failed_frames == 5
    assert arm.metrics["self_collision_frames"] == 5 and arm.metrics["ground_penetration_frames"] == 0
    assert "self-collision" in arm.reason and "torso" in arm.reason

    floor = layer.check(still(body_pose(**FLOOR), frames=5))
    assert not floor.passed and floor.metrics["ground_penetration_frames"] == 5
    assert floor.metrics["self_collision_frames"] == 0 and "ground penetration" in floor.reason


def test_collision_layer_flags_only_the_colliding_frames(mj_model):
    body = np.tile(body_pose(), (12, 1))
    body[4:6] = body_pose(**ARM_IN_TORSO)
    result = CollisionLayer(mj_model, 0.002, 0.0).check(make_reference(np.zeros((12, 3)), body))
    assert result.failure_indices == (4, 5)


def test_wheels_on_the_floor_are_not_ground_penetration(mj_model):
    """The wheels touch the floor in every frame; only other bodies count."""
    layer = CollisionLayer(mj_model, 0.0, 0.0)
    result = layer.check(make_reference(np.tile([0.3, 0.2, 1.0], (3, 1)), np.zeros((3, 18))))
    assert result.passed and result.metrics["max_ground_depth_m"] == 0.0


# ----- rollout ------------------------------------------------------------------------------------------
def test_rollout_keeps_a_standing_robot_up(mj_model, cfg):
    result = RolloutLayer(mj_model, cfg.feasibility.rollout, 0.0).check(still(body_pose(), frames=30))
    assert result.passed and result.metrics["max_tilt_deg"] < 1.0 and result.metrics["max_base_error_m"] < 0.02


def test_rollout_falls_when_the_torso_leans_out_of_the_polygon(mj_model, cfg):
    frames = 60
    ramp = np.clip(np.arange(frames) / 20.0, 0.0, 1.0)[:, None]
    reference = make_reference(np.zeros((frames, 3)), ramp * body_pose(**LEAN))
    result = RolloutLayer(mj_model, cfg.feasibility.rollout, 0.0).check(reference)
    assert not result.passed and "falls" in result.reason
    first = result.failure_indices[0]
    assert result.failure_indices == tuple(range(first, frames))  # it does not get up again


def test_rollout_fails_a_base_the_wheels_cannot_follow(mj_model, cfg):
    pose = np.zeros((30, 3))
    pose[15:, 0] = 2.0  # a 2 m jump with no wheel command
    result = RolloutLayer(mj_model, cfg.feasibility.rollout, 0.0).check(make_reference(pose, np.zeros((30, 18))))
    assert not result.passed and result.failure_indices[0] == 15 and "drifts" in result.reason


def test_rollout_drives_the_planned_base_with_the_decoder_wheel_commands(mj_model, cfg, full_robot):
    """Planner → decoder → MuJoCo wheels: the simulated base follows an eased 0.85 m arc with a 0.6 rad turn."""
    t = np.arange(90) / FPS
    s = np.clip(t / 3.0, 0.0, 1.0)
    ease = 3 * s**2 - 2 * s**3
    raw = RawMotion(FPS, np.c_[0.8 * ease, 0.3 * ease**2, 0.6 * ease], np.zeros((90, 18)), {"dataset": "test"})
    reference = plan_reference(raw, cfg, robot=full_robot)
    layer = RolloutLayer(mj_model, cfg.feasibility.rollout, 0.0)
    result = layer.check(reference)
    assert result.passed and result.metrics["max_base_error_m"] < 0.05
    reversed_wheels = dataclasses.replace(reference, wheel_rate=-reference.wheel_rate)
    assert layer.check(reversed_wheels).metrics["max_base_error_m"] > 0.3


#: torso folded forward and back up (COM over the wheels), arms out sideways: ≈ 75 N m at torso_joint1 (limit 100)
LOADED = {"torso_joint1": 0.6, "torso_joint2": -0.6, "left_arm_joint2": 1.5, "right_arm_joint2": -1.5}
#: torso folded and leaning forward: ≈ 257 N m at torso_joint1, beyond its 100 N m
OVERLOAD = {"torso_joint1": 1.0, "torso_joint2": 0.5}


def rollout_layer(mj_model, cfg, feedforward: bool) -> RolloutLayer:
    return RolloutLayer(mj_model, cfg.feasibility.rollout.model_copy(update={"feedforward": feedforward}), 0.0)


def servo_error(rollout: RolloutLayer, reference) -> np.ndarray:
    """|q − q_ref| of every position servo's joint at the end of the last simulated frame."""
    joints = rollout.states.joint_qpos[~rollout.rolling]
    return np.abs(rollout.data.qpos[joints] - reference.joint_pos[-1, ~rollout.rolling])


def torque_about(model, data, joint: str, base_acc: np.ndarray) -> float:
    """Gravity + base-acceleration torque the joint must hold, ((c − p) × m (a − g)) · axis, from its subtree's COM."""
    j = model.joint(joint)
    mass, com = model.body_subtreemass[j.bodyid[0]], data.subtree_com[j.bodyid[0]]
    force = mass * (base_acc - model.opt.gravity)
    return float(np.dot(np.cross(com - data.xanchor[j.id], force), data.xaxis[j.id]))


def test_targets_make_the_mujoco_servo_apply_the_feedforward(mj_model, cfg):
    """At the reference state (q_ref, q̇_ref ≠ 0) MuJoCo's servo force on target u is exactly clamp(τ_ff)."""
    rollout = rollout_layer(mj_model, cfg, True)
    servos = rollout.servos
    rng = np.random.default_rng(0)
    qpos = rollout.states.reference_qpos(still(body_pose(**LOADED), frames=1))
    qvel = np.zeros((1, mj_model.nv))
    qvel[0, servos.dof] = rng.uniform(-1.0, 1.0, len(servos.dof))
    tau_ff = rng.uniform(-150.0, 150.0, (1, len(servos.dof)))  # some beyond the 18-100 N m limits
    data = mujoco.MjData(mj_model)
    data.qpos[:], data.qvel[:] = qpos[0], qvel[0]
    data.ctrl[servos.actuator] = feedforward_targets(mj_model, servos, qpos, qvel, tau_ff)[0]
    mujoco.mj_forward(mj_model, data)
    expected = np.clip(tau_ff[0], servos.force_range[:, 0], servos.force_range[:, 1])
    np.testing.assert_allclose(data.actuator_force[servos.actuator], expected, atol=1e-6)


def test_feedforward_is_the_gravity_and_base_acceleration_torque(mj_model, cfg):
    """τ_ff at a fixed pose on a base accelerating at 1 m/s² (the reference's planar motion, finite differences)
    equals the torque of the subtree's weight and inertia about the torso joints; contacts play no part."""
    t = np.arange(9) / FPS
    base = np.column_stack([0.5 * t**2, np.zeros_like(t), np.zeros_like(t)])  # ẍ = 1 m/s²
    reference = make_reference(base, np.tile(body_pose(**LOADED), (len(t), 1)))
    rollout = rollout_layer(mj_model, cfg, True)
    tau_ff = rollout.feedforward(reference)
    data = mujoco.MjData(mj_model)
    data.qpos[:] = rollout.states.reference_qpos(reference)[4]
    mujoco.mj_forward(mj_model, data)
    for joint in ("torso_joint1", "torso_joint2", "torso_joint3"):
        j = list(rollout.servos.dof).index(mj_model.joint(joint).dofadr[0])
        static = torque_about(mj_model, data, joint, np.zeros(3))
        moving = torque_about(mj_model, data, joint, np.array([1.0, 0.0, 0.0]))
        assert abs(moving - static) > 1.0  # the acceleration matters at this pose
        assert tau_ff[4, j] == pytest.approx(moving, abs=0.2)


def test_feedforward_holds_a_loaded_pose_where_pure_pd_sags(mj_model, cfg):
    reference = still(body_pose(**LOADED), frames=30)
    with_ff, pure_pd = rollout_layer(mj_model, cfg, True), rollout_layer(mj_model, cfg, False)
    ff_result, pd_result = with_ff.check(reference), pure_pd.check(reference)
    sag = np.abs(with_ff.feedforward(reference)[-1]) / with_ff.servos.kp  # PD's steady-state error τ_g / k_p
    assert ff_result.passed and servo_error(with_ff, reference).max() < 0.005
    assert ff_result.metrics["max_servo_load"] < 0.9  # holds 75 N m within the 100 N m limit
    worst = sag.argmax()  # torso_joint1, 75 N m: PD holds it only by lagging τ_g / k_p ≈ 0.04 rad (or more)
    assert sag[worst] > 0.03 and servo_error(pure_pd, reference)[worst] >= 0.9 * sag[worst]
    assert pd_result.metrics["max_servo_load"] > ff_result.metrics["max_servo_load"]


def test_servo_force_stays_within_forcerange_when_the_reference_needs_more(mj_model, cfg):
    rollout = rollout_layer(mj_model, cfg, True)
    result = rollout.check(still(body_pose(**OVERLOAD), frames=30))
    assert result.metrics["max_feedforward_load"] > 2.0  # the reference asks for 2.5× the torso's effort limit
    assert result.metrics["max_servo_load"] <= 1.0 + 1e-9  # MuJoCo's forcerange clamps PD + τ_ff together
    assert not result.passed and "needs" in result.reason and "torso_joint1 (limit 100)" in result.reason
    assert not rollout.data.qfrc_applied.any()  # no torque enters outside the actuators


def test_servos_refuse_an_actuator_that_is_not_a_position_servo(mj_model, cfg):
    wheel = mj_model.actuator("wheel_motor_joint1").id
    with pytest.raises(ModelError, match="wheel_motor_joint1.*not joint position servos"):
        PositionServos.of(mj_model, np.array([wheel]))


# ----- chain, report, command -------------------------------------------------------------------------
@pytest.fixture(scope="module")
def screen(cfg, full_robot):
    return FeasibilityFilter(cfg, full_robot)


def test_chain_short_circuits_at_the_first_failing_layer(screen, cfg):
    report = screen.screen(still(body_pose(**LEAN)))
    assert report.status == "rejected" and report.first_failure == "com"
    statuses = {layer["name"]: layer["status"] for layer in report.layers}
    assert statuses == {"com": "failed", "zmp": "skipped", "collision": "skipped"}
    assert report.support_scale == cfg.feasibility.support_scale
    assert report.failure_tolerance == cfg.feasibility.failure_tolerance
    assert report.config_hash == screen.config_hash and report.code_version.startswith("r1opt")
    assert report.processing_time_s > 0 and report.num_frames == 20


def test_chain_reaches_the_collision_layer(screen):
    report = screen.screen(still(body_pose(**ARM_IN_TORSO), frames=5))
    assert report.first_failure == "collision"
    assert [layer["status"] for layer in report.layers] == ["passed", "passed", "failed"]
    passed = screen.screen(still(body_pose()))
    assert passed.passed and passed.first_failure is None and len(passed.layers) == 3


def test_report_round_trip_and_bad_reports(screen, tmp_path):
    report = screen.screen(still(body_pose(**LEAN)))
    save_report(tmp_path / "r.json", report)
    assert load_report(tmp_path / "r.json") == report
    (tmp_path / "bad.json").write_text(json.dumps({"contract": "other"}))
    with pytest.raises(ContractError, match="contract"):
        load_report(tmp_path / "bad.json")
    (tmp_path / "cut.json").write_text(report.to_json()[:50])
    with pytest.raises(ContractError, match="cut.json"):
        load_report(tmp_path / "cut.json")


def test_filter_command_prints_and_writes_reports(tmp_path, capsys):
    good, bad = tmp_path / "good.npz", tmp_path / "lean.npz"
    save_reference(good, still(body_pose()))
    save_reference(bad, still(body_pose(**LEAN)))
    assert filter_main([str(good), "-o", str(tmp_path / "out"), "--rollout"]) == 0
    assert '"status": "passed"' in capsys.readouterr().out
    assert [layer["name"] for layer in load_report(tmp_path / "out" / "good.report.json").layers] == [
        "com", "zmp", "collision", "rollout"]
    assert filter_main([str(good), str(bad), "-o", str(tmp_path / "out")]) == 1
    assert load_report(tmp_path / "out" / "lean.report.json").first_failure == "com"
    (tmp_path / "broken.npz").write_bytes(b"not a zip")
    capsys.readouterr()
    (tmp_path / "out" / "good.report.json").unlink()
    # an unreadable file is reported and the others are still screened and written
    assert filter_main([str(tmp_path / "broken.npz"), str(good), "-o", str(tmp_path / "out")]) == 2
    captured = capsys.readouterr()
    assert "broken.npz" in captured.err and "1 of 2 references could not be read" in captured.err
    assert '"status": "passed"' in captured.out and (tmp_path / "out" / "good.report.json").is_file()


def test_a_one_frame_reference_is_screened(screen):
    report = screen.screen(still(body_pose(), frames=1))
    assert report.passed and report.num_frames == 1


@pytest.mark.parametrize("section, change, field", [
    ("feasibility", {"layers": ["com", "com"]}, "feasibility.layers"),
    ("feasibility", {"layers": ["com", "balance"]}, "feasibility.layers"),
    ("feasibility", {"support_scale": 1.5}, "feasibility.support_scale"),
    ("feasibility", {"failure_tolerance": -0.1}, "feasibility.failure_tolerance"),
    ("batch", {"min_frames": 50, "max_frames": 10}, "batch"),
])
def test_bad_feasibility_and_batch_config_names_the_field(cfg, tmp_path, section, change, field):
    import tomli_w

    from r1opt.config import DEFAULT_CONFIG, ConfigError, load_config

    try:
        import tomllib
    except ImportError:  # pragma: no cover
        import tomli as tomllib
    data = tomllib.loads(DEFAULT_CONFIG.read_text())
    data[section].update(change)
    path = tmp_path / "bad.toml"
    path.write_text(tomli_w.dumps(data))
    with pytest.raises(ConfigError, match=rf"bad.toml.*{field}"):
        load_config(path)
