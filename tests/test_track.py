"""Tracking stage (paper §12): BaseDecode action, rewards and curriculum, the MuJoCo env, PPO training and its CLI."""

from __future__ import annotations

import json
import tomllib

import mujoco
import numpy as np
import pytest
import tomli_w
import torch

from r1opt.config import DEFAULT_CONFIG, load_config
from r1opt.io import RawMotion, save_raw, save_reference
from r1opt.kinematics import BODY_JOINTS
from r1opt.planner import plan_reference
from r1opt.track import NUM_ACTIONS, OBS_SIZE, ContactCurriculum, DirectionalScaling, TrackingEnv, TrackingReward
from r1opt.track.__main__ import main as track_main

FPS = 30.0


def _raw(frames: int, moving: bool) -> RawMotion:
    t = np.arange(frames) / FPS
    base = np.c_[0.3 * t, 0.1 * np.sin(2 * t), 0.4 * np.sin(t)] if moving else np.zeros((frames, 3))
    joints = np.zeros((frames, 18))
    if moving:
        joints[:, 1] = 0.3 * np.sin(3 * t)  # torso
        joints[:, 7] = -0.5 * np.sin(2 * t) ** 2  # left elbow (limit -2.09 .. 0.35)
    return RawMotion(FPS, base, joints, {"dataset": "synthetic", "name": "moving" if moving else "still"})


@pytest.fixture(scope="module")
def moving(cfg, full_robot):
    return plan_reference(_raw(45, True), cfg, robot=full_robot)


@pytest.fixture(scope="module")
def still(cfg, full_robot):
    return plan_reference(_raw(30, False), cfg, robot=full_robot)


@pytest.fixture(scope="module")
def env(moving, cfg, full_robot):
    return TrackingEnv(moving, cfg, 3, seed=0, robot=full_robot)


# ----- action --------------------------------------------------------------------------------------------
def test_directional_scaling_reaches_gamma_of_each_side_of_the_range():
    lower, upper, default = np.array([-1.0, -0.2, -3.0]), np.array([2.0, 3.0, 0.5]), np.array([0.0, 0.1, -1.0])
    scaling = DirectionalScaling(default, lower, upper, 0.95)
    assert np.array_equal(scaling(np.zeros(3)), default)
    assert np.allclose(scaling(np.ones(3)), default + 0.95 * (upper - default))
    assert np.allclose(scaling(-np.ones(3)), default - 0.95 * (default - lower))
    assert np.allclose(scaling(np.ones(3)) - scaling(-np.ones(3)), 0.95 * (upper - lower))
    assert np.allclose(scaling(np.full(3, 0.5)), default + 0.5 * 0.95 * (upper - default))  # linear on each side
    with pytest.raises(ValueError):
        DirectionalScaling(upper + 1.0, lower, upper, 0.95)


def test_body_action_uses_the_simulator_limits_and_the_config_gamma(env, cfg):
    scaling = env.decode.scaling
    model = env.model
    lower, upper = model.jnt_range[[model.joint(n).id for n in BODY_JOINTS]].T
    gamma = cfg.track.joint_limit_scale
    assert gamma == 0.95 and np.array_equal(scaling.lower, lower) and np.array_equal(scaling.upper, upper)
    assert np.all(scaling(np.ones(18)) < upper) and np.all(scaling(-np.ones(18)) > lower)
    state = env.decode.initial_state(np.zeros(3), np.zeros(3), np.zeros(3))
    command, _ = env.decode(np.r_[np.zeros(3), np.full(18, 7.0)], np.zeros(3), np.zeros(3), np.zeros(3), state)
    assert np.allclose(command.body, scaling(np.ones(18)))  # the action is clipped to ±1 first


