"""BVH -> :class:`HumanMotion` (paper §5 for mocap skeletons): joint map, Z-up, metres, canonical lengths.

Steps, for a parsed clip (:mod:`r1opt.human.bvh_parser`):

1. **Joint map**: BVH names (a ``namespace:`` prefix stripped) are matched against the config maps
   ``[human.bvh_joint_maps.*]``; the first map whose 22 joints all exist is used, and every SMPL-X
   parent must map to a BVH ancestor of its child.
2. **Axes**: ``W`` takes BVH world vectors to the canonical frame (x forward, y left, z up); its rows
   are the BVH axes after the configured up axis, cyclically (Y-up: forward +z, left +x). Positions
   map as ``W·p``, global rotations as ``W·R·Wᵀ``.
3. **Units**: the ankle-knee-hip-pelvis-spine-neck-head chain of the zero pose, times a candidate unit
   of ``[human.bvh_units]``, must lie in ``standing_height_range``; the first unit that fits is used.
4. **Calibration frame**: frame 0 is dropped when some mapped joint turns by more than
   ``calibration_jump_deg`` between frames 0 and 1 (the cgspeed T-pose frame).
5. **Canonical rotations**: the zero pose need not be the canonical T-pose (LAFAN1 rigs): a constant
   correction ``G_j`` per joint turns its zero-pose bone onto the canonical T-pose bone
   (:func:`_rest_corrections`), and ``R_can,j = W·R_j·Wᵀ·G_jᵀ`` is the identity in the T-pose. For a
   CMU/Mixamo T-pose rig the corrections are near the identity.
6. **Canonical segment lengths** (the BVH analogue of β_can, paper §5.1): joints are re-placed along
   the SMPL-X tree, ``x_j = x_p(j) + B_j · (L_j · d_j)``, with ``B_j = W·R·Wᵀ`` of the BVH joint that
   carries the bone (the BVH parent of ``j``'s joint), ``d_j`` the measured zero-pose direction from
   ``p(j)`` to ``j`` (the config direction where they coincide) and ``L_j`` the norm of the config
   offset. The root keeps its measured trajectory (like SMPL-X's ``τ``); measured lengths are kept in
   ``source["measured_lengths"]``. The rebuild is exact where the joints between ``p(j)`` and ``j``'s
   BVH parent have zero offsets (the CMU, LAFAN1 and Mixamo rigs).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from r1opt.human.bvh_parser import BvhClip, read_bvh
from r1opt.human.config import HumanConfig
from r1opt.human.errors import HumanInputError, require
from r1opt.human.motion import SMPLX_BODY_JOINTS, HumanMotion
from r1opt.human.preprocess import ResamplePlan, resampling_record
from r1opt.human.skeleton import SMPLX_BODY_PARENTS, chain_fk, matrices_to_wxyz, place_joints

_AXES = {"x": 0, "y": 1, "z": 2}
_COINCIDENT = 1e-6  # m: a measured bone shorter than this has no direction of its own
_PARENT_OR_ROOT = [max(p, 0) for p in SMPLX_BODY_PARENTS]
_J = {name: i for i, name in enumerate(SMPLX_BODY_JOINTS)}
_STANDING_CHAIN = ("left_ankle", "left_knee", "left_hip", "pelvis", "spine1", "spine2", "spine3", "neck", "head")
_FIRST_CHILD = {p: j for j, p in reversed(list(enumerate(SMPLX_BODY_PARENTS))) if p > 0}


def _select_map(clip: BvhClip, config: HumanConfig) -> tuple[str, np.ndarray]:
    """Name of the first complete joint map and the BVH index of each SMPL-X body joint."""
    names = [n.split(":")[-1] for n in clip.names]
    missing = {}
    for map_name, mapping in config.bvh_joint_maps.items():
        absent = sorted({mapping[j] for j in SMPLX_BODY_JOINTS} - set(names))
        if not absent:
            return map_name, np.array([names.index(mapping[j]) for j in SMPLX_BODY_JOINTS])
        missing[map_name] = absent
    raise HumanInputError(f"{clip.path}: field 'HIERARCHY joint names': expected the joints of one of the "
                          f"maps {sorted(missing)} ([human.bvh_joint_maps]), got none complete (missing "
                          + "; ".join(f"{m}: {', '.join(a[:4])}" for m, a in missing.items()) + ")")


def _ancestors(parents: tuple[int, ...], j: int) -> list[int]:
    chain = []
    while parents[j] >= 0:
        j = parents[j]
        chain.append(j)
    return chain


def _check_tree(clip: BvhClip, index: np.ndarray, map_name: str) -> None:
    for j in range(1, len(SMPLX_BODY_JOINTS)):
        parent = index[SMPLX_BODY_PARENTS[j]]
        require(parent in _ancestors(clip.parents, index[j]), clip.path, f"joint map '{map_name}'",
                f"{clip.names[parent]!r} ({SMPLX_BODY_JOINTS[SMPLX_BODY_PARENTS[j]]}) above "
                f"{clip.names[index[j]]!r} ({SMPLX_BODY_JOINTS[j]}) in the hierarchy", "not an ancestor")


def _canonical_axes(up_axis: str) -> np.ndarray:
    """``W`` (rows [forward, left, up] in BVH coordinates): cyclic after ``up`` (Y-up: forward +z, left +x)."""
    u = _AXES[up_axis]
    return np.eye(3)[[(u + 1) % 3, (u + 2) % 3, u]]


def _standing_height(rest: np.ndarray, index: np.ndarray) -> float:
    """Thigh + shin + the pelvis-to-head chain of the rest skeleton (file units): any zero pose works."""
    chain = [_J[n] for n in _STANDING_CHAIN]
    return float(np.linalg.norm(rest[index[chain[1:]]] - rest[index[chain[:-1]]], axis=1).sum())


def _unit(clip: BvhClip, height: float, config: HumanConfig) -> tuple[str, float]:
    low, high = config.standing_height_range
    for name, metres in config.bvh_units.items():
        if low <= height * metres <= high:
            return name, metres
    raise HumanInputError(f"{clip.path}: field 'OFFSET': expected a skeleton whose ankle-to-head chain is {low}-"
                          f"{high} m in one of the units {dict(config.bvh_units)}, got {height:.4g} file units")


def _align(canonical: np.ndarray, measured: np.ndarray) -> np.ndarray:
    """Shortest-arc rotation taking direction ``measured`` onto ``canonical`` (identity for a zero vector)."""
    if np.linalg.norm(measured) < _COINCIDENT or np.linalg.norm(canonical) < _COINCIDENT:
        return np.eye(3)
    return Rotation.align_vectors(canonical[None], measured[None])[0].as_matrix()


def _rest_corrections(clip: BvhClip, rest: np.ndarray, index: np.ndarray, template: np.ndarray) -> np.ndarray:
    """``G_j`` (22, 3, 3): the rotation taking joint ``j``'s zero-pose bone onto the canonical T-pose.

    Bone of ``j``: to its (first) SMPL-X child; for a leaf, to its farthest BVH descendant, matched with
    the leaf's own canonical bone (continuing straight). The pelvis aligns two directions: right-to-left
    hip exactly, and pelvis to the lowest spine joint apart from it as well as it can. Canonical
    rotations are then ``W·R·Wᵀ·G_jᵀ``.
    """
    rest_j = rest[index]
    require(np.linalg.norm(rest_j[_J["left_hip"]] - rest_j[_J["right_hip"]]) > _COINCIDENT, clip.path,
            "OFFSET (hips)", "left and right hips apart in the zero pose", "coincident hips")
    identity = np.tile(np.eye(3), (1, len(SMPLX_BODY_JOINTS), 1, 1))
    canonical_rest = chain_fk(identity, template, np.zeros((1, 3)), SMPLX_BODY_PARENTS)[0][0]  # T-pose
    corrections = np.tile(np.eye(3), (len(SMPLX_BODY_JOINTS), 1, 1))
    spine = next((_J[n] for n in ("spine1", "spine2", "spine3")
                  if np.linalg.norm(rest_j[_J[n]] - rest_j[0]) > _COINCIDENT), _J["neck"])

    def pelvis_axes(x: np.ndarray) -> list[np.ndarray]:  # across the hips; up to the lowest spine joint
        return [x[_J["left_hip"]] - x[_J["right_hip"]], x[spine] - x[0]]

    corrections[0] = Rotation.align_vectors(pelvis_axes(canonical_rest), pelvis_axes(rest_j),
                                            weights=[np.inf, 1.0])[0].as_matrix()
    for j in range(1, len(SMPLX_BODY_JOINTS)):
        child = _FIRST_CHILD.get(j)
        if child is not None:
            corrections[j] = _align(template[child], rest_j[child] - rest_j[j])
            continue
        below = [k for k in range(len(clip.names)) if index[j] in _ancestors(clip.parents, k)]
        if below:
            far = max(below, key=lambda k: np.linalg.norm(rest[k] - rest_j[j]))
            corrections[j] = _align(template[j], rest[far] - rest_j[j])
    return corrections


def _calibration_frame(world: np.ndarray, threshold_deg: float, index: np.ndarray) -> bool:
    """Whether frame 0 jumps by more than ``threshold_deg`` to frame 1 at some mapped joint (geodesic angle)."""
    if world.shape[0] < 2:
        return False
    world = world[:, index]
    relative = np.einsum("jba,jbc->jac", world[0], world[1])
    cosine = np.clip((np.trace(relative, axis1=1, axis2=2) - 1) / 2, -1.0, 1.0)
    return bool(np.degrees(np.arccos(cosine)).max() > threshold_deg)


def _frames(clip: BvhClip, index: np.ndarray, config: HumanConfig,
            fps: float | None) -> tuple[bool, np.ndarray, ResamplePlan | None]:
    """Whether frame 0 is a calibration frame, the source frames to run FK on and, with ``fps``, the resampling
    plan over the frames after the calibration frame, expressed on those FK frames."""
    skip = _calibration_frame(clip.forward_kinematics(np.arange(min(2, clip.num_frames)))[1],
                              config.calibration_jump_deg, index)
    kept = clip.num_frames - int(skip)
    require(kept >= 1, clip.path, "Frames", "at least one frame after the calibration frame", 0)
    if fps is None:
        return skip, np.arange(int(skip), clip.num_frames), None
    plan = ResamplePlan.of(kept, 1.0 / clip.frame_time, fps)
    frames = plan.frames()
    return skip, frames + int(skip), plan.on(frames)


def bvh_to_motion(clip: BvhClip, config: HumanConfig, fps: float | None = None) -> HumanMotion:
    """Convert a parsed BVH clip to an uncentred :class:`HumanMotion` at the file's rate or, with ``fps``,
    resampled to ``fps`` (:class:`ResamplePlan`; FK runs only on the source frames the resampling reads)."""
    map_name, index = _select_map(clip, config)
    _check_tree(clip, index, map_name)
    W = _canonical_axes(config.bvh_up_axis)
    rest = clip.rest_positions() @ W.T                            # zero pose, canonical axes, file units
    height = _standing_height(rest, index)
    unit, metres = _unit(clip, height, config)
    template = np.array([[0.0, 0.0, 0.0]] + [config.canonical_offsets[n] for n in SMPLX_BODY_JOINTS[1:]])
    corrections = _rest_corrections(clip, rest, index, template)

    skip, frames, plan = _frames(clip, index, config, fps)
    positions, world = clip.forward_kinematics(frames)

    canonical = W @ world @ W.T                                   # (F, Jb, 3, 3)
    owner = np.array([max(clip.parents[i], 0) for i in index])
    measured = (rest[index] - rest[index[_PARENT_OR_ROOT]]) * metres
    lengths = np.linalg.norm(measured, axis=1)
    template_len = np.linalg.norm(template, axis=1)
    direction = np.where((lengths > _COINCIDENT)[:, None], measured / np.maximum(lengths, _COINCIDENT)[:, None],
                         template / np.maximum(template_len, _COINCIDENT)[:, None])
    root = positions[:, index[0]] @ W.T * metres
    segment = template_len if config.canonical_shape else lengths  # canonical lengths, or the measured ones
    joints = place_joints(root, canonical[:, owner], direction * segment[:, None], SMPLX_BODY_PARENTS)
    require(bool(np.isfinite(joints).all()), clip.path, "MOTION", "channel values giving finite joint positions",
            "NaN or inf after FK")

    source = {
        "format": "bvh", "path": str(clip.path), "dataset": clip.path.parent.name, "action": clip.path.stem,
        "joint_map": map_name, "unit": unit, "metres_per_unit": metres, "up_axis": config.bvh_up_axis,
        "canonical_lengths": config.canonical_shape, "calibration_frame_skipped": skip,
        "source_frames": clip.num_frames,
        "measured_lengths": {n: float(v) for n, v in zip(SMPLX_BODY_JOINTS[1:], lengths[1:])},
        "measured_standing_chain": height * metres,
    }
    rotations = matrices_to_wxyz(canonical[:, index] @ corrections.transpose(0, 2, 1))
    if plan is not None:
        joints, rotations = plan.apply(joints, rotations)
        source = resampling_record(source, 1.0 / clip.frame_time, clip.num_frames - int(skip), fps, len(plan.u))
    return HumanMotion(fps=1.0 / clip.frame_time if plan is None else float(fps), joint_names=SMPLX_BODY_JOINTS,
                       positions=joints, rotations=rotations, source=source)


def load_bvh(path: str | Path, config: HumanConfig, fps: float | None = None) -> HumanMotion:
    """Read a BVH file into an uncentred :class:`HumanMotion` at the file's own frame rate or at ``fps``."""
    return bvh_to_motion(read_bvh(path), config, fps)
