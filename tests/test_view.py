"""r1opt.view: headless rendering of raw / reference clips, overlays, sheets, videos and input errors.

conftest.py sets ``MUJOCO_GL=egl`` (unless set) before any test imports MuJoCo.
"""

from __future__ import annotations

import pickle
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest

from r1opt.human import make_demo_motion
from r1opt.io.raw import ContractError, RawMotion, RawTargets, save_raw
from r1opt.kinematics.joints import BODY_JOINTS
from r1opt.kinematics.mujoco_model import load_mujoco_model
from r1opt.view import ClipRenderer, camera_right, contact_sheet, human_skeleton, load_clip, sheet_frames, video_frames
from r1opt.view.__main__ import main
from r1opt.view.clip import clip_from_reference
from r1opt.view.interactive import NoDisplayError, require_display
from r1opt.view.output import parse_grid
from r1opt.view.overlay import skeleton_bones, triads_from_raw

W, H = 96, 72
T = 6


@pytest.fixture(scope="module")
def model(cfg):
    return load_mujoco_model(cfg.robot.mjcf)


def _raw(gate: np.ndarray | None = None) -> RawMotion:
    """A short synthetic clip: the base drives forward and turns, the arms swing; targets at the wrists."""
    t = np.arange(T) / 30.0
    base = np.column_stack([0.3 * t, 0.1 * t, 1.5 * t])
    joints = np.zeros((T, 18))
    joints[:, BODY_JOINTS.index("left_arm_joint1")] = -3.0 * t
    joints[:, BODY_JOINTS.index("right_arm_joint1")] = -3.0 * t
    poses = np.zeros((T, 2, 7))
    poses[..., :3] = [[0.2, 0.3, 1.0], [0.2, -0.3, 1.0]]
    poses[..., 3] = 1.0
    per_frame = {"gate_override": np.zeros(T) if gate is None else gate}
    return RawMotion(30.0, base, joints, source={"dataset": "synthetic", "action": "drive"},
                     meta={"per_frame": per_frame}, targets=RawTargets(("left_arm_link7", "right_arm_link7"), poses))


@pytest.fixture
def raw_file(tmp_path) -> Path:
    path = tmp_path / "clip.pkl"
    save_raw(path, _raw(np.array([0.0, 0.0, 0.0, 0.5, 1.0, 1.0])))
    return path


def _red_pixels(image: np.ndarray) -> int:
    r, g, b = (image[..., i].astype(int) for i in range(3))
    return int(((r > 150) & (g < 60) & (b < 60)).sum())


def _green_columns(image: np.ndarray) -> np.ndarray:
    r, g, b = (image[..., i].astype(int) for i in range(3))
    return np.nonzero((g > r + 40) & (g > b + 40))[1]


def test_frames_have_the_requested_size_are_not_blank_and_change(model, cfg, raw_file):
    clip = load_clip(raw_file, model)
    with ClipRenderer(model, clip, cfg.view, W, H) as renderer:
        images = [renderer.render(k) for k in (0, T - 1)]
    for image in images:
        assert image.shape == (H, W, 3) and image.dtype == np.uint8
        assert image.std() > 10.0  # a robot on a floor, not a flat colour
    assert np.abs(images[0].astype(int) - images[1].astype(int)).mean() > 1.0


def test_squat_marker_is_red_and_only_while_the_gate_is_on(model, cfg, tmp_path):
    off, on = tmp_path / "off.pkl", tmp_path / "on.pkl"
    save_raw(off, _raw(np.zeros(T)))
    save_raw(on, _raw(np.ones(T)))
    images = []
    for path in (off, on):
        with ClipRenderer(model, load_clip(path, model), cfg.view, 160, 120) as renderer:
            images.append(renderer.render(2))
    assert _red_pixels(images[1]) > _red_pixels(images[0]) + 20


def test_human_skeleton_is_drawn_on_the_camera_right(model, cfg, raw_file):
    clip = load_clip(raw_file, model)
    motion = make_demo_motion(fps=30.0, seconds=0.3, config=cfg.human)
    skeleton = human_skeleton(motion, 1.2 * camera_right(cfg.view.camera_azimuth))
    with ClipRenderer(model, clip, cfg.view, 160, 120, human=skeleton) as renderer:
        image = renderer.render(0)
    green = _green_columns(image[40:])  # below the label
    assert green.size > 50
    # the lookat sits between robot and human, so the human is right of the image centre
    assert np.median(green) > 80


