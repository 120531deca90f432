"""Tracking stage (paper §12): BaseDecode action, rewards and curriculum, the MuJoCo env, PPO training and its CLI."""

from __future__ import annotations

import json

import mujoco
import numpy as np
import pytest
import tomli_w
import tomllib
import torch

from r1opt.config import DEFAULT_CONFIG, load_config
from r1opt.feasibility.feedforward import feedforward_targets
from r1opt.feasibility.rollout import RolloutLayer
from r1opt.io import RawMotion, save_raw, save_reference
from r1opt.kinematics import BODY_JOINTS, WHEEL_LINKS
from r1opt.kinematics.mujoco_model import load_mujoco_model
from r1opt.planner import plan_reference
from r1opt.track import NUM_ACTIONS, OBS_SIZE, ContactCurriculum, DirectionalScaling, TrackingEnv, TrackingReward
from r1opt.track.__main__ import main as track_main
from r1opt.track.vecenv import TrackingVecEnv
from tests.test_feasibility import LOADED, body_pose
from tests.test_feasibility import still as still_reference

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


def test_absolute_body_action_uses_the_simulator_limits_and_the_config_gamma(moving, cfg, full_robot):
    env = TrackingEnv(moving, cfg.override("track.action_mode", "absolute"), 1, robot=full_robot)
    scaling = env.decode.body
    model = env.model
    lower, upper = model.jnt_range[[model.joint(n).id for n in BODY_JOINTS]].T
    gamma = cfg.track.joint_limit_scale
    assert gamma == 0.95 and np.array_equal(scaling.lower, lower) and np.array_equal(scaling.upper, upper)
    assert np.all(scaling(np.ones(18)) < upper) and np.all(scaling(-np.ones(18)) > lower)
    state = env.decode.initial_state(np.zeros(3), np.zeros(3), np.zeros(3))
    reference = np.full(18, 0.1)  # not used in absolute mode
    command, _ = env.decode(np.r_[np.zeros(3), np.full(18, 7.0)], np.zeros(3), np.zeros(3), reference, np.zeros(3),
                            state)
    assert np.allclose(command.body, scaling(np.ones(18)))  # the action is clipped to ±1 first
    zero, _ = env.decode(np.zeros(21), np.zeros(3), np.zeros(3), reference, np.zeros(3), state)
    assert np.array_equal(zero.body, model.qpos0[env.sensors.joint_qpos[:18]])  # the zero action: the default pose


def test_residual_body_action_is_the_reference_plus_the_scaled_residual(env, cfg):
    assert cfg.track.action_mode == "residual"
    state = env.decode.initial_state(np.zeros(3), np.zeros(3), np.zeros(3))
    lower, upper = env.decode.body.lower, env.decode.body.upper
    reference = 0.5 * (lower + upper)
    residual = np.linspace(-0.9, 0.9, 18)
    command, _ = env.decode(np.r_[np.zeros(3), residual], np.zeros(3), np.zeros(3), reference, np.zeros(3), state)
    assert np.allclose(command.body, reference + cfg.track.residual_scale * residual)
    zero, _ = env.decode(np.zeros(21), np.zeros(3), np.zeros(3), reference, np.zeros(3), state)
    assert np.array_equal(zero.body, reference)  # the zero action replays the reference
    beyond, _ = env.decode(np.r_[np.zeros(3), np.full(18, 5.0)], np.zeros(3), np.zeros(3), upper - 0.01, np.zeros(3),
                           state)
    assert np.array_equal(beyond.body, upper)  # clipped ā = 1, then to the joint range
    below, _ = env.decode(np.r_[np.zeros(3), np.full(18, -5.0)], np.zeros(3), np.zeros(3), lower + 0.01, np.zeros(3),
                          state)
    assert np.array_equal(below.body, lower)


