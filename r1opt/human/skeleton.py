"""Forward kinematics along a joint tree with fixed rest offsets (the SMPL-X body tree, or a BVH tree).

For a joint ``j`` with parent ``p(j)``, local rotation ``r_j`` and rest offset ``o_j`` from its parent:

    R_j = R_p(j) · r_j,        x_j = x_p(j) + B_j · o_j,        R_root = r_root,  x_root = τ

where the *bone rotation* ``B_j`` is the global rotation of the joint that carries the bone to ``j``:
``B_j = R_p(j)`` for an ordinary chain (SMPL-X FK, BVH FK). With every ``r_j = I`` all global rotations
are the identity: the rest pose defines the canonical orientation convention of ``DESIGN.md``.

Rotations are ``(..., 3, 3)`` matrices inside this package; files and the public API use wxyz.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.spatial.transform import Rotation

#: parent of each of the 22 SMPL-X body joints (order ``SMPLX_BODY_JOINTS``); -1 for the root
SMPLX_BODY_PARENTS: tuple[int, ...] = (
    -1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19,
)


def compose_chain(local: np.ndarray, parents: Sequence[int]) -> np.ndarray:
    """Global rotations ``R_j = R_p(j) · r_j`` from local ones ``(T, J, 3, 3)``; parents precede children."""
    world = np.empty_like(local)
    for j, p in enumerate(parents):  # the tree order is the recursion; each step is vectorised over T
        world[:, j] = local[:, j] if p < 0 else world[:, p] @ local[:, j]
    return world


def place_joints(root: np.ndarray, bone_rotations: np.ndarray, offsets: np.ndarray,
                 parents: Sequence[int]) -> np.ndarray:
    """Joint positions ``x_j = x_p(j) + B_j · o_j`` (T, J, 3); ``offsets`` is (J, 3) or (T, J, 3)."""
    T, J = bone_rotations.shape[:2]
    offsets = np.broadcast_to(offsets, (T, J, 3))
    bones = np.einsum("tjab,tjb->tja", bone_rotations, offsets)
    positions = np.empty((T, J, 3))
    for j, p in enumerate(parents):
        positions[:, j] = root if p < 0 else positions[:, p] + bones[:, j]
    return positions


def chain_fk(local: np.ndarray, offsets: np.ndarray, root: np.ndarray,
             parents: Sequence[int]) -> tuple[np.ndarray, np.ndarray]:
    """Ordinary chain FK (``B_j = R_p(j)``): returns positions (T, J, 3) and global rotations (T, J, 3, 3)."""
    world = compose_chain(local, parents)
    parent_rot = world[:, [max(p, 0) for p in parents]]
    return place_joints(root, parent_rot, offsets, parents), world


def matrices_to_wxyz(matrices: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotation matrices -> (..., 4) unit quaternions, scalar first (wxyz)."""
    shape = matrices.shape[:-2]
    quat = Rotation.from_matrix(matrices.reshape(-1, 3, 3)).as_quat(scalar_first=True)
    return quat.reshape(*shape, 4)


def quaternion_product(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Hamilton product ``p ⊗ q`` of (..., 4) wxyz quaternions:
    ``(p_w q_w − p_v·q_v, p_w q_v + q_w p_v + p_v × q_v)``."""
    pw, px, py, pz = np.moveaxis(p, -1, 0)
    qw, qx, qy, qz = np.moveaxis(q, -1, 0)  # written out per component: np.cross costs more than all of it
    return np.stack([pw * qw - px * qx - py * qy - pz * qz, pw * qx + px * qw + py * qz - pz * qy,
                     pw * qy - px * qz + py * qw + pz * qx, pw * qz + px * qy - py * qx + pz * qw], axis=-1)


def euler_to_wxyz(order: str, degrees: np.ndarray) -> np.ndarray:
    """Intrinsic Euler angles (..., k) in degrees about the axes of ``order`` (``"ZYX"``: ``R = R_z·R_y·R_x``)
    -> (..., 4) wxyz: ``q = q_1 ⊗ q_2 ⊗ …``, ``q_i = (cos θ_i/2, sin θ_i/2 · e_i)``. Elementwise over every
    frame and joint at once (scipy's ``from_euler`` costs ~2 µs a rotation)."""
    half = np.radians(degrees) / 2
    result = None
    for i, axis in enumerate(order):
        q = np.zeros(half.shape[:-1] + (4,))
        q[..., 0], q[..., 1 + "XYZ".index(axis)] = np.cos(half[..., i]), np.sin(half[..., i])
        result = q if result is None else quaternion_product(result, q)
    return result


def wxyz_to_matrices(quat: np.ndarray) -> np.ndarray:
    """(..., 4) wxyz quaternions -> (..., 3, 3) rotation matrices."""
    shape = quat.shape[:-1]
    return Rotation.from_quat(quat.reshape(-1, 4), scalar_first=True).as_matrix().reshape(*shape, 3, 3)
