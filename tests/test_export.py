"""``python -m r1opt.export``: GMR pickle, BeyondMimic CSV and mjlab npz carry the file's base pose and joints."""

from __future__ import annotations

import pickle

import mujoco
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from r1opt.eval.__main__ import main as eval_main
from r1opt.eval.metrics import LinkTrajectories, register_planar
from r1opt.export import CSV_JOINTS, load_export_input, mjcf_orders
from r1opt.export.__main__ import main as export_main
from r1opt.io import ContractError, RawMotion, RawTargets, load_raw, save_raw, save_reference
from r1opt.io.gmr import GMR_KEYS, GMR_R1PRO_QPOS
from r1opt.kinematics import ACTIVE_JOINTS, GRIPPER_JOINTS
from r1opt.planner import plan_reference

FPS = 30.0


def _raw(frames: int = 40) -> RawMotion:
    """A base that turns through ±π (yaw 0 → 4 rad) and moving body joints, with targets."""
    rng = np.random.default_rng(3)
    t = np.arange(frames) / FPS
    base = np.c_[0.3 * t, -0.2 * t, 4.0 * t / t[-1]]
    joints = 0.3 * np.sin(np.outer(t, np.arange(1, 19)))
    links = ("torso_link4", *(f"{side}_arm_link{k}" for side in ("left", "right") for k in (2, 4, 7)))
    poses = rng.normal(size=(frames, len(links), 7))
    poses[..., 3:] /= np.linalg.norm(poses[..., 3:], axis=-1, keepdims=True)
    targets = RawTargets(links, poses)
    return RawMotion(FPS, base, joints, {"dataset": "synthetic"}, {}, targets)


@pytest.fixture(scope="module")
def files(tmp_path_factory, cfg, full_robot):
    folder = tmp_path_factory.mktemp("export")
    raw = _raw()
    save_raw(folder / "clip.pkl", raw)
    save_reference(folder / "ref.npz", plan_reference(raw, cfg, robot=full_robot))
    return folder


def _export(src, fmt, out) -> None:
    assert export_main([str(src), "--format", fmt, "-o", str(out)]) == 0


@pytest.mark.parametrize("name", ["clip.pkl", "ref.npz"])
def test_gmr_pickle_round_trips_base_and_joints(files, tmp_path, name):
    motion = load_export_input(files / name)
    _export(files / name, "gmr", tmp_path / "gmr.pkl")
    data = pickle.loads((tmp_path / "gmr.pkl").read_bytes())  # plain pickle + numpy, as GMR's scripts read it
    assert tuple(data) == GMR_KEYS and data["fps"] == FPS
    T = len(motion.base_pose)
    assert data["root_pos"].shape == (T, 3) and data["root_rot"].shape == (T, 4) and data["dof_pos"].shape == (T, 20)
    back = load_raw(tmp_path / "gmr.pkl")
    np.testing.assert_allclose(back.base_pose, motion.base_pose, rtol=0, atol=1e-9)
    np.testing.assert_allclose(back.joint_pos, motion.body_pos, rtol=0, atol=1e-9)
    # GMR's own reading: qpos = root_pos | root_rot back to qpos order | dof_pos, named by its model's joints
    qpos = np.hstack([data["root_pos"], data["root_rot"][:, [3, 0, 1, 2]], data["dof_pos"]])
    column = dict(zip(GMR_R1PRO_QPOS, qpos.T))
    np.testing.assert_allclose(column["base_yaw"], motion.base_pose[:, 2], atol=1e-12)
    for k, name_ in enumerate(ACTIVE_JOINTS):
        np.testing.assert_allclose(column[name_], motion.joint_pos[:, k], atol=1e-12, err_msg=name_)


def test_gmr_joint_order_is_the_r1pro_tree_with_a_planar_base(cfg):
    """GMR's r1_pro.xml: our robot with slide x, slide y, hinge yaw on base_link and no grippers; MuJoCo orders
    its qpos depth-first, which must be GMR_R1PRO_QPOS."""
    spec = mujoco.MjSpec.from_file(str(cfg.robot.mjcf))
    for joint in list(spec.joints):
        if joint.name in GRIPPER_JOINTS or joint.type == mujoco.mjtJoint.mjJNT_FREE:
            spec.delete(joint)
    for actuator in list(spec.actuators):
        if actuator.target in GRIPPER_JOINTS:
            spec.delete(actuator)
    base = spec.body("base_link")  # its only joint was the free one
    for name, kind, axis in (("base_x", mujoco.mjtJoint.mjJNT_SLIDE, [1, 0, 0]),
                             ("base_y", mujoco.mjtJoint.mjJNT_SLIDE, [0, 1, 0]),
                             ("base_yaw", mujoco.mjtJoint.mjJNT_HINGE, [0, 0, 1])):
        base.add_joint(name=name, type=kind, axis=axis)
    model = spec.compile()
    order = sorted((model.joint(i).qposadr[0], model.joint(i).name) for i in range(model.njnt))
    assert tuple(name for _, name in order) == GMR_R1PRO_QPOS


def test_gmr_pickle_of_another_robot_is_a_clear_error(tmp_path):
    T = 5
    g1 = {"fps": 30, "root_pos": np.zeros((T, 3)), "root_rot": np.tile([0, 0, 0, 1.0], (T, 1)),
          "dof_pos": np.zeros((T, 29)), "local_body_pos": None, "link_body_list": None}
    (tmp_path / "g1.pkl").write_bytes(pickle.dumps(g1))
    expected = r"g1.pkl: key .dof_pos.: expected .* shape \(5, 20\) \(GMR.s galaxea_r1pro model: steer_motor_joint3"
    with pytest.raises(ContractError, match=expected + r".*got float64 \(5, 29\)"):
        load_raw(tmp_path / "g1.pkl")
    (tmp_path / "nofps.pkl").write_bytes(pickle.dumps(dict(g1, fps=-1.0, dof_pos=np.zeros((T, 20)))))
    with pytest.raises(ContractError, match="key 'fps'"):
        load_raw(tmp_path / "nofps.pkl")


