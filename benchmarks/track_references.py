"""The tracking evaluation's references: windows of the developers' clips that pass screening, as reference files.

    PYTHONPATH=. python benchmarks/track_references.py -o DIR [--seconds 3] [--stride 3] [--count 16]
        [--clips demo synthetic cmu]

Each clip of :func:`clips.benchmark_clips` (the demo, the synthetic bend / overhead / squat / drink, the CMU clips
of ``../shared``) is cut into windows of ``--seconds`` starting every ``--stride`` seconds (default: consecutive);
each window goes through the pipeline (retarget, plan, the ``[feasibility]`` screening: paper §10) and is written
as ``DIR/<clip>_<start frame>.npz`` when it passes, until ``--count`` references. A table lists every window's
verdict. It also writes ``DIR/ablation/circle_walk.npz``, the planned reference of :func:`circle_walk` (the turning
reference of the planner-and-contact ablation; the paper's is a "circle walk", its motion D). Then
``python -m r1opt.track eval DIR/*.npz -o EVAL --ablation DIR/ablation/circle_walk.npz`` trains and evaluates a
policy on each.
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import numpy as np
from clips import MarkdownTable, benchmark_clips

from r1opt.config import load_config
from r1opt.errors import R1optError
from r1opt.io import RawMotion, save_reference
from r1opt.pipeline import Pipeline
from r1opt.planner import plan_reference


def circle_walk(seconds: float = 6.0, radius: float = 0.8, speed: float = 0.4, fps: float = 30.0) -> RawMotion:
    """A walk along a circle, facing along it (yaw rate ``speed / radius``), the elbows bending."""
    t = np.arange(round(seconds * fps)) / fps
    angle = speed / radius * t
    base = np.c_[radius * np.sin(angle), radius * (1 - np.cos(angle)), angle]
    joints = np.zeros((len(t), 18))
    joints[:, 7] = joints[:, 14] = -0.3 * (1 - np.cos(2 * t))  # the elbows (arm_joint4) bend and stretch
    return RawMotion(fps, base, joints, {"dataset": "synthetic", "name": "circle_walk"})


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("-o", "--output", type=Path, required=True)
    parser.add_argument("--seconds", type=float, default=3.0)
    parser.add_argument("--stride", type=float, help="seconds between window starts (default: --seconds)")
    parser.add_argument("--count", type=int, default=16)
    parser.add_argument("--clips", nargs="+", default=["demo", "synthetic", "cmu"])
    args = parser.parse_args()
    config = load_config()
    pipeline = Pipeline(config)
    args.output.mkdir(parents=True, exist_ok=True)
    table, kept = MarkdownTable(["window", "frames", "status", "first failure / file"]), 0
    for name, motion in benchmark_clips(args.clips, config).items():
        width, stride = round(args.seconds * motion.fps), round((args.stride or args.seconds) * motion.fps)
        for start in range(0, motion.num_frames - width + 1, stride):
            if kept >= args.count:
                break
            window = dataclasses.replace(motion, positions=motion.positions[start : start + width],
                                         rotations=motion.rotations[start : start + width],
                                         source={**motion.source, "frames": [start, start + width]})
            try:
                result = pipeline.run(window)
            except R1optError as exc:
                table.add([f"{name} @{start}", str(width), "failed", str(exc)[:80]])
                continue
            if result.report.passed:
                path = args.output / f"{name}_{start}.npz"
                save_reference(path, result.reference)
                kept += 1
            cell = path.name if result.report.passed else str(result.report.first_failure)
            table.add([f"{name} @{start}", str(result.reference.num_frames), result.report.status, cell])
    table.finish()
    (args.output / "ablation").mkdir(exist_ok=True)
    save_reference(args.output / "ablation" / "circle_walk.npz", plan_reference(circle_walk(), config))
    print(f"{kept} references in {args.output}, the ablation's circle walk in {args.output / 'ablation'}")


if __name__ == "__main__":
    main()
