"""The MuJoCo Warp backend of the tracking env (``track.backend = "warp"``) and the batched maths both backends
share: decoding, reward and observation on numpy and torch alike, agreement with CPU MuJoCo on a short rollout,
training on the worlds, and the one-line error where mujoco-warp is missing."""

from __future__ import annotations

import importlib.util
import json
import sys

import numpy as np
import pytest
import tomli_w
import tomllib
import torch

from r1opt.config import DEFAULT_CONFIG
from r1opt.io import save_reference
from r1opt.planner import plan_reference
from r1opt.track import NUM_ACTIONS, TrackingEnv
from r1opt.track.__main__ import main as track_main
from r1opt.track.backend import make_env
from r1opt.track.warp_env import BackendError
from tests.test_track import _raw

needs_warp = pytest.mark.skipif(importlib.util.find_spec("mujoco_warp") is None,
                                reason="mujoco-warp is not installed (optional extra gpu)")


@pytest.fixture(scope="module")
def moving(cfg, full_robot):
    return plan_reference(_raw(45, True), cfg, robot=full_robot)


@pytest.fixture(scope="module")
def cpu_env(moving, cfg, full_robot):
    env = TrackingEnv(moving, cfg, 2, robot=full_robot)
    yield env
    env.close()


def _as_torch(value):
    return torch.as_tensor(value, dtype=torch.float64)


# ----- one implementation on numpy and torch -------------------------------------------------------------
def test_batched_decoding_is_the_planner_decoder_frame_by_frame(cpu_env, moving):
    """The decoder's one-frame rule run over a clip, frame after frame, gives the planner's WheelDecoder commands
    (its recurrence over the whole clip), and the twist law the ReactivePlanner's: the two stay one algorithm."""
    decode, frames = cpu_env.decode, 80
    # the direction of travel turns 5 rad one way and 10 back (the targets wind past each ±π steering limit and
    # come back by π with the rolling sign flipped) while the speed dips through the hysteresis band and stops
    t = np.arange(frames)
    speed, heading = 0.3 * np.clip(np.abs(t - 50) / 12.0, 0.0, 1.0), 5.0 * np.sin(2.0 * np.pi * t / frames)
    twist = np.c_[speed * np.cos(heading), speed * np.sin(heading), 0.1 * np.sin(0.3 * t)]
    state = decode.initial_state(twist[0], np.zeros(3), np.zeros(3))
    whole = decode.decoder.decode(twist[1:], state.wheels)
    wheels, filtered, applied = state.wheels, state.filtered.tolist(), state.applied.tolist()
    for t in range(1, frames):
        wheels = decode.law.wheel_step(twist[t], wheels)
        assert np.array_equal(wheels.steer, whole.steer[t - 1]) and np.array_equal(wheels.rate, whole.rate[t - 1])
        assert np.array_equal(wheels.moving, whole.moving[t - 1])
        error = np.array([0.05, -0.02, 0.1]) * np.sin(t)
        expected = decode.planner.twist_step(error.tolist(), twist[t].tolist(), filtered, applied)
        batched = decode.law.twist_step(error, twist[t], type(state)(np.array(filtered), np.array(applied), wheels))
        assert np.allclose(batched[0], expected[0], atol=1e-12) and np.allclose(batched[1], expected[1], atol=1e-12)
        filtered, applied = expected
    assert 0.0 < whole.moving.mean() < 1.0 and np.abs(np.diff(whole.target, axis=0)).max() > 2.5  # stops, flips


def test_decoding_on_torch_tensors_is_the_numpy_decoding_per_environment(cpu_env, moving):
    """A batch of (N, 21) actions decoded on torch equals each environment decoded alone on numpy."""
    decode, rng, frames = cpu_env.decode, np.random.default_rng(3), [2, 9, 17, 30]
    actions = rng.uniform(-1.5, 1.5, (len(frames), NUM_ACTIONS))
    base_pose = moving.base_pose[frames] + rng.normal(0, 0.05, (len(frames), 3))
    args = (moving.base_pose[frames], moving.base_twist[frames], moving.joint_pos[frames, :18], base_pose)
    state = decode.initial_state(moving.base_twist[frames], moving.steer_angle[frames], moving.wheel_rate[frames])
    on_torch = decode.to(_as_torch)
    torch_state = on_torch.initial_state(*(_as_torch(a[frames]) for a in (moving.base_twist, moving.steer_angle,
                                                                             moving.wheel_rate)))
    batch, _ = on_torch(_as_torch(actions), *map(_as_torch, args), torch_state)
    for i in range(len(frames)):
        single_state = type(state)(state.filtered[i], state.applied[i],
                                   type(state.wheels)(*(getattr(state.wheels, k)[i]
                                                        for k in ("target", "steer", "rate", "moving"))))
        alone, _ = decode(actions[i], *(a[i] for a in args), single_state)
        for name in ("action", "body", "twist", "steer", "rate"):
            assert np.allclose(getattr(batch, name)[i].numpy(), getattr(alone, name), atol=1e-12), name
    assert np.abs(batch.twist.numpy() - moving.base_twist[frames]).max() > 1e-3  # the base actions took effect


