"""``python -m r1opt.eval RAW.pkl [RAW.pkl ...] [-o DIR] [--plot DIR] [--config F]``: the paper's metrics table.

Prints the macro-averaged table (mean, std, range over motions) and the executability table per motion
(:mod:`r1opt.eval.executability`: joint steps and speeds, base heading drift, worst-side elbow / wrist, seeded frames)
and, with ``-o``, writes ``metrics.csv`` (per-motion rows + summary) and ``metrics.md`` (both tables).
``--plot DIR`` writes the figures of
:mod:`r1opt.eval.plots` (``metrics.png``, ``link_errors.csv``; with ``--arm-ablation`` /
``--canonical-ablation`` the paper's Fig. 3 / Fig. 5 layouts from two earlier ``link_errors.csv``).
A RAW may be GMR's robot-motion pickle of the R1 Pro: it has no IK targets, so ``--targets OURS.pkl`` scores every
RAW against the targets of r1opt's raw file of the same clip (``--targets-start K``: from its frame K), and
``--register`` first moves each robot trajectory by the planar rigid motion that best fits the targets
(GMR keeps the capture's world frame, r1opt centres it).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from r1opt.config import load_config
from r1opt.errors import command


@command
def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m r1opt.eval", description=__doc__.splitlines()[0])
    parser.add_argument("raw", nargs="*", help="raw .pkl files written by python -m r1opt.retarget")
    parser.add_argument("-o", "--out-dir", help="write metrics.csv and metrics.md here")
    parser.add_argument("--config", help="config TOML (default configs/r1pro.toml)")
    parser.add_argument("--plot", metavar="DIR",
                        help="write metrics.png and link_errors.csv (and the ablation figures) here")
    parser.add_argument("--metrics-csv", help="with --plot and no RAW: plot this metrics.csv")
    parser.add_argument("--arm-ablation", nargs=2, metavar=("BASELINE", "ABLATION"),
                        help="with --plot: link_errors.csv of the shoulder-rooted and uniform-root runs (paper Fig. 3)")
    parser.add_argument("--canonical-ablation", nargs=2, metavar=("NO_NORM", "CANONICAL"),
                        help="with --plot: link_errors.csv without and with canonical-shape FK (paper Fig. 5)")
    parser.add_argument("--targets", metavar="OURS.pkl",
                        help="score every RAW against the IK targets of this r1opt raw file (e.g. GMR's output)")
    parser.add_argument("--targets-start", type=int, default=0, metavar="K",
                        help="with --targets: RAW frame 0 is its frame K (GMR's smplx_to_robot.py skips frame 0: 1)")
    parser.add_argument("--register", action="store_true",
                        help="fit each robot trajectory to its targets by a planar rigid motion before scoring")
    args = parser.parse_args(argv)
    plot_inputs = (args.metrics_csv, args.arm_ablation, args.canonical_ablation)
    if any(v is not None for v in plot_inputs) and not args.plot:
        parser.error("--metrics-csv, --arm-ablation and --canonical-ablation need --plot DIR")
    if not args.raw and all(v is None for v in plot_inputs):
        parser.error("give RAW files, or --plot DIR with --metrics-csv / --arm-ablation / --canonical-ablation")
    if args.raw and args.metrics_csv:
        parser.error("--metrics-csv replaces RAW files: give one or the other")
    from r1opt.eval.executability import executability
    from r1opt.eval.metrics import (  # after parsing:
        METRICS,
        link_trajectories,
        macro_average,
        motion_metrics,
        register_planar,
        with_targets,
    )
    from r1opt.eval.report import executability_markdown, per_motion_csv, summary_markdown  # --help: no Pinocchio
    from r1opt.io.atomic import atomic_write_bytes
    from r1opt.io.raw import load_raw
    from r1opt.kinematics.robot import RobotModel

    cfg = load_config(args.config)
    robot = RobotModel.ik(cfg.robot.urdf)
    raws = [load_raw(p) for p in args.raw]
    if args.targets:
        source = load_raw(args.targets)
        raws = [with_targets(raw, source, args.targets_start, args.targets) for raw in raws]
    trajectories = [link_trajectories(raw, robot) for raw in raws]
    if args.register:
        trajectories = [register_planar(traj) for traj in trajectories]
    per_motion = [motion_metrics(traj, cfg.eval) for traj in trajectories]
    speed_limits = robot.velocity_limits()[3:]
    executable = [executability(raw, traj, speed_limits, cfg.eval) for raw, traj in zip(raws, trajectories)]
    names = [Path(p).stem for p in args.raw]
    if args.plot:
        from r1opt.eval.plots import write_plots  # matplotlib only when plotting
        values = np.array([[m[k] for k in METRICS] for m in per_motion]) if per_motion else None
        written = write_plots(Path(args.plot), cfg, names, values, trajectories, *plot_inputs)
        print("wrote " + ", ".join(str(p) for p in written))
    if not raws:
        return 0
    summary = macro_average(per_motion)
    table = summary_markdown(summary, len(raws)) + "\n" + executability_markdown(names, executable)
    print(table, end="")
    if args.out_dir:
        out = Path(args.out_dir)
        atomic_write_bytes(out / "metrics.csv", per_motion_csv(names, per_motion, summary).encode())
        atomic_write_bytes(out / "metrics.md", table.encode())
        print(f"wrote {out / 'metrics.csv'} and {out / 'metrics.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