def test_base_actions_are_scaled_to_the_base_noise(env, cfg):
    """The base dimensions are scaled by k = base_init_noise_std / init_noise_std: a policy output of ±1/k reaches
    the full offset, and the policy's own std σ explores the base with the paper's k σ."""
    ppo, c = cfg.track.ppo, cfg.track.action_clip
    k = ppo.base_init_noise_std / ppo.init_noise_std
    assert np.allclose(env.decode.scale, np.r_[np.full(3, k), np.ones(18)]) and k < 1
    assert env.decode.offset_max.tolist() == list(cfg.track.base_offset_max)
    state = env.decode.initial_state(np.zeros(3), np.zeros(3), np.zeros(3))
    for base, offset in ((np.array([1 / k, 0, 0]), np.array([1.0, 0, 0])),
                         (np.array([0, -0.5, 2 * c / k]), [0, -k / 2, c])):  # clipped at ±c
        command, _ = env.decode(np.r_[base, np.zeros(18)], np.zeros(3), np.zeros(3), np.zeros(18), np.zeros(3), state)
        assert np.allclose(command.action[:3], offset)
        assert np.allclose(env.decode.commanded_pose(command.action[:3], np.zeros(3)),
                           np.asarray(offset) * cfg.track.base_offset_max)


def test_zero_base_action_on_the_reference_gives_the_reference_twist(env, moving):
    for f in (5, 20, 40):
        state = env.decode.initial_state(moving.base_twist[f], moving.steer_angle[f], moving.wheel_rate[f])
        pose, twist = moving.base_pose[f], moving.base_twist[f]
        command, _ = env.decode(np.zeros(NUM_ACTIONS), pose, twist, moving.joint_pos[f, :18], pose, state)
        assert np.allclose(command.twist, twist, atol=1e-12)
        assert not np.allclose(twist, 0.0)
        # a forward target offset adds forward feedback; the wheels roll at the rate the decoder gives that twist
        ahead, _ = env.decode(np.r_[1.0, np.zeros(20)], pose, twist, moving.joint_pos[f, :18], pose, state)
        assert ahead.twist[0] > twist[0]
        wheels = env.decode.decoder.decode(ahead.twist[None], state.wheels)
        assert np.array_equal(ahead.rate, wheels.rate[0]) and np.array_equal(ahead.steer, wheels.steer[0])


