"""BVH path: the real CMU clips (skipped when ../shared is absent) and synthetic files made here."""

from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from r1opt.config import load_config
from r1opt.human import SMPLX_BODY_JOINTS, HumanInputError, load_bvh, load_motion, resample
from r1opt.human.skeleton import SMPLX_BODY_PARENTS

CMU = Path(__file__).resolve().parents[2] / "shared" / "motions" / "cmu_bvh"
CFG = load_config().human
J = {n: i for i, n in enumerate(SMPLX_BODY_JOINTS)}
CLIPS = ["cmu_12_01_walk.bvh", "02_01.bvh", "05_06.bvh"]


def _cmu(name):
    if not (CMU / name).exists():
        pytest.skip(f"CMU reference clip {CMU / name} not present (../shared is absent)")
    return CMU / name


def _matrices(motion):
    return Rotation.from_quat(motion.rotations.reshape(-1, 4), scalar_first=True).as_matrix().reshape(
        motion.num_frames, len(motion.joint_names), 3, 3)


def _bones(motion):
    return np.linalg.norm(motion.positions[:, 1:] - motion.positions[:, list(SMPLX_BODY_PARENTS[1:])], axis=2)


@pytest.fixture(scope="module", params=CLIPS)
def cmu_motion(request):
    return load_motion(_cmu(request.param), CFG)


def test_cmu_clip_properties(cmu_motion):
    m = cmu_motion
    assert m.fps == 30.0 and m.source["unit"] == "cmu" and m.source["joint_map"] == "cmu"
    np.testing.assert_allclose(m.positions[0, J["pelvis"]], 0.0, atol=1e-12)      # centred
    bones = _bones(m)
    np.testing.assert_allclose(bones, np.broadcast_to(bones[0], bones.shape), atol=1e-3)  # constant (30 Hz lerp)
    canonical = np.linalg.norm([CFG.canonical_offsets[n] for n in SMPLX_BODY_JOINTS[1:]], axis=1)
    np.testing.assert_allclose(bones[0], canonical, atol=1e-3)                     # canonical lengths
    measured = m.source["measured_lengths"]
    assert 0.3 < measured["left_knee"] < 0.5 and measured["spine1"] == 0.0        # kept, in metres
    R = _matrices(m)
    for side, sign in (("left", 1), ("right", -1)):  # left joints on +y of the pelvis (hips) / chest frame
        for joint, frame in (("hip", "pelvis"), ("shoulder", "spine3")):
            rel = m.positions[:, J[f"{side}_{joint}"]] - m.positions[:, J[frame]]
            assert np.all(sign * np.einsum("tba,tb->ta", R[:, J[frame]], rel)[:, 1] > 0.03), f"{side}_{joint}"


def test_cmu_standing_height_is_adult():
    m = load_motion(_cmu("02_01.bvh"), CFG, center=False)
    z = m.positions[0, :, 2]
    span = z.max() - z.min()          # head joint to toes; the head top adds ~0.15 m
    assert 1.4 <= span + 0.15 <= 2.1
    assert 0.8 < m.positions[0, J["pelvis"], 2] < 1.2  # the pelvis stands at hip height before centring


def test_cmu_walk_heading_is_the_direction_of_travel():
    m = load_motion(_cmu("cmu_12_01_walk.bvh"), CFG)
    assert m.source["calibration_frame_skipped"] is True and m.source["source_frames"] == 524
    velocity = np.gradient(m.positions[:, J["pelvis"], :2], axis=0) * m.fps
    moving = np.linalg.norm(velocity, axis=1) > 0.5
    assert moving.mean() > 0.8
    forward = _matrices(m)[moving, J["pelvis"], :2, 0]
    # average over the gait cycle: the pelvis yaws a little each step
    travel = velocity[moving].mean(0)
    heading = forward.mean(0)
    assert heading @ travel / np.linalg.norm(heading) / np.linalg.norm(travel) > 0.97
    assert np.all(_matrices(m)[:, J["pelvis"], 2, 2] > 0.9)  # upright: pelvis z axis up


def test_clip_without_calibration_frame_keeps_frame_zero():
    m = load_bvh(_cmu("02_01.bvh"), CFG)
    assert m.source["calibration_frame_skipped"] is False and m.num_frames == 343


# ---- synthetic BVH files (no ../shared needed) ---------------------------------------------------------

