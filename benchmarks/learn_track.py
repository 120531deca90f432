"""Does the tracking policy learn? A short CPU run against the PD replay of the same reference.

    PYTHONPATH=. python benchmarks/learn_track.py [REF.npz] [--iterations 120] [--envs 16] [--seeds 0 1] [-o DIR]

Without ``REF.npz`` the reference is a 3 s synthetic walk (0.3 m/s forward with a lateral sway and a turning
heading, the torso and left elbow moving; planned by :func:`r1opt.planner.plan_reference`). For each seed the
policy is trained for ``--iterations`` PPO iterations on ``--envs`` environments (``DIR/seed_<s>``, with its
``learning_curves.png``), then its deterministic rollout from frame 0 is compared with the PD replay (no policy):
steps, fall, base error, joint RMSE.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

import numpy as np

from r1opt.config import load_config
from r1opt.io import RawMotion, load_reference
from r1opt.planner import plan_reference
from r1opt.track.train import play, play_pd, train

FPS = 30.0


def synthetic_walk(seconds: float = 3.0) -> RawMotion:
    t = np.arange(int(seconds * FPS)) / FPS
    base = np.c_[0.3 * t, 0.1 * np.sin(2 * t), 0.4 * np.sin(t)]
    joints = np.zeros((len(t), 18))
    joints[:, 1] = 0.3 * np.sin(3 * t)  # torso
    joints[:, 7] = -0.5 * np.sin(2 * t) ** 2  # left elbow
    return RawMotion(FPS, base, joints, {"dataset": "synthetic", "name": "walk_3s"})


def row(name: str, errors: dict) -> str:
    return (f"| {name} | {errors['steps']} | {errors['fell']} | {errors['base_position_error_m']['mean']:.4f} | "
            f"{errors['joint_rmse_rad']:.4f} |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("reference", type=Path, nargs="?")
    parser.add_argument("--iterations", type=int, default=120)
    parser.add_argument("--envs", type=int, default=16)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
    parser.add_argument("-o", "--output", type=Path, help="run folders (default: a temporary folder)")
    args = parser.parse_args()
    config = load_config()
    reference = load_reference(args.reference) if args.reference else plan_reference(synthetic_walk(), config)
    out = args.output or Path(tempfile.mkdtemp(prefix="learn_track_"))
    print(f"{reference.num_frames} frames; {args.iterations} iterations on {args.envs} envs; runs in {out}")
    print("| rollout | steps | fell | base error mean (m) | joint RMSE (rad) |\n|---|---|---|---|---|")
    print(row("PD replay", play_pd(reference, config)))
    for seed in args.seeds:
        run = out / f"seed_{seed}"
        summary = train(reference, config, run, args.iterations, args.envs, seed)
        errors = play(reference, config, run / summary["checkpoint"])
        (run / "play.json").write_text(json.dumps(errors, indent=2))
        print(row(f"policy, seed {seed} ({summary['env_steps_per_s_with_updates']:.0f} env steps/s)", errors))


if __name__ == "__main__":
    main()
