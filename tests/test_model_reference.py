"""The project's URDF against Galaxea's reference URDF: same links, joints, limits and FK."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin

from r1opt.kinematics import BODY_JOINTS, IK_COORDS, WHEEL_JOINTS


def _joints(path) -> dict[str, ET.Element]:
    return {j.get("name"): j for j in ET.parse(path).getroot().findall("joint")}


def _random_configurations(model: pin.Model, count: int, seed: int) -> list[np.ndarray]:
    """Uniform within limits for bounded joints; continuous joints at a uniform random angle."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        q = pin.neutral(model)
        for jid in range(1, model.njoints):
            joint = model.joints[jid]
            if joint.nq == 2:
                a = rng.uniform(-np.pi, np.pi)
                q[joint.idx_q : joint.idx_q + 2] = np.cos(a), np.sin(a)
            else:
                i = joint.idx_q
                q[i] = rng.uniform(model.lowerPositionLimit[i], model.upperPositionLimit[i])
        out.append(q)
    return out


def test_same_links_and_joints(cfg, reference_urdf):
    ours, ref = ET.parse(cfg.robot.urdf).getroot(), ET.parse(reference_urdf).getroot()
    assert {link.get("name") for link in ours.findall("link")} == {link.get("name") for link in ref.findall("link")}
    assert _joints(cfg.robot.urdf).keys() == _joints(reference_urdf).keys()


def test_limits_axes_and_origins_match_reference(cfg, reference_urdf):
    ours, ref = _joints(cfg.robot.urdf), _joints(reference_urdf)
    for name, r in ref.items():
        o = ours[name]
        assert o.get("type") == r.get("type"), name
        for end in ("parent", "child"):
            assert o.find(end).get("link") == r.find(end).get("link"), name
        for tag, attr in (("origin", "xyz"), ("origin", "rpy"), ("axis", "xyz")):
            if r.get("type") == "fixed" and tag == "axis":
                continue
            np.testing.assert_allclose([float(v) for v in o.find(tag).get(attr).split()],
                                       [float(v) for v in r.find(tag).get(attr).split()], atol=0,
                                       err_msg=f"{name} {tag}")
        if r.find("limit") is not None:
            for key in ("lower", "upper", "velocity", "effort"):
                assert float(o.find("limit").get(key)) == float(r.find("limit").get(key)), f"{name}.{key}"


def test_masses_and_inertias_match_reference(cfg, reference_urdf):
    def inertials(path):
        return {link.get("name"): link.find("inertial") for link in ET.parse(path).getroot().findall("link")}
    ours, ref = inertials(cfg.robot.urdf), inertials(reference_urdf)
    for name, r in ref.items():
        assert float(ours[name].find("mass").get("value")) == float(r.find("mass").get("value")), name
        for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
            assert float(ours[name].find("inertia").get(key)) == float(r.find("inertia").get(key)), f"{name}.{key}"


def test_fk_of_every_link_equals_reference(cfg, reference_urdf):
    ours, ref = pin.buildModelFromUrdf(str(cfg.robot.urdf)), pin.buildModelFromUrdf(str(reference_urdf))
    od, rd = ours.createData(), ref.createData()
    links = [f.name for f in ref.frames if f.type == pin.FrameType.BODY]
    assert len(links) == 46
    worst_pos = worst_rot = 0.0
    for q_ref in _random_configurations(ref, 120, seed=1):
        q = pin.neutral(ours)
        for jid in range(1, ref.njoints):  # map by joint name
            j_ours = ours.joints[ours.getJointId(ref.names[jid])]
            j_ref = ref.joints[jid]
            q[j_ours.idx_q : j_ours.idx_q + j_ours.nq] = q_ref[j_ref.idx_q : j_ref.idx_q + j_ref.nq]
        pin.framesForwardKinematics(ours, od, q)
        pin.framesForwardKinematics(ref, rd, q_ref)
        for link in links:
            a = od.oMf[ours.getFrameId(link, pin.FrameType.BODY)]
            b = rd.oMf[ref.getFrameId(link, pin.FrameType.BODY)]
            worst_pos = max(worst_pos, np.linalg.norm(a.translation - b.translation))
            worst_rot = max(worst_rot, np.linalg.norm(pin.log3(a.rotation.T @ b.rotation)))
    assert worst_pos < 1e-6 and worst_rot < 1e-6, (worst_pos, worst_rot)


def test_ik_model_joint_order_and_limits(ik_robot, reference_urdf):
    assert ik_robot.nq == ik_robot.nv == 21
    assert ik_robot.coordinate_names == IK_COORDS
    ref = _joints(reference_urdf)
    lower, upper = ik_robot.position_limits()
    vmax = ik_robot.velocity_limits()
    for i, name in enumerate(BODY_JOINTS, start=3):
        limit = ref[name].find("limit")
        assert (lower[i], upper[i], vmax[i]) == tuple(float(limit.get(key)) for key in ("lower", "upper", "velocity"))
    assert np.all(np.isinf(lower[:3])) and np.all(np.isinf(vmax[:3]))


def test_full_model_has_wheels(full_robot):
    assert full_robot.nv == 27 and full_robot.nq == 30
    assert set(WHEEL_JOINTS) <= set(full_robot.coordinate_names)
    assert full_robot.coordinate_names[:3] == ("x", "y", "yaw")
