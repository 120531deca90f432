"""The reference .npz contract, the FK body states in it, and ``python -m r1opt.plan`` on good and bad input."""

from __future__ import annotations

import json
import pickle

import numpy as np
import pinocchio as pin
import pytest
from scipy.spatial.transform import Rotation

from r1opt.io import ContractError, RawMotion, load_reference, save_raw, save_reference
from r1opt.io.reference import KEYS
from r1opt.kinematics import ACTIVE_JOINTS, ROLL_JOINTS, STEER_JOINTS
from r1opt.plan import main as plan_main
from r1opt.planner import BodyKinematics, full_model_state, plan_reference

FPS = 30.0


def _raw(frames: int = 60) -> RawMotion:
    t = np.arange(frames) / FPS
    base = np.c_[0.4 * t, 0.1 * np.sin(2 * t), 0.5 * np.sin(t)]
    joints = np.zeros((frames, 18))
    joints[:, 1] = 0.3 * np.sin(3 * t)  # torso pitch
    joints[:, 7] = 0.5 * np.sin(2 * t)  # left elbow
    return RawMotion(FPS, base, joints, {"dataset": "synthetic", "name": "wiggle"})


@pytest.fixture(scope="module")
def reference(cfg, full_robot):
    return plan_reference(_raw(), cfg, robot=full_robot)


def test_round_trip_and_beyondmimic_layout(reference, tmp_path):
    path = tmp_path / "ref.npz"
    save_reference(path, reference)
    with np.load(path, allow_pickle=False) as data:  # what a BeyondMimic-style loader does
        assert set(data.files) == set(KEYS)
        T, B = data["joint_pos"].shape[0], len(data["body_names"])
        assert data["fps"].shape == (1,) and data["fps"][0] == FPS
        assert data["joint_pos"].shape == data["joint_vel"].shape == (T, 24)
        assert data["body_pos_w"].shape == data["body_lin_vel_w"].shape == data["body_ang_vel_w"].shape == (T, B, 3)
        assert data["body_quat_w"].shape == (T, B, 4)
        assert tuple(data["joint_names"]) == ACTIVE_JOINTS
    loaded = load_reference(path)
    for key in ("joint_pos", "body_quat_w", "base_twist", "wheel_rate", "time_scale"):
        assert np.array_equal(getattr(loaded, key), getattr(reference, key))
    assert loaded.meta["planner"] == reference.meta["planner"] and loaded.meta["source"]["name"] == "wiggle"
    assert {"code_version", "config_hash", "timings", "time_scaling", "tracking"} <= set(loaded.meta)


def test_quaternions_are_wxyz_and_follow_the_base_yaw(reference):
    base = reference.body_names.index("base_link")
    yaw = reference.base_pose[:, 2]
    expected = np.c_[np.cos(yaw / 2), np.zeros_like(yaw), np.zeros_like(yaw), np.sin(yaw / 2)]
    assert np.allclose(reference.body_quat_w[:, base], expected, atol=1e-9) or \
        np.allclose(reference.body_quat_w[:, base], -expected, atol=1e-9)
    assert np.allclose(reference.body_pos_w[:, base, :2], reference.base_pose[:, :2])


def test_body_velocities_match_the_motion_of_the_bodies(reference):
    dt = 1.0 / reference.fps
    inner = slice(2, -2)
    lin = np.gradient(reference.body_pos_w, dt, axis=0)
    assert np.abs(lin[inner] - reference.body_lin_vel_w[inner]).max() < 0.05
    q = reference.body_quat_w
    rot = [Rotation.from_quat(q[t][:, [1, 2, 3, 0]]) for t in range(len(q))]
    ang = np.array([(rot[t + 1] * rot[t - 1].inv()).as_rotvec() / (2 * dt) for t in range(1, len(q) - 1)])
    # wheels spin at several rad/s: central differences of their angle lag the commanded rate by Δrate/2
    assert np.allclose(ang[1:-1], reference.body_ang_vel_w[2:-2], rtol=0.02, atol=0.02)


def test_wheel_columns_hold_the_decoder_commands(reference):
    steer = [ACTIVE_JOINTS.index(n) for n in STEER_JOINTS]
    roll = [ACTIVE_JOINTS.index(n) for n in ROLL_JOINTS]
    assert np.array_equal(reference.joint_pos[:, steer], reference.steer_angle)
    assert np.array_equal(reference.joint_vel[:, roll], reference.wheel_rate)
    roll_angle = reference.joint_pos[:, roll]
    assert np.allclose(np.diff(roll_angle, axis=0) * reference.fps, reference.wheel_rate[:-1])


def _corrupt(reference, tmp_path, **changes):
    arrays = reference.to_arrays()
    arrays.update(changes)
    for key, value in list(arrays.items()):
        if value is None:
            del arrays[key]
    path = tmp_path / "bad.npz"
    np.savez(path, **arrays)
    return path


