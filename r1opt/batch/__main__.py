"""``python -m r1opt.batch INPUT_DIR -o OUT_DIR [--workers N] [--backend local|ray] [--manifest SET.toml] [...]``

Retarget, plan and screen every clip under INPUT_DIR (AMASS ``.npz`` except ``*_stagei.npz``, ``.bvh``, human
``.npz``), or exactly the clips of a fixed motion set (``--manifest``, paths relative to INPUT_DIR). Writes per
clip ``<path>.raw.pkl``, ``<path>.ref.npz``, ``<path>.report.json`` under OUT_DIR, then ``summary.csv``,
``summary.md`` and ``manifest.json``. Finished clips (same config hash, same input) are skipped on a rerun.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from rich.console import Console
from rich.table import Table

from r1opt.config import load_config
from r1opt.errors import command

if TYPE_CHECKING:
    from r1opt.batch.worker import ClipRecord


def _print_summary(out_dir: Path, records: list[ClipRecord]) -> None:
    from r1opt.batch.summary import HEADER, row_cells, summarize

    table = Table(title=f"feasibility screening: {out_dir}")
    for name in HEADER:
        table.add_column(name)
    for row in summarize(records):
        table.add_row(*row_cells(row))
    console = Console(width=None if sys.stdout.isatty() else 160)
    console.print(table)
    resumed = sum(r.resumed for r in records)
    console.print(f"{len(records)} inputs ({resumed} resumed); manifest: {out_dir / 'manifest.json'}")


@command
def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m r1opt.batch", description=__doc__.splitlines()[0])
    parser.add_argument("input_dir", type=Path, help="dataset root (clips are named by their path under it)")
    parser.add_argument("-o", "--output-dir", type=Path, required=True)
    parser.add_argument("--workers", type=int, help="parallel workers (default: [batch] workers)")
    parser.add_argument("--backend", choices=("local", "ray"), default="local")
    parser.add_argument("--address", help="Ray cluster address (default: start a local Ray)")
    parser.add_argument("--manifest", type=Path, help="run exactly this fixed motion set (manifests/*.toml)")
    parser.add_argument("--rollout", action="store_true", help="append the MuJoCo rollout layer to the screening")
    parser.add_argument("--body-model", help="SMPL-X / SMPL-H body model file for AMASS clips")
    parser.add_argument("--config", type=Path, help="config TOML (default: configs/r1pro.toml)")
    parser.add_argument("--force", action="store_true", help="redo every clip (no resume)")
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args(argv)
    from r1opt.batch.clips import discover_clips  # after parsing: --help loads no numerical library
    from r1opt.batch.manifest import load_motion_set
    from r1opt.batch.pipeline import run_batch
    from r1opt.feasibility import with_rollout

    config = load_config(args.config)
    config = with_rollout(config) if args.rollout else config
    if args.manifest is not None:
        motion_set = load_motion_set(args.manifest)
        clips = motion_set.clips(args.input_dir.resolve(), config.batch.manifest_suffixes)
        run_info = {"motion_set": motion_set.name, "manifest": str(args.manifest)}
    else:
        clips = discover_clips(args.input_dir, config.batch.exclude_suffixes, skip=(args.output_dir,))
        run_info = {"input_dir": str(args.input_dir)}
    workers = args.workers or config.batch.workers
    if workers < 1:
        print(f"error: --workers: expected at least 1, got {workers}", file=sys.stderr)
        return 2
    records = run_batch(clips, args.output_dir, config, workers, args.backend, args.address, args.body_model,
                        progress=not args.no_progress, run_info=run_info, force=args.force)
    _print_summary(args.output_dir, records)
    return 0


if __name__ == "__main__":
    sys.exit(main())
