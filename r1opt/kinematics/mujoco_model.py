"""Loading the project's MJCF into MuJoCo, optionally dressed with render meshes (``models/r1pro/meshes``)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Sequence

import mujoco
import numpy as np

from r1opt.errors import MissingFileError, ModelError
from r1opt.kinematics.joints import ACTIVE_JOINTS

#: geom group of the primitive collision geometry when official meshes are shown instead
PRIMITIVE_GROUP = 3
#: geom group of the mesh visuals added by :func:`load_mujoco_model`
MESH_GROUP = 1
#: the MJCF's free joint carrying the planar base
FREE_BASE = "floating_base"
#: render colours: the R1 Pro's light shells, and its dark chassis, wheel modules and grippers
SHELL_RGBA = (0.86, 0.87, 0.89, 1.0)
DARK_RGBA = (0.24, 0.25, 0.27, 1.0)
DARK_LINKS = ("base_link", "steer_motor", "wheel_motor", "left_gripper", "right_gripper")


def load_mujoco_model(mjcf: str | Path, mesh_dir: str | Path | None = None) -> mujoco.MjModel:
    """Compile the MJCF; with ``mesh_dir``, add ``<mesh_dir>/<link>.STL`` as a visual-only geom per link.

    The mesh geoms have no contacts and no mass (``contype = conaffinity = 0``, density 0), so dynamics
    and collisions are those of the primitive model; the primitives move to group 3 (hidden by default).
    Meshes take :data:`SHELL_RGBA`, or :data:`DARK_RGBA` for :data:`DARK_LINKS`, whose primitives (the base box,
    which has no mesh) take it too.
    """
    mjcf = Path(mjcf)
    if not mjcf.is_file():
        raise MissingFileError(f"{mjcf}: MJCF model not found")
    if mesh_dir is None:
        return mujoco.MjModel.from_xml_path(str(mjcf))
    mesh_dir = Path(mesh_dir)
    if not mesh_dir.is_dir():
        raise MissingFileError(f"{mesh_dir}: mesh folder (robot.mesh_dir / --mesh-dir) not found")
    spec = mujoco.MjSpec.from_file(str(mjcf))
    found = 0
    for body in spec.bodies[1:]:
        path = mesh_dir / f"{body.name}.STL"
        rgba = DARK_RGBA if body.name.startswith(DARK_LINKS) else SHELL_RGBA
        if not path.is_file():
            for geom in body.geoms:
                geom.rgba = rgba
            continue
        spec.add_mesh(name=f"{body.name}_mesh", file=str(path.resolve()))
        for geom in body.geoms:
            geom.group = PRIMITIVE_GROUP
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname=f"{body.name}_mesh", contype=0,
                      conaffinity=0, group=MESH_GROUP, density=0, rgba=list(rgba))
        found += 1
    if found == 0:
        raise MissingFileError(f"{mesh_dir}: no <link>.STL mesh matches a link of {mjcf}")
    return spec.compile()


class PlanarBaseStates:
    """MuJoCo states of a planar base (x, y, ψ) on the floor plus named hinges, vectorised over frames::

        qpos[base] = (x, y, 0, cos ψ/2, 0, 0, sin ψ/2)   (wxyz)      qvel[base] = (ẋ, ẏ, 0, 0, 0, ψ̇)

    (world linear velocity, body-frame angular velocity); every other coordinate keeps ``qpos0`` / 0.
    """

    def __init__(self, model: mujoco.MjModel, joint_names: Sequence[str] = ACTIVE_JOINTS):
        self.model = model
        unknown = [n for n in (FREE_BASE, *joint_names) if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n) < 0]
        if unknown:
            raise ModelError(f"MJCF model: joints {unknown} are not in the model")
        base = model.joint(FREE_BASE)
        self.base_qpos, self.base_dof = int(base.qposadr[0]), int(base.dofadr[0])
        self.joint_qpos = np.array([model.joint(name).qposadr[0] for name in joint_names], dtype=int)
        self.joint_dof = np.array([model.joint(name).dofadr[0] for name in joint_names], dtype=int)

    def qpos(self, base_pose: np.ndarray, joint_pos: np.ndarray) -> np.ndarray:
        """(T, nq) from (T, 3) base poses and (T, J) joint positions."""
        T, half = len(base_pose), 0.5 * base_pose[:, 2]
        qpos = np.tile(self.model.qpos0, (T, 1))
        qpos[:, self.base_qpos : self.base_qpos + 7] = np.column_stack(
            [base_pose[:, 0], base_pose[:, 1], np.zeros(T), np.cos(half), np.zeros((T, 2)), np.sin(half)])
        qpos[:, self.joint_qpos] = joint_pos
        return qpos

    def qvel(self, base_rate: np.ndarray, joint_vel: np.ndarray) -> np.ndarray:
        """(T, nv) from (T, 3) world base rates (ẋ, ẏ, ψ̇) and (T, J) joint velocities."""
        qvel = np.zeros((len(base_rate), self.model.nv))
        qvel[:, self.base_dof : self.base_dof + 2] = base_rate[:, :2]
        qvel[:, self.base_dof + 5] = base_rate[:, 2]
        qvel[:, self.joint_dof] = joint_vel
        return qvel

    def tilt(self, qpos: np.ndarray) -> float:
        """Angle (rad) between the base's z-axis and the vertical: ``acos(1 − 2(q_x² + q_y²))``."""
        qx, qy = qpos[self.base_qpos + 4 : self.base_qpos + 6]
        return math.acos(min(max(1.0 - 2.0 * (qx * qx + qy * qy), -1.0), 1.0))

    def set_state(self, data: mujoco.MjData, qpos: np.ndarray, qvel: np.ndarray) -> None:
        """Reset ``data`` to one state (a row of :meth:`qpos` / :meth:`qvel`) and run ``mj_forward``."""
        mujoco.mj_resetData(self.model, data)
        data.qpos[:] = qpos
        data.qvel[:] = qvel
        mujoco.mj_forward(self.model, data)
