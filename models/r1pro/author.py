"""Author the project's own R1 Pro model from ``facts.toml`` and ``sim.toml``.

Writes, next to this file:

* ``r1pro.urdf`` — kinematics, limits, masses and inertias of the reference robot with primitive
  geometry (boxes at each reference mesh's bounding box, cylinders of the wheel radius for wheels);
* ``r1pro.xml`` — the MJCF for MuJoCo from the same facts at full precision (a test checks MuJoCo and
  Pinocchio agree to 1e-6), with a floor, a free base, actuators, wheel–floor friction and the
  self-collision pairs of ``sim.toml``;
* ``meshes/<link>.STL`` + ``meshes/NOTICE`` — render meshes: decimated copies of Galaxea's Apache-2.0 meshes
  (``../shared/models/r1pro/meshes``, or ``--mesh-source DIR``). Quadric edge-collapse decimation
  (fast-simplification, through trimesh) to a total of :data:`MESH_FACE_BUDGET` triangles shared by the links
  in proportion to their surface area (at least :data:`MESH_MIN_FACES` each). They are visual only: the
  primitives above stay the collision model. Needs the ``author`` extra (``pip install -e .[author]``).

Run ``python models/r1pro/author.py`` after editing either TOML file; ``tests/test_model_files.py``
fails when the committed files are not what this script writes.
"""

from __future__ import annotations

import argparse
import math
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import tomllib
from scipy.spatial.transform import Rotation

HERE = Path(__file__).resolve().parent
#: Galaxea's meshes (GalaxeaManipSim, Apache-2.0) in the reference data beside the project
MESH_SOURCE = HERE.parents[2] / "shared" / "models" / "r1pro" / "meshes"
#: triangles of all render meshes together; 640x480 software (llvmpipe) renders stay above 60 frames/s
MESH_FACE_BUDGET = 20000
MESH_MIN_FACES = 100
#: fast-simplification's aggressiveness: its default 7 collapses thin parts (an arm link lost 5 cm of extent),
#: 3 keeps every link's extent within 2 mm of the official mesh at these counts
MESH_AGGRESSION = 3
MESH_NOTICE = """Render meshes of the Galaxea R1 Pro: modified copies of Galaxea's meshes.

Source: OpenGalaxea/GalaxeaManipSim, galaxea_sim/assets/r1_pro/meshes/ (binary STL),
Copyright 2025 Galaxea, licensed under the Apache License, Version 2.0 (the LICENSE file here).

Changes: every mesh was decimated by models/r1pro/author.py (quadric edge collapse, fast-simplification
through trimesh) to the triangle counts below; vertices and frames are otherwise as in the source.
base_link has no mesh here (the source's base_link.STL was not available): it renders as its primitive.

"""


def _vec(values) -> str:
    return " ".join(repr(float(v)) for v in values)


def _primitive(link: dict, wheel: dict) -> tuple[str, dict, str] | None:
    """Geometry of one link: (URDF geometry tag, its attributes, origin xyz) or None."""
    if link["name"].startswith(wheel["link_prefix"]):
        return "cylinder", {"radius": repr(wheel["radius"]), "length": repr(wheel["width"])}, "0 0 0"
    if "mesh_bbox_min" not in link:
        return None
    lo, hi = link["mesh_bbox_min"], link["mesh_bbox_max"]
    size = [round(b - a, 6) for a, b in zip(lo, hi)]
    centre = [round((b + a) / 2, 6) for a, b in zip(lo, hi)]
    return "box", {"size": _vec(size)}, _vec(centre)


def write_urdf(facts: dict, sim: dict) -> str:
    """The URDF text: every link and joint of the reference, same names, primitive geometry."""
    robot = ET.Element("robot", name=facts["robot_name"])
    robot.append(ET.Comment(" Authored by models/r1pro/author.py from facts.toml; do not edit by hand. "))
    wheel = sim["wheel"]
    for link in facts["link"]:
        el = ET.SubElement(robot, "link", name=link["name"])
        inertial = ET.SubElement(el, "inertial")
        ET.SubElement(inertial, "origin", xyz=_vec(link["com"]), rpy="0 0 0")
        ET.SubElement(inertial, "mass", value=repr(link["mass"]))
        names = ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]
        ET.SubElement(inertial, "inertia", {k: repr(v) for k, v in zip(names, link["inertia"])})
        shape = _primitive(link, wheel)
        if shape is None:
            continue
        tag, attrs, xyz = shape
        rpy = f"{math.pi / 2!r} 0 0" if tag == "cylinder" else "0 0 0"  # cylinder axis z -> spin axis y
        for kind in ("visual", "collision"):
            g = ET.SubElement(el, kind)
            ET.SubElement(g, "origin", xyz=xyz, rpy=rpy)
            ET.SubElement(ET.SubElement(g, "geometry"), tag, attrs)
    for joint in facts["joint"]:
        el = ET.SubElement(robot, "joint", name=joint["name"], type=joint["type"])
        ET.SubElement(el, "origin", xyz=_vec(joint["xyz"]), rpy=_vec(joint["rpy"]))
        ET.SubElement(el, "parent", link=joint["parent"])
        ET.SubElement(el, "child", link=joint["child"])
        if "axis" in joint:
            ET.SubElement(el, "axis", xyz=_vec(joint["axis"]))
        if "lower" in joint:
            keys = ("lower", "upper", "effort", "velocity")
            ET.SubElement(el, "limit", {k: repr(joint[k]) for k in keys})
    ET.indent(robot)
    return '<?xml version="1.0" encoding="utf-8"?>\n' + ET.tostring(robot, encoding="unicode") + "\n"


