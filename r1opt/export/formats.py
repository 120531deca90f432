"""One entry per export format, and the one call the command makes (the writers load when one is used)."""

from __future__ import annotations

from importlib import import_module
from pathlib import Path

#: format -> module of r1opt.export with its ``write_<format>(motion, output[, mjcf])``
FORMATS = ("gmr", "beyondmimic", "mjlab")


def export_file(path: str | Path, fmt: str, output: str | Path, mjcf: str | Path):
    """Read ``path`` (raw ``.pkl`` / reference ``.npz``), write it as ``fmt`` to ``output``; returns the motion and
    a one-line summary. ``mjcf`` is the robot model whose joint and body orders ``mjlab`` uses."""
    if fmt not in FORMATS:
        raise ValueError(f"--format: expected one of {FORMATS}, got {fmt!r}")
    from r1opt.export.source import load_export_input

    motion, output = load_export_input(path), Path(output)
    write = getattr(import_module(f"r1opt.export.{fmt}"), f"write_{fmt}")
    return motion, (write(motion, output, mjcf) if fmt == "mjlab" else write(motion, output))