# ----- rewards -------------------------------------------------------------------------------------------
def test_reward_terms_are_one_at_the_reference_and_smaller_away(cfg):
    dt, still = 1.0 / cfg.track.policy_hz, np.zeros(NUM_ACTIONS)
    reward = TrackingReward(cfg.track.reward.replace(action_rate_weight=0.1), dt)  # BeyondMimic's weight
    on = reward(np.zeros(2), 0.0, np.zeros(18), np.full(3, 200.0), still, 0.2)
    assert (on.base, on.joint, on.focus, on.contact, on.rate) == (1.0, 1.0, 1.0, 0.0, 0.0)
    assert cfg.track.reward.dt_scaled and on.total == pytest.approx((2.0 + 2.0 + 6.0) * dt)
    change = np.r_[np.zeros(3), 0.5, np.zeros(16), -0.2]
    off = reward(np.array([0.1, 0.0]), 0.2, np.full(18, 0.1), np.array([200.0, 5.0, 0.0]), change, 0.2)
    assert off.base < 1 and off.joint < 1 and off.focus < 1 and off.contact == -2.0
    assert off.rate == pytest.approx(-0.29)
    assert off.total == pytest.approx((2 * off.base + 2 * off.joint + 6 * off.focus - 0.2 * 2 - 0.1 * 0.29) * dt)
    focus_only = np.zeros(18)
    focus_only[BODY_JOINTS.index(cfg.track.reward.focus_joints[0])] = 0.5
    hit = reward(np.zeros(2), 0.0, focus_only, np.full(3, 200.0), still, 0.2)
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
    assert result.terms[0, 0] == pytest.approx(1.0, abs=1e-3)
    # the joints' Laplace twin falls by β |e| / σ^f: 0.01 is a mean joint error of 0.08 mrad
    assert result.terms[0, 1:3] == pytest.approx(np.ones(2), abs=0.01)
    assert np.abs(result.obs[0, 1:19] - result.obs[0, 19:37]).max() < 5e-4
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
        assert result.terms.shape == (2, 5) and result.obs.shape == (2, OBS_SIZE)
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
    # a base far from its reference
    env.data[0].qpos[env.sensors.base_qpos] += cfg.feasibility.rollout.max_base_error + 0.1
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
    sigma = load_config(smoke_config).track.ppo.init_noise_std
    std = torch.load(run / "model_0.pt", weights_only=True)["actor_state_dict"]["distribution.std_param"]
    assert torch.allclose(std, torch.tensor(sigma), rtol=0.04)  # one std for all: the base is scaled instead
    history = summary["history"]
    assert len(history) == 2 and summary["mean_step_reward"] == [row["reward"] for row in history]
    for row in history:
        assert row["kl_base"] >= 0 and row["kl_body"] >= 0 and row["learning_rate"] > 0
        # entropy of a group: Σ ½ log(2πe σ²) over its dimensions, at σ ≈ init_noise_std after two small updates
        assert row["entropy_base"] == pytest.approx(3 * 0.5 * np.log(2 * np.pi * np.e * sigma**2), abs=0.1)
        assert row["entropy_body"] == pytest.approx(18 * 0.5 * np.log(2 * np.pi * np.e * sigma**2), abs=0.5)
        assert 0 <= row["r_base"] <= 1 and 0 <= row["r_joint"] <= 1 and -3 <= row["r_contact"] <= 0
    assert (run / "learning_curves.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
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
        missing = tmp_path / "none.pt"
        argv, expected = [ref, "--play", str(missing), "-o", out], f"{missing}: checkpoint not found"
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


def test_action_group_stats_match_torch_distributions():
    from torch.distributions import Normal, kl_divergence

    from r1opt.track.train import action_group_stats

    generator = torch.Generator().manual_seed(0)
    old_mean, mean = torch.randn(64, 21, generator=generator), torch.randn(64, 21, generator=generator)
    old_std, std = 0.1 + torch.rand(64, 21, generator=generator), 0.1 + torch.rand(64, 21, generator=generator)
    stats = action_group_stats(old_mean, old_std, mean, std)
    kl = kl_divergence(Normal(old_mean, old_std), Normal(mean, std))
    entropy = Normal(mean, std).entropy()
    for name, dims in (("base", slice(0, 3)), ("body", slice(3, 21))):
        assert stats[f"kl_{name}"] == pytest.approx(float(kl[:, dims].sum(1).mean()), rel=1e-5)
        assert stats[f"entropy_{name}"] == pytest.approx(float(entropy[:, dims].sum(1).mean()), rel=1e-5)
    # a base mean moved by Δ at std 0.02 costs (0.25/0.02)² = 156x the KL of the same move at std 0.25
    small = action_group_stats(torch.zeros(1, 21), torch.full((1, 21), 0.02), torch.full((1, 21), 0.01),
                               torch.full((1, 21), 0.02))
    large = action_group_stats(torch.zeros(1, 21), torch.full((1, 21), 0.25), torch.full((1, 21), 0.01),
                               torch.full((1, 21), 0.25))
    assert small["kl_base"] / large["kl_base"] == pytest.approx(156.25, rel=1e-4)


def test_anything_but_a_wheel_on_the_floor_is_seen_and_ends_the_episode(moving, cfg, full_robot, monkeypatch):
    env = TrackingEnv(moving, cfg, 1, robot=full_robot)
    env.reset(frame=10)
    forces, depth = env.sensors.floor_contacts(env.data[0])
    assert depth == 0.0 and (forces > cfg.track.reward.contact_force_min).all()  # on the reference: wheels only
    data = env.data[0]
    data.qpos[env.sensors.base_qpos + 2] -= 0.25  # sunk: the chassis reaches the floor
    mujoco.mj_forward(env.model, data)
    depth = env.sensors.floor_contacts(data)[1]
    assert depth == pytest.approx(env.sensors.contacts.depths(data)[1]) and depth > 0.01  # the rollout's reading
    env.reset(frame=10)
    real = env.sensors.floor_contacts
    monkeypatch.setattr(env.sensors, "floor_contacts", lambda d: (real(d)[0], 1e-4))
    result = env.step(np.zeros((1, NUM_ACTIONS)))
    assert result.terminated[0] and result.position_error[0] < 0.05  # on the reference otherwise


def test_threads_step_the_same_physics_as_one(moving, cfg, full_robot):
    actions = np.random.default_rng(5).uniform(-0.5, 0.5, (5, 3, NUM_ACTIONS))
    runs = []
    for threads in (1, 2):
        env = TrackingEnv(moving, cfg.override("track.threads", threads), 3, seed=4, robot=full_robot)
        obs = [env.reset(4)] + [env.step(a).obs for a in actions]
        assert (env._pool is None) == (threads == 1)
        env.close()
        runs.append(np.stack(obs))
    assert np.array_equal(runs[0], runs[1])


def _pd_replay(reference, config, robot, steps):
    env = TrackingEnv(reference, config, 1, robot=robot)
    env.reset(frame=0)
    env.contact_weight = 1.0
    joints, terms = [], []
    for _ in range(steps):
        result = env.step(np.zeros((1, NUM_ACTIONS)))
        assert not (result.terminated[0] or result.timed_out[0])
        joints.append(env.data[0].qpos[env.sensors.joint_qpos[:18]].copy())
        terms.append(result.terms[0])
    return np.array(joints), np.array(terms), env


def test_the_physics_timestep_keeps_servos_and_wheel_contacts_stable(still, moving, cfg, full_robot):
    """The configured substeps (timestep 1 / (policy_hz · substeps)) against a 3x finer timestep: the PD replay of
    the moving reference follows the same joint trajectory, every wheel stays loaded at every step, and a still
    robot stays still (no servo or contact chatter) for 28 steps."""
    n = cfg.track.substeps
    coarse, terms, _ = _pd_replay(moving, cfg, full_robot, 40)
    fine, fine_terms, _ = _pd_replay(moving, cfg.override("track.substeps", 3 * n), full_robot, 40)
    assert np.abs(coarse - fine).max() < 0.01  # rad
    assert (terms[:, 3] == 0).all() and (fine_terms[:, 3] == 0).all()  # no wheel ever unloaded
    assert np.median(np.abs(coarse - moving.joint_pos[1:41, :18])) < 0.01  # the servos follow (torso_joint1 sags)
    held, held_terms, env = _pd_replay(still, cfg, full_robot, 28)
    assert np.abs(held - still.joint_pos[0, :18]).max() < 0.01 and (held_terms[:, 3] == 0).all()
    assert np.linalg.norm(env.data[0].qvel) < 0.05 and np.abs(env.track(0).pose_error[:2]).max() < 1e-3


def test_the_previous_action_is_observed_only_when_configured(moving, cfg, full_robot):
    """``observe_previous_action``: the observation's last 21 entries are the clipped, scaled action of the step
    (``S a``, base scaled by k), else zeros (a fed-back noisy action grew a noise integrator in training)."""
    actions = np.full((1, NUM_ACTIONS), 0.5)
    for observed in (True, False):
        env = TrackingEnv(moving, _with_track(cfg, observe_previous_action=observed), 1, robot=full_robot)
        env.reset(frame=3)
        obs = env.step(actions).obs
        expected = env.decode.scale * 0.5 if observed else np.zeros(NUM_ACTIONS)
        assert np.allclose(obs[0, -NUM_ACTIONS:], expected, atol=1e-7) and np.abs(expected).max() in (0.0, 0.5)


def test_actuator_targets_ramp_from_the_last_step_to_the_new_ones(moving, cfg, full_robot, monkeypatch):
    """The rollout layer's first-order hold: over a step's n physics steps the body servo targets are
    u_{t−1} + (s/n)(u_t − u_{t−1}), s = 1..n, from the reset frame's reference targets on the first step, the wheel
    commands held; the PD replay then follows the moving reference within 2 mrad RMS (a target held for the whole
    step lags it by about a frame: ≈ q̇_ref / fps, 11 mrad RMS on the demo)."""
    env, n = TrackingEnv(moving, cfg, 1, robot=full_robot), cfg.track.substeps
    env.reset(frame=5)
    act, start = env.sensors.actuator, env.data[0].ctrl.copy()
    assert np.allclose(start[act[:18]], moving.joint_pos[5, :18] + env.servo_offset[5], atol=1e-12)
    assert np.allclose(start[act[18:]], np.r_[moving.steer_angle[5], moving.wheel_rate[5]], atol=1e-12)
    seen, mj_step = [], mujoco.mj_step
    monkeypatch.setattr(mujoco, "mj_step", lambda m, d, *args: (seen.append(d.ctrl.copy()), mj_step(m, d, *args)))
    env.step(np.full((1, NUM_ACTIONS), 0.5))
    end = env.data[0].ctrl.copy()
    assert len(seen) == n and not np.allclose(start, end)
    ramp = np.arange(1, n + 1)[:, None] / n
    assert np.allclose(np.array(seen)[:, act[:18]], start[act[:18]] + ramp * (end - start)[act[:18]], atol=1e-12)
    assert (np.array(seen)[:, act[18:]] == end[act[18:]]).all()
    monkeypatch.undo()
    joints, _, _ = _pd_replay(moving, cfg, full_robot, 40)
    assert np.sqrt(np.mean((joints - moving.joint_pos[1:41, :18]) ** 2)) < 0.002


def test_servo_feedforward_holds_a_loaded_pose_that_pure_pd_lets_sag(cfg, full_robot):
    """PD replay of a held forward-leaning pose (torso_joint1 ≈ 75 N m of gravity): with ``track.feedforward`` the
    body servos track it within 1 mrad; pure PD lags by ≈ τ_g / k_p. The env's offsets are the rollout layer's
    feed-forward targets minus the reference joints (one implementation)."""
    reference = still_reference(body_pose(**LOADED), frames=30)
    held, _, env = _pd_replay(reference, cfg, full_robot, 28)
    sagged, _, pure = _pd_replay(reference, _with_track(cfg, feedforward=False), full_robot, 28)
    rollout = RolloutLayer(env.model, cfg.feasibility.rollout, 0.0)
    qpos, qvel = env.qpos_ref, env.qvel_ref
    targets = feedforward_targets(env.model, rollout.servos, qpos, qvel, rollout.feedforward(reference))
    assert np.allclose(env.servo_offset, targets[:, :18] - reference.joint_pos[:, :18], atol=1e-9)
    assert not pure.servo_offset.any()
    torso = BODY_JOINTS.index("torso_joint1")
    assert abs(env.servo_offset[-1, torso]) > 0.03  # the gravity load / k_p the target is shifted by
    assert np.abs(held[-1] - reference.joint_pos[-1, :18]).max() < 0.001
    assert abs(sagged[-1, torso] - reference.joint_pos[-1, torso]) > 0.9 * abs(env.servo_offset[-1, torso])


def test_pd_replay_writes_the_errors_json_of_a_policy_rollout(reference_file, smoke_config, moving, tmp_path):
    out = tmp_path / "pd.json"
    assert track_main([str(reference_file), "--play", "pd", "-o", str(out), "--config", str(smoke_config)]) == 0
    errors = json.loads(out.read_text())
    assert errors["checkpoint"] == "pd" and errors["steps"] == moving.num_frames - 1 and errors["reached_end"]
    assert errors["joint_rmse_rad"] < 0.1 and errors["base_position_error_m"]["max"] < 0.05
    run = tmp_path / "run"
    assert track_main([str(reference_file), "-o", str(run), "--iterations", "1", "--envs", "2",
                       "--config", str(smoke_config)]) == 0
    policy = tmp_path / "policy.json"
    assert track_main([str(reference_file), "--play", str(run / "model_0.pt"), "-o", str(policy),
                       "--config", str(smoke_config)]) == 0
    assert set(json.loads(policy.read_text())) == set(errors)  # the same errors JSON
    # the actor's output layer starts scaled by actor_output_scale: the untrained policy replays the reference
    untrained = json.loads(policy.read_text())
    assert untrained["reached_end"] and abs(untrained["joint_rmse_rad"] - errors["joint_rmse_rad"]) < 0.01


def test_vecenv_iteration_stats_count_the_episodes_that_ended(moving, cfg, full_robot):
    from r1opt.track.vecenv import TrackingVecEnv

    env = TrackingEnv(moving, cfg, 2, robot=full_robot)
    vecenv = TrackingVecEnv(env, ContactCurriculum(0.2, 0.5, 10), 4)
    for i in range(2):
        env.reset_env(i, frame=moving.num_frames - 4)  # three steps to the last frame
    vecenv.episode_length_buf[:] = 0
    for _ in range(3):
        _, _, dones, extras = vecenv.step(torch.zeros(2, NUM_ACTIONS))
    assert dones.all() and extras["time_outs"].all()
    stats = vecenv.pop_iteration_stats()
    assert stats["episode_length"] == 3 and stats["fall_rate"] == 0.0
    assert 0 < stats["r_joint"] <= 1 and stats["reward"] > 0 and stats["joint_rmse_rad"] >= 0
    assert np.isnan(vecenv.pop_iteration_stats()["episode_length"])  # the tally restarted


def test_a_checkpoint_of_another_action_mode_is_a_clear_error(reference_file, smoke_config, tmp_path, capsys):
    run = tmp_path / "run"
    assert track_main([str(reference_file), "-o", str(run), "--iterations", "1", "--envs", "2",
                       "--config", str(smoke_config)]) == 0
    data = tomllib.loads(smoke_config.read_text())
    data["track"]["action_mode"] = "absolute"
    absolute = tmp_path / "absolute.toml"
    absolute.write_text(tomli_w.dumps(data))
    capsys.readouterr()
    out = tmp_path / "p.json"
    assert track_main([str(reference_file), "--play", str(run / "model_0.pt"), "-o", str(out),
                       "--config", str(absolute)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1] == (f"error: {run / 'model_0.pt'}: trained with action_mode 'residual'; "
                       "this config decodes action_mode 'absolute'")
    assert not out.exists()


def test_a_run_resumes_from_its_last_checkpoint(reference_file, smoke_config, tmp_path, capsys):
    run = tmp_path / "run"
    assert track_main([str(reference_file), "-o", str(run), "--iterations", "2", "--envs", "2",
                       "--config", str(smoke_config)]) == 0
    first = json.loads((run / "track.json").read_text())
    (run / "track.json").unlink()  # as if killed before the end
    assert track_main([str(reference_file), "--resume", str(run), "--iterations", "3", "--envs", "2",
                       "--config", str(smoke_config)]) == 0
    resumed = json.loads((run / "track.json").read_text())
    assert resumed["checkpoint"] == "model_2.pt" and len(resumed["history"]) == 3
    assert resumed["history"][:2] == first["history"]  # the earlier iterations' history came with the checkpoint
    assert resumed["env_steps"] == 3 * 4 * 2  # steps of all three iterations (the curriculum's clock)
    capsys.readouterr()
    assert track_main([str(reference_file), "--resume", str(tmp_path / "empty"), "--config", str(smoke_config)]) == 2
    assert "no model_<iteration>.pt checkpoint to resume from" in capsys.readouterr().err


def test_the_onnx_actor_agrees_with_the_torch_actor(reference_file, smoke_config, moving, cfg, tmp_path):
    import onnxruntime

    from r1opt.config import load_config as load
    from r1opt.track.train import _loaded_runner

    run = tmp_path / "run"
    assert track_main([str(reference_file), "-o", str(run), "--iterations", "1", "--envs", "2",
                       "--config", str(smoke_config)]) == 0
    onnx_path = tmp_path / "actor.onnx"
    assert track_main([str(reference_file), "--play", str(run / "model_0.pt"), "-o", str(tmp_path / "e.json"),
                       "--export-onnx", str(onnx_path), "--config", str(smoke_config)]) == 0
    session = onnxruntime.InferenceSession(str(onnx_path), providers=["CPUExecutionProvider"])
    policy = _loaded_runner(moving, load(smoke_config), run / "model_0.pt").get_inference_policy()
    env = TrackingEnv(moving, cfg, 1, robot=None)
    for frame in (0, 20, 40):
        env.reset(frame=frame)
        obs = env.observations() + np.random.default_rng(frame).normal(0, 0.1, (1, OBS_SIZE)).astype(np.float32)
        with torch.inference_mode():
            expected = policy(TrackingVecEnv.wrap(obs)).numpy()
        (actions,) = session.run(None, {"obs": obs})
        assert actions.shape == (1, NUM_ACTIONS) and np.allclose(actions, expected, atol=1e-5)


def _paper_reward(cfg):
    """The reward config with no Laplace twin: the paper's single exponentials."""
    return cfg.track.reward.replace(fine_share=0.0)


def test_reward_terms_are_the_paper_exponentials(cfg):
    """With ``fine_share = 0``, r_base = exp(−‖Δp‖²/σ_p² − e_ψ²/σ_ψ²), r_joint = mean
    exp(−Δq²/σ_q²), evaluated by hand (mutmut: the σ exponents and the division survived the coarser test above)."""
    r = _paper_reward(cfg)
    reward, still = TrackingReward(r, 1.0), np.zeros(NUM_ACTIONS)
    joints = np.linspace(-0.3, 0.3, 18)
    terms = reward(np.array([0.1, -0.05]), 0.2, joints, np.full(3, 200.0), still, 0.0)
    assert terms.base == pytest.approx(np.exp(-0.0125 / r.base_position_sigma**2 - 0.04 / r.yaw_sigma**2), rel=1e-12)
    yaw_only = reward(np.zeros(2), 0.2, joints, np.full(3, 200.0), still, 0.0)
    assert yaw_only.base == pytest.approx(np.exp(-0.04 / r.yaw_sigma**2))
    assert reward(np.array([0.1, 0.0]), 0.0, joints, np.full(3, 200.0), still, 0.0).base == pytest.approx(
        np.exp(-0.01 / r.base_position_sigma**2))
    assert terms.joint == pytest.approx(np.mean(np.exp(-joints**2 / r.joint_sigma**2)), rel=1e-12)


def test_tracking_kernels_mix_the_paper_exponential_with_a_laplace_twin(cfg):
    """K = (1 − β) exp(−Σ a²/σ²) + β exp(−Σ a/σ^f) by hand, and what it is for: at a 2 mrad joint error the paper's
    kernel is flat (reward changes of 10⁻⁵) while the mixed one changes by a fifth, and the twin's slope at a zero
    error is not zero (a Gaussian's is: it let joints tracked within a mrad wander)."""
    r = cfg.track.reward
    (fp, fy, fq), beta, reward, still = r.fine_sigma, r.fine_share, TrackingReward(r, 1.0), np.zeros(NUM_ACTIONS)
    joints = np.linspace(-0.02, 0.02, 18)
    terms = reward(np.array([0.01, -0.005]), 0.02, joints, np.full(3, 200.0), still, 0.0)
    joint = (1 - beta) * np.exp(-joints**2 / r.joint_sigma**2) + beta * np.exp(-np.abs(joints) / fq)
    assert terms.joint == pytest.approx(np.mean(joint), rel=1e-12)
    base = ((1 - beta) * np.exp(-1.25e-4 / r.base_position_sigma**2 - 4e-4 / r.yaw_sigma**2)
            + beta * np.exp(-np.sqrt(1.25e-4) / fp - 0.02 / fy))
    assert terms.base == pytest.approx(base, rel=1e-12)
    paper = TrackingReward(_paper_reward(cfg), 1.0)
    small = [f(np.zeros(2), 0.0, np.full(18, 0.002), np.full(3, 200.0), still, 0.0).joint for f in (paper, reward)]
    assert 1 - small[0] < 1e-4 and 1 - small[1] > 0.1
    tiny = [reward(np.zeros(2), 0.0, np.full(18, e), np.full(3, 200.0), still, 0.0).joint for e in (0.0, 1e-5)]
    assert (tiny[0] - tiny[1]) / 1e-5 == pytest.approx(beta / fq, rel=0.01)


def test_wheel_forces_are_the_contact_forces_on_the_wheel_bodies(still, cfg, full_robot):
    """The per-wheel sum over contacts against MuJoCo's own per-body external contact force (``cfrc_ext`` after
    ``mj_rnePostConstraint``), and their total against the robot's weight when it stands still."""
    env = TrackingEnv(still, cfg, 1, robot=full_robot)
    env.reset(frame=0)
    for _ in range(15):
        env.step(np.zeros((1, NUM_ACTIONS)))
    model, data = env.model, env.data[0]
    forces, depth = env.sensors.floor_contacts(data)
    mujoco.mj_rnePostConstraint(model, data)
    wheels = [model.body(name).id for name in WHEEL_LINKS]
    per_body = np.linalg.norm(data.cfrc_ext[wheels, 3:], axis=1)
    assert depth == 0.0 and np.allclose(forces, per_body, rtol=2e-3)
    weight = model.body_subtreemass[0] * -model.opt.gravity[2]
    assert forces.sum() == pytest.approx(weight, rel=0.01)


def test_the_fall_test_is_the_rollout_layers_rule(cfg):
    """One rule for the rollout layer and the env: tilt beyond the bound, a non-wheel floor penetration deeper than
    zero (a contact that only touches is no fall), a non-finite state; lost beyond max_base_error."""
    from r1opt.feasibility.fall import FallTest
    from r1opt.feasibility.rollout import RolloutLayer

    fall = FallTest.from_config(cfg.feasibility.rollout)
    tilt = np.radians(cfg.feasibility.rollout.max_tilt_deg)
    assert not fall.down(tilt - 1e-6, 0.0, True) and fall.down(tilt + 1e-6, 0.0, True)
    assert fall.down(0.0, 1e-6, True) and not fall.down(0.0, 0.0, True) and fall.down(0.0, 0.0, False)
    limit = cfg.feasibility.rollout.max_base_error
    assert fall.lost(limit + 1e-6) and not fall.lost(limit) and list(fall.lost(np.array([0.0, 2 * limit]))) == [0, 1]
    layer = RolloutLayer(load_mujoco_model(cfg.robot.mjcf), cfg.feasibility.rollout, 0.0)
    assert layer.fall == fall