def test_zero_base_action_on_the_reference_gives_the_reference_twist(env, moving):
    for f in (5, 20, 40):
        state = env.decode.initial_state(moving.base_twist[f], moving.steer_angle[f], moving.wheel_rate[f])
        pose, twist = moving.base_pose[f], moving.base_twist[f]
        command, _ = env.decode(np.zeros(NUM_ACTIONS), pose, twist, pose, state)
        assert np.allclose(command.twist, twist, atol=1e-12)
        assert not np.allclose(twist, 0.0)
        # a forward target offset adds forward feedback; the wheels roll at the rate the decoder gives that twist
        ahead, _ = env.decode(np.r_[1.0, np.zeros(20)], pose, twist, pose, state)
        assert ahead.twist[0] > twist[0]
        wheels = env.decode.decoder.decode(ahead.twist[None], state.wheels)
        assert np.array_equal(ahead.rate, wheels.rate[0]) and np.array_equal(ahead.steer, wheels.steer[0])


# ----- rewards -------------------------------------------------------------------------------------------
def test_reward_terms_are_one_at_the_reference_and_smaller_away(cfg):
    dt = 1.0 / cfg.track.policy_hz
    reward = TrackingReward(cfg.track.reward, dt)
    on = reward(np.zeros(2), 0.0, np.zeros(18), np.full(3, 200.0), 0.2)
    assert (on.base, on.joint, on.focus, on.contact) == (1.0, 1.0, 1.0, 0.0)
    assert cfg.track.reward.dt_scaled and on.total == pytest.approx((2.0 + 2.0 + 6.0) * dt)
    off = reward(np.array([0.1, 0.0]), 0.2, np.full(18, 0.1), np.array([200.0, 5.0, 0.0]), 0.2)
    assert off.base < 1 and off.joint < 1 and off.focus < 1 and off.contact == -2.0
    assert off.total == pytest.approx((2 * off.base + 2 * off.joint + 6 * off.focus - 0.2 * 2) * dt)
    focus_only = np.zeros(18)
    focus_only[BODY_JOINTS.index(cfg.track.reward.focus_joints[0])] = 0.5
    hit = reward(np.zeros(2), 0.0, focus_only, np.full(3, 200.0), 0.2)
    assert 1 - hit.focus > 1 - hit.joint > 0  # an error on a focus joint weighs more in r_focus


def test_contact_curriculum_switches_at_half_the_iterations(cfg):
    curriculum = ContactCurriculum(cfg.track.reward.contact_weight, cfg.track.reward.contact_switch, 1500)
    assert [curriculum(k) for k in (0, 749, 750, 1500)] == [0.0, 0.0, 0.2, 0.2]


# ----- environment ---------------------------------------------------------------------------------------
def test_reset_puts_the_robot_on_the_reference(env, moving):
    obs = env.reset(frame=12)
    assert obs.shape == (3, OBS_SIZE) and obs.dtype == np.float32
    terms = env.evaluate(0)
    assert (terms.base, terms.joint, terms.focus) == (1.0, 1.0, 1.0)
    assert np.allclose(obs[:, 1:19], moving.joint_pos[12, :18]) and np.allclose(obs[:, 1:19], obs[:, 19:37])
    assert obs[0, 0] == pytest.approx(12 / (moving.num_frames - 1))


def test_a_still_robot_holding_the_reference_keeps_every_term(still, cfg, full_robot):
    env = TrackingEnv(still, cfg, 1, robot=full_robot)
    env.reset(frame=0)
    env.contact_weight = 0.2
    for _ in range(10):  # the zero action is the default pose, which is this reference's pose
        result = env.step(np.zeros((1, NUM_ACTIONS)))
    assert result.terms[0, 3] == 0.0  # all three wheels press on the floor
    assert result.terms[0, :3] == pytest.approx(np.ones(3), abs=1e-3)
    assert not result.terminated[0] and result.position_error[0] < 1e-3


def test_step_shapes_and_seeded_determinism(moving, cfg, full_robot):
    actions = np.random.default_rng(3).uniform(-0.3, 0.3, (6, 2, NUM_ACTIONS))
    runs = []
    for seed in (7, 7, 8):
        env = TrackingEnv(moving, cfg, 2, robot=full_robot)
        obs = [env.reset(seed)]
        starts = [e.start for e in env.episodes]
        for a in actions:
            result = env.step(a)
            obs.append(result.obs)
        assert result.reward.shape == result.terminated.shape == result.timed_out.shape == (2,)
        assert result.terms.shape == (2, 4) and result.obs.shape == (2, OBS_SIZE)
        runs.append((starts, np.stack(obs)))
    assert runs[0][0] == runs[1][0] and np.array_equal(runs[0][1], runs[1][1])
    assert runs[0][0] != runs[2][0]