def test_skeleton_bones_follow_the_smplx_tree(cfg):
    motion = make_demo_motion(fps=30.0, seconds=0.2, config=cfg.human)
    bones = skeleton_bones(motion.joint_names)
    assert bones.shape == (len(motion.joint_names) - 1, 2)  # a tree: one bone per non-root joint
    names = motion.joint_names
    assert (names.index("left_knee"), names.index("left_ankle")) in set(map(tuple, bones))
    # lifted by the centering offset: the feet stand on the floor, not 0.9 m below it
    skeleton = human_skeleton(motion, np.zeros(3))
    assert abs(skeleton.positions[0].min(axis=0)[2]) < 0.15


def test_triads_carry_the_target_rotation(raw_file):
    from r1opt.io.raw import load_raw
    raw = load_raw(raw_file)
    triads = triads_from_raw(raw.targets, raw.fps)
    np.testing.assert_allclose(triads.rotations[0, 0], np.eye(3), atol=1e-12)
    pos, rot = triads.at(10.0)  # clamped to the last frame
    np.testing.assert_allclose(pos, raw.targets.poses[-1, :, :3])


@pytest.mark.parametrize("gate_in", ["raw_file", "raw_meta"])
def test_reference_clip_time_follows_the_time_scale(model, tmp_path, gate_in):
    """The gate comes from the raw file the reference names, or (references written before the per-frame arrays
    stayed in the raw file) from its ``raw_meta.per_frame``."""
    from types import SimpleNamespace

    from r1opt.io import RawMotion, save_raw
    n, gate = 11, [0, 0, 0, 1, 1, 1]
    if gate_in == "raw_file":
        (tmp_path / "raw").mkdir()
        save_raw(tmp_path / "raw" / "a.pkl", RawMotion(10.0, np.zeros((6, 3)), np.zeros((6, 18)),
                                                       meta={"per_frame": {"gate_override": np.array(gate)}}))
        meta = {"raw_meta": {"solver": "x"}, "raw_file": "raw/a.pkl"}
    else:
        meta = {"raw_meta": {"per_frame": {"gate_override": gate}}}
    ref = SimpleNamespace(
        fps=10.0, num_frames=n, time_scale=np.full(n, 0.6), base_pose=np.zeros((n, 3)),
        joint_pos=np.zeros((n, 24)), meta=meta,
        joint_names=__import__("r1opt.kinematics.joints", fromlist=["ACTIVE_JOINTS"]).ACTIVE_JOINTS,
    )
    clip = clip_from_reference(ref, model, tmp_path / "ref.npz")
    np.testing.assert_allclose(clip.clip_time, 0.06 * np.arange(n))  # ṡ = 0.6: 1 s shows 0.6 s of the clip
    # raw frame round(s_k · fps) = round(0.6 k): the gated raw frames 3..5 are shown from output frame 5 on
    np.testing.assert_array_equal(clip.squat_gate > 0, np.arange(n) >= 5)


def test_frame_selection():
    np.testing.assert_array_equal(video_frames(10, 30.0, 15.0), [0, 2, 4, 6, 8])
    np.testing.assert_array_equal(video_frames(10, 30.0, 30.0, 2, 5), [2, 3, 4])
    np.testing.assert_array_equal(sheet_frames(101, 2, 3), [0, 20, 40, 60, 80, 100])
    with pytest.raises(ValueError, match="frame range"):
        video_frames(10, 30.0, 30.0, 5, 20)
    assert parse_grid("3x4") == (3, 4)
    with pytest.raises(ValueError, match="ROWSxCOLS"):
        parse_grid("3by4")


def test_contact_sheet_tiles_row_by_row():
    images = [np.full((4, 5, 3), k, dtype=np.uint8) for k in range(6)]
    sheet = contact_sheet(images, 2, 3)
    assert sheet.shape == (8, 15, 3)
    for k in range(6):
        r, c = divmod(k, 3)
        assert (sheet[4 * r:4 * r + 4, 5 * c:5 * c + 5] == k).all()


def test_cli_png_sheet_and_video(raw_file, tmp_path, capsys):
    png, sheet, video = tmp_path / "f.png", tmp_path / "s.png", tmp_path / "v.mp4"
    size = ["--width", str(W), "--height", str(H)]
    assert main([str(raw_file), "-o", str(png), "--frame", "3", *size]) == 0
    assert iio.imread(png).shape == (H, W, 3)
    assert main([str(raw_file), "-o", str(sheet), "--sheet", "2x3", *size]) == 0
    assert iio.imread(sheet).shape == (2 * H, 3 * W, 3)
    assert main([str(raw_file), "-o", str(video), "--fps", "15", "--human", "demo", *size]) == 0
    frames = np.stack(list(iio.imiter(video)))  # imageio picks its ffmpeg reader
    assert frames.shape[0] == 3 and frames.shape[1:3] == (H, W)
    assert "wrote" in capsys.readouterr().out


