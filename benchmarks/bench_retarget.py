"""Retargeting benchmark: every QP backend and both modes, against mink (GMR's stack), same targets.

    python benchmarks/bench_retarget.py [--clips demo cmu] [--backends proxsuite daqp ...] [--frames N]
                                        [--markdown OUT.md]

For each clip (the demo clip, and the CMU BVH clips in ../shared/motions/cmu_bvh when present), the
targets are built once; every solver then runs on exactly those targets from the same start. One table:
frames/s (wall, one process), CPU (process) ms per frame (a loaded machine inflates it less than wall time, but
it does: compare rows of one run), per-stage ms per frame, mean task position / rotation error (FK of the
result against the targets, all task links), max joint-limit violation, QP fallbacks, iterations/frame.
The r1opt rows run the whole Algorithm 1 (both tables, squat blend + arm re-IK, yaw safeguard, posture
regularisation); the "IK only" row runs the configured solver on GMR's problem (no posture, yaw or squat
step); the mink row runs GMR's two-table loop only. Each row is the best of ``--repeat`` runs, taken
round-robin over a clip's rows (:func:`best_of`), its wall and CPU times each their own best; "× mink" is the
ratio of mink's CPU time to the row's.
With ``qp.box_active_set_changes > 0`` (the default) a backend is only called for the QPs the exact box active-set
solve does not settle.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np
import pinocchio as pin
from rich.console import Console
from rich.table import Table

sys.path.insert(0, str(Path(__file__).resolve().parent))
from clips import benchmark_clips  # noqa: E402
from mink_baseline import MinkRetargeter  # noqa: E402

from r1opt.config import Config, load_config  # noqa: E402
from r1opt.human import HumanMotion  # noqa: E402
from r1opt.kinematics import RobotModel  # noqa: E402
from r1opt.pipeline import Pipeline  # noqa: E402
from r1opt.qp import BACKENDS  # noqa: E402
from r1opt.retarget import Retargeter, TargetSequence, build_targets  # noqa: E402


def clips(names: list[str], cfg: Config, frames: int | None) -> dict[str, HumanMotion]:
    out = benchmark_clips(names, cfg)
    return {k: _truncate(m, frames) for k, m in out.items()} if frames else out


def _truncate(m: HumanMotion, frames: int) -> HumanMotion:
    return HumanMotion(m.fps, m.joint_names, m.positions[:frames], m.rotations[:frames], m.source)


def task_errors(robot: RobotModel, q: np.ndarray, targets: TargetSequence) -> tuple[float, float]:
    """Mean position (m) and rotation (deg) error over frames and task links."""
    pos, rot = [], []
    for t in range(q.shape[0]):
        robot.update(q[t])
        for k, link in enumerate(targets.link_names):
            M = robot.frame_placement(link)
            pos.append(np.linalg.norm(M.translation - targets.positions[t, k]))
            rot.append(np.linalg.norm(pin.log3(targets.rotations[t, k].T @ M.rotation)))
    return float(np.mean(pos)), float(np.degrees(np.mean(rot)))


def limit_violation(robot: RobotModel, q: np.ndarray) -> float:
    lower, upper = robot.position_limits()
    return float(max(0.0, (lower - q).max(), (q - upper).max()))


def ik_only(cfg: Config) -> Config:
    """The problem GMR solves: Algorithm 1 without its additions to the IK (posture regularisation, yaw
    safeguard, squat substitution, shoulder re-rooting, arm seeding, frame velocity bound), each table to convergence
    as GMR's loop does (no first-table step cap), so that solver speed and task error compare like for like."""
    rt = cfg.retarget
    return cfg.replace(retarget=rt.replace(
        stage1_iterations=cfg.qp.max_iterations,
        yaw=rt.yaw.replace(enabled=False),
        squat=rt.squat.replace(h_mid=-100.0),  # α ≈ 0 < α_guard: ρ = 0 on every frame
        posture=rt.posture.replace(torso_weight=0.0, smoothness_weight=0.0),
        reroot=rt.reroot.replace(enabled=False), seeding=rt.seeding.replace(enabled=False),
        frame_velocity_limit=False))


@dataclass(frozen=True)
class Row:
    """One table row: a solver set up on one clip. ``run_once`` returns (wall seconds, CPU seconds, output);
    ``describe`` makes the row's result dict from the fastest run's output and wall time."""

    solver: str
    run_once: Callable[[], tuple[float, float, object]]
    describe: Callable[[object, float], dict]


