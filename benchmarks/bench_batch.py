"""Batch throughput: input frames/s of ``python -m r1opt.batch`` (load → retarget → plan → filter, outputs written)
on real BVH segments, with 1 and/or 2 local workers, and the projected time for the paper's 16,268 sequences.

    python benchmarks/bench_batch.py [--clips 40] [--seconds 13] [--workers 2] [--demo-clips 0] [--repeats 1]
    python benchmarks/bench_batch.py --breakdown [--clips 8]          # one worker's time per stage
    python benchmarks/bench_batch.py --single-clip 40 4 [--repeats 3]  # the retarget CLI per frame vs mink
    python benchmarks/bench_batch.py --first-frame [--repeats 5]       # start to the first retargeted frame

Inputs: ``--clips`` BVH files of ``--seconds`` each cut from the CMU clips of ../shared/motions/cmu_bvh (the
original header, a window of the motion table): clip k comes from file k mod 4 at a start spread over the
file; a file shorter than the window is extended by playing it back and forth (forward, reversed, forward, …:
the motion stays continuous), so every clip is real captured motion. Plus ``--demo-clips`` human ``.npz``
clips of the demo motion. Every run is one ``python -m r1opt.batch`` process started from the shell on an
empty output folder: wall time includes interpreter and worker start-up, imports, model loading and the
summary. Frames are input frames at [human] target_fps (each clip's ``input_frames`` in the manifest),
before any TOPP-RA slowdown. The load average (1 min) is printed before and after each run: this VM's 2 cores
are shared, and wall times are only comparable at equal load (best of ``--repeats``).

Columns: "CPU s" is the CPU time of the batch process, its fork server and workers (start-up included; the
benchmark adopts the fork server, which outlives the batch process by a moment, to count it). "CPU-ms/frame"
is the workers' summed per-clip CPU time (``cpu_time_s``, load to report) over the frames: the steady-state cost
of one frame, which load barely moves; "start-up CPU s" is the rest (imports, model loading, summary). "idle
frames/s" is ``frames / (CPU s / workers)``: the wall rate of the same work on as many idle cores. The two
projections for 16,268 sequences of ``--mean-seconds`` (13 s): at the measured wall rate, and on ``workers``
idle cores (start-up once, then the measured CPU per frame, the clips spread evenly over the workers).
"""

from __future__ import annotations

import argparse
import ctypes
import dataclasses
import json
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from rich.console import Console
from rich.table import Table

from r1opt.config import load_config
from r1opt.human import make_demo_motion, save_human

sys.path.insert(0, str(Path(__file__).resolve().parent))
from clips import CMU_DIR  # noqa: E402

PAPER_SEQUENCES = 16_268


def _split_bvh(path: Path) -> tuple[str, float, list[str]]:
    """Header (through ``MOTION``), frame time and the motion lines of a BVH file."""
    lines = path.read_text().splitlines()
    start = next(i for i, line in enumerate(lines) if line.strip() == "MOTION")
    frame_time = float(lines[start + 2].split(":")[1])
    rows = [line for line in lines[start + 3:] if line.strip()]
    return "\n".join(lines[: start + 1]), frame_time, rows


def write_bvh_segments(root: Path, clips: int, seconds: float) -> None:
    """``clips`` BVH windows of ``seconds`` from the CMU files (see the module docstring)."""
    sources = sorted(CMU_DIR.glob("*.bvh"))
    if not sources:
        raise SystemExit(f"{CMU_DIR}: no CMU BVH clips (../shared is absent); use --clips 0 --demo-clips N")
    parsed = [_split_bvh(path) for path in sources]
    per_file = -(-clips // len(sources))
    for k in range(clips):
        header, frame_time, rows = parsed[k % len(sources)]
        length = int(round(seconds / frame_time))
        cycle = rows + rows[-2:0:-1]  # back and forth: continuous at both turns
        uses = k // len(sources)  # the how-many-th clip of this file: starts evenly spread over the file
        start = uses * len(rows) // per_file
        window = [cycle[(start + i) % len(cycle)] for i in range(length)]
        text = f"{header}\nFrames: {length}\nFrame Time: {frame_time:.7f}\n" + "\n".join(window) + "\n"
        out = root / "CMU" / f"{sources[k % len(sources)].stem}_seg{uses:02d}.bvh"
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(text)


def write_demo_clips(root: Path, clips: int, seconds: float) -> None:
    demo = make_demo_motion(config=load_config().human)
    length = min(int(round(seconds * demo.fps)), demo.num_frames)
    for k in range(clips):
        start = round(k * (demo.num_frames - length) / max(clips - 1, 1))
        part = dataclasses.replace(demo, positions=demo.positions[start:start + length],
                                   rotations=demo.rotations[start:start + length])
        save_human(root / "demo" / f"clip_{k:03d}.npz", part)


def _cpu_seconds() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)  # every waited-for descendant: the workers too
    return usage.ru_utime + usage.ru_stime


