"""Loading the project's MJCF into MuJoCo, optionally dressed with the official meshes for rendering."""

from __future__ import annotations

from pathlib import Path

import mujoco

#: geom group of the primitive collision geometry when official meshes are shown instead
PRIMITIVE_GROUP = 3
#: geom group of the mesh visuals added by :func:`load_mujoco_model`
MESH_GROUP = 1


def load_mujoco_model(mjcf: str | Path, mesh_dir: str | Path | None = None) -> mujoco.MjModel:
    """Compile the MJCF; with ``mesh_dir``, add ``<mesh_dir>/<link>.STL`` as a visual-only geom per link.

    The mesh geoms have no contacts and no mass (``contype = conaffinity = 0``, density 0), so dynamics
    and collisions are those of the primitive model; the primitives move to group 3 (hidden by default).
    """
    mjcf = Path(mjcf)
    if not mjcf.is_file():
        raise FileNotFoundError(f"{mjcf}: MJCF model not found")
    if mesh_dir is None:
        return mujoco.MjModel.from_xml_path(str(mjcf))
    mesh_dir = Path(mesh_dir)
    if not mesh_dir.is_dir():
        raise FileNotFoundError(f"{mesh_dir}: mesh folder (robot.mesh_dir / --mesh-dir) not found")
    spec = mujoco.MjSpec.from_file(str(mjcf))
    found = 0
    for body in spec.bodies[1:]:
        path = mesh_dir / f"{body.name}.STL"
        if not path.is_file():
            continue
        spec.add_mesh(name=f"{body.name}_mesh", file=str(path.resolve()))
        for geom in body.geoms:
            geom.group = PRIMITIVE_GROUP
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname=f"{body.name}_mesh", contype=0,
                      conaffinity=0, group=MESH_GROUP, density=0, rgba=[0.82, 0.82, 1.0, 1.0])
        found += 1
    if found == 0:
        raise FileNotFoundError(f"{mesh_dir}: no <link>.STL mesh matches a link of {mjcf}")
    return spec.compile()