MIXAMO = CFG.bvh_joint_maps["mixamo"]
CHILDREN = {j: [c for c in range(22) if SMPLX_BODY_PARENTS[c] == j] for j in range(22)}


def _dfs(j=0):
    return [j] + [k for c in CHILDREN[j] for k in _dfs(c)]


DFS = _dfs()
TO_BVH = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])  # canonical (fwd, left, up) -> BVH (x, y, z)
CANONICAL = np.array([[0.0, 0.0, 0.0]] + [CFG.canonical_offsets[n] for n in SMPLX_BODY_JOINTS[1:]])


def bvh_text(offsets, tips, euler_zyx, root, prefix="mixamorig:", frame_time=0.0333333):
    """A Y-up BVH with Mixamo names: offsets/tips (22, 3) in BVH axes, euler_zyx (F, 22, 3) deg, root (F, 3)."""
    lines = ["HIERARCHY"]

    def block(j, depth):
        pad = "  " * depth
        chans = "6 Xposition Yposition Zposition Zrotation Yrotation Xrotation" if j == 0 else \
            "3 Zrotation Yrotation Xrotation"
        lines.extend([f"{pad}{'ROOT' if j == 0 else 'JOINT'} {prefix}{MIXAMO[SMPLX_BODY_JOINTS[j]]}", f"{pad}{{",
                      f"{pad}  OFFSET " + " ".join(f"{v:.9f}" for v in offsets[j]), f"{pad}  CHANNELS {chans}"])
        for c in CHILDREN[j]:
            block(c, depth + 1)
        if not CHILDREN[j]:
            lines.extend([f"{pad}  End Site", f"{pad}  {{", f"{pad}    OFFSET " + " ".join(f"{v:.9f}" for v in tips[j]),
                          f"{pad}  }}"])
        lines.append(f"{pad}}}")

    block(0, 0)
    motion = np.concatenate([root, euler_zyx[:, DFS].reshape(len(root), -1)], axis=1)
    lines += ["MOTION", f"Frames: {len(root)}", f"Frame Time: {frame_time}"]
    lines += [" ".join(f"{v:.9f}" for v in row) for row in motion]
    return "\n".join(lines) + "\n"


def synthetic_bvh(frames=4, scale=1.0, prefix="mixamorig:", seed=0, tpose_frame=False):
    """The canonical skeleton (times ``scale``), T-pose zero pose facing +z, smooth random motion."""
    rng = np.random.default_rng(seed)
    offsets = CANONICAL @ TO_BVH.T * scale
    euler = rng.normal(0, 10, (1, 22, 3)) + np.cumsum(rng.normal(0, 1.5, (frames, 22, 3)), axis=0)
    root = np.stack([np.zeros(frames), np.full(frames, 0.95), np.linspace(0, 0.2, frames)], 1) * scale
    if tpose_frame:
        euler[0] = 0.0
        euler[0, J["left_shoulder"], 2] = 80.0   # the calibration frame is far from frame 1
    return bvh_text(offsets, offsets / 2, euler, root, prefix)  # End Sites continue the leaf bones


def test_units_are_detected_and_canonical_lengths_make_them_agree(tmp_path):
    (tmp_path / "m.bvh").write_text(synthetic_bvh(scale=1.0))
    (tmp_path / "cm.bvh").write_text(synthetic_bvh(scale=100.0))
    m, cm = load_bvh(tmp_path / "m.bvh", CFG), load_bvh(tmp_path / "cm.bvh", CFG)
    assert (m.source["unit"], cm.source["unit"], m.source["joint_map"]) == ("m", "cm", "mixamo")
    np.testing.assert_allclose(m.positions, cm.positions, atol=1e-6)
    np.testing.assert_allclose(m.rotations, cm.rotations, atol=1e-9)
    assert m.positions[-1, 0, 0] - m.positions[0, 0, 0] == pytest.approx(0.2, abs=1e-6)  # +z of file = +x
    assert m.positions[0, 0, 2] == pytest.approx(0.95, abs=1e-6)                        # y of file = z


