"""The heading of a body segment: one definition, defined whatever its pitch and roll (issue #11).

The heading of a rotation ``R`` is the angle of the rotation about the world z-axis nearest to it::

    h(R) = atan2(R_10 − R_01, R_00 + R_11) = 2 atan2(q_z, q_w)

the second form being the twist angle of the swing–twist decomposition of ``q = (q_w, q_x, q_y, q_z)``
about z (``R_00 + R_11 = 2(q_w² − q_z²)``, ``R_10 − R_01 = 4 q_w q_z``). For ``R = R_z(ψ) R_y(θ)`` or
``R_z(ψ) R_x(φ)`` it is ``ψ`` for every pitch ``θ`` and roll ``φ`` short of ±π; the projection of the x-axis
on the ground (``atan2(R_10, R_00)``, what r1opt used before) spins as a bend from the waist points that axis
at the floor. Its *confidence* ``c(R) = q_w² + q_z² = ½ |(R_00 + R_11) + i(R_10 − R_01)|`` ∈ [0, 1] is 1 for a
rotation about z alone, ``cos²(θ/2)`` for a pitch ``θ`` and 0 only upside down, where no heading exists.

A clip's heading (:func:`sequence_heading`) sums the complex headings of the pelvis and, where the pelvis is
far from upright, the chest, ``z_t = c_p e^{i h_p} + (1 − c_p) c_c e^{i h_c}``; the angles of the frames with
``|z_t| ≥ min_confidence`` are unwrapped in time and the others (upside down) interpolated between them, so the
clip's heading is continuous.
"""

from __future__ import annotations

import numpy as np


def heading_vector(R: np.ndarray) -> np.ndarray:
    """(...,) complex ``(R_00 + R_11) + i (R_10 − R_01)`` = ``2 c(R) e^{i h(R)}`` of rotations (..., 3, 3)."""
    return (R[..., 0, 0] + R[..., 1, 1]) + 1j * (R[..., 1, 0] - R[..., 0, 1])


def heading_yaw(R: np.ndarray) -> np.ndarray:
    """Heading ``h(R) = atan2(R_10 − R_01, R_00 + R_11)`` of rotations (..., 3, 3), in (−π, π]."""
    return np.angle(heading_vector(R))


def heading_confidence(R: np.ndarray) -> np.ndarray:
    """``c(R) = q_w² + q_z²`` ∈ [0, 1] of rotations (..., 3, 3): 1 about z alone, 0 upside down."""
    return 0.5 * np.abs(heading_vector(R))


def sequence_heading(pelvis: np.ndarray, chest: np.ndarray | None = None, min_confidence: float = 0.05) -> np.ndarray:
    """(T,) continuous heading of a clip from pelvis (and chest) rotations (T, 3, 3), as the module docstring."""
    z_pelvis = 0.5 * heading_vector(pelvis)
    z = z_pelvis if chest is None else z_pelvis + (1.0 - np.abs(z_pelvis)) * 0.5 * heading_vector(chest)
    known = np.abs(z) >= min_confidence
    if not known.any():
        return np.zeros(len(z))
    frames = np.arange(len(z))
    return np.interp(frames, frames[known], np.unwrap(np.angle(z[known])))
