"""AMASS SMPL-X / SMPL-H path on a small synthetic body model with the real array layout (made here)."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from scipy.spatial.transform import Rotation

from r1opt.config import load_config
from r1opt.human import BODY_MODEL_ENV, SMPLX_BODY_JOINTS, HumanInputError, load_amass, load_motion
from r1opt.human.skeleton import SMPLX_BODY_PARENTS
from r1opt.human.smplx import SMPL_TO_CANONICAL

J = {n: i for i, n in enumerate(SMPLX_BODY_JOINTS)}
CFG = load_config().human
B = 16


def _parents(num_joints):
    """SMPL-X body tree, then hand/face joints hanging off the wrists (their layout does not matter here)."""
    return list(SMPLX_BODY_PARENTS) + [20 + (k % 2) for k in range(num_joints - 22)]


def make_body_model(path, num_joints=55, seed=0):
    """A body model .npz with the SMPL-X array layout: 3 vertices per joint, J_regressor averaging them."""
    rng = np.random.default_rng(seed)
    canonical = np.array([[0.0, 0.0, 0.0]] + [CFG.canonical_offsets[n] for n in SMPLX_BODY_JOINTS[1:]])
    offsets = canonical @ SMPL_TO_CANONICAL  # canonical (fwd, left, up) -> SMPL frame (left, up, fwd)
    parents = _parents(num_joints)
    joints = np.zeros((num_joints, 3))
    joints[0] = [0.0, -0.35, 0.02]
    for j in range(1, num_joints):
        joints[j] = joints[parents[j]] + (offsets[j] if j < 22 else rng.normal(0, 0.03, 3))
    V = 3 * num_joints
    v_template = np.repeat(joints, 3, axis=0) + rng.normal(0, 0.01, (V, 3))
    regressor = np.kron(np.eye(num_joints), np.full((1, 3), 1 / 3))
    shapedirs = rng.normal(0, 0.01, (V, 3, B))
    kintree = np.array([[2**32 - 1] + parents[1:], list(range(num_joints))], dtype=np.uint32)
    np.savez(path, v_template=v_template, shapedirs=shapedirs, J_regressor=regressor, kintree_table=kintree,
             f=np.zeros((1, 3), dtype=np.int32))
    return path


def make_clip(path, T=12, seed=1, width=165, split_keys=False, betas=None):
    rng = np.random.default_rng(seed)
    poses = rng.normal(0, 0.4, (T, width))
    trans = np.cumsum(rng.normal(0, 0.01, (T, 3)), axis=0)
    data = {"trans": trans, "betas": rng.normal(0, 1, 16) if betas is None else betas,
            "gender": np.str_("neutral")}
    if split_keys:
        data.update(root_orient=poses[:, :3], pose_body=poses[:, 3:66], pose_hand=poses[:, 75:],
                    mocap_frame_rate=np.float64(120.0))
    else:
        data.update(poses=poses, **({"mocap_frame_rate": np.float64(120.0)} if width == 165 else
                                    {"mocap_framerate": np.float64(120.0)}))
    np.savez(path, **data)
    return path, poses, trans


@pytest.fixture
def model(tmp_path):
    return make_body_model(tmp_path / "SMPLX_NEUTRAL.npz")


def _reference_fk(model_path, poses, trans, beta):
    """Independent per-frame 4x4 chain over the model arrays, as SMPL-X computes joints."""
    m = np.load(model_path)
    rest = m["J_regressor"] @ (m["v_template"] + m["shapedirs"][:, :, :len(beta)] @ beta)
    parents = m["kintree_table"][0].astype(np.int64)
    out_p = np.zeros((len(poses), 22, 3))
    out_r = np.zeros((len(poses), 22, 3, 3))
    for t in range(len(poses)):
        G = []
        for j in range(22):
            A = np.eye(4)
            A[:3, :3] = Rotation.from_rotvec(poses[t, 3 * j:3 * j + 3]).as_matrix()
            A[:3, 3] = rest[j] - (rest[parents[j]] if j else 0)
            G.append(A if j == 0 else G[parents[j]] @ A)
            out_p[t, j] = G[j][:3, 3] + trans[t]
            out_r[t, j] = G[j][:3, :3]
    return out_p, out_r


def _matrices(motion):
    return Rotation.from_quat(motion.rotations.reshape(-1, 4), scalar_first=True).as_matrix().reshape(
        motion.num_frames, 22, 3, 3)


@pytest.mark.parametrize("split_keys", [False, True])
def test_fk_equals_an_independent_reference(tmp_path, model, split_keys):
    clip, poses, trans = make_clip(tmp_path / "walk_stageii.npz", split_keys=split_keys)
    motion = load_amass(clip, CFG, body_model=model)
    ref_p, ref_r = _reference_fk(model, poses, trans, np.array(CFG.canonical_beta))
    np.testing.assert_allclose(motion.positions, ref_p, atol=1e-10)
    np.testing.assert_allclose(_matrices(motion), ref_r @ SMPL_TO_CANONICAL.T, atol=1e-10)
    assert motion.fps == 120.0 and motion.joint_names == SMPLX_BODY_JOINTS
    assert motion.source["format"] == "amass-smplx" and len(motion.source["betas"]) == 16


def test_zero_pose_standing_upright_is_identity_everywhere(tmp_path, model):
    poses = np.zeros((2, 165))
    poses[:, :3] = Rotation.from_matrix(SMPL_TO_CANONICAL).as_rotvec()  # upright, facing +x
    np.savez(tmp_path / "zero.npz", poses=poses, trans=np.zeros((2, 3)), betas=np.zeros(16),
             mocap_frame_rate=np.float64(30.0))
    motion = load_amass(tmp_path / "zero.npz", CFG, body_model=model)
    np.testing.assert_allclose(_matrices(motion), np.broadcast_to(np.eye(3), (2, 22, 3, 3)), atol=1e-12)
    p = motion.positions[0]
    assert p[J["left_hip"], 1] > p[J["pelvis"], 1] > p[J["right_hip"], 1]     # left = +y
    assert p[J["head"], 2] > p[J["neck"], 2] > p[J["pelvis"], 2]              # z up
    assert p[J["left_foot"], 0] > p[J["left_ankle"], 0]                       # toes forward (+x)


def test_canonical_shape_ignores_the_clip_betas_but_follows_beta_can(tmp_path, model):
    a = load_amass(make_clip(tmp_path / "a.npz", betas=np.zeros(16))[0], CFG, body_model=model)
    b = load_amass(make_clip(tmp_path / "b.npz", betas=np.full(16, 2.0))[0], CFG, body_model=model)
    np.testing.assert_allclose(a.positions, b.positions, atol=1e-12)
    assert b.source["betas"] == [2.0] * 16
    bent = CFG.replace(canonical_beta=[3.0] + [0.0] * 9)
    c = load_amass(tmp_path / "a.npz", bent, body_model=model)
    def bone(m):
        return np.linalg.norm(m.positions[0, J["left_knee"]] - m.positions[0, J["left_hip"]])
    assert abs(bone(c) - bone(a)) > 1e-4


def test_without_canonical_shape_the_clip_betas_shape_the_skeleton(tmp_path, model):
    own = CFG.replace(canonical_shape=False)
    a = load_amass(make_clip(tmp_path / "a.npz", betas=np.zeros(16))[0], own, body_model=model)
    b = load_amass(make_clip(tmp_path / "b.npz", betas=np.full(16, 2.0))[0], own, body_model=model)
    def bone(m):
        return np.linalg.norm(m.positions[0, J["left_knee"]] - m.positions[0, J["left_hip"]])
    assert abs(bone(a) - bone(b)) > 1e-4
    canonical = load_amass(tmp_path / "a.npz", CFG, body_model=model)  # β = 0 = β_can: the same skeleton
    np.testing.assert_allclose(a.positions, canonical.positions, atol=1e-12)


def test_smplh_clip_needs_an_smplh_model(tmp_path, model):
    clip = make_clip(tmp_path / "legacy_poses.npz", width=156)[0]
    with pytest.raises(HumanInputError, match="J_regressor.*52 joints"):
        load_amass(clip, CFG, body_model=model)
    smplh = make_body_model(tmp_path / "smplh.npz", num_joints=52)
    motion = load_amass(clip, CFG, body_model=smplh)
    assert motion.source["format"] == "amass-smplh" and motion.fps == 120.0


def test_body_model_from_the_environment_and_load_motion(tmp_path, model, monkeypatch):
    clip = make_clip(tmp_path / "clip.npz", T=13)[0]
    monkeypatch.delenv(BODY_MODEL_ENV, raising=False)
    with pytest.raises(HumanInputError, match="--body-model"):
        load_motion(clip, CFG)
    monkeypatch.setenv(BODY_MODEL_ENV, str(model))
    motion = load_motion(clip, CFG)  # 13 frames at 120 Hz = 0.1 s -> 4 frames at 30 Hz, centred
    assert motion.num_frames == 4 and motion.fps == 30.0
    np.testing.assert_allclose(motion.positions[0, 0], 0.0, atol=1e-12)


@pytest.mark.parametrize("name, data, fragment", [
    ("x_stagei.npz", {"betas": np.zeros(16)}, "stage-I"),
    ("a.npz", {"poses": np.zeros((3, 165))}, "'trans': expected present"),
    ("a.npz", {"trans": np.zeros((3, 3)), "mocap_frame_rate": np.float64(30)}, "'poses'"),
    ("a.npz", {"trans": np.zeros((3, 3)), "poses": np.zeros((3, 100)), "mocap_frame_rate": np.float64(30)},
     "'poses'"),
    ("a.npz", {"trans": np.zeros((3, 3)), "poses": np.zeros((3, 165))}, "mocap_frame_rate"),
    ("a.npz", {"trans": np.zeros((3, 3)), "poses": np.zeros((3, 165)), "mocap_frame_rate": np.float64(0)},
     "a frame rate in"),
    ("a.npz", {"trans": np.zeros((0, 3)), "poses": np.zeros((0, 165)), "mocap_frame_rate": np.float64(30)},
     "'trans': expected at least one frame"),
    ("a.npz", {"trans": np.full((3, 3), np.nan), "poses": np.zeros((3, 165)),
               "mocap_frame_rate": np.float64(30)}, "'trans': expected finite"),
])
def test_bad_clips_name_file_and_field(tmp_path, model, name, data, fragment):
    np.savez(tmp_path / name, **data)
    with pytest.raises(HumanInputError, match=fragment) as info:
        load_amass(tmp_path / name, CFG, body_model=model)
    assert str(tmp_path / name) in str(info.value)


def test_bad_body_model_is_refused(tmp_path):
    path = make_body_model(tmp_path / "m.npz")
    m = dict(np.load(path))
    m["kintree_table"] = m["kintree_table"][:, ::-1].copy()
    np.savez(tmp_path / "bad.npz", **m)
    clip = make_clip(tmp_path / "c.npz")[0]
    with pytest.raises(HumanInputError, match="bad.npz: field 'kintree_table'"):
        load_amass(clip, CFG, body_model=tmp_path / "bad.npz")
    del m["shapedirs"]
    np.savez(tmp_path / "bad2.npz", **m)
    with pytest.raises(HumanInputError, match="'shapedirs': expected present"):
        load_amass(clip, CFG, body_model=tmp_path / "bad2.npz")


_KEYS = ["trans", "poses", "root_orient", "pose_body", "betas", "gender", "mocap_frame_rate", "mocap_framerate"]
_ARRAYS = hnp.arrays(
    dtype=st.sampled_from([np.float64, np.float32, np.int32, np.bool_, np.dtype("<U3")]),
    shape=st.sampled_from([(), (0,), (3,), (3, 3), (3, 63), (3, 156), (3, 165), (2, 165), (3, 3, 1)]))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(content=st.dictionaries(st.sampled_from(_KEYS), _ARRAYS, max_size=6))
def test_fuzzed_amass_files_give_the_clear_error(tmp_path, content):
    """Random keys, dtypes and shapes: a motion or HumanInputError, never another exception."""
    model = make_body_model(tmp_path / "model.npz")
    path = tmp_path / "fuzz.npz"
    np.savez(path, **content)
    try:
        motion = load_amass(path, CFG, body_model=model)
    except HumanInputError as exc:
        assert str(tmp_path) in str(exc)
    else:
        assert np.isfinite(motion.positions).all()
