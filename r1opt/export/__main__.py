"""``python -m r1opt.export RAW.pkl|REF.npz --format gmr|beyondmimic|mjlab -o OUT [--config F]``

Writes a raw clip (``python -m r1opt.retarget``) or a planned reference (``python -m r1opt.plan``) in another
tool's format: ``gmr`` GMR's robot-motion ``.pkl`` of ``galaxea_r1pro``, ``beyondmimic`` the CSV that
BeyondMimic's ``csv_to_npz.py`` converts, ``mjlab`` the motion ``.npz`` of mjlab's tracking task (a reference only).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from r1opt.config import load_config
from r1opt.errors import command
from r1opt.export.formats import FORMATS, export_file


@command
def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m r1opt.export", description=__doc__.splitlines()[0])
    parser.add_argument("input", type=Path, help="raw .pkl or reference .npz")
    parser.add_argument("--format", required=True, choices=FORMATS)
    parser.add_argument("-o", "--output", type=Path, required=True, help="file to write (.pkl, .csv, .npz)")
    parser.add_argument("--config", type=Path,
                        help="config TOML, for the MJCF of --format mjlab (default configs/r1pro.toml)")
    args = parser.parse_args(argv)
    motion, summary = export_file(args.input, args.format, args.output, load_config(args.config).robot.mjcf)
    print(f"wrote {args.output}: {summary}, {len(motion.base_pose)} frames at {motion.fps:g} fps")
    return 0


if __name__ == "__main__":
    sys.exit(main())
