"""Planner benchmark: per-step time of both base planners and of the decoder, TOPP-RA time per clip.

    python benchmarks/bench_planner.py [--clips demo cmu synthetic] [--repeats N] [--solvers daqp proxqp osqp]
                                       [--replan-every K ...] [--markdown OUT.md]

Each clip (the demo clip, the CMU BVH clips in ../shared/motions/cmu_bvh when present, the synthetic bend /
overhead / squat / drink) is first retargeted by one :class:`~r1opt.pipeline.Pipeline` (per-frame IK and the
trajectory stage, built once; its wall time is the budget: planning should cost < 10 % of it), then
planned with the ``reactive`` planner and the ``mpc`` planner for each solver (and each
``--replan-every`` period, default ``planner.mpc.replan_every``) by one
:class:`~r1opt.planner.ReferencePlanner` per config (models and TOPP-RA constraints built once, as for a
batch of clips). Times are the best of ``--repeats`` runs (one process, wall clock), retargeting
included. Columns: frames in → out, TOPP-RA slowdown, planner, mean / max planner step (µs), decoder
µs per frame, TOPP-RA ms per clip (the at-speed check or re-timing, + the re-timing where the wheels lag), body
FK ms per clip, whole ``plan`` ms and µs per output frame, its share of the retargeting time, the max / RMS base
distance and max yaw error to the (time-scaled) raw base, and the max / 99th-percentile difference between the
base twist re-composed from the wheel commands and the planned one where the base moves
(``meta["wheel_twist_error"]``; target ≤ 0.05 m/s). Timings are wall clock on a shared machine: compare rows of
one run.
"""

from __future__ import annotations

import argparse
import platform
import sys
import time
from pathlib import Path

from rich.console import Console
from rich.table import Table

sys.path.insert(0, str(Path(__file__).resolve().parent))
from clips import benchmark_clips  # noqa: E402

from r1opt.config import Config, load_config  # noqa: E402
from r1opt.io import RawMotion, Reference  # noqa: E402
from r1opt.kinematics import RobotModel  # noqa: E402
from r1opt.pipeline import Pipeline  # noqa: E402
from r1opt.planner import BodyKinematics, ReferencePlanner  # noqa: E402

COLUMNS = ("clip", "frames", "slowdown", "planner", "step µs", "step max µs", "decoder µs/frame",
           "TOPP-RA ms", "FK ms", "plan ms", "plan µs/frame", "plan / retarget", "max err m", "rms err m",
           "max yaw err rad", "wheel twist err max / p99 m/s")


def with_mpc(cfg: Config, solver: str, replan_every: int) -> Config:
    return cfg.override("planner.mpc", cfg.planner.mpc.replace(solver=solver, replan_every=replan_every))


def best_of(repeats: int, function, *args):
    """The result of the fastest of ``repeats`` calls and its wall time (stage timings come from that run)."""
    best, best_seconds = None, float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        result = function(*args)
        seconds = time.perf_counter() - start
        if seconds < best_seconds:
            best, best_seconds = result, seconds
    return best, best_seconds


def row(name: str, raw: RawMotion, reference: Reference, seconds: float, retarget_seconds: float,
        replan_every: int = 1) -> tuple[str, ...]:
    timing, tracking = reference.meta["timings"], reference.meta["tracking"]
    planner = reference.meta["planner"] + (f" k={replan_every}" if replan_every > 1 else "")
    return (
        name, f"{raw.num_frames} → {reference.num_frames}", f"{reference.meta['time_scaling']['slowdown']:.3f}",
        planner, f"{timing['planner_step_mean_s'] * 1e6:.0f}", f"{timing['planner_step_max_s'] * 1e6:.0f}",
        f"{timing['decoder_s'] / reference.num_frames * 1e6:.0f}",
        f"{timing['time_scaling_s'] * 1e3:.1f} + {timing['slip_retiming_s'] * 1e3:.1f}",
        f"{timing['body_fk_s'] * 1e3:.1f}", f"{seconds * 1e3:.1f}", f"{seconds / reference.num_frames * 1e6:.0f}",
        f"{seconds / retarget_seconds:.1%}",
        f"{tracking['max_position_error_m']:.4f}", f"{tracking['rms_position_error_m']:.4f}",
        f"{tracking['max_yaw_error_rad']:.3f}",
        f"{reference.meta['wheel_twist_error']['max_m_s']:.3f} / {reference.meta['wheel_twist_error']['p99_m_s']:.3f}",
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    clips = ("demo", "cmu", "synthetic")
    parser.add_argument("--clips", nargs="+", default=list(clips), choices=clips)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--solvers", nargs="+", default=None, help="MPC solvers (default: planner.mpc.solver)")
    parser.add_argument("--replan-every", nargs="+", type=int, default=None,
                        help="MPC replanning periods (default: planner.mpc.replan_every)")
    parser.add_argument("--markdown", type=Path, help="also write the table as Markdown")
    args = parser.parse_args()
    cfg = load_config()
    pipeline = Pipeline(cfg).build("retarget")
    robot = RobotModel.full(cfg.robot.urdf)
    bodies = BodyKinematics.from_mjcf(cfg.robot.mjcf, robot.link_names)
    mpcs = [(solver, k) for solver in args.solvers or [cfg.planner.mpc.solver]
            for k in args.replan_every or [cfg.planner.mpc.replan_every]]
    planners = {"reactive": ReferencePlanner(cfg, robot, bodies)}
    planners |= {mpc: ReferencePlanner(with_mpc(cfg, *mpc), robot, bodies) for mpc in mpcs}
    rows = []
    for name, motion in benchmark_clips(args.clips, cfg).items():
        raw, retarget_seconds = best_of(args.repeats, pipeline.retarget, motion)
        reference, seconds = best_of(args.repeats, planners["reactive"].plan, raw, "reactive")
        rows.append(row(name, raw, reference, seconds, retarget_seconds))
        for mpc in mpcs:
            reference, seconds = best_of(args.repeats, planners[mpc].plan, raw, "mpc")
            rows.append(row(name, raw, reference, seconds, retarget_seconds, mpc[1]))
    table = Table(title=f"planner benchmark ({platform.processor() or platform.machine()}, best of {args.repeats})")
    for column in COLUMNS:
        table.add_column(column, justify="left" if column in ("clip", "planner") else "right")
    for values in rows:
        table.add_row(*values)
    Console().print(table)
    if args.markdown:
        lines = ["| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
        lines += ["| " + " | ".join(values) + " |" for values in rows]
        args.markdown.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