def _actuator_group(joint_name: str, groups: dict) -> tuple[str, dict]:
    """(name, table) of the sim.toml actuator group whose prefix matches the joint."""
    for name, group in groups.items():
        if any(joint_name.startswith(p) for p in group["prefixes"]):
            return name, group
    raise KeyError(f"sim.toml: no actuator group matches joint {joint_name!r}")


def _quat_wxyz(rpy) -> list[float]:
    """URDF fixed-axis roll-pitch-yaw, R = Rz(yaw) Ry(pitch) Rx(roll), as a wxyz quaternion."""
    x, y, z, w = Rotation.from_euler("xyz", rpy).as_quat()
    return [w, x, y, z]


def _mjcf_body(parent: ET.Element, link: dict, joint: dict | None, facts: dict, sim: dict) -> ET.Element:
    """One <body> for a link: pose from its parent joint, full inertia, joint, primitive geom."""
    body = ET.SubElement(parent, "body", name=link["name"])
    if joint is not None:
        body.set("pos", _vec(joint["xyz"]))
        if any(joint["rpy"]):
            body.set("quat", _vec(_quat_wxyz(joint["rpy"])))
    ixx, ixy, ixz, iyy, iyz, izz = link["inertia"]
    ET.SubElement(body, "inertial", pos=_vec(link["com"]), mass=repr(link["mass"]),
                  fullinertia=_vec([ixx, iyy, izz, ixy, ixz, iyz]))
    if joint is None:
        ET.SubElement(body, "freejoint", name="floating_base")
    elif joint["type"] != "fixed":
        group_name, _ = _actuator_group(joint["name"], sim["actuator"])
        attrs = {"name": joint["name"], "axis": _vec(joint["axis"]), "class": group_name}
        attrs["type"] = "slide" if joint["type"] == "prismatic" else "hinge"
        if "lower" in joint:
            attrs["range"] = _vec([joint["lower"], joint["upper"]])
        ET.SubElement(body, "joint", attrs)
    shape = _primitive(link, sim["wheel"])
    if shape is not None:
        tag, attrs, xyz = shape
        geom = {"name": f"{link['name']}_collision", "type": tag, "pos": xyz}
        if tag == "cylinder":
            geom.update(size=_vec([float(attrs["radius"]), float(attrs["length"]) / 2]),
                        quat=_vec(_quat_wxyz([math.pi / 2, 0, 0])))
            geom["class"] = "wheel_geom"
        else:
            geom.update(size=_vec([round(v / 2, 6) for v in map(float, attrs["size"].split())]))
            geom["class"] = "link_geom"
        ET.SubElement(body, "geom", geom)
    return body


def _mjcf_defaults(root: ET.Element, sim: dict) -> None:
    """Default classes: one per actuator group (joint damping/armature), wheel and link geoms."""
    default = ET.SubElement(root, "default")
    for name, group in sim["actuator"].items():
        cls = ET.SubElement(default, "default", {"class": name})
        ET.SubElement(cls, "joint", damping=repr(group["damping"]), armature=repr(group["armature"]))
    wheel = sim["wheel"]
    cls = ET.SubElement(default, "default", {"class": "wheel_geom"})
    # wheels touch the floor only (contype 1 / conaffinity 1; the floor has conaffinity 3)
    ET.SubElement(cls, "geom", contype="1", conaffinity="1", condim=str(wheel["condim"]),
                  friction=_vec(wheel["friction"]), rgba="0.2 0.2 0.2 1")
    cls = ET.SubElement(default, "default", {"class": "link_geom"})
    # links touch the floor, never each other except through the explicit <pair> list
    ET.SubElement(cls, "geom", contype="2", conaffinity="0", rgba="0.82 0.82 1 1")


def _mjcf_actuators(root: ET.Element, facts: dict, sim: dict) -> None:
    """Position actuators (steer, torso, arms, grippers) and velocity actuators (wheels)."""
    actuator = ET.SubElement(root, "actuator")
    for joint in facts["joint"]:
        if joint["type"] == "fixed":
            continue
        _, group = _actuator_group(joint["name"], sim["actuator"])
        effort = joint.get("effort", group.get("effort"))
        attrs = {"name": joint["name"], "joint": joint["name"], "forcerange": _vec([-effort, effort])}
        if group["kind"] == "position":
            attrs.update(kp=repr(group["kp_per_effort"] * effort), kv=repr(group["kv_per_effort"] * effort),
                         ctrlrange=_vec([joint["lower"], joint["upper"]]))
            ET.SubElement(actuator, "position", attrs)
        else:
            attrs.update(kv=repr(group["kv"]), ctrlrange=_vec([-group["max_rate"], group["max_rate"]]))
            ET.SubElement(actuator, "velocity", attrs)