@pytest.mark.parametrize("change, key", [
    ({"joint_pos": None}, "joint_pos"),
    ({"base_twist": np.zeros((5, 3))}, "base_twist"),
    ({"wheel_rate": np.full((60, 3), np.nan)}, "wheel_rate"),
    ({"meta": np.array(json.dumps({"contract": "r1opt.reference/0"}))}, "meta.contract"),
    ({"joint_names": np.array(ACTIVE_JOINTS[::-1])}, "joint_names"),
])
def test_bad_reference_files_name_the_key(reference, tmp_path, change, key):
    path = _corrupt(reference, tmp_path, **change)
    with pytest.raises(ContractError, match=f"{path}.*'{key}'"):
        load_reference(path)


def test_pickled_arrays_are_refused(reference, tmp_path):
    path = _corrupt(reference, tmp_path, body_names=np.array([object()], dtype=object))
    with pytest.raises(ContractError, match=str(path)):
        load_reference(path)


def test_an_invalid_reference_is_never_written(reference, tmp_path):
    bad = reference.__class__(**{**reference.__dict__, "time_scale": np.ones(3)})
    path = tmp_path / "never.npz"
    with pytest.raises(ContractError, match="time_scale"):
        save_reference(path, bad)
    assert not path.exists() and not list(tmp_path.iterdir())


def test_plan_command_writes_a_reference(tmp_path, capsys):
    raw_path, out = tmp_path / "clip.pkl", tmp_path / "clip.npz"
    save_raw(raw_path, _raw())
    assert plan_main([str(raw_path), "-o", str(out), "--planner", "mpc"]) == 0
    assert load_reference(out).meta["planner"].startswith("mpc:")
    assert "frames" in capsys.readouterr().out


@pytest.mark.parametrize("edit, key", [
    (lambda d: d.update(joint_pos=np.zeros((60, 17))), "joint_pos"),
    (lambda d: d["base_pose"].__setitem__((3, 1), np.nan), "base_pose"),
    (lambda d: d.update(version="r1opt.raw/99"), "version"),
])
def test_plan_command_reports_bad_raw_files(tmp_path, capsys, edit, key):
    data = _raw().to_dict()
    data["base_pose"] = data["base_pose"].copy()
    edit(data)
    raw_path = tmp_path / "bad.pkl"
    raw_path.write_bytes(pickle.dumps(data))
    assert plan_main([str(raw_path), "-o", str(tmp_path / "out.npz")]) == 2
    message = capsys.readouterr().err
    assert str(raw_path) in message and f"'{key}'" in message
    assert not (tmp_path / "out.npz").exists()


def test_body_states_equal_pinocchio_frame_queries(cfg, full_robot):
    """The MuJoCo fast path against the definition: Pinocchio frame placements and LOCAL_WORLD_ALIGNED
    frame velocities of the full model, at random base poses / rates and random active joints."""
    rng = np.random.default_rng(3)
    lower, upper = full_robot.position_limits()
    index = [full_robot.joint_q_index(name) for name in ACTIVE_JOINTS]
    lo, hi = np.nan_to_num(lower[index], neginf=-3.0), np.nan_to_num(upper[index], posinf=3.0)
    T = 6
    base_pose, base_rate = rng.uniform(-3, 3, (T, 3)), rng.normal(size=(T, 3))
    joint_pos, joint_vel = rng.uniform(lo, hi, (T, 24)), rng.normal(size=(T, 24))
    names = full_robot.link_names
    states = BodyKinematics.from_mjcf(cfg.robot.mjcf, names).states(base_pose, base_rate, joint_pos, joint_vel)
    q, v = full_model_state(full_robot, base_pose, base_rate, joint_pos, joint_vel)
    for t in range(T):
        pin.forwardKinematics(full_robot.model, full_robot.data, q[t], v[t])
        pin.updateFramePlacements(full_robot.model, full_robot.data)
        for b, name in enumerate(names):
            fid = full_robot.frame_id(name)
            placement = full_robot.data.oMf[fid]
            velocity = pin.getFrameVelocity(full_robot.model, full_robot.data, fid, pin.LOCAL_WORLD_ALIGNED)
            x, y, z, w = pin.Quaternion(placement.rotation).coeffs()
            quat = states.quat_w[t, b] * np.sign(states.quat_w[t, b] @ [w, x, y, z])
            assert np.allclose(states.pos_w[t, b], placement.translation, rtol=0, atol=1e-9)
            assert np.allclose(quat, [w, x, y, z], rtol=0, atol=1e-9)
            assert np.allclose(states.lin_vel_w[t, b], velocity.linear, rtol=0, atol=1e-9)
            assert np.allclose(states.ang_vel_w[t, b], velocity.angular, rtol=0, atol=1e-9)


@pytest.mark.parametrize("frames", [1, 2, 5])
@pytest.mark.parametrize("kind", ["reactive", "mpc"])
def test_very_short_clips_plan(cfg, full_robot, frames, kind):
    reference = plan_reference(_raw(frames), cfg, kind, robot=full_robot)
    assert reference.num_frames == frames and np.isfinite(reference.joint_vel).all()
    assert np.allclose(reference.base_pose[0], _raw(frames).base_pose[0])