def _adopt_orphans() -> None:
    """Make this process the reaper of its orphaned descendants (Linux ``PR_SET_CHILD_SUBREAPER``): the batch's
    fork server and resource tracker outlive the batch process by a moment, and their CPU (the workers' too, which
    the fork server waits for) reaches ``RUSAGE_CHILDREN`` only once this process has waited for them."""
    ctypes.CDLL(None, use_errno=True).prctl(36, 1, 0, 0, 0)  # 36 = PR_SET_CHILD_SUBREAPER


def _reap_orphans() -> None:
    while True:
        try:
            os.waitpid(-1, 0)
        except ChildProcessError:
            return


def run_once(root: Path, out: Path, workers: int) -> tuple[float, float, dict]:
    """One ``python -m r1opt.batch`` process: wall seconds, CPU seconds of it and its workers, its manifest."""
    command = [sys.executable, "-m", "r1opt.batch", str(root), "-o", str(out), "--workers", str(workers),
               "--no-progress"]
    start, cpu = time.perf_counter(), _cpu_seconds()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL, cwd=Path(__file__).resolve().parents[1])
    wall = time.perf_counter() - start
    _reap_orphans()
    return wall, _cpu_seconds() - cpu, json.loads((out / "manifest.json").read_text())


def _cli_seconds(clip: Path, out: Path, extra: list[str]) -> tuple[float, float]:
    """Wall and CPU seconds of one ``python -m r1opt.retarget CLIP -o OUT`` process (parse, retarget, write)."""
    command = [sys.executable, "-m", "r1opt.retarget", str(clip), "-o", str(out), "--no-progress", *extra]
    start, cpu = time.perf_counter(), _cpu_seconds()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL, cwd=Path(__file__).resolve().parents[1])
    return time.perf_counter() - start, _cpu_seconds() - cpu


def single_clip(tmp: Path, long_s: float, short_s: float, repeats: int) -> Table:
    """``python -m r1opt.retarget`` on a long and a short window of one CMU file (best of ``repeats`` each, wall and
    CPU): (long − short) / (frames difference) is the per-frame cost with start-up cancelled, against the mink loop
    (GMR's solver stack, in process, IK only) on the targets of the same long clip."""
    from mink_baseline import MinkRetargeter

    from r1opt.human import load_motion
    from r1opt.retarget import Retargeter, build_targets

    cfg = load_config()
    clips = {}
    for name, seconds in (("long", long_s), ("short", short_s)):
        write_bvh_segments(tmp / name, 1, seconds)
        clips[name] = next((tmp / name).rglob("*.bvh"))
    frames = {name: load_motion(path, cfg.human).num_frames for name, path in clips.items()}
    table = Table(title=f"single clip, one process: {clips['long'].name} windows of {long_s:g} s and {short_s:g} s "
                        f"({frames['long']} and {frames['short']} frames at {cfg.human.target_fps:g} fps)")
    for name in ("run", "load", "long: wall / CPU s", "short: wall / CPU s", "ms/frame wall (CPU)",
                 "frames/s wall (CPU)", "x mink"):
        table.add_column(name, justify="right")
    targets = build_targets(load_motion(clips["long"], cfg.human), cfg.retarget)
    q0, mink_runs = Retargeter(cfg).initial_configuration(targets), []
    for _ in range(repeats):
        baseline, cpu = MinkRetargeter(cfg), time.process_time()
        mink_runs.append((baseline.run(targets, q0).seconds, time.process_time() - cpu))
    mink = [min(run[k] for run in mink_runs) / frames["long"] for k in (0, 1)]
    for label, extra in (("retarget CLI", []), ("retarget CLI --no-trajectory", ["--no-trajectory"])):
        load = os.getloadavg()[0]
        times = {name: [_cli_seconds(path, tmp / f"{name}.pkl", extra) for _ in range(repeats)]
                 for name, path in clips.items()}
        best = {name: (min(w for w, _ in runs), min(c for _, c in runs)) for name, runs in times.items()}
        per_frame = [(best["long"][k] - best["short"][k]) / (frames["long"] - frames["short"]) for k in (0, 1)]
        table.add_row(label, f"{load:.1f}", "{:.2f} / {:.2f}".format(*best["long"]),
                      "{:.2f} / {:.2f}".format(*best["short"]), f"{1e3 * per_frame[0]:.2f} ({1e3 * per_frame[1]:.2f})",
                      f"{1 / per_frame[0]:.0f} ({1 / per_frame[1]:.0f})", f"{mink[0] / per_frame[0]:.2f} "
                      f"({mink[1] / per_frame[1]:.2f})")
    table.add_row("mink + daqp (GMR loop), in process", f"{os.getloadavg()[0]:.1f}", "", "",
                  f"{1e3 * mink[0]:.2f} ({1e3 * mink[1]:.2f})", f"{1 / mink[0]:.0f} ({1 / mink[1]:.0f})", "1")
    return table