def test_episode_times_out_at_the_last_reference_frame(moving, cfg, full_robot):
    env = TrackingEnv(moving, cfg, 1, robot=full_robot)
    env.reset(frame=moving.num_frames - 3)
    outcomes = [env.step(np.zeros((1, NUM_ACTIONS))).timed_out[0] for _ in range(2)]
    assert outcomes == [False, True]
    assert env.episodes[0].steps == 0  # reset at once


def test_leaving_the_reference_base_terminates(moving, cfg, full_robot):
    env = TrackingEnv(moving, cfg, 1, robot=full_robot)
    env.reset(frame=0)
    env.data[0].qpos[env.sensors.base_qpos] += cfg.feasibility.rollout.max_base_error + 0.1  # a base far from its reference
    assert env.step(np.zeros((1, NUM_ACTIONS))).terminated[0]


# ----- training and the command --------------------------------------------------------------------------
@pytest.fixture(scope="module")
def smoke_config(tmp_path_factory, cfg):
    """The default config with a tiny PPO (4 steps per env, small MLP) and absolute model paths."""
    data = tomllib.loads(DEFAULT_CONFIG.read_text())
    data["robot"] = {"urdf": str(cfg.robot.urdf), "mjcf": str(cfg.robot.mjcf)}
    data["track"]["ppo"].update(steps_per_env=4, num_mini_batches=2, num_learning_epochs=1, hidden_dims=[32, 32])
    path = tmp_path_factory.mktemp("track_cfg") / "smoke.toml"
    path.write_text(tomli_w.dumps(data))
    return path


@pytest.fixture(scope="module")
def reference_file(tmp_path_factory, moving):
    path = tmp_path_factory.mktemp("track_ref") / "ref.npz"
    save_reference(path, moving)
    return path


def test_ppo_smoke_run_writes_a_checkpoint_that_play_loads(reference_file, smoke_config, tmp_path, capsys):
    run = tmp_path / "run"
    assert track_main([str(reference_file), "-o", str(run), "--iterations", "2", "--envs", "4",
                       "--config", str(smoke_config)]) == 0
    summary = json.loads((run / "track.json").read_text())
    assert summary["iterations"] == 2 and summary["env_steps"] == 2 * 4 * 4
    assert len(summary["mean_step_reward"]) == 2 and (run / summary["checkpoint"]).is_file()
    std = torch.load(run / "model_0.pt", weights_only=True)["actor_state_dict"]["distribution.std_param"]
    assert torch.allclose(std[:3], torch.tensor(0.02), atol=0.01) and torch.allclose(std[3:], torch.tensor(0.25), atol=0.01)
    out = tmp_path / "play.json"
    assert track_main([str(reference_file), "--play", str(run / summary["checkpoint"]), "-o", str(out),
                       "--config", str(smoke_config)]) == 0
    errors = json.loads(out.read_text())
    assert 1 <= errors["steps"] <= 44 and errors["fell"] != errors["reached_end"]
    assert errors["fell"] or errors["steps"] == 44  # over the whole 45-frame reference
    assert errors["base_position_error_m"]["max"] >= errors["base_position_error_m"]["mean"] >= 0
    assert errors["joint_rmse_rad"] >= 0 and errors["config_hash"] == summary["config_hash"]
    assert not list(tmp_path.glob(".*.tmp"))  # atomic writes leave no temp files


def test_play_with_a_policy_of_another_shape_is_a_clear_error(reference_file, smoke_config, tmp_path, capsys):
    run = tmp_path / "run"
    assert track_main([str(reference_file), "-o", str(run), "--iterations", "1", "--envs", "2",
                       "--config", str(smoke_config)]) == 0
    capsys.readouterr()
    assert track_main([str(reference_file), "--play", str(run / "model_0.pt"), "-o", str(tmp_path / "p.json")]) == 2
    assert f"{run / 'model_0.pt'}: not an r1opt.track PPO checkpoint" in capsys.readouterr().err
    assert not (tmp_path / "p.json").exists()


