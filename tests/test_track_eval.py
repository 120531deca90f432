"""The tracking evaluation protocol: ``python -m r1opt.track eval`` on a tiny run, and the ablation interfaces."""

from __future__ import annotations

import json

import numpy as np
import pytest
import tomli_w
import tomllib

from r1opt.config import DEFAULT_CONFIG
from r1opt.io import RawMotion, save_reference
from r1opt.planner import plan_reference
from r1opt.track import NUM_ACTIONS, TrackingEnv
from r1opt.track.__main__ import main as track_main
from r1opt.track.evaluate import DirectWheelEnv, stability_layer_off

FPS = 30.0


@pytest.fixture(scope="module")
def turning(cfg, full_robot):
    """1.5 s walking forward while turning (0.6 rad/s), the torso bending a little."""
    t = np.arange(45) / FPS
    base = np.c_[0.5 * np.sin(0.6 * t), 0.5 * (1 - np.cos(0.6 * t)), 0.6 * t]
    joints = np.zeros((len(t), 18))
    joints[:, 1] = 0.2 * np.sin(2 * t)
    return plan_reference(RawMotion(FPS, base, joints, {"dataset": "synthetic", "name": "turn"}), cfg,
                          robot=full_robot)


@pytest.fixture(scope="module")
def files(tmp_path_factory, turning, cfg):
    folder = tmp_path_factory.mktemp("track_eval")
    save_reference(folder / "turn.npz", turning)
    data = tomllib.loads(DEFAULT_CONFIG.read_text())
    data["robot"] = {"urdf": str(cfg.robot.urdf), "mjcf": str(cfg.robot.mjcf)}
    data["track"]["ppo"].update(steps_per_env=4, num_mini_batches=2, num_learning_epochs=1, hidden_dims=[32, 32])
    (folder / "smoke.toml").write_text(tomli_w.dumps(data))
    return folder / "turn.npz", folder / "smoke.toml"


def test_eval_writes_one_table_of_pd_replay_and_policy_and_the_ablation(files, tmp_path, capsys):
    reference, config = files
    out = tmp_path / "eval"
    assert track_main(["eval", str(reference), str(reference), "-o", str(out), "--iterations", "1", "--envs", "2",
                       "--ablation", str(reference), "--config", str(config)]) == 0
    table = json.loads((out / "eval.json").read_text())
    assert [row["reference"] for row in table["references"]] == ["0_turn", "1_turn"]  # distinct names
    for row in table["references"]:
        assert (out / "runs" / row["reference"] / "model_0.pt").is_file() and row["frames"] == 45
        assert row["policy"]["checkpoint"].endswith("model_0.pt") and row["pd"]["checkpoint"] == "pd"
        for errors in (row["pd"], row["policy"]):
            assert errors["steps"] == 44 or errors["fell"]
            assert 0 <= errors["unloaded_wheels_mean"] <= 3 and errors["max_tilt_deg"] >= 0
    assert table["references"][0]["pd"] == table["references"][1]["pd"]  # PD replay is deterministic
    ablation = {row["interface"]: row for row in table["ablation"]}
    assert list(ablation) == ["stability layer", "stability layer off", "direct 6-D steer/wheel"]
    full = ablation["stability layer"]
    assert {k: v for k, v in full.items() if k != "interface"} == table["references"][0]["pd"]
    # the direct interface has no base feedback: its base drifts farther from the turning reference
    assert ablation["direct 6-D steer/wheel"]["base_position_error_m"]["max"] > full["base_position_error_m"]["max"]
    md = (out / "eval.md").read_text().splitlines()
    assert md[0].startswith("| reference | frames | PD fell |") and md[2].startswith("| 0_turn | 45 |")
    assert any(line.startswith("| stability layer off |") for line in md)
    assert not list(out.glob(".*.tmp"))
    assert "2 references" in capsys.readouterr().out


def test_eval_with_checkpoints_needs_one_per_reference(files, tmp_path, capsys):
    reference, config = files
    argv = ["eval", str(reference), str(reference), "-o", str(tmp_path / "e"), "--checkpoints",
            str(tmp_path / "a.pt"), "--config", str(config)]
    assert track_main(argv) == 2
    assert "--checkpoints: expected one per reference (2), got 1" in capsys.readouterr().err
    assert not (tmp_path / "e" / "eval.json").exists()


def test_the_ablation_interfaces_change_what_they_name(turning, cfg, full_robot):
    off = TrackingEnv(turning, stability_layer_off(cfg), 1, robot=full_robot)
    on = TrackingEnv(turning, cfg, 1, robot=full_robot)
    assert off.decode.planner.alpha > 0.99 > on.decode.planner.alpha  # no low-pass
    assert (off.decode.decoder.rate_step > 100 * on.decode.decoder.rate_step).all()
    assert off.decode.decoder.config.s_on < 1e-5 and cfg.planner.decoder.s_on == 0.06
    direct = DirectWheelEnv(turning, cfg, 1, robot=full_robot)
    direct.reset(frame=10)
    direct.step(np.full((1, NUM_ACTIONS), 0.7))  # the action is not used: the reference commands are sent
    sensors = direct.sensors
    assert np.array_equal(direct.data[0].ctrl[sensors.actuator[18:21]], turning.steer_angle[11])
    assert np.array_equal(direct.data[0].ctrl[sensors.actuator[21:]], turning.wheel_rate[11])
    # the body servos as in every other row: the reference joints plus the servo feed-forward
    body = turning.joint_pos[11, :18] + direct.servo_offset[11]
    assert np.array_equal(direct.data[0].ctrl[sensors.actuator[:18]], body)
    assert np.abs(direct.servo_offset[11]).max() > 1e-3


def test_eval_of_a_file_that_is_not_a_reference_is_one_line(files, tmp_path, capsys):
    reference, config = files
    bad = tmp_path / "clip.npz"
    bad.write_bytes(b"not a zip")
    assert track_main(["eval", str(reference), str(bad), "-o", str(tmp_path / "e"), "--config", str(config)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith(f"error: {bad}: not a readable reference npz") and not (tmp_path / "e").exists()
