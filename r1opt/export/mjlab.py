"""``--format mjlab``: the motion ``.npz`` that mjlab's tracking task (``MotionLoader`` / ``MotionCommand``) reads.

mjlab loads ``joint_pos``, ``joint_vel`` (T, J) and ``body_pos_w``, ``body_quat_w`` (wxyz),
``body_lin_vel_w``, ``body_ang_vel_w`` (T, B, ·) with ``np.load`` and indexes them with the robot entity's own
orders: joints are every joint of the entity's MJCF but the leading free joint, bodies are
``spec.bodies[1:]`` (every body but the world), both in MJCF order. Our reference keeps its 24 active joints
and the Pinocchio link order, so this export reorders both onto :func:`mjcf_orders` of the project's MJCF
(grippers at their default, velocity 0) and adds ``fps`` (1,), ``joint_names`` and ``body_names``.
World positions, wxyz quaternions and world-frame velocities of the body origins are the same conventions
in both, so values are copied unchanged. It needs a planned reference (``python -m r1opt.plan``).
"""

from __future__ import annotations

import io
from pathlib import Path

import mujoco
import numpy as np

from r1opt.export.source import ExportMotion
from r1opt.io.atomic import atomic_write_bytes
from r1opt.io.errors import ContractError, require
from r1opt.io.reference import Reference

_BODY_KEYS = ("body_pos_w", "body_quat_w", "body_lin_vel_w", "body_ang_vel_w")


def mjcf_orders(mjcf: str | Path) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """(joint names without the leading free joint, body names without the world) of an MJCF, as mjlab's
    ``Entity.joint_names`` / ``Entity.body_names`` list them."""
    spec = mujoco.MjSpec.from_file(str(mjcf))
    joints = list(spec.joints)
    if joints and joints[0].type == mujoco.mjtJoint.mjJNT_FREE:
        joints = joints[1:]
    return tuple(j.name for j in joints), tuple(b.name for b in spec.bodies[1:])


def _columns(have: tuple[str, ...], want: tuple[str, ...], path: Path, key: str, *, defaults: bool) -> np.ndarray:
    """Index of each wanted name in ``have``; -1 (a default) where allowed, else an error naming the missing."""
    index = {name: i for i, name in enumerate(have)}
    missing = [name for name in want if name not in index]
    require(defaults or not missing, path, key, "every body of the MJCF", f"missing {missing}")
    return np.array([index.get(name, -1) for name in want])


def mjlab_arrays(ref: Reference, path: Path, mjcf: str | Path) -> dict[str, np.ndarray]:
    """The reference's arrays in the MJCF's joint and body orders."""
    joints, bodies = mjcf_orders(mjcf)
    cols = _columns(ref.joint_names, joints, path, "joint_names", defaults=True)
    model = mujoco.MjModel.from_xml_path(str(mjcf))
    default = np.array([model.qpos0[model.joint(name).qposadr[0]] for name in joints])
    known = cols >= 0
    joint_pos = np.tile(default, (ref.num_frames, 1))
    joint_pos[:, known] = ref.joint_pos[:, cols[known]]
    joint_vel = np.zeros_like(joint_pos)
    joint_vel[:, known] = ref.joint_vel[:, cols[known]]
    rows = _columns(ref.body_names, bodies, path, "body_names", defaults=False)
    arrays = {key: getattr(ref, key)[:, rows] for key in _BODY_KEYS}
    return {"fps": np.array([ref.fps]), "joint_names": np.array(joints), "body_names": np.array(bodies),
            "joint_pos": joint_pos, "joint_vel": joint_vel, **arrays}


def write_mjlab(motion: ExportMotion, output: Path, mjcf: str | Path) -> str:
    """Write the mjlab motion ``.npz`` atomically (``allow_pickle``-free)."""
    if motion.reference is None:
        raise ContractError(f"{motion.path}: '<file>': --format mjlab needs a reference .npz (body states): "
                            f"run python -m r1opt.plan {motion.path} -o REF.npz first")
    arrays = mjlab_arrays(motion.reference, motion.path, mjcf)
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    atomic_write_bytes(output, buffer.getvalue())
    return f"mjlab motion, {len(arrays['joint_names'])} joints, {len(arrays['body_names'])} bodies"