def r1opt_row(cfg: Config, motion: HumanMotion, backend: str, mode: str, label: str = "") -> Row:
    retargeter = Pipeline(cfg.replace(qp=cfg.qp.replace(backend=backend, mode=mode))).retargeter
    solver = f"r1opt {backend}/{mode}{label}"

    def run_once() -> tuple[float, float, object]:
        start, cpu_start = time.perf_counter(), time.process_time()
        result = retargeter.run(motion)
        return time.perf_counter() - start, time.process_time() - cpu_start, result

    def describe(result, seconds: float) -> dict:
        T = result.num_frames
        return {"solver": solver, "fps": T / seconds, "q": np.c_[result.base_pose, result.joint_pos],
                "targets": result.targets, "stages": {k: 1e3 * v / T for k, v in result.timings.items()},
                "fallbacks": int(result.fallbacks.sum()), "iterations": float(result.iterations.mean())}

    return Row(solver, run_once, describe)


def mink_row(cfg: Config, targets: TargetSequence) -> Row:
    q0 = Retargeter(cfg).initial_configuration(targets)
    solver = "mink + daqp (GMR loop)"

    def run_once() -> tuple[float, float, object]:
        run = MinkRetargeter(cfg).run(targets, q0)
        return run.seconds, run.cpu_seconds, run

    def describe(run, seconds: float) -> dict:
        T = run.q.shape[0]
        return {"solver": solver, "fps": T / seconds, "q": run.q, "targets": targets,
                "stages": {"ik (both tables)": 1e3 * seconds / T}, "fallbacks": 0,
                "iterations": float(run.iterations.mean())}

    return Row(solver, run_once, describe)


def best_of(rows: list[Row], repeat: int) -> list[dict]:
    """Every row once per round, ``repeat`` rounds; each row keeps its fastest run. Spreading a row's runs
    over the whole measurement keeps a slow spell of this shared machine from landing on one row. Each result dict
    gains ``cpu_ms``: the row's best CPU time per frame."""
    best: list[tuple[float, object]] = [(float("inf"), None)] * len(rows)
    cpu = [float("inf")] * len(rows)
    for _ in range(repeat):
        for k, row in enumerate(rows):
            seconds, cpu_seconds, output = row.run_once()
            cpu[k] = min(cpu[k], cpu_seconds)
            if seconds < best[k][0]:
                best[k] = (seconds, output)
    described = [row.describe(output, seconds) for row, (seconds, output) in zip(rows, best)]
    return [{**d, "cpu_ms": 1e3 * c / d["q"].shape[0]} for d, c in zip(described, cpu)]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--clips", nargs="+", default=["demo", "cmu"])
    parser.add_argument("--backends", nargs="+", default=list(BACKENDS))
    parser.add_argument("--modes", nargs="+", default=["weighted", "hierarchical"])
    parser.add_argument("--frames", type=int, help="truncate every clip to this many frames")
    parser.add_argument("--no-mink", action="store_true")
    parser.add_argument("--repeat", type=int, default=3,
                        help="best of this many runs per row (round-robin over the rows)")
    parser.add_argument("--markdown", help="also write the table as Markdown here")
    args = parser.parse_args(argv)
    cfg = load_config()
    robot = RobotModel.ik(cfg.robot.urdf)
    console = Console()
    cpu = platform.processor() or platform.machine()
    table = Table(title=f"Retargeting on {cpu}, {os.cpu_count()} cores, one process")
    columns = ["clip", "solver", "frames/s", "cpu ms/frame", "× mink (cpu)", "ms/frame by stage", "pos err m",
               "rot err deg", "max limit viol",
               "fallbacks", "iter/frame"]
    for c in columns:
        table.add_column(c)
    rows = []
    for name, motion in clips(args.clips, cfg, args.frames).items():
        table_rows = [r1opt_row(cfg, motion, b, m) for m in args.modes for b in args.backends]
        table_rows.append(r1opt_row(ik_only(cfg), motion, cfg.qp.backend, cfg.qp.mode, ", IK only"))
        if not args.no_mink:
            table_rows.append(mink_row(cfg, build_targets(motion, cfg.retarget)))
        runs = best_of(table_rows, args.repeat)
        mink_cpu = runs[-1]["cpu_ms"] if not args.no_mink else float("nan")
        for run in runs:
            pos, rot = task_errors(robot, run["q"], run["targets"])
            stages = ", ".join(f"{k} {v:.2f}" for k, v in run["stages"].items())
            row = [f"{name} ({motion.num_frames})", run["solver"], f"{run['fps']:.0f}", f"{run['cpu_ms']:.3f}",
                   f"{mink_cpu / run['cpu_ms']:.2f}", stages, f"{pos:.4f}",
                   f"{rot:.2f}", f"{limit_violation(robot, run['q']):.1e}", str(run["fallbacks"]),
                   f"{run['iterations']:.1f}"]
            rows.append(row)
            table.add_row(*row)
            console.print(" | ".join(row))
    console.print(table)
    if args.markdown:
        lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
        lines += ["| " + " | ".join(r) + " |" for r in rows]
        Path(args.markdown).write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