def test_reward_terms_on_torch_batches_are_the_per_environment_terms(cpu_env):
    rng, reward = np.random.default_rng(1), cpu_env.reward
    position, yaw = rng.normal(0, 0.1, (5, 2)), rng.normal(0, 0.2, 5)
    joints, forces, change = rng.normal(0, 0.1, (5, 18)), rng.uniform(0, 60, (5, 3)), rng.normal(0, 0.3, (5, 21))
    terms, total = reward.terms(*map(_as_torch, (position, yaw, joints, forces, change)), 0.3)
    for i in range(5):
        alone = reward(position[i], float(yaw[i]), joints[i], forces[i], change[i], 0.3)
        expected = [alone.base, alone.joint, alone.focus, alone.contact, alone.rate]
        assert np.allclose(terms[i].numpy(), expected, atol=1e-12)
        assert total[i].item() == pytest.approx(alone.total, rel=1e-7)  # w_c × the integer count: float32 on torch
    assert len(set(terms[:, 3].tolist())) > 1  # some wheels counted as unloaded, some not


# ----- the MuJoCo Warp worlds ----------------------------------------------------------------------------
@needs_warp
def test_warp_worlds_agree_with_cpu_mujoco_on_a_short_rollout(moving, cfg, full_robot):
    """Same reset frame, same actions (world 0: the PD replay, world 1: random residual and base actions) for
    10 policy steps (120 physics steps): states, rewards, observations and wheel loads agree within float32 and
    solver tolerances. Measured here: body joints 8e-4 rad, base xy 2.5e-4 m, yaw 1.2e-4 rad, reward 1.5e-5 with the
    paper's kernels (0.2 % with the joints' fine Laplace twin),
    mean wheel loads 2 %."""
    from r1opt.track.warp_env import WarpTrackingEnv

    cpu, warp = TrackingEnv(moving, cfg, 2, robot=full_robot), WarpTrackingEnv(moving, cfg, 2, robot=full_robot)
    obs_cpu, obs_warp = cpu.reset(frame=0), warp.reset(frame=0)
    assert obs_warp.shape == obs_cpu.shape and np.allclose(obs_warp.cpu().numpy(), obs_cpu, atol=1e-5)
    rng, loads_cpu, loads_warp = np.random.default_rng(0), [], []
    body_q = cpu.sensors.joint_qpos[:18]
    for _ in range(10):
        actions = np.zeros((2, NUM_ACTIONS))
        actions[1] = rng.uniform(-0.5, 0.5, NUM_ACTIONS)
        a, b = cpu.step(actions), warp.step(torch.as_tensor(actions, device=warp.device))
        qpos_cpu, qpos_warp = np.array([d.qpos for d in cpu.data]), warp.qpos.cpu().numpy()
        body_u = cpu.sensors.actuator[:18]  # the same body targets, the servo feed-forward offsets included
        assert np.allclose(warp.ctrl.cpu().numpy()[:, body_u], np.array([d.ctrl for d in cpu.data])[:, body_u],
                           atol=1e-5)
        assert np.abs(qpos_cpu[:, body_q] - qpos_warp[:, body_q]).max() < 5e-3  # rad
        assert np.abs(qpos_cpu[:, :2] - qpos_warp[:, :2]).max() < 2e-3  # m
        assert np.allclose(b.yaw_error.cpu().numpy(), a.yaw_error, atol=2e-3)
        # the joints' 4 mrad Laplace twin turns the joint differences into reward differences of ~0.2 %
        assert np.allclose(b.reward.cpu().numpy(), a.reward, rtol=5e-3, atol=0.0)
        assert np.array_equal(b.terms[:, 3].cpu().numpy(), a.terms[:, 3])  # the same wheels count as unloaded
        assert not a.terminated.any() and not b.terminated.cpu().numpy().any() and not b.timed_out.any()
        obs_cpu, obs_warp = a.obs, b.obs.cpu().numpy()
        exact = np.r_[0, 19:37, 55:73, 88:109]  # phase, q_ref, q̇_ref, previous action: no physics in them
        assert np.allclose(obs_warp[:, exact], obs_cpu[:, exact], atol=1e-5)
        assert np.allclose(obs_warp[:, 1:19], obs_cpu[:, 1:19], atol=5e-3)  # joint positions
        loads_cpu.append([cpu.sensors.floor_contacts(d)[0] for d in cpu.data])
        loads_warp.append(warp.floor_contacts()[0].cpu().numpy())
    cpu.close()
    assert np.abs(cpu.servo_offset).max() > 1e-3  # the offsets were on (rad)
    mean_cpu, mean_warp = np.mean(loads_cpu, axis=0), np.mean(loads_warp, axis=0)
    assert np.allclose(mean_warp, mean_cpu, rtol=0.05)  # N per wheel
    weight = cpu.model.body_subtreemass[0] * -cpu.model.opt.gravity[2]
    assert 0.9 * weight < mean_warp[0].sum() < 1.2 * weight  # the wheels carry the robot


