"""``python -m r1opt.batch INPUT_DIR -o OUT_DIR [--workers N] [--backend local|ray] [--manifest SET.toml] [...]``

Retarget, plan and screen every clip under INPUT_DIR (AMASS ``.npz`` except ``*_stagei.npz``, ``.bvh``, human
``.npz``), or exactly the clips of a fixed motion set (``--manifest``, paths relative to INPUT_DIR). Writes per
clip ``<path>.raw.pkl``, ``<path>.ref.npz``, ``<path>.report.json`` under OUT_DIR, then ``summary.csv``,
``summary.md`` and ``manifest.json``. Finished clips (same config hash, same input) are skipped on a rerun.

Across machines sharing one filesystem: run ``--shard K/N`` on machine K (each writes its clips and
``manifest.shard-K-of-N.json``); once all are done, one run without ``--shard`` resumes every clip (nothing is
redone) and writes the summary and manifest of the whole set.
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


def _shard(text: str) -> tuple[int, int]:
    """``K/N`` with ``1 <= K <= N``."""
    try:
        k, n = (int(part) for part in text.split("/"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected K/N such as 2/8, got {text!r}") from None
    if not 1 <= k <= n:
        raise argparse.ArgumentTypeError(f"expected 1 <= K <= N, got {text!r}")
    return k, n


def _positive(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected at least 1, got {value}")
    return value


def _print_summary(out_dir: Path, records: list[ClipRecord], tag: str) -> None:
    from r1opt.batch.summary import HEADER, row_cells, summarize

    table = Table(title=f"feasibility screening: {out_dir}")
    for name in HEADER:
        table.add_column(name)
    for row in summarize(records):
        table.add_row(*row_cells(row))
    console = Console(width=None if sys.stdout.isatty() else 160)
    console.print(table)
    resumed = sum(r.resumed for r in records)
    console.print(f"{len(records)} inputs ({resumed} resumed); manifest: {out_dir / f'manifest{tag}.json'}")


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
    parser.add_argument("--shard", type=_shard, metavar="K/N",
                        help="run only shard K of N (every N-th clip from the K-th; summary/manifest tagged "
                             ".shard-K-of-N): one per machine on a shared output folder")
    parser.add_argument("--limit", type=_positive, metavar="N", help="run only the first N clips (of the shard)")
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args(argv)
    from r1opt.batch.runner import start_worker_server  # after parsing: --help loads nothing heavy

    if args.backend == "local":
        start_worker_server()  # imports the stages while this process reads the config and finds the clips
    from r1opt.batch.clips import discover_clips, select_clips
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
    clips = select_clips(clips, args.shard, args.limit)
    tag = f".shard-{args.shard[0]}-of-{args.shard[1]}" if args.shard else ""
    run_info |= {"shard": list(args.shard) if args.shard else None, "limit": args.limit}
    records = run_batch(clips, args.output_dir, config, workers, args.backend, args.address, args.body_model,
                        progress=not args.no_progress, run_info=run_info, force=args.force, tag=tag)
    _print_summary(args.output_dir, records, tag)
    return 0


if __name__ == "__main__":
    sys.exit(main())
