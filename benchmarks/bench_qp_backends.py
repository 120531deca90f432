"""Micro-benchmark of the QP layer: microseconds per step and per QP, every backend, both modes.

Part 1, fixed random IK-shaped problems (no robot): 21 coordinates, 8 frame tasks with stage-2-like
weights (base (100, 5), the others (10, 5)), step bounds like the limits at 30 Hz, and a sequence of
slowly drifting problems, as consecutive frames are, so that warm starts matter. Hierarchical mode
uses three levels: base | wrists | torso, shoulders and elbows (6 + 12 rows leave 3 free coordinates). Reports µs
per step (assembly + QPs), µs per QP, the largest deviation from the ProxSuite step and the fallbacks.

Part 2, :class:`IKSolver` on the R1 Pro IK model tracking a smooth trajectory of reachable targets
(FK of a sinusoidal joint trajectory), one ``solve`` per frame: µs per iteration (FK + tasks + QPs)
and solves per second.

Each run is repeated ``--repeats`` times and the fastest kept (the machine may be shared). Solvers'
own console output (OSQP prints a polishing notice from C) is silenced while timing.

    .venv/bin/python benchmarks/bench_qp_backends.py [--frames 300] [--repeats 3] [--backends proxsuite daqp ...]
"""

from __future__ import annotations

import argparse
import contextlib
import os
import platform
import time
import warnings

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # one core: BLAS threads only slow 21×21 products down
import numpy as np  # noqa: E402

from r1opt.config import load_config  # noqa: E402
from r1opt.kinematics import RobotModel  # noqa: E402
from r1opt.qp import BACKENDS, FrameTask, IKSolver, StepSolver, TaskStack, make_backend  # noqa: E402

NV = 21
LINKS = (
    "base_link", "torso_link4", "left_arm_link2", "right_arm_link2",
    "left_arm_link4", "left_arm_link7", "right_arm_link4", "right_arm_link7",
)
LEVELS = ((0,), (5, 7), (1, 2, 3, 4, 6))  # task indices per hierarchy level: base | wrists | the rest


@contextlib.contextmanager
def silenced_stdout():
    """Point file descriptor 1 at /dev/null (C libraries print there, not to sys.stdout)."""
    saved = os.dup(1)
    with open(os.devnull, "w") as null:
        os.dup2(null.fileno(), 1)
        try:
            yield
        finally:
            os.dup2(saved, 1)
            os.close(saved)


def fastest(run, repeats: int) -> tuple:
    """The row of the fastest of ``repeats`` runs (its second field is the elapsed time)."""
    with silenced_stdout():
        rows = [run() for _ in range(repeats)]
    return min(rows, key=lambda row: row[1])


def random_problems(
    frames: int, seed: int = 0,
) -> tuple[list[np.ndarray], list[np.ndarray], np.ndarray, np.ndarray, np.ndarray]:
    """Drifting Jacobians and residuals (one per frame), weights and step bounds."""
    rng = np.random.default_rng(seed)
    rows = 6 * len(LINKS)
    jacobian = rng.standard_normal((rows, NV)) * 0.5
    error = rng.standard_normal(rows) * 0.05
    jacobians, errors = [], []
    for _ in range(frames):
        jacobian = jacobian + rng.standard_normal((rows, NV)) * 0.01
        error = 0.9 * error + rng.standard_normal(rows) * 0.01
        jacobians.append(jacobian.copy())
        errors.append(error.copy())
    weights = np.tile(np.repeat([10.0, 5.0], 3), len(LINKS))
    weights[:3] = 100.0
    bound = np.full(NV, 0.1)
    bound[:3] = np.inf
    return jacobians, errors, weights, -bound, bound


def bench_steps(config, backends: list[str], frames: int, repeats: int) -> list[tuple]:
    jacobians, errors, weights, lower, upper = random_problems(frames)
    tasks = [FrameTask(link, 1.0, 1.0) for link in LINKS]
    table, reference = [], {}
    for mode in ("weighted", "hierarchical"):
        levels = [[tasks[i] for i in level] for level in LEVELS] if mode == "hierarchical" else [tasks]
        stack = TaskStack(levels, NV)
        order = [i for level in LEVELS for i in level] if mode == "hierarchical" else list(range(len(LINKS)))
        rows = np.concatenate([np.arange(6 * i, 6 * i + 6) for i in order])
        stack.weights[:] = weights[rows]
        for name in backends:
            qp = config.replace(mode=mode, backend=name)

            def run():
                solver = StepSolver(qp, make_backend(qp))
                steps, qps, fallbacks, elapsed = [], 0, 0, 0.0
                for jacobian, error in zip(jacobians, errors):
                    stack.jacobian[:] = jacobian[rows]
                    stack.error[:] = error[rows]
                    start = time.perf_counter()
                    step = solver.solve(stack, lower, upper, None)
                    elapsed += time.perf_counter() - start
                    steps.append(step.dq)
                    qps += len(step.statuses)
                    fallbacks += step.fallbacks
                return np.array(steps), elapsed, qps, fallbacks

            steps, elapsed, qps, fallbacks = fastest(run, repeats)
            reference.setdefault(mode, steps)
            deviation = np.abs(steps - reference[mode]).max()
            table.append((mode, name, 1e6 * elapsed / frames, 1e6 * elapsed / max(qps, 1), qps / frames, deviation,
                          fallbacks))
    return table


