"""``--format gmr``: GMR's robot-motion pickle of the R1 Pro (layout in :mod:`r1opt.io.gmr`)."""

from __future__ import annotations

import pickle
from pathlib import Path

from r1opt.export.source import ExportMotion
from r1opt.io.atomic import atomic_write_bytes
from r1opt.io.gmr import GmrMotion


def gmr_motion(motion: ExportMotion) -> GmrMotion:
    """The base pose, body joints and (from a reference) wheel joints in GMR's ``galaxea_r1pro`` coordinates."""
    return GmrMotion.from_joints(motion.fps, motion.base_pose, motion.body_pos, motion.wheel_pos)


def write_gmr(motion: ExportMotion, output: Path) -> str:
    """Pickle GMR's dict atomically (plain numpy arrays, floats and ``None``: readable with numpy + pickle)."""
    data = gmr_motion(motion).to_dict()
    atomic_write_bytes(output, pickle.dumps(data, protocol=pickle.HIGHEST_PROTOCOL))
    return f"GMR robot motion (galaxea_r1pro), dof_pos {data['dof_pos'].shape}"