@pytest.mark.parametrize("make_bad, message", [
    (lambda p: p.with_name("missing.pkl"), "file not found"),
    (lambda p: p.write_bytes(pickle.dumps({**_raw().to_dict(), "joint_pos": np.zeros((T, 17))})) and p,
     "key 'joint_pos'"),
    (lambda p: p.with_suffix(".npz").write_bytes(b"not a zip") and p.with_suffix(".npz"), "not a readable reference"),
    (lambda p: p.with_suffix(".txt").write_text("x") and p.with_suffix(".txt"),
     "expected a raw .pkl or a reference .npz"),
])
def test_bad_input_is_a_clear_error(tmp_path, capsys, make_bad, message):
    path = make_bad(tmp_path / "bad.pkl")
    assert main([str(path), "-o", str(tmp_path / "out.png")]) == 2
    err = capsys.readouterr().err
    assert message in err and path.name in err
    assert not (tmp_path / "out.png").exists()


def test_bad_options_are_clear_errors(raw_file, tmp_path, capsys):
    assert main([str(raw_file), "-o", str(tmp_path / "v.mp4"), "--width", "95"]) == 2
    assert "even sizes" in capsys.readouterr().err
    assert main([str(raw_file), "-o", str(tmp_path / "v.gif")]) == 2
    assert ".mp4 or .png" in capsys.readouterr().err
    assert main([str(raw_file), "-o", str(tmp_path / "f.png"), "--frame", "99"]) == 2
    assert "frame range" in capsys.readouterr().err


def test_load_clip_names_missing_model_joints(cfg, tmp_path):
    import mujoco
    bare = mujoco.MjModel.from_xml_string('<mujoco><worldbody><body><freejoint name="floating_base"/>'
                                          '<geom size="0.1"/></body></worldbody></mujoco>')
    path = tmp_path / "clip.pkl"
    save_raw(path, _raw())
    with pytest.raises(ContractError, match="torso_joint1"):
        load_clip(path, bare)


