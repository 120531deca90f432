"""Decorative geoms appended to a ``mujoco.MjvScene`` after ``mjv_updateScene`` (user geoms).

Each geom is initialised with ``mjv_initGeom``; a segment from ``a`` to ``b`` is a capsule placed by
``mjv_connector``. The same functions draw into the offscreen renderer's scene and into the
interactive viewer's ``user_scn``.
"""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np

from r1opt.view.config import ViewConfig
from r1opt.view.overlay import HumanSkeleton, TargetTriads

_IDENTITY = np.eye(3).ravel()
#: colours of a triad's x, y, z axes
AXIS_RGBA = np.array([[0.9, 0.1, 0.1, 1.0], [0.1, 0.8, 0.1, 1.0], [0.1, 0.2, 0.9, 1.0]], dtype=np.float32)


class SceneFullError(RuntimeError):
    """The scene has no room for another geom (``maxgeom`` reached)."""


def _next_geom(scene: mujoco.MjvScene) -> mujoco.MjvGeom:
    if scene.ngeom >= scene.maxgeom:
        raise SceneFullError(f"MjvScene is full ({scene.maxgeom} geoms): raise the renderer's max_geom")
    geom = scene.geoms[scene.ngeom]
    scene.ngeom += 1
    return geom


def add_spheres(scene: mujoco.MjvScene, centers: np.ndarray, radius: float, rgba: Sequence[float]) -> None:
    """One sphere of ``radius`` at each row of ``centers`` (N, 3)."""
    size = np.array([radius, 0.0, 0.0])
    color = np.asarray(rgba, dtype=np.float32)
    for center in np.asarray(centers, dtype=float).reshape(-1, 3):
        mujoco.mjv_initGeom(_next_geom(scene), mujoco.mjtGeom.mjGEOM_SPHERE, size, center, _IDENTITY, color)


def add_segments(scene: mujoco.MjvScene, starts: np.ndarray, ends: np.ndarray, radius: float,
                 rgba: np.ndarray) -> None:
    """Capsules from ``starts[i]`` to ``ends[i]`` (N, 3); ``rgba`` is one colour (4,) or one per segment (N, 4)."""
    starts, ends = np.asarray(starts, dtype=float).reshape(-1, 3), np.asarray(ends, dtype=float).reshape(-1, 3)
    colors = np.broadcast_to(np.asarray(rgba, dtype=np.float32), (len(starts), 4))
    for a, b, color in zip(starts, ends, colors):
        geom = _next_geom(scene)
        mujoco.mjv_initGeom(geom, mujoco.mjtGeom.mjGEOM_CAPSULE, np.zeros(3), np.zeros(3), _IDENTITY, color)
        mujoco.mjv_connector(geom, mujoco.mjtGeom.mjGEOM_CAPSULE, radius, a, b)


def add_skeleton(scene: mujoco.MjvScene, joints: np.ndarray, bones: np.ndarray, cfg: ViewConfig) -> None:
    """Bones as capsules and joints as spheres, colours and sizes from ``[view]``."""
    add_segments(scene, joints[bones[:, 0]], joints[bones[:, 1]], cfg.bone_radius, np.asarray(cfg.human_rgba))
    add_spheres(scene, joints, cfg.joint_radius, cfg.joint_rgba)


def add_triads(scene: mujoco.MjvScene, positions: np.ndarray, rotations: np.ndarray, cfg: ViewConfig) -> None:
    """Per frame (L): three axes ``p → p + ℓ R e_i`` coloured x red, y green, z blue."""
    ends = positions[:, None, :] + cfg.triad_length * np.swapaxes(rotations, -1, -2)  # (L, 3 axes, 3)
    starts = np.repeat(positions, 3, axis=0)
    add_segments(scene, starts, ends.reshape(-1, 3), cfg.triad_radius, np.tile(AXIS_RGBA, (len(positions), 1)))


def draw_overlay(scene: mujoco.MjvScene, cfg: ViewConfig, clip_time: float, base_pose: np.ndarray,
                 squat_gate: float, human: HumanSkeleton | None, triads: TargetTriads | None) -> None:
    """Everything drawn over the robot at one frame: skeleton, triads and, while ρ > 0, the squat marker."""
    if human is not None:
        add_skeleton(scene, human.at(clip_time), human.bones, cfg)
    if triads is not None:
        add_triads(scene, *triads.at(clip_time), cfg)
    if squat_gate > 0.0:
        marker = np.array([base_pose[0], base_pose[1], cfg.squat_marker_height])
        add_spheres(scene, marker, cfg.squat_marker_radius, cfg.squat_rgba)
