"""Tracking-environment benchmark: env steps per second of ``TrackingEnv`` and where a step's time goes.

    PYTHONPATH=. python benchmarks/bench_track.py REF.npz [--envs 1 4 16] [--threads 1 2] [--steps 200] [--repeat 3]

Each configuration resets all environments from ``--seed`` and takes ``--steps`` policy steps with uniform
random actions in [-0.3, 0.3] (no policy, no PPO update): env steps/s = envs × steps / wall seconds, the best of
``--repeat`` runs (the machine is shared: best-of-N is the least noisy figure). The decode and physics shares come
from timing :meth:`BaseDecode.__call__` and :meth:`TrackingEnv.physics` (wall time of the threaded physics)
inside the same run.
"""

from __future__ import annotations

import argparse
import platform
import time
from pathlib import Path

import numpy as np

from r1opt.config import Config, load_config
from r1opt.io import Reference, load_reference
from r1opt.kinematics import RobotModel
from r1opt.track import NUM_ACTIONS, TrackingEnv


class _Timed:
    """Wraps a callable and sums its wall time."""

    def __init__(self, fn):
        self.fn, self.seconds = fn, 0.0

    def __getattr__(self, name):
        return getattr(self.fn, name)

    def __call__(self, *args, **kwargs):
        start = time.perf_counter()
        try:
            return self.fn(*args, **kwargs)
        finally:
            self.seconds += time.perf_counter() - start


def measure(env: TrackingEnv, steps: int, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    env.reset(seed)
    decode, physics = _Timed(env.decode), _Timed(env.physics)
    env.decode, env.physics = decode, physics
    try:
        start = time.perf_counter()
        for _ in range(steps):
            env.step(rng.uniform(-0.3, 0.3, (env.num_envs, NUM_ACTIONS)))
        seconds = time.perf_counter() - start
    finally:
        env.decode, env.physics = decode.fn, physics.fn
    return {"envs": env.num_envs, "steps/s": env.num_envs * steps / seconds,
            "decode %": 100 * decode.seconds / seconds, "physics %": 100 * physics.seconds / seconds}


def setup(path: Path, repeat: int) -> tuple[Config, Reference, RobotModel]:
    """The config, the reference at ``path`` and the robot; prints the line that says what is measured."""
    config, reference = load_config(), load_reference(path)
    print(f"{platform.processor() or platform.machine()}, {reference.num_frames} frames, "
          f"{config.track.substeps} physics steps per action at {config.track.policy_hz:g} Hz, best of {repeat}")
    return config, reference, RobotModel.full(config.robot.urdf)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("reference", type=Path)
    parser.add_argument("--envs", type=int, nargs="+", default=[1, 4, 16])
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    config, reference, robot = setup(args.reference, args.repeat)
    print("| envs | threads | env steps/s | decode % | physics % |\n|---|---|---|---|---|")
    for n in args.envs:
        for threads in args.threads:
            env = TrackingEnv(reference, config.override("track.threads", threads), n, args.seed, robot)
            row = max((measure(env, args.steps, args.seed) for _ in range(args.repeat)), key=lambda r: r["steps/s"])
            env.close()
            print(f"| {n} | {threads} | {row['steps/s']:.0f} | {row['decode %']:.0f} | {row['physics %']:.0f} |")


if __name__ == "__main__":
    main()