@needs_warp
def test_warp_worlds_reset_on_a_fall_and_train_with_rsl_rl(moving, cfg, full_robot, tmp_path):
    """A world pushed past the base-error bound terminates and restarts at a reference frame while the other runs
    on; a one-iteration PPO run on the worlds writes its checkpoint (tensors shared with rsl-rl)."""
    from r1opt.track.train import train
    from r1opt.track.warp_env import WarpTrackingEnv

    env = WarpTrackingEnv(moving, cfg, 2, seed=0, robot=full_robot)
    env.reset(frame=5)
    env.qpos[0, env.sensors.base_qpos] += cfg.feasibility.rollout.max_base_error + 0.1
    result = env.step(torch.zeros(2, NUM_ACTIONS))
    assert result.terminated.tolist() == [True, False]
    assert env.steps.tolist() == [0, 1] and 0 <= env.start[0] < moving.num_frames - 1 and env.start[1] == 5
    assert abs(env.qpos[0, env.sensors.base_qpos].item() - moving.base_pose[env.start[0].item(), 0]) < 1e-5
    config = cfg.override("track.backend", "warp").override("track.ppo.steps_per_env", 4)
    summary = train(moving, config, tmp_path / "run", 1, 4)
    assert summary["env_steps"] == 4 * 4 and (tmp_path / "run" / "model_0.pt").is_file()
    assert np.isfinite(summary["mean_step_reward"]).all()


# ----- a backend that cannot run here --------------------------------------------------------------------
def test_warp_backend_without_mujoco_warp_is_one_clear_line_and_exit_2(moving, cfg, tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "mujoco_warp", None)  # as if the gpu extra were not installed
    with pytest.raises(BackendError, match=r'track\.backend = "warp" needs the mujoco-warp package'):
        make_env(moving, cfg.override("track.backend", "warp"), 2)
    data = tomllib.loads(DEFAULT_CONFIG.read_text())
    data["robot"] = {"urdf": str(cfg.robot.urdf), "mjcf": str(cfg.robot.mjcf)}
    data["track"]["backend"] = "warp"
    config_file, reference_file = tmp_path / "warp.toml", tmp_path / "ref.npz"
    config_file.write_text(tomli_w.dumps(data))
    save_reference(reference_file, moving)
    capsys.readouterr()
    assert track_main([str(reference_file), "-o", str(tmp_path / "run"), "--config", str(config_file)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "gpu extra" in err and "Traceback" not in err
    assert not (tmp_path / "run" / "track.json").exists()
    # --backend overrides the config's track.backend, both ways
    default_config = tmp_path / "default.toml"
    default_config.write_text(tomli_w.dumps({**data, "track": {**data["track"], "backend": "mujoco"}}))
    assert track_main([str(reference_file), "-o", str(tmp_path / "run"), "--backend", "warp",
                       "--config", str(default_config)]) == 2
    assert "gpu extra" in capsys.readouterr().err
    assert track_main([str(reference_file), "-o", str(tmp_path / "run"), "--backend", "mujoco", "--iterations", "1",
                       "--envs", "2", "--config", str(config_file)]) == 0
    assert json.loads((tmp_path / "run" / "track.json").read_text())["env_steps"] > 0
    data["track"]["backend"] = "cuda"
    config_file.write_text(tomli_w.dumps(data))
    assert track_main([str(reference_file), "-o", str(tmp_path / "run"), "--config", str(config_file)]) == 2
    assert "track.backend" in capsys.readouterr().err
