"""The MJCF against the URDF (MuJoCo vs Pinocchio), its mass, actuators, contacts and rest stability."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
import tomllib
from scipy.spatial.transform import Rotation

from r1opt.kinematics import BODY_JOINTS, ROLL_JOINTS, STEER_JOINTS
from r1opt.kinematics.mujoco_model import MESH_GROUP, load_mujoco_model
from tests.conftest import SHARED

REFERENCE_MASS = 93.27  # kg, the reference URDF's total (93.2657)


@pytest.fixture(scope="module")
def sim(cfg):
    return load_mujoco_model(cfg.robot.mjcf)


def _set_qpos(model, data, base_pose, joints: dict[str, float]):
    data.qpos[:] = model.qpos0
    x, y, yaw = base_pose
    data.qpos[:3] = x, y, 0.0
    data.qpos[3:7] = np.roll(Rotation.from_euler("z", yaw).as_quat(), 1)  # wxyz
    for name, value in joints.items():
        data.qpos[model.joint(name).qposadr[0]] = value


def test_mujoco_and_pinocchio_agree_on_every_body(sim, full_robot):
    data = mujoco.MjData(sim)
    rng = np.random.default_rng(7)
    lower, upper = full_robot.position_limits()
    body_lo = [lower[full_robot.joint_q_index(n)] for n in BODY_JOINTS]
    body_hi = [upper[full_robot.joint_q_index(n)] for n in BODY_JOINTS]
    bodies = [sim.body(b).name for b in range(1, sim.nbody)]
    assert len(bodies) == 46
    worst = 0.0
    for _ in range(100):
        base, body = rng.uniform(-3, 3, 3), rng.uniform(body_lo, body_hi)
        steer, roll = rng.uniform(-3, 3, 3), rng.uniform(-3, 3, 3)
        full_robot.update(full_robot.configuration(base, body, steer, roll))
        _set_qpos(sim, data, base, dict(zip(BODY_JOINTS + STEER_JOINTS + ROLL_JOINTS, np.r_[body, steer, roll])))
        mujoco.mj_kinematics(sim, data)
        for b, name in enumerate(bodies, start=1):
            M = full_robot.frame_placement(name)
            worst = max(worst, np.abs(M.translation - data.xpos[b]).max(),
                        np.abs(M.rotation - data.xmat[b].reshape(3, 3)).max())
    assert worst < 1e-6, worst


def test_total_mass_matches_reference(sim, ik_robot):
    assert float(np.sum(sim.body_mass)) == pytest.approx(REFERENCE_MASS, rel=1e-3)
    assert ik_robot.total_mass == pytest.approx(REFERENCE_MASS, rel=1e-3)
    assert float(np.sum(sim.body_mass)) == pytest.approx(ik_robot.total_mass, abs=1e-9)


def test_actuators_and_force_limits(sim, cfg):
    names = [sim.actuator(i).name for i in range(sim.nu)]
    assert set(BODY_JOINTS + STEER_JOINTS + ROLL_JOINTS) <= set(names)
    for name in STEER_JOINTS:
        assert sim.actuator(name).gainprm[0] > 0 and sim.actuator(name).biasprm[1] < 0  # position servo
        np.testing.assert_allclose(sim.actuator(name).forcerange, [-50, 50])
    for name in ROLL_JOINTS:
        assert sim.actuator(name).biasprm[1] == 0 and sim.actuator(name).biasprm[2] < 0  # velocity servo
    np.testing.assert_allclose(sim.actuator("torso_joint1").forcerange, [-100, 100])
    np.testing.assert_allclose(sim.actuator("left_arm_joint1").forcerange, [-55, 55])
    np.testing.assert_allclose(sim.actuator("right_arm_joint7").forcerange, [-18, 18])
    np.testing.assert_allclose(sim.actuator("left_arm_joint4").ctrlrange, [-2.0944, 0.3491])


def test_wheels_are_cylinders_of_the_wheel_radius(sim, ik_robot):
    for i in range(1, 4):
        geom = sim.geom(f"wheel_motor_link{i}_collision")
        assert geom.type[0] == mujoco.mjtGeom.mjGEOM_CYLINDER
        assert geom.size[0] == pytest.approx(ik_robot.wheel_radius)


def test_rest_pose_touches_the_floor_with_wheels_only(sim):
    data = mujoco.MjData(sim)
    mujoco.mj_forward(sim, data)
    touching = {frozenset((sim.geom(c.geom1).name, sim.geom(c.geom2).name)) for c in data.contact[: data.ncon]}
    assert touching == {frozenset(("floor", f"wheel_motor_link{i}_collision")) for i in range(1, 4)}


def test_self_collision_pairs_fire_only_among_declared_pairs(sim):
    declared = {frozenset((sim.geom(int(sim.pair_geom1[i])).name, sim.geom(int(sim.pair_geom2[i])).name))
                for i in range(sim.npair)}
    data = mujoco.MjData(sim)
    rng = np.random.default_rng(8)
    arm = [sim.joint(n) for n in BODY_JOINTS[4:]]
    fired = set()
    for _ in range(300):
        data.qpos[:] = sim.qpos0
        for j in arm:
            data.qpos[j.qposadr[0]] = rng.uniform(*j.range)
        mujoco.mj_forward(sim, data)
        for c in data.contact[: data.ncon]:
            pair = frozenset((sim.geom(c.geom1).name, sim.geom(c.geom2).name))
            if "floor" not in " ".join(pair):
                assert pair in declared, pair
                fired.add(pair)
    assert len(fired) >= 3  # arms do reach the torso and each other in random poses


def test_standing_still_is_stable(sim):
    """Holding every servo at q = 0 for 1 s, the robot stays put and upright on its wheels."""
    data = mujoco.MjData(sim)
    data.ctrl[:] = 0.0
    for _ in range(int(1.0 / sim.opt.timestep)):
        mujoco.mj_step(sim, data)
    assert np.linalg.norm(data.qpos[:2]) < 0.01
    assert abs(data.qpos[2]) < 0.01
    up = Rotation.from_quat(np.roll(data.qpos[3:7], -1)).apply([0, 0, 1])
    assert up[2] > np.cos(np.radians(1.0))


def test_official_meshes_are_visual_only(cfg, sim):
    mesh_dir = SHARED / "models" / "r1pro" / "meshes"
    if not mesh_dir.is_dir():
        pytest.skip(f"official meshes not found at {mesh_dir} (../shared is absent)")
    dressed = load_mujoco_model(cfg.robot.mjcf, mesh_dir)
    assert dressed.nmesh >= 30
    mesh_geoms = [i for i in range(dressed.ngeom) if dressed.geom_type[i] == mujoco.mjtGeom.mjGEOM_MESH]
    assert all(dressed.geom_group[i] == MESH_GROUP and dressed.geom_contype[i] == 0 and dressed.geom_conaffinity[i] == 0
               for i in mesh_geoms)
    assert float(np.sum(dressed.body_mass)) == pytest.approx(float(np.sum(sim.body_mass)), abs=1e-9)


def test_missing_mesh_dir_is_a_clear_error(cfg, tmp_path):
    with pytest.raises(FileNotFoundError, match="mesh folder"):
        load_mujoco_model(cfg.robot.mjcf, tmp_path / "nope")
    with pytest.raises(FileNotFoundError, match="no <link>.STL mesh"):
        load_mujoco_model(cfg.robot.mjcf, tmp_path)


def test_bundled_render_meshes_are_the_default_and_fit_their_links(cfg, sim):
    """robot.mesh_dir defaults to models/r1pro/meshes: every link but base_link gets a visual-only mesh, and
    its vertices in the link frame span the bounding box of the official mesh (facts.toml) within 4 mm."""
    assert cfg.robot.mesh_dir == cfg.robot.mjcf.parent / "meshes"
    dressed = load_mujoco_model(cfg.robot.mjcf, cfg.robot.mesh_dir)
    meshes = [i for i in range(dressed.ngeom) if dressed.geom_type[i] == mujoco.mjtGeom.mjGEOM_MESH]
    assert len(meshes) == 32 and all(dressed.geom_contype[i] == 0 for i in meshes)
    assert float(np.sum(dressed.body_mass)) == pytest.approx(float(np.sum(sim.body_mass)), abs=1e-9)
    facts = {link["name"]: link for link in tomllib.loads((cfg.robot.mjcf.parent / "facts.toml").read_text())["link"]}
    data = mujoco.MjData(dressed)
    mujoco.mj_kinematics(dressed, data)
    for i in meshes:
        body, mesh = dressed.geom_bodyid[i], dressed.geom_dataid[i]
        start, count = dressed.mesh_vertadr[mesh], dressed.mesh_vertnum[mesh]
        world = data.geom_xpos[i] + dressed.mesh_vert[start:start + count] @ data.geom_xmat[i].reshape(3, 3).T
        local = (world - data.xpos[body]) @ data.xmat[body].reshape(3, 3)
        link = facts[dressed.body(body).name]
        np.testing.assert_allclose(local.min(axis=0), link["mesh_bbox_min"], atol=4e-3, err_msg=link["name"])
        np.testing.assert_allclose(local.max(axis=0), link["mesh_bbox_max"], atol=4e-3, err_msg=link["name"])
