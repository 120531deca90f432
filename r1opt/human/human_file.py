"""The human ``.npz`` file: a saved :class:`HumanMotion`, so any later stage can re-run without the source.

Keys (``np.savez``, no pickled objects): ``version`` (``"r1opt.human/1"``), ``fps`` (scalar),
``joint_names`` (J,) str, ``positions`` (T, J, 3) m, ``rotations`` (T, J, 4) wxyz unit quaternions,
``source_json`` (the ``source`` dict as a JSON string).
"""

from __future__ import annotations

import io
import json
from pathlib import Path

import numpy as np

from r1opt.human.errors import HumanInputError, require, require_frame_rate
from r1opt.human.motion import HumanMotion
from r1opt.human.npz import read_npz
from r1opt.io import atomic_write_bytes

HUMAN_VERSION = "r1opt.human/1"
_KEYS = ("version", "fps", "joint_names", "positions", "rotations", "source_json")


def save_human(path: str | Path, motion: HumanMotion) -> None:
    """Write ``motion`` to ``path`` atomically (a crash leaves no partial file)."""
    buffer = io.BytesIO()
    np.savez(buffer, version=np.str_(HUMAN_VERSION), fps=np.float64(motion.fps),
             joint_names=np.array(motion.joint_names, dtype=str),
             positions=np.asarray(motion.positions, dtype=np.float64),
             rotations=np.asarray(motion.rotations, dtype=np.float64),
             source_json=np.str_(json.dumps(motion.source, sort_keys=True, default=str)))
    atomic_write_bytes(path, buffer.getvalue())


def load_human(path: str | Path) -> HumanMotion:
    """Read and validate a human ``.npz``; bad content raises :class:`HumanInputError` naming the key."""
    path = Path(path)
    data = read_npz(path, _KEYS)
    version = data["version"]
    require(version.shape == () and version.dtype.kind == "U" and str(version) == HUMAN_VERSION,
            path, "version", repr(HUMAN_VERSION), repr(version))
    fps = require_frame_rate(data["fps"], path, "fps")
    names = data["joint_names"]
    require(names.ndim == 1 and names.dtype.kind == "U" and len(set(names.tolist())) == len(names) > 0
            and "pelvis" in names, path, "joint_names", "unique joint names (J,) including 'pelvis'",
            repr(names)[:200])
    J = len(names)
    positions, rotations = data["positions"], data["rotations"]
    for key, arr, width in (("positions", positions, 3), ("rotations", rotations, 4)):
        require(arr.dtype.kind == "f" and arr.ndim == 3 and arr.shape[0] >= 1 and arr.shape[1:] == (J, width),
                path, key, f"a float array of shape (T>=1, {J}, {width})", f"{arr.dtype} {arr.shape}")
        require(bool(np.isfinite(arr).all()), path, key, "finite values", "NaN or inf")
    require(rotations.shape[0] == positions.shape[0], path, "rotations",
            f"{positions.shape[0]} frames like positions", rotations.shape[0])
    norms = np.linalg.norm(rotations, axis=-1)
    require(bool(np.all(np.abs(norms - 1.0) < 1e-3)), path, "rotations", "unit quaternions (wxyz)",
            f"norms in [{norms.min():.4g}, {norms.max():.4g}]")
    source_json = data["source_json"]
    require(source_json.shape == () and source_json.dtype.kind == "U", path, "source_json", "a JSON string",
            repr(source_json.dtype))
    try:
        source = json.loads(str(source_json))
    except json.JSONDecodeError as exc:
        raise HumanInputError(f"{path}: field 'source_json': expected a JSON object, got {exc}") from None
    require(isinstance(source, dict), path, "source_json", "a JSON object", type(source).__name__)
    return HumanMotion(fps=fps, joint_names=tuple(names.tolist()), positions=positions.astype(np.float64),
                       rotations=rotations / norms[..., None], source=source)
