"""Batch throughput: clips/s and frames/s of ``python -m r1opt.batch`` (load → retarget → plan → filter,
outputs written) with 1 and 2 local workers, and the projected time for the paper's 16,268 sequences.

    python benchmarks/bench_batch.py [--clips N] [--seconds S] [--workers 1 2] [--mean-seconds M]

Inputs: N human ``.npz`` clips of S seconds cut from the demo motion (walk, reach, bend, squat) plus the
CMU BVH clips of ../shared/motions/cmu_bvh when present. Every run starts from an empty output folder
(no resume); wall time includes the worker start-up; frames are the retargeted input frames at
[human] target_fps (the raw files), before any TOPP-RA slowdown; "ms/frame in worker" is the summed per-clip
processing time (load to report) over the frames, i.e. the steady-state cost of one frame on one worker.
The projection scales the measured frames/s to 16,268 clips of M seconds each (default 13 s: AMASS has
> 40 h in > 11,000 motions); it assumes the machine is otherwise idle.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import platform
import shutil
import tempfile
import time
from pathlib import Path

from rich.console import Console
from rich.table import Table

from r1opt.batch import discover_clips, run_batch
from r1opt.config import load_config
from r1opt.human import make_demo_motion, save_human
from r1opt.io import load_raw

sys.path.insert(0, str(Path(__file__).resolve().parent))
from clips import CMU_DIR  # noqa: E402
PAPER_SEQUENCES = 16_268


def write_inputs(root: Path, clips: int, seconds: float) -> None:
    cfg = load_config()
    demo = make_demo_motion(config=cfg.human)
    length = int(round(seconds * demo.fps))
    starts = [round(k * (demo.num_frames - length) / max(clips - 1, 1)) for k in range(clips)]
    for k, start in enumerate(starts):
        part = dataclasses.replace(demo, positions=demo.positions[start : start + length],
                                   rotations=demo.rotations[start : start + length])
        save_human(root / "demo" / f"clip_{k:03d}.npz", part)
    if CMU_DIR.is_dir():
        (root / "CMU").mkdir()
        for path in sorted(CMU_DIR.glob("*.bvh")):
            shutil.copy(path, root / "CMU" / path.name)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--clips", type=int, default=8, help="demo clips")
    parser.add_argument("--seconds", type=float, default=3.0, help="length of each demo clip")
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--mean-seconds", type=float, default=13.0, help="assumed mean sequence length for the projection")
    args = parser.parse_args()
    cfg = load_config()
    table = Table(title=f"r1opt.batch on {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs")
    for name in ("workers", "clips", "frames", "wall s", "clips/s", "frames/s", "ms/frame in worker", "passed",
                 f"{PAPER_SEQUENCES} seqs (h)"):
        table.add_column(name, justify="right")
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp) / "in"
        write_inputs(root, args.clips, args.seconds)
        clips = discover_clips(root, cfg.batch.exclude_suffixes)
        for workers in args.workers:
            start = time.perf_counter()
            records = run_batch(clips, Path(tmp) / f"out{workers}", cfg, workers, progress=False)
            wall = time.perf_counter() - start
            out = Path(tmp) / f"out{workers}"
            frames = sum(load_raw(out / r.outputs["raw"]).num_frames for r in records if "raw" in r.outputs)
            busy = sum(r.processing_time_s for r in records)
            failures += [(workers, r) for r in records if r.status == "failed"]
            projected_h = PAPER_SEQUENCES * args.mean_seconds * 30.0 / (frames / wall) / 3600
            table.add_row(str(workers), str(len(records)), str(frames), f"{wall:.1f}", f"{len(records) / wall:.2f}",
                          f"{frames / wall:.0f}", f"{1000 * busy / frames:.2f}", str(sum(r.status == "passed" for r in records)), f"{projected_h:.1f}")
    console = Console(width=None if sys.stdout.isatty() else 160)
    console.print(table)
    for workers, record in failures:
        console.print(f"{workers} workers: {record.path} failed: {record.reason}")


if __name__ == "__main__":
    main()