def bench_robot(config, backends: list[str], frames: int, repeats: int) -> list[tuple]:
    robot = RobotModel.ik(load_config().robot.urdf)
    lower, upper = robot.position_limits()
    finite = np.isfinite(lower)
    middle = np.where(finite, (np.where(finite, lower, 0) + np.where(finite, upper, 0)) / 2, 0.0)
    amplitude = np.where(finite, 0.25 * (np.where(finite, upper, 1) - np.where(finite, lower, 0)), 0.5)
    phase = np.random.default_rng(1).uniform(0, 2 * np.pi, robot.nv)
    trajectory = [middle + amplitude * np.sin(2 * np.pi * 0.5 * t / 30.0 + phase) for t in range(frames)]
    tasks = [FrameTask(link, 10.0, 5.0) for link in LINKS]
    tasks[0].set_weights(100.0, 5.0)
    targets = []
    for q in trajectory:
        robot.update(q)
        targets.append([robot.frame_placement(link).copy() for link in LINKS])
    table = []
    for mode in ("weighted", "hierarchical"):
        levels = [[tasks[i] for i in level] for level in LEVELS] if mode == "hierarchical" else [tasks]
        for name in backends:
            qp = config.replace(mode=mode, backend=name)

            def run():
                solver = IKSolver(robot, qp)
                q = trajectory[0].copy()
                iterations, fallbacks, elapsed, position_error = 0, 0, 0.0, []
                for frame_targets in targets:
                    for task, target in zip(tasks, frame_targets):
                        task.set_target(target)
                    start = time.perf_counter()
                    result = solver.solve(q, levels)
                    elapsed += time.perf_counter() - start
                    q = result.q
                    iterations += result.iterations
                    fallbacks += result.fallbacks
                    position_error.append(result.task_errors[:, 0].max())
                return iterations, elapsed, fallbacks, float(np.mean(position_error))

            iterations, elapsed, fallbacks, error = fastest(run, repeats)
            table.append((mode, name, 1e6 * elapsed / iterations, iterations / frames, frames / elapsed, error,
                          fallbacks))
    return table


def _cpu_name() -> str:
    with contextlib.suppress(OSError):
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    return platform.machine()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=300, help="problems (part 1) and frames (part 2) per run")
    parser.add_argument("--repeats", type=int, default=3, help="runs per configuration; the fastest is reported")
    parser.add_argument("--backends", nargs="+", default=list(BACKENDS), choices=BACKENDS)
    args = parser.parse_args()
    backends = ["proxsuite"] + [b for b in args.backends if b != "proxsuite"]
    config = load_config().qp
    warnings.simplefilter("ignore")  # qpsolvers' sparse-conversion and solver deprecation notices
    print(f"machine: {_cpu_name()}, {os.cpu_count()} cores, "
          f"{platform.python_implementation()} {platform.python_version()}, numpy {np.__version__}")
    print(f"qp config: damping={config.damping} eps={config.solver_eps} max_iterations={config.max_iterations}\n")
    print(f"Part 1: random IK-shaped steps, n=21, 8 tasks, {args.frames} drifting problems")
    print(f"{'mode':13s} {'backend':9s} {'µs/step':>9s} {'µs/QP':>8s} {'QPs/step':>8s} "
          f"{'max |Δ| vs proxsuite':>21s} {'fallbacks':>9s}")
    steps = bench_steps(config, backends, args.frames, args.repeats)
    for mode, name, per_step, per_qp, qps, deviation, fallbacks in steps:
        print(f"{mode:13s} {name:9s} {per_step:9.1f} {per_qp:8.1f} {qps:8.2f} {deviation:21.2e} {fallbacks:9d}")
    print(f"\nPart 2: IKSolver on the R1 Pro IK model, 8 frame tasks, {args.frames} frames of a smooth trajectory")
    print(f"{'mode':13s} {'backend':9s} {'µs/iter':>9s} {'iter/frame':>10s} {'solves/s':>9s} "
          f"{'mean max pos err (m)':>21s} {'fallbacks':>9s}")
    solves = bench_robot(config, backends, args.frames, args.repeats)
    for mode, name, per_iteration, iterations, rate, error, fallbacks in solves:
        print(f"{mode:13s} {name:9s} {per_iteration:9.1f} {iterations:10.2f} {rate:9.0f} {error:21.2e} {fallbacks:9d}")


if __name__ == "__main__":
    main()
