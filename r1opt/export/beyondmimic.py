"""``--format beyondmimic``: the LAFAN1-style CSV that BeyondMimic's ``scripts/csv_to_npz.py`` converts.

One row per frame, comma-separated, no header, at the clip's own frame rate (pass it as
``--input_fps``)::

    x, y, z, qx, qy, qz, qw, q_1 … q_24

``csv_to_npz`` reads columns 0..2 as the root position, 3..6 as the root quaternion (xyzw, reordered there
to wxyz) and the rest as joint positions in the order of its ``joint_names`` list, which for the R1 Pro is
:data:`CSV_JOINTS` (= ``ACTIVE_JOINTS``: body 18, steering 3, rolling 3). The root is ``base_link``, whose
origin is on the floor: ``z = 0`` and ``q = (0, 0, sin ψ/2, cos ψ/2)`` for the base yaw ψ. Values are
written with 17 significant digits, so a row reads back to the same doubles.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from r1opt.export.source import ExportMotion
from r1opt.io.atomic import atomic_write_bytes
from r1opt.kinematics.joints import ACTIVE_JOINTS

#: the joint columns (7 onwards), in order
CSV_JOINTS: tuple[str, ...] = ACTIVE_JOINTS


def csv_rows(base_pose: np.ndarray, joint_pos: np.ndarray) -> np.ndarray:
    """(T, 7 + 24): root position (x, y, 0), yaw quaternion xyzw, joints."""
    T, half = len(base_pose), 0.5 * base_pose[:, 2]
    zeros = np.zeros(T)
    return np.column_stack([base_pose[:, 0], base_pose[:, 1], zeros, zeros, zeros, np.sin(half), np.cos(half),
                            joint_pos])


def write_beyondmimic(motion: ExportMotion, output: Path) -> str:
    """Write the CSV atomically."""
    buffer = io.StringIO()
    np.savetxt(buffer, csv_rows(motion.base_pose, motion.joint_pos), delimiter=",", fmt="%.17g")
    atomic_write_bytes(output, buffer.getvalue().encode())
    fps = f"{motion.fps:g}"
    note = "" if float(motion.fps).is_integer() else " (csv_to_npz takes an integer --input_fps: resample first)"
    return f"BeyondMimic CSV, {motion.joint_pos.shape[1]} joints, --input_fps {fps}{note}"