def test_without_canonical_shape_the_measured_lengths_are_kept():
    path = _cmu("02_01.bvh")
    measured = load_bvh(path, CFG.replace(canonical_shape=False))
    canonical = load_bvh(path, CFG)
    knee, hip = measured.index("left_knee"), measured.index("left_hip")
    def thigh(m):
        return np.linalg.norm(m.positions[0, knee] - m.positions[0, hip])
    assert thigh(measured) == pytest.approx(measured.source["measured_lengths"]["left_knee"], abs=1e-9)
    assert thigh(canonical) == pytest.approx(np.linalg.norm(CFG.canonical_offsets["left_knee"]), abs=1e-9)
    def bones(m):
        return np.linalg.norm(m.positions[0, 1:] - m.positions[0, list(SMPLX_BODY_PARENTS[1:])], axis=1)
    np.testing.assert_allclose(bones(measured), list(measured.source["measured_lengths"].values()), atol=1e-9)
    assert np.abs(bones(measured) - bones(canonical)).max() > 0.02  # this subject is not the canonical body


def test_zero_pose_is_identity_and_matches_the_canonical_rest(tmp_path):
    text = synthetic_bvh(frames=2).split("MOTION")[0] + "MOTION\nFrames: 1\nFrame Time: 0.01\n" + \
        " ".join(["0"] * 69) + "\n"
    (tmp_path / "rest.bvh").write_text(text)
    m = load_bvh(tmp_path / "rest.bvh", CFG)
    np.testing.assert_allclose(_matrices(m)[0], np.broadcast_to(np.eye(3), (22, 3, 3)), atol=1e-12)
    offsets = m.positions[0, 1:] - m.positions[0, list(SMPLX_BODY_PARENTS[1:])]
    np.testing.assert_allclose(offsets, [CFG.canonical_offsets[n] for n in SMPLX_BODY_JOINTS[1:]], atol=1e-9)


def test_a_zero_pose_that_is_not_a_t_pose_gives_the_same_motion(tmp_path):
    """LAFAN1-style rigs: every joint's zero-pose frame turned by Q_j (a swing off its bone). Re-expressing
    the same motion (offsets Q_p(c)ᵀ·o_c, local rotations Q_pᵀ·r_j·Q_j) must give the same positions and
    the same canonical rotations: the rest corrections recover Q_j from the bones."""
    rng = np.random.default_rng(5)
    frames = 6
    offsets = CANONICAL @ TO_BVH.T
    tips = offsets / 2
    local = Rotation.from_rotvec(rng.normal(0, 0.3, (frames * 22, 3))).as_matrix().reshape(frames, 22, 3, 3)
    root = np.stack([np.zeros(frames), np.full(frames, 0.95), np.linspace(0, 0.3, frames)], 1)
    first_child = {j: CHILDREN[j][0] for j in range(22) if CHILDREN[j]}
    Q = np.empty((22, 3, 3))
    for j in range(22):
        bone = offsets[first_child[j]] if j in first_child else tips[j]
        axis = np.cross(bone, rng.normal(size=3))
        Q[j] = Rotation.from_rotvec(axis / np.linalg.norm(axis) * rng.uniform(0.3, 1.2)).as_matrix()
    parent_q = Q[[max(p, 0) for p in SMPLX_BODY_PARENTS]]
    parent_q[0] = np.eye(3)
    offsets2 = np.einsum("jba,jb->ja", parent_q, offsets)
    tips2 = np.einsum("jba,jb->ja", Q, tips)
    local2 = parent_q.transpose(0, 2, 1)[None] @ local @ Q[None]
    def euler(m):
        return Rotation.from_matrix(m.reshape(-1, 3, 3)).as_euler("ZYX", degrees=True).reshape(frames, 22, 3)
    (tmp_path / "tpose.bvh").write_text(bvh_text(offsets, tips, euler(local), root))
    (tmp_path / "odd.bvh").write_text(bvh_text(offsets2, tips2, euler(local2), root))
    a, b = load_bvh(tmp_path / "tpose.bvh", CFG), load_bvh(tmp_path / "odd.bvh", CFG)
    np.testing.assert_allclose(b.positions, a.positions, atol=1e-6)
    angle = (Rotation.from_quat(a.rotations.reshape(-1, 4), scalar_first=True).inv()
             * Rotation.from_quat(b.rotations.reshape(-1, 4), scalar_first=True)).magnitude()
    assert angle.max() < 1e-5


def test_calibration_frame_is_skipped(tmp_path):
    (tmp_path / "t.bvh").write_text(synthetic_bvh(frames=5, tpose_frame=True, seed=3))
    m = load_bvh(tmp_path / "t.bvh", CFG)
    assert m.source["calibration_frame_skipped"] is True and m.num_frames == 4