def breakdown(tmp: Path, clips: int, seconds: float) -> Table:
    """Where one worker's time goes: ``clips`` CMU windows through the stages in this process (after one warm-up
    clip), each stage timed (wall, one process: at the load shown), the retargeter's and planner's own sub-stage
    timers (``meta.stage_seconds``, ``meta.timings``) splitting theirs; ms per input frame and share."""
    from r1opt.io import save_raw, save_reference, save_report
    from r1opt.pipeline import Pipeline

    write_bvh_segments(tmp / "in", clips, seconds)
    paths = sorted((tmp / "in").rglob("*.bvh"))
    pipeline = Pipeline(load_config()).build()
    totals: dict[str, float] = {}
    frames, load, cpu = 0, os.getloadavg()[0], 0.0

    def timed(name: str, function, *args):
        start = time.perf_counter()
        output = function(*args)
        totals[name] = totals.get(name, 0.0) + time.perf_counter() - start
        return output

    for k, path in enumerate([paths[0], *paths]):
        if k == 1:  # the first clip warms up (lazy imports, compiled kernels' first calls): not counted
            totals, frames, cpu = {}, 0, time.process_time()
        motion = timed("load (parse BVH, FK, resample)", pipeline.load, path)
        raw = timed("retarget", pipeline.retarget, motion)
        for name, value in raw.meta["stage_seconds"].items():
            totals[f"  {name}"] = totals.get(f"  {name}", 0.0) + value
        reference = timed("plan", pipeline.plan, raw)
        for name, value in reference.meta["timings"].items():
            if not name.startswith("planner_step"):
                totals[f"  {name}"] = totals.get(f"  {name}", 0.0) + value
        report = timed("screen", pipeline.screen, reference)
        timed("write raw + reference + report", lambda: (save_raw(tmp / "a.pkl", raw),
                                                         save_reference(tmp / "a.npz", reference, tmp / "a.pkl"),
                                                         save_report(tmp / "a.json", report)))
        frames += motion.num_frames
    cpu = time.process_time() - cpu
    whole = sum(v for name, v in totals.items() if not name.startswith(" "))
    table = Table(title=f"one worker, {clips} CMU windows of {seconds:g} s ({frames} input frames), load "
                        f"{load:.1f}-{os.getloadavg()[0]:.1f}: {1e3 * whole / frames:.2f} ms/frame wall, "
                        f"{1e3 * cpu / frames:.2f} CPU-ms/frame")
    for name in ("stage", "ms/frame", "share"):
        table.add_column(name, justify="right" if name != "stage" else "left")
    for name, value in totals.items():
        table.add_row(name, f"{1e3 * value / frames:.3f}", f"{100 * value / whole:.1f} %")
    return table


#: run in a child ``python -c``: ``python -m r1opt.retarget ARGS`` with its first frame reported (seconds since the
#: process started, from /proc, and its CPU seconds) on stderr as ``first frame: WALL CPU``
_FIRST_FRAME = """
import os, runpy, sys, time
with open(f"/proc/{os.getpid()}/stat") as f:
    ticks = int(f.read().rsplit(")", 1)[1].split()[19])
with open("/proc/uptime") as f:
    started = time.perf_counter() - (float(f.read().split()[0]) - ticks / os.sysconf("SC_CLK_TCK"))
import r1opt.retarget.retargeter as module
frame = module.Retargeter._frame
def first(self, clip, t, q):
    if t == 0:
        q = frame(self, clip, t, q)
        print(f"first frame: {time.perf_counter() - started} {time.process_time()}", file=sys.stderr, flush=True)
        return q
    return frame(self, clip, t, q)
module.Retargeter._frame = first
sys.argv = ["r1opt.retarget", *sys.argv[1:]]
runpy.run_module("r1opt.retarget", run_name="__main__")
"""


