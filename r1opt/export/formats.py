"""One entry per export format, and the one call the command makes."""

from __future__ import annotations

from pathlib import Path

from r1opt.export.beyondmimic import write_beyondmimic
from r1opt.export.gmr import write_gmr
from r1opt.export.mjlab import write_mjlab
from r1opt.export.source import ExportMotion, load_export_input

FORMATS = ("gmr", "beyondmimic", "mjlab")


def export_file(path: str | Path, fmt: str, output: str | Path, mjcf: str | Path) -> tuple[ExportMotion, str]:
    """Read ``path`` (raw ``.pkl`` / reference ``.npz``), write it as ``fmt`` to ``output``; returns the motion and
    a one-line summary. ``mjcf`` is the robot model whose joint and body orders ``mjlab`` uses."""
    motion, output = load_export_input(path), Path(output)
    if fmt == "gmr":
        return motion, write_gmr(motion, output)
    if fmt == "beyondmimic":
        return motion, write_beyondmimic(motion, output)
    if fmt == "mjlab":
        return motion, write_mjlab(motion, output, mjcf)
    raise ValueError(f"--format: expected one of {FORMATS}, got {fmt!r}")
