"""r1opt.eval plots: per-link errors (shoulder / ground / pelvis references), the three figures, the --plot command."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from r1opt.eval.__main__ import main
from r1opt.eval.metrics import METRICS, LinkTrajectories, macro_average
from r1opt.eval.plots import (
    ARM_BARS,
    LinkError,
    PlotInputError,
    arm_ablation_values,
    improvement,
    link_errors,
    link_errors_csv,
    read_link_errors,
    read_metrics_csv,
)
from r1opt.eval.report import per_motion_csv
from r1opt.io.raw import RawMotion, RawTargets, save_raw

LINKS = ("base_link", "torso_link4", "left_arm_link2", "left_arm_link4", "left_arm_link7",
         "right_arm_link2", "right_arm_link4", "right_arm_link7")
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _trajectories(seed: int = 0, T: int = 5) -> LinkTrajectories:
    rng = np.random.default_rng(seed)
    pos = rng.normal(size=(T, len(LINKS), 3))
    rot = Rotation.random(T * len(LINKS), random_state=seed).as_matrix().reshape(T, len(LINKS), 3, 3)
    return LinkTrajectories(LINKS, pos, rot, pos.copy(), rot.copy())


def _values(rows, reference, kind):
    return {r.link: r.value for r in rows if r.reference == reference and r.kind == kind}


def test_link_errors_are_zero_on_target_and_isolate_one_link(cfg):
    traj = _trajectories()
    rows = link_errors("m", traj, cfg.eval, "base_link")
    assert all(abs(r.value) < 1e-9 for r in rows)
    moved = traj.robot_pos.copy()
    moved[:, LINKS.index("left_arm_link7")] += [0.0, 0.0, 0.05]
    rows = link_errors("m", LinkTrajectories(LINKS, moved, traj.robot_rot, traj.target_pos, traj.target_rot),
                       cfg.eval, "base_link")
    shoulder = _values(rows, "shoulder", "pos")
    assert shoulder["left_arm_link7"] == pytest.approx(0.05)
    assert shoulder["right_arm_link7"] == pytest.approx(0.0, abs=1e-12)
    assert _values(rows, "pelvis", "pos")["left_arm_link7"] == pytest.approx(0.05)
    assert "base_link" not in _values(rows, "pelvis", "pos")  # the root is the reference, not a row


def test_pelvis_relative_errors_ignore_a_rigid_motion_of_the_whole_robot(cfg):
    traj = _trajectories(1)
    R = Rotation.from_euler("z", 40, degrees=True).as_matrix()
    shifted = LinkTrajectories(LINKS, traj.robot_pos @ R.T + [1.0, -2.0, 0.0], R @ traj.robot_rot,
                               traj.target_pos, traj.target_rot)
    rows = link_errors("m", shifted, cfg.eval, "base_link")
    assert max(_values(rows, "pelvis", "pos").values()) < 1e-9
    assert max(_values(rows, "pelvis", "rot").values()) < 1e-6
    assert min(_values(rows, "ground", "rot").values()) > 1.0  # ground-referenced errors do see it


def _link_file(tmp_path, name, scale):
    """A link_errors.csv whose every value is ``scale`` times a fixed per-row value."""
    rows = []
    for motion in ("A", "B"):
        for k, link in enumerate(LINKS[1:], start=1):
            rows += [LinkError(motion, link, "pelvis", "pos", scale * 0.01 * k),
                     LinkError(motion, link, "pelvis", "rot", scale * 2.0 * k)]
            if link.split("_")[-1] in ("link4", "link7"):
                rows += [LinkError(motion, link, "shoulder", "pos", scale * 0.1 * k),
                         LinkError(motion, link, "ground", "rot", scale * 1.0 * k)]
    path = tmp_path / f"{name}.csv"
    path.write_text(link_errors_csv(rows))
    return path


def test_arm_ablation_values_follow_the_paper_axis(cfg, tmp_path):
    base, abl = (read_link_errors(_link_file(tmp_path, n, s)) for n, s in (("base", 1.0), ("abl", 3.0)))
    motions, b, a = arm_ablation_values(base, abl, cfg.eval)
    assert motions == ["A", "B"]
    assert [label for label, *_ in ARM_BARS] == ["LEP", "LER", "REP", "RER", "LWP", "LWR", "RWP", "RWR"]
    k = {link: i for i, link in enumerate(LINKS)}
    # LEP: left elbow shoulder-relative position; RWR: right wrist ground rotation
    assert b[0, 0] == pytest.approx(0.1 * k["left_arm_link4"])
    assert b[0, 7] == pytest.approx(1.0 * k["right_arm_link7"])
    np.testing.assert_allclose(a / b, 3.0)


def test_improvement_is_relative_error_reduction(tmp_path):
    no_norm, canonical = (read_link_errors(_link_file(tmp_path, n, s)) for n, s in (("nn", 1.0), ("can", 0.75)))
    motions, links, percent = improvement(no_norm, canonical, "pos")
    assert motions == ["A", "B"] and links == list(LINKS[1:])
    np.testing.assert_allclose(percent, 25.0)  # 100 (1 - 0.75) / 1
    _, _, worse = improvement(canonical, no_norm, "rot")
    assert (worse < 0).all()


def _is_png(path) -> bool:
    data = path.read_bytes()
    return data.startswith(PNG_SIGNATURE) and len(data) > 2000


def test_plot_commands_write_pngs_from_small_files(tmp_path):
    per_motion = [{k: 0.1 * (i + 1) for k in METRICS} for i in range(3)]
    metrics = tmp_path / "metrics.csv"
    metrics.write_text(per_motion_csv(["A", "B", "C"], per_motion, macro_average(per_motion)))
    names, values, summary = read_metrics_csv(metrics)
    assert names == ["A", "B", "C"] and values.shape == (3, len(METRICS))
    assert set(summary) == {"mean", "std", "min", "max"}
    out = tmp_path / "plots"
    base, abl = _link_file(tmp_path, "base", 1.0), _link_file(tmp_path, "abl", 2.0)
    assert main(["--plot", str(out), "--metrics-csv", str(metrics), "--arm-ablation", str(base), str(abl),
                 "--canonical-ablation", str(abl), str(base)]) == 0
    for name in ("metrics.png", "arm_root_ablation.png", "canonical_shape_improvement.png"):
        assert _is_png(out / name), name


def test_plot_from_raw_files_writes_link_errors(cfg, ik_robot, tmp_path):
    """Targets equal to the robot's own FK: every per-link error is ~0."""
    T = 4
    base = np.column_stack([np.linspace(0, 0.3, T), np.zeros(T), np.linspace(0, 0.5, T)])
    joints = np.zeros((T, 18))
    joints[:, 4] = np.linspace(-0.5, 0.5, T)
    poses = np.empty((T, len(LINKS), 7))
    for t in range(T):
        ik_robot.update(ik_robot.configuration(base[t], joints[t]))
        for k, link in enumerate(LINKS):
            pos, quat = ik_robot.frame_pose(link)
            poses[t, k] = np.concatenate([pos, quat])
    raw = tmp_path / "clip.pkl"
    save_raw(raw, RawMotion(30.0, base, joints, targets=RawTargets(LINKS, poses)))
    out = tmp_path / "plots"
    assert main([str(raw), "--plot", str(out)]) == 0
    rows = read_link_errors(out / "link_errors.csv")
    assert {r.motion for r in rows} == {"clip"} and len(rows) == 8 + 2 * (len(LINKS) - 1)
    assert max(r.value for r in rows) < 1e-6
    assert _is_png(out / "metrics.png")


def test_bad_plot_inputs_are_clear_errors(tmp_path, capsys):
    out = str(tmp_path / "plots")
    assert main(["--plot", out, "--metrics-csv", str(tmp_path / "none.csv")]) == 2
    assert "none.csv: file not found" in capsys.readouterr().err
    bad = tmp_path / "bad.csv"
    bad.write_text("motion,torso_ground_pos\nA,0.1\n")
    assert main(["--plot", out, "--metrics-csv", str(bad)]) == 2
    assert "bad.csv: columns" in capsys.readouterr().err
    nan = tmp_path / "nan.csv"
    nan.write_text("motion,link,reference,kind,value\nA,l,pelvis,pos,abc\n")
    with pytest.raises(PlotInputError, match="column 'value'"):
        read_link_errors(nan)
    other = tmp_path / "other.csv"
    other.write_text("motion,link,reference,kind,value\nZ,l,pelvis,pos,0.1\n")
    base = _link_file(tmp_path, "base", 1.0)
    assert main(["--plot", out, "--canonical-ablation", str(base), str(other)]) == 2
    assert "share no motion" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["--arm-ablation", str(base), str(base)])  # needs --plot
    assert "need --plot" in capsys.readouterr().err
