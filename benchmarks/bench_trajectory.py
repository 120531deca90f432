"""Trajectory stage benchmark (issue 15): the per-frame IK's output against the stage's, per clip and solver.

    python benchmarks/bench_trajectory.py [--clips demo cmu synthetic] [--backends banded_ipm osqp ...]
                                          [--frames N] [--no-plan] [--rollout] [--repeats N] [--markdown OUT.md]
                                          [--config F]

For each clip (the demo, the CMU BVH clips of ../shared when present, the synthetic bend / overhead / squat,
and ``standing``: the overhead reach with mocap-like jitter on the pelvis, σ 0.03 rad of yaw and 3 mm of
sway per frame — a standing person whose base should stay still) the per-frame IK runs once; the "IK only"
row is its output as it is (``--no-trajectory``), every other row
the trajectory stage on it with one solver (ours, ``banded_ipm`` or ``banded_admm``, or a sparse qpsolvers
backend). Columns: frames in → out, mean task position error (m, FK against the targets at the row's own timing),
worst-side shoulder-relative elbow / wrist error (m, mean over frames: ``r1opt.eval.executability``), max joint
step (rad per frame), max joint speed / URDF limit, max joint acceleration / ``body_acc_max``, max base
twist-rate / limit, the stage's slowdown (duration ratio; the largest local one; the limit that set it), QPs our
solver left to the fallback / QPs, QPs per window, the output frames whose exact COM / ZMP stays outside the
support triangle and whose torques stay over the effort limits (the elastic rows left violated), stage seconds
and frames/s (input frames; the best of
``--repeats``). With planning (default) each clip's IK-only and first-solver rows are also planned
(``ReferencePlanner``) and screened: the planner's own TOPP-RA slowdown (1.00: it only confirmed the timing),
planning seconds, the largest difference between the base twist re-composed from the wheel commands and the
planned twist where the base moves (m/s, the reference's ``meta["wheel_twist_error"]``), and every screening
layer's verdict (all run, not short-circuited; ``--rollout`` adds the MuJoCo rollout): ``ok`` or the failing
frames. Timings are one process on a shared machine: compare rows of one run, not runs.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from clips import MarkdownTable, benchmark_clips  # noqa: E402

from r1opt.config import Config, load_config  # noqa: E402
from r1opt.eval.executability import executability  # noqa: E402
from r1opt.eval.metrics import link_trajectories  # noqa: E402
from r1opt.feasibility import FeasibilityFilter, RobotTrajectory, with_rollout  # noqa: E402
from r1opt.human import HumanMotion  # noqa: E402
from r1opt.human.synthetic import make_synthetic_motion  # noqa: E402
from r1opt.planner import ReferencePlanner  # noqa: E402
from r1opt.retarget import Retargeter, RetargetResult  # noqa: E402
from r1opt.retarget.pipeline import to_raw  # noqa: E402
from r1opt.retarget.trajectory import TRAJECTORY_SOLVERS, TrajectoryStage  # noqa: E402

COLUMNS = ("clip", "row", "frames", "pos err m", "elbow / wrist m", "max step", "speed / limit", "acc / limit",
           "twist rate / limit", "slowdown", "max local", "binding", "fallbacks / QPs", "QPs / window",
           "unbalanced / over effort", "stage s", "frames/s", "TOPP-RA", "plan s", "wheel twist err m/s", "screening")


def plan_columns(raw, planner: ReferencePlanner, screen: FeasibilityFilter, cfg: Config) -> list[str]:
    start = time.perf_counter()
    reference = planner.plan(raw)
    seconds = time.perf_counter() - start
    scaling, error = reference.meta["time_scaling"], reference.meta["wheel_twist_error"]["max_m_s"]
    return [f"{scaling['slowdown']:.2f}", f"{seconds:.2f}", f"{error:.3f}", screening(screen, reference)]


def screening(screen: FeasibilityFilter, reference) -> str:
    """Every layer's verdict (``ok`` or its failing frames), each layer run whatever the one before said."""
    trajectory = RobotTrajectory.from_reference(screen.robot, reference)
    results = [layer.check(trajectory if layer.uses_trajectory else reference) for layer in screen.layers.values()]
    return " ".join(f"{r.name} {'ok' if r.passed else r.failed_frames}" for r in results)


def motion_columns(stage: TrajectoryStage, result: RetargetResult, motion: HumanMotion, cfg: Config) -> list[str]:
    q = np.hstack([result.base_pose, result.joint_pos])
    use = stage.limit_use(q, 1.0 / result.fps)
    step = float(np.abs(np.diff(result.joint_pos, axis=0)).max(initial=0.0))
    raw = to_raw(result, motion, cfg, 0.0)
    arms = executability(raw, link_trajectories(raw, stage.robot), stage.robot.velocity_limits()[3:], cfg.eval)
    return [f"{result.num_frames}", f"{result.task_errors[..., 0].mean():.4f}",
            f"{arms.worst_elbow_mean:.3f} / {arms.worst_wrist_mean:.3f}", f"{step:.2f}", f"{use['velocity']:.2f}",
            f"{use['acceleration']:.2f}", f"{use['twist_rate']:.2f}"]