def write_mjcf(facts: dict, sim: dict) -> str:
    """The MJCF text: the same links, joints, inertias as the URDF, plus floor, free base, actuators."""
    root = ET.Element("mujoco", model="r1pro")
    root.append(ET.Comment(" Authored by models/r1pro/author.py from facts.toml and sim.toml; do not edit by hand. "))
    ET.SubElement(root, "compiler", angle="radian", autolimits="true")
    ET.SubElement(root, "option", timestep=repr(sim["option"]["timestep"]), integrator="implicitfast")
    _mjcf_defaults(root, sim)
    world = ET.SubElement(root, "worldbody")
    ET.SubElement(world, "light", name="sun", pos="0 0 4", dir="0 0 -1", directional="true", castshadow="false")
    ET.SubElement(world, "geom", name="floor", type="plane", size="0 0 0.05", contype="1", conaffinity="3",
                  friction=_vec(sim["wheel"]["friction"]), rgba="0.6 0.6 0.6 1")
    links = {link["name"]: link for link in facts["link"]}
    children: dict[str, list[dict]] = {}
    for joint in facts["joint"]:
        children.setdefault(joint["parent"], []).append(joint)
    root_link = facts["link"][0]["name"]
    stack = [(world, links[root_link], None)]
    while stack:
        parent, link, joint = stack.pop()
        body = _mjcf_body(parent, link, joint, facts, sim)
        if joint is None:
            body.set("pos", _vec([0, 0, sim["option"]["base_height"]]))
        stack.extend((body, links[j["child"]], j) for j in reversed(children.get(link["name"], [])))
    contact = ET.SubElement(root, "contact")
    for a, b in _self_collision_pairs(sim["self_collision"]):
        ET.SubElement(contact, "pair", geom1=f"{a}_collision", geom2=f"{b}_collision")
    _mjcf_actuators(root, facts, sim)
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"


def _self_collision_pairs(table: dict) -> list[tuple[str, str]]:
    """Pairs of link names from sim.toml's [self_collision] groups: each [[a, b]] entry names two groups."""
    pairs = []
    for left, right in table["group_pairs"]:
        for a in table["groups"][left]:
            for b in table["groups"][right]:
                pairs.append((a, b))
    return pairs


def decimated_meshes(facts: dict, source: Path) -> dict[str, bytes]:
    """``{file name: binary STL}`` of the decimated link meshes, plus ``NOTICE`` (source, changes, face counts).

    Link ``i`` is decimated to about ``max(MESH_MIN_FACES, round(MESH_FACE_BUDGET · A_i / Σ A))`` faces
    (``A`` = surface area; the gentler :data:`MESH_AGGRESSION` may keep a few more), or keeps all of its own.
    """
    import trimesh  # the authoring extra: not needed at run time

    links = {link["name"] for link in facts["link"]}
    meshes = {p.stem: trimesh.load_mesh(p) for p in sorted(source.glob("*.STL")) if p.stem in links}
    if not meshes:
        raise FileNotFoundError(f"{source}: no <link>.STL of the R1 Pro's links (pass --mesh-source DIR)")
    total = sum(mesh.area for mesh in meshes.values())
    files, counts = {}, []
    for name, mesh in meshes.items():
        faces = max(MESH_MIN_FACES, round(MESH_FACE_BUDGET * mesh.area / total))
        if len(mesh.faces) > faces:
            mesh = mesh.simplify_quadric_decimation(face_count=faces, aggression=MESH_AGGRESSION)
        files[f"{name}.STL"] = mesh.export(file_type="stl")
        counts.append(f"{name}.STL: {len(mesh.faces)} triangles")
    files["NOTICE"] = (MESH_NOTICE + "\n".join(counts) + "\n").encode()
    return files


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mesh-source", type=Path, default=MESH_SOURCE, help="Galaxea's <link>.STL meshes")
    parser.add_argument("--no-meshes", action="store_true", help="write the URDF and MJCF only")
    args = parser.parse_args(argv)
    facts = tomllib.loads((HERE / "facts.toml").read_text())
    sim = tomllib.loads((HERE / "sim.toml").read_text())
    (HERE / "r1pro.urdf").write_text(write_urdf(facts, sim))
    (HERE / "r1pro.xml").write_text(write_mjcf(facts, sim))
    print(f"wrote {HERE / 'r1pro.urdf'} and {HERE / 'r1pro.xml'}")
    if not args.no_meshes:
        out = HERE / "meshes"
        out.mkdir(exist_ok=True)
        for name, data in decimated_meshes(facts, args.mesh_source).items():
            (out / name).write_bytes(data)
        print(f"wrote {out} (from {args.mesh_source})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