@pytest.mark.parametrize("name", ["clip.pkl", "ref.npz"])
def test_beyondmimic_csv_reads_back_as_csv_to_npz_reads_it(files, tmp_path, name):
    motion = load_export_input(files / name)
    _export(files / name, "beyondmimic", tmp_path / "m.csv")
    rows = np.loadtxt(tmp_path / "m.csv", delimiter=",")  # what csv_to_npz.py does
    assert rows.shape == (len(motion.base_pose), 7 + len(CSV_JOINTS))
    np.testing.assert_allclose(rows[:, :2], motion.base_pose[:, :2], rtol=0, atol=1e-9)
    assert np.all(rows[:, 2] == 0.0)
    quat = rows[:, 3:7]
    np.testing.assert_allclose(np.linalg.norm(quat, axis=1), 1.0, atol=1e-12)
    assert np.all(quat[:, :2] == 0.0) and np.all(np.sum(quat[1:] * quat[:-1], axis=1) > 0)  # yaw only, no sign flip
    yaw = np.unwrap(2 * np.arctan2(quat[:, 2], quat[:, 3]))
    np.testing.assert_allclose(yaw, motion.base_pose[:, 2], rtol=0, atol=1e-9)
    np.testing.assert_allclose(rows[:, 7:], motion.joint_pos, rtol=0, atol=1e-9)


def test_mjlab_npz_is_in_the_mjcf_orders_and_reproduces_the_bodies(files, tmp_path, cfg):
    _export(files / "ref.npz", "mjlab", tmp_path / "m.npz")
    data = dict(np.load(tmp_path / "m.npz"))  # mjlab's MotionLoader: np.load without pickles
    joints, bodies = mjcf_orders(cfg.robot.mjcf)
    assert tuple(data["joint_names"]) == joints and tuple(data["body_names"]) == bodies
    assert len(joints) == 28 and len(bodies) == 46
    model = mujoco.MjModel.from_xml_path(str(cfg.robot.mjcf))
    mj = mujoco.MjData(model)
    ref = load_export_input(files / "ref.npz").reference
    for t in (0, len(data["joint_pos"]) // 2, len(data["joint_pos"]) - 1):
        mj.qpos[:3], mj.qpos[3:7] = data["body_pos_w"][t, 0], data["body_quat_w"][t, 0]  # the root body
        for k, name in enumerate(joints):
            mj.qpos[model.joint(name).qposadr[0]] = data["joint_pos"][t, k]
        mujoco.mj_kinematics(model, mj)
        np.testing.assert_allclose(mj.xpos[1:], data["body_pos_w"][t], atol=1e-9)
        np.testing.assert_allclose(np.abs(np.sum(mj.xquat[1:] * data["body_quat_w"][t], axis=1)), 1.0, atol=1e-9)
    for k, name in enumerate(joints):
        expected = ref.joint_vel[:, ACTIVE_JOINTS.index(name)] if name in ACTIVE_JOINTS else 0.0
        np.testing.assert_allclose(data["joint_vel"][:, k], expected, atol=1e-12, err_msg=name)


def test_mjlab_needs_a_reference(files, tmp_path, capsys):
    assert export_main([str(files / "clip.pkl"), "--format", "mjlab", "-o", str(tmp_path / "m.npz")]) == 2
    assert "needs a reference .npz" in capsys.readouterr().err and not (tmp_path / "m.npz").exists()


def test_eval_scores_a_gmr_pickle_against_our_targets(files, tmp_path, capsys):
    _export(files / "clip.pkl", "gmr", tmp_path / "gmr.pkl")
    assert eval_main([str(tmp_path / "gmr.pkl"), "--targets", str(files / "clip.pkl"), "-o", str(tmp_path)]) == 0
    ours = eval_main([str(files / "clip.pkl"), "-o", str(tmp_path / "ours")])
    assert ours == 0
    capsys.readouterr()
    assert (tmp_path / "metrics.csv").read_text().splitlines()[1].split(",")[1:] == \
        (tmp_path / "ours" / "metrics.csv").read_text().splitlines()[1].split(",")[1:]
    assert eval_main([str(tmp_path / "gmr.pkl")]) == 2  # no targets of its own
    assert eval_main([str(tmp_path / "gmr.pkl"), "--targets", str(files / "clip.pkl"), "--targets-start", "1"]) == 2
    assert "frames 1..40" in capsys.readouterr().err


def test_planar_registration_undoes_a_world_offset():
    """Another tool's world frame differs by a yaw and a floor shift: --register recovers the targets exactly."""
    rng = np.random.default_rng(5)
    T, L = 6, 4
    target_pos = rng.normal(size=(T, L, 3))
    target_rot = Rotation.random(T * L, random_state=1).as_matrix().reshape(T, L, 3, 3)
    world = Rotation.from_rotvec([0, 0, 0.7])
    moved_pos = (target_pos - [1.5, -0.4, 0.0]) @ world.as_matrix()  # R⁻¹ (p − t)
    moved_rot = world.inv().as_matrix() @ target_rot
    traj = LinkTrajectories(tuple(f"l{k}" for k in range(L)), moved_pos, moved_rot, target_pos, target_rot)
    back = register_planar(traj)
    np.testing.assert_allclose(back.robot_pos, target_pos, atol=1e-12)
    np.testing.assert_allclose(back.robot_rot, target_rot, atol=1e-12)
