"""MuJoCo Warp tracking-env benchmark: env steps per second of ``WarpTrackingEnv`` against the number of worlds.

    PYTHONPATH=. python benchmarks/bench_track_warp.py REF.npz [--worlds 16 32 64] [--steps 50] [--repeat 3]
        [--device cpu|cuda:0]

Each world count resets every world from ``--seed`` and takes one warm-up policy step (on a first run it compiles
the warp kernels: tens of seconds on the CPU; the kernel cache makes later runs start in seconds), then
``--steps`` policy steps with uniform random actions in [-0.3, 0.3] (no policy, no PPO update): env steps/s =
worlds × steps / wall seconds, the best of ``--repeat`` runs; "physics only" times the ``substeps`` warp steps alone
(the rest of an env step is the torch maths: decoding, readings, contacts, rewards, resets). On a CUDA device the
clock is read after a synchronisation. The maths is that of ``benchmarks/bench_track.py``'s CPU env, on torch
tensors.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import torch
from bench_track import setup  # the sibling script (benchmarks/ is on sys.path when a script there runs)

from r1opt.track import NUM_ACTIONS
from r1opt.track.warp_env import WarpTrackingEnv


def _synchronised(env: WarpTrackingEnv) -> float:
    env.wp.synchronize_device(env.wp_device)
    return time.perf_counter()


def measure(env: WarpTrackingEnv, steps: int, seed: int) -> float:
    """Env steps/s of ``steps`` policy steps with random actions."""
    generator = torch.Generator(device=env.device).manual_seed(seed)
    env.reset(seed)
    actions = [torch.rand(env.num_envs, NUM_ACTIONS, generator=generator, device=env.device) * 0.6 - 0.3
               for _ in range(steps)]
    start = _synchronised(env)
    for action in actions:
        env.step(action)
    return env.num_envs * steps / (_synchronised(env) - start)


def measure_physics(env: WarpTrackingEnv, steps: int) -> float:
    """Env steps/s of the physics alone (``substeps`` warp steps per env step)."""
    start = _synchronised(env)
    for _ in range(steps):
        env.physics()
    return env.num_envs * steps / (_synchronised(env) - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("reference", type=Path)
    parser.add_argument("--worlds", type=int, nargs="+", default=[16, 32, 64])
    parser.add_argument("--steps", type=int, default=50)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--device", help="warp device (default: CUDA when present, else the CPU)")
    args = parser.parse_args()
    config, reference, robot = setup(args.reference, args.repeat)
    print("| device | worlds | first step s | env steps/s | physics only, env steps/s |\n|---|---|---|---|---|")
    for n in args.worlds:
        env = WarpTrackingEnv(reference, config, n, args.seed, robot, device=args.device)
        env.reset(args.seed)
        start = _synchronised(env)
        env.step(torch.zeros(n, NUM_ACTIONS, device=env.device))
        first = _synchronised(env) - start
        best = max(measure(env, args.steps, args.seed) for _ in range(args.repeat))
        physics = max(measure_physics(env, args.steps) for _ in range(args.repeat))
        print(f"| {env.wp_device} | {n} | {first:.1f} | {best:.0f} | {physics:.0f} |")


if __name__ == "__main__":
    main()