def test_interactive_without_display_is_a_clear_error(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(NoDisplayError, match="needs a display"):
        require_display()


def test_interactive_plays_every_frame_with_the_overlay(model, cfg, raw_file, monkeypatch):
    """A stand-in for mujoco.viewer's passive handle: the loop poses each frame and fills ``user_scn``."""
    import contextlib

    import mujoco

    from r1opt.view import interactive

    class FakeViewer:
        def __init__(self, m, d):
            self.data, self.user_scn, self.seen = d, mujoco.MjvScene(m, maxgeom=500), []

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            return False

        def is_running(self):
            return len(self.seen) < T

        def lock(self):
            return contextlib.nullcontext()

        def sync(self):
            self.seen.append((self.data.qpos[:2].copy(), self.user_scn.ngeom))

    viewers = []
    monkeypatch.setenv("DISPLAY", ":99")
    def launch_passive(model, data):
        viewers.append(FakeViewer(model, data))
        return viewers[-1]
    monkeypatch.setattr(interactive.mujoco.viewer, "launch_passive", launch_passive)
    monkeypatch.setattr(interactive.time, "sleep", lambda s: None)
    clip = load_clip(raw_file, model)
    interactive.play(model, clip, cfg.view, np.arange(T), None, triads_from_raw(clip.targets, clip.fps))
    seen = viewers[0].seen
    assert len(seen) == T
    np.testing.assert_allclose([q for q, _ in seen], clip.base_pose[:, :2])
    gate = clip.squat_gate
    # 2 triads x 3 axes, plus the squat marker on gated frames
    assert [n for _, n in seen] == [6 + int(g > 0) for g in gate]


def test_several_files_make_a_lettered_grid_with_blank_cells(raw_file, tmp_path):
    other = tmp_path / "other.pkl"
    save_raw(other, _raw())
    grid = tmp_path / "grid.png"
    size = ["--width", str(W), "--height", str(H)]
    assert main([str(raw_file), str(other), "--sheet", "2x2", *size, "-o", str(grid)]) == 0
    image = iio.imread(grid)
    assert image.shape == (2 * H, 2 * W, 3)
    assert image[:H, :W].std() > 10.0 and image[:H, W:].std() > 10.0  # two rendered cells
    assert (image[H:] == 255).all()  # the two cells after the last file are blank


def test_several_files_need_a_sheet_that_fits(raw_file, tmp_path, capsys):
    assert main([str(raw_file), str(raw_file), "-o", str(tmp_path / "v.mp4")]) == 2
    assert "one --sheet grid" in capsys.readouterr().err
    assert main([str(raw_file)] * 3 + ["--sheet", "1x2", "-o", str(tmp_path / "g.png")]) == 2
    assert "do not fit 2 cells" in capsys.readouterr().err


def test_human_source_uses_the_clip_recorded_in_the_file(cfg, tmp_path, capsys):
    from r1opt.human import save_human
    clip = tmp_path / "human.npz"
    save_human(clip, make_demo_motion(fps=30.0, seconds=0.3, config=cfg.human))
    raw = _raw()
    with_source, without = tmp_path / "with.pkl", tmp_path / "without.pkl"
    save_raw(with_source, RawMotion(raw.fps, raw.base_pose, raw.joint_pos,
                                    source={"format": "human", "path": str(clip)}, meta=raw.meta, targets=raw.targets))
    save_raw(without, raw)
    plain, drawn = tmp_path / "plain.png", tmp_path / "drawn.png"
    size = ["--width", "160", "--height", "120", "--frame", "0"]
    assert main([str(with_source), "--human", "source", "-o", str(drawn), *size]) == 0
    assert main([str(with_source), "-o", str(plain), *size]) == 0
    assert _green_columns(iio.imread(drawn)).size > _green_columns(iio.imread(plain)).size + 50
    assert main([str(without), "--human", "source", "-o", str(plain), *size]) == 2
    assert "source.path" in capsys.readouterr().err


def test_meshes_by_default_primitives_on_request(raw_file, tmp_path):
    """The default render draws the dark wheel-module meshes and light shells; --primitives the collision shapes."""
    meshes, primitives = tmp_path / "m.png", tmp_path / "p.png"
    size = ["--width", "160", "--height", "120", "--frame", "3"]
    assert main([str(raw_file), "-o", str(meshes), *size]) == 0
    assert main([str(raw_file), "-o", str(primitives), "--primitives", *size]) == 0
    a, b = iio.imread(meshes).astype(int), iio.imread(primitives).astype(int)
    assert np.mean(np.any(a != b, axis=-1)) > 0.01
    def dark(img):  # share of dark pixels: the chassis is dark with meshes, light as a primitive
        return np.mean(np.all(img < 80, axis=-1))
    assert dark(a) > dark(b)
    with pytest.raises(SystemExit):
        main([str(raw_file), "-o", str(meshes), "--primitives", "--mesh-dir", str(tmp_path)])


def test_a_retimed_raw_clip_draws_the_human_at_its_source_frames(model, cfg):
    """The trajectory stage's time map (``meta.trajectory.source_frames``): frame k of a re-timed raw file shows the
    human at its source frame, not at frame k (the skeleton fell behind the robot by the slowdown)."""
    import argparse

    from r1opt.view.clip import clip_from_raw
    from r1opt.view.command import overlays

    demo = make_demo_motion(config=cfg.human)
    frames = 2 * demo.num_frames  # a uniform 2x slowdown
    source_frames = np.linspace(0.0, demo.num_frames - 1, frames)
    raw = RawMotion(30.0, np.zeros((frames, 3)), np.zeros((frames, 18)), source={"format": "demo", "clip": "demo"},
                    meta={"per_frame": {"gate_override": np.zeros(frames)},
                          "trajectory": {"source_frames": source_frames}})
    clip = clip_from_raw(raw, model, Path("retimed.pkl"))
    skeleton, _ = overlays(clip, "retimed.pkl", cfg, argparse.Namespace(human="source", body_model=None))
    pelvis = demo.index("pelvis")
    for k in (0, frames // 3, frames - 1):
        expected = demo.positions[int(np.rint(source_frames[k])), pelvis] + skeleton.offset
        np.testing.assert_allclose(skeleton.at(k / 30.0)[pelvis, :2], expected[:2], atol=1e-9)
    bad = RawMotion(30.0, raw.base_pose, raw.joint_pos, raw.source,
                    {**raw.meta, "trajectory": {"source_frames": source_frames[:-1]}})
    with pytest.raises(ContractError, match="source_frames"):
        clip_from_raw(bad, model, Path("bad.pkl"))