@pytest.mark.parametrize("case", ["missing_reference", "raw_not_reference", "missing_checkpoint",
                                  "garbage_checkpoint", "bad_envs"])
def test_bad_input_is_a_one_line_error_naming_the_file(case, reference_file, tmp_path, capsys):
    ref, out = str(reference_file), str(tmp_path / "out")
    if case == "missing_reference":
        argv, expected = [str(tmp_path / "none.npz"), "-o", out], f"{tmp_path / 'none.npz'}: file not found"
    elif case == "raw_not_reference":
        raw = tmp_path / "clip.pkl"
        save_raw(raw, _raw(10, False))
        argv, expected = [str(raw), "-o", out], f"{raw}: not a readable reference npz"
    elif case == "missing_checkpoint":
        argv, expected = [ref, "--play", str(tmp_path / "none.pt"), "-o", out], f"{tmp_path / 'none.pt'}: checkpoint not found"
    elif case == "garbage_checkpoint":
        bad = tmp_path / "bad.pt"
        bad.write_bytes(b"not a checkpoint")
        argv, expected = [ref, "--play", str(bad), "-o", out], f"{bad}: not an r1opt.track PPO checkpoint"
    else:
        argv, expected = [ref, "-o", out, "--envs", "0"], "--envs must be at least 1"
    assert track_main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("error: ") and expected in err[-1]
    assert not (tmp_path / "out").exists()


def test_track_config_is_validated(tmp_path):
    data = tomllib.loads(DEFAULT_CONFIG.read_text())
    data["track"]["reward"]["focus_joints"] = ["torso_joint1", "knee"]
    path = tmp_path / "bad.toml"
    path.write_text(tomli_w.dumps(data))
    with pytest.raises(ValueError, match=r"track\.reward\.focus_joints.*knee"):
        load_config(path)


def _with_track(cfg, **track):
    return cfg.replace(track=cfg.track.replace(**track))


@pytest.mark.parametrize("tilt_deg, falls", [(25.0, True), (5.0, False)])
def test_a_tilted_base_on_the_reference_terminates_beyond_the_tilt_limit(moving, cfg, full_robot, tilt_deg, falls):
    env = TrackingEnv(moving, cfg, 1, robot=full_robot)
    env.reset(frame=0)
    data, b = env.data[0], env.sensors.base_qpos
    roll = np.radians(tilt_deg)
    quat = np.empty(4)
    mujoco.mju_mulQuat(quat, data.qpos[b + 3 : b + 7].copy(), np.array([np.cos(roll / 2), np.sin(roll / 2), 0, 0]))
    data.qpos[b + 3 : b + 7] = quat
    data.qpos[b + 2] += 0.2  # in the air: the wheels cannot right it within one step
    mujoco.mj_forward(env.model, data)
    result = env.step(np.zeros((1, NUM_ACTIONS)))
    assert result.position_error[0] < 0.05  # on the reference base: only the tilt can end the episode
    assert result.terminated[0] == falls and (tilt_deg > cfg.feasibility.rollout.max_tilt_deg) == falls


def test_reference_frames_at_another_policy_rate_are_the_nearest_ones(moving, cfg, full_robot):
    """At 20 Hz actions on a 30 fps reference (1.5 frames per action) step k reads the frame nearest its time
    k / 20 s (ties to the later frame): 2, 3, 5, 6, 8, ... — not truncated (1, 3, 4, 6, ...), not rounded to even."""
    env = TrackingEnv(moving, _with_track(cfg, policy_hz=20.0, substeps=22), 1, robot=full_robot)
    env.reset(frame=0)
    frame_times = np.arange(moving.num_frames) / moving.fps
    for k in range(1, 9):
        result = env.step(np.zeros((1, NUM_ACTIONS)))
        assert not (result.terminated[0] or result.timed_out[0])
        distance = np.abs(frame_times - k / 20.0)
        nearest = int(np.flatnonzero(distance <= distance.min() + 1e-9).max())
        obs = result.obs[0]
        assert round(float(obs[0]) * (moving.num_frames - 1)) == nearest == env.frame(0)
        assert np.allclose(obs[19:37], moving.joint_pos[nearest, :18])  # the observation's reference is that frame