@pytest.mark.parametrize("edit, fragment", [
    (lambda t: t.replace("mixamorig:Hips", "Root"), "one of the maps"),
    (lambda t: t[: len(t) // 2], "truncated"),
    (lambda t: t[: t.rindex(" ")], "MOTION"),
    (lambda t: t.replace("Frame Time: 0.0333333", "Frame Time: 0"), "Frame Time"),
    (lambda t: t.replace("Frames: 4", "Frames: 0"), "Frames"),
    (lambda t: t.replace("Zrotation", "Qrotation", 1), "CHANNELS"),
    (lambda t: t.replace("HIERARCHY", "HIERARCHIE"), "HIERARCHY"),
    (lambda t: t.replace("OFFSET 0.000000000 0.000000000 0.000000000", "OFFSET 0 nan 0", 1), "finite"),
    (lambda t: t.replace("Frame Time: 0.0333333", "Frame Time: 1e300"), "frame rate"),
])
def test_bad_bvh_gives_the_clear_error(tmp_path, edit, fragment):
    path = tmp_path / "bad.bvh"
    path.write_text(edit(synthetic_bvh()))
    with pytest.raises(HumanInputError, match=fragment) as info:
        load_bvh(path, CFG)
    assert str(path) in str(info.value)


def test_unreadable_bvh(tmp_path):
    (tmp_path / "bin.bvh").write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(HumanInputError, match="readable text"):
        load_bvh(tmp_path / "bin.bvh", CFG)
    with pytest.raises(HumanInputError, match="no such file"):
        load_bvh(tmp_path / "absent.bvh", CFG)


@pytest.mark.parametrize("content", [bytes(range(256)) * 20, b"HIERARCHY\nROOT " + b"a" * 4000 + b"\n",
                                     b"HIERARCHY ROOT Hips { OFFSET 0 0 " + b"9" * 3000 + b"x }"])
def test_errors_about_large_inputs_stay_one_short_line(tmp_path, content):
    (tmp_path / "big.bvh").write_bytes(content)
    with pytest.raises(HumanInputError) as info:
        load_bvh(tmp_path / "big.bvh", CFG)
    message = str(info.value)
    assert "\n" not in message and len(message) <= 300 and "big.bvh: field '" in message


VALID = synthetic_bvh(frames=3)
TOKENS = VALID.split()


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(cut=st.integers(0, len(TOKENS)), swaps=st.lists(
    st.tuples(st.integers(0, len(TOKENS) - 1),
              st.sampled_from(["{", "}", "JOINT", "End", "Site", "OFFSET", "CHANNELS", "MOTION", "nan", "1e309",
                               "-7", "0", "99", "Xposition", "Frames:", "x"])), max_size=3))
def test_fuzzed_bvh_never_crashes(tmp_path, cut, swaps):
    tokens = TOKENS[:cut] if not swaps else list(TOKENS)
    for pos, word in swaps:
        tokens[pos % len(tokens)] = word
    path = tmp_path / "fuzz.bvh"
    path.write_text(" ".join(tokens))
    try:
        motion = load_bvh(path, CFG)
    except HumanInputError as exc:
        assert str(path) in str(exc)
    else:
        assert np.isfinite(motion.positions).all()


@pytest.mark.parametrize("frames, frame_time, tpose",
                         [(40, 1 / 120.0, False), (41, 1 / 100.0, True), (9, 1 / 24, False)])
def test_loading_at_a_rate_equals_loading_then_resampling(tmp_path, frames, frame_time, tpose):
    """FK runs only on the source frames the resampling reads: the same motion as FK on all, then resampling."""
    text = synthetic_bvh(frames=frames, seed=5, tpose_frame=tpose).replace("Frame Time: 0.0333333",
                                                                           f"Frame Time: {frame_time}")
    assert f"Frame Time: {frame_time}" in text
    (tmp_path / "r.bvh").write_text(text)
    direct, full = load_bvh(tmp_path / "r.bvh", CFG, fps=30.0), resample(load_bvh(tmp_path / "r.bvh", CFG), 30.0)
    assert direct.fps == full.fps == 30.0 and direct.source == full.source
    np.testing.assert_allclose(direct.positions, full.positions, atol=1e-12)
    np.testing.assert_allclose(direct.rotations, full.rotations, atol=1e-12)