def first_frame(tmp: Path, repeats: int) -> Table:
    """Seconds from the start of ``python -m r1opt.retarget CLIP`` (a 13 s CMU window) to its first retargeted frame,
    wall and CPU, best of ``repeats``."""
    write_bvh_segments(tmp, 1, 13.0)
    clip = next(tmp.rglob("*.bvh"))
    runs = []
    for _ in range(repeats):
        load = os.getloadavg()[0]
        command = [sys.executable, "-c", _FIRST_FRAME, str(clip), "-o", str(tmp / "a.pkl"), "--no-progress"]
        done = subprocess.run(command, check=True, capture_output=True, text=True,
                              cwd=Path(__file__).resolve().parents[1])
        line = next(line for line in done.stderr.splitlines() if line.startswith("first frame:"))
        runs.append((*map(float, line.split()[2:]), load))
    table = Table(title=f"python -m r1opt.retarget {clip.name}: first retargeted frame after process start")
    for name in ("best wall s", "its CPU s", "its load", f"all {repeats} wall s"):
        table.add_column(name, justify="right")
    wall, cpu, load = min(runs)
    table.add_row(f"{wall:.2f}", f"{cpu:.2f}", f"{load:.1f}", " ".join(f"{run[0]:.2f}" for run in runs))
    return table


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--clips", type=int, default=40, help="BVH segments cut from the CMU clips")
    parser.add_argument("--seconds", type=float, default=13.0, help="length of each clip")
    parser.add_argument("--demo-clips", type=int, default=0, help="demo-motion clips added to the BVH segments")
    parser.add_argument("--workers", type=int, nargs="+", default=[2])
    parser.add_argument("--repeats", type=int, default=1, help="runs per worker count; the fastest is reported")
    parser.add_argument("--mean-seconds", type=float, default=13.0, help="assumed mean sequence length (projection)")
    parser.add_argument("--single-clip", type=float, nargs=2, metavar=("LONG_S", "SHORT_S"),
                        help="instead: python -m r1opt.retarget on a long and a short CMU window against the mink loop")
    parser.add_argument("--breakdown", action="store_true",
                        help="instead: the per-stage time of --clips windows in this process (one worker's view)")
    parser.add_argument("--first-frame", action="store_true",
                        help="instead: seconds to the first retargeted frame of python -m r1opt.retarget (--repeats)")
    args = parser.parse_args()
    _adopt_orphans()
    if args.first_frame:
        with tempfile.TemporaryDirectory() as tmp:
            Console(width=None if sys.stdout.isatty() else 160).print(first_frame(Path(tmp), max(args.repeats, 1)))
        return
    if args.breakdown:
        with tempfile.TemporaryDirectory() as tmp:
            Console(width=None if sys.stdout.isatty() else 160).print(breakdown(Path(tmp), args.clips, args.seconds))
        return
    if args.single_clip:
        with tempfile.TemporaryDirectory() as tmp:
            Console(width=None if sys.stdout.isatty() else 160).print(single_clip(Path(tmp), *args.single_clip,
                                                                                  max(args.repeats, 1)))
        return
    target_fps = load_config().human.target_fps
    table = Table(title=f"r1opt.batch on {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs: "
                        f"{args.clips} BVH segments + {args.demo_clips} demo clips of {args.seconds:g} s")
    for name in ("workers", "clips", "frames", "load", "wall s", "frames/s", "CPU s", "start-up CPU s",
                 "CPU-ms/frame", "idle frames/s", "passed", f"{PAPER_SEQUENCES} x {args.mean_seconds:g} s: h (idle h)"):
        table.add_column(name, justify="right")
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp) / "in"
        write_bvh_segments(root, args.clips, args.seconds)
        write_demo_clips(root, args.demo_clips, args.seconds)
        for workers in args.workers:
            runs = []
            for r in range(args.repeats):
                before = os.getloadavg()[0]
                runs.append((*run_once(root, Path(tmp) / f"out{workers}_{r}", workers), before, os.getloadavg()[0]))
            wall, cpu, manifest, before, after = min(runs, key=lambda run: run[0])
            clips = manifest["clips"]
            frames = sum(c["input_frames"] for c in clips)
            busy = sum(c["cpu_time_s"] for c in clips)
            failures += [(workers, c) for c in clips if c["status"] == "failed"]
            dataset_frames = PAPER_SEQUENCES * args.mean_seconds * target_fps
            projected_h = dataset_frames / (frames / wall) / 3600
            idle_h = ((cpu - busy) + dataset_frames * busy / frames) / workers / 3600
            table.add_row(str(workers), str(len(clips)), str(frames), f"{before:.1f}-{after:.1f}", f"{wall:.1f}",
                          f"{frames / wall:.0f}", f"{cpu:.1f}", f"{cpu - busy:.1f}", f"{1000 * busy / frames:.2f}",
                          f"{frames / (cpu / workers):.0f}", str(sum(c["status"] == "passed" for c in clips)),
                          f"{projected_h:.2f} ({idle_h:.2f})")
    console = Console(width=None if sys.stdout.isatty() else 160)
    console.print(table)
    for workers, clip in failures:
        console.print(f"{workers} workers: {clip['path']} failed: {clip['reason']}")


if __name__ == "__main__":
    main()
