"""Robustness and executability of the retargeter on the clips that break a local IK (issue #11).

    python benchmarks/bench_robustness.py [--clips demo cmu synthetic] [--markdown OUT.md] [--config F]

For each clip (the demo, the CMU BVH clips of ../shared when present, the synthetic bend / overhead / squat / drink of
:mod:`r1opt.human.synthetic`) the full Algorithm 1 runs once with the configured solver; the table has the
paper's fidelity columns (mean ground-referenced position error over the task links, shoulder-relative elbow /
wrist, elbow / wrist orientation error; against the targets as built) next to the columns of
:mod:`r1opt.eval.executability`: largest one-frame joint step, frames with a step > 0.3 rad, max joint speed
over its URDF limit, base heading drift against the person's, worst-side elbow / wrist error (mean, max),
frames where an arm seed won, and the IK's frames/s (one process; timings vary with the machine's load).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from clips import MarkdownTable, benchmark_clips  # noqa: E402

from r1opt.config import load_config  # noqa: E402
from r1opt.eval.executability import executability  # noqa: E402
from r1opt.eval.metrics import link_trajectories, motion_metrics  # noqa: E402
from r1opt.retarget import Retargeter  # noqa: E402
from r1opt.retarget.pipeline import to_raw  # noqa: E402

COLUMNS = ("clip (frames)", "frames/s", "pos err m", "elbow m", "wrist m", "elbow / wrist rot deg", "max step rad",
           "steps > 0.3",
           "speed / limit", "heading drift rad", "worst elbow mean / max m", "worst wrist mean / max m", "seeded")


def row(name: str, motion, retargeter: Retargeter, robot, cfg) -> list[str]:
    start = time.perf_counter()
    result = retargeter.run(motion)
    seconds = time.perf_counter() - start
    raw = to_raw(result, motion, cfg, seconds)
    traj = link_trajectories(raw, robot)
    fidelity = motion_metrics(traj, cfg.eval)
    ex = executability(raw, traj, robot.velocity_limits()[3:], cfg.eval)
    return [f"{name} ({raw.num_frames})", f"{raw.num_frames / seconds:.0f}",
            f"{np.linalg.norm(traj.robot_pos - traj.target_pos, axis=-1).mean():.4f}",
            f"{fidelity['elbow_shoulder_pos']:.3f}",
            f"{fidelity['wrist_shoulder_pos']:.3f}",
            f"{fidelity['elbow_ground_rot']:.1f} / {fidelity['wrist_ground_rot']:.1f}",
            f"{ex.max_joint_step:.2f}", f"{ex.frames_step_over}",
            f"{ex.max_speed_ratio:.1f}", f"{ex.base_heading_drift:.2f}",
            f"{ex.worst_elbow_mean:.3f} / {ex.worst_elbow_max:.3f}",
            f"{ex.worst_wrist_mean:.3f} / {ex.worst_wrist_max:.3f}",
            f"{ex.seeded_frames}"]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--clips", nargs="+", default=["demo", "cmu", "synthetic"])
    parser.add_argument("--config", help="config TOML (default configs/r1pro.toml)")
    parser.add_argument("--markdown", help="also write the table here")
    args = parser.parse_args(argv)
    cfg = load_config(args.config)
    retargeter = Retargeter(cfg)
    robot = retargeter.robot
    table = MarkdownTable(COLUMNS)
    for name, motion in benchmark_clips(args.clips, cfg).items():
        table.add(row(name, motion, retargeter, robot, cfg))
    table.finish(args.markdown)
    return 0


if __name__ == "__main__":
    sys.exit(main())