def clip_rows(name: str, motion: HumanMotion, cfg: Config, retargeter: Retargeter, backends: list[str],
              planner: ReferencePlanner | None, screen: FeasibilityFilter | None, repeats: int = 1) -> list[list[str]]:
    start = time.perf_counter()
    result = retargeter.run(motion)
    ik_seconds = time.perf_counter() - start
    rows = []
    stage = TrajectoryStage(cfg, robot=retargeter.robot)
    ik_row = [name, f"IK only ({ik_seconds:.1f} s)"] + motion_columns(stage, result, motion, cfg) + [""] * 8
    if planner is not None:
        ik_row += plan_columns(to_raw(result, motion, cfg, ik_seconds), planner, screen, cfg)
    rows.append(ik_row)
    for k, backend in enumerate(backends):
        stage = TrajectoryStage(cfg, cfg.retarget.trajectory.replace(solver=backend), retargeter.robot)
        seconds = np.inf
        for _ in range(repeats):
            start = time.perf_counter()
            out = stage.run(result)
            seconds = min(seconds, time.perf_counter() - start)
        r = out.report
        row = [name, backend] + motion_columns(stage, out.result, motion, cfg) + [
            f"{r.slowdown:.2f}", f"{r.max_local_slowdown:.2f}",
            r.binding.split(" (")[0] + f" ({r.required_slowdown:.1f})",
            f"{r.solver_fallbacks}/{r.qp_solves}", f"{r.qp_solves / r.windows:.1f}",
            f"{len(r.unbalanced_frames)} / {len(r.over_effort_frames)}", f"{seconds:.2f}",
            f"{result.num_frames / seconds:.0f}"]
        if planner is not None:
            raw = to_raw(out.result, motion, cfg, ik_seconds + seconds, r)
            row += plan_columns(raw, planner, screen, cfg) if k == 0 else [""] * 4
        rows.append(row)
    return rows


def standing_motion(cfg: Config, yaw_jitter: float = 0.03, sway: float = 0.003, seed: int = 0) -> HumanMotion:
    """The synthetic overhead reach with white jitter on the pelvis yaw (rad) and on every joint's xy (m)."""
    motion = make_synthetic_motion("overhead", config=cfg.human)
    rng = np.random.default_rng(seed)
    pelvis = motion.index("pelvis")
    rotations = motion.rotations.copy()
    w, x, y, z = rotations[:, pelvis].T
    half = 0.5 * rng.normal(0.0, yaw_jitter, motion.num_frames)
    c, s = np.cos(half), np.sin(half)  # q ← (cos, 0, 0, sin) ⊗ q: a turn about world z
    rotations[:, pelvis] = np.stack([c * w - s * z, c * x - s * y, c * y + s * x, c * z + s * w], axis=1)
    positions = motion.positions.copy()
    positions[:, :, :2] += rng.normal(0.0, sway, (motion.num_frames, 1, 2))
    return HumanMotion(motion.fps, motion.joint_names, positions, rotations, dict(motion.source, jitter=True))


def _truncate(motion: HumanMotion, frames: int | None) -> HumanMotion:
    if not frames:
        return motion
    return HumanMotion(motion.fps, motion.joint_names, motion.positions[:frames], motion.rotations[:frames],
                       motion.source)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--clips", nargs="+", default=["demo", "cmu", "synthetic", "standing"])
    parser.add_argument("--backends", nargs="+", default=list(TRAJECTORY_SOLVERS), choices=TRAJECTORY_SOLVERS)
    parser.add_argument("--frames", type=int, help="only the first N frames of each clip")
    parser.add_argument("--no-plan", action="store_true", help="skip planning and screening")
    parser.add_argument("--rollout", action="store_true", help="screen with the MuJoCo rollout layer too")
    parser.add_argument("--repeats", type=int, default=1, help="stage runs per row: the fastest is reported")
    parser.add_argument("--config", help="config TOML (default configs/r1pro.toml)")
    parser.add_argument("--markdown", help="also write the table here")
    args = parser.parse_args(argv)
    cfg = load_config(args.config)
    cfg = with_rollout(cfg) if args.rollout else cfg
    retargeter = Retargeter(cfg)
    screen = None if args.no_plan else FeasibilityFilter(cfg)
    planner = None if args.no_plan else ReferencePlanner(cfg, robot=screen.robot)
    columns = COLUMNS if planner is not None else COLUMNS[:-4]
    table = MarkdownTable(columns)
    clips = benchmark_clips(args.clips, cfg)
    if "standing" in args.clips:
        clips["standing"] = standing_motion(cfg)
    for name, motion in clips.items():
        for row in clip_rows(name, _truncate(motion, args.frames), cfg, retargeter, args.backends, planner, screen,
                             args.repeats):
            table.add(row)
    table.finish(args.markdown)
    return 0


if __name__ == "__main__":
    sys.exit(main())
