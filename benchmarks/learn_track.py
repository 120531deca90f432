"""Does the tracking policy learn? A short CPU run against the PD replay of the same reference.

    PYTHONPATH=. python benchmarks/learn_track.py [REF.npz ...] [--iterations 120] [--envs 16] [--seeds 0 1]
        [--set track.residual_scale=0.05 ...] [-o DIR]

``--set KEY=VALUE`` overrides a config field (the value read as a Python literal, else as a string). Without
``REF.npz`` the reference is a 3 s synthetic walk (0.3 m/s forward with a lateral sway and a turning
heading, the torso and left elbow moving; planned by :func:`r1opt.planner.plan_reference`). For each seed the
policy is trained for ``--iterations`` PPO iterations on ``--envs`` environments (``DIR/seed_<s>``, with its
``learning_curves.png``), then its deterministic rollout from frame 0 is compared with the PD replay (no policy):
steps, fall, base error, yaw error, joint RMSE, and the run's wall minutes.
"""

from __future__ import annotations

import argparse
import ast
import json
import tempfile
import time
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


def row(name: str, errors: dict, minutes: float | None = None) -> str:
    return (f"| {name} | {errors['steps']} | {errors['fell']} | {errors['base_position_error_m']['mean']:.4f} | "
            f"{errors['yaw_error_rad']['mean']:.4f} | {errors['joint_rmse_rad']:.5f} | "
            f"{errors['unloaded_wheels_mean']:.2f} | "
            f"{'' if minutes is None else f'{minutes:.1f}'} |")


def literal(text: str):
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return text


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("references", type=Path, nargs="*")
    parser.add_argument("--iterations", type=int, default=120)
    parser.add_argument("--envs", type=int, default=16)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="config override")
    parser.add_argument("-o", "--output", type=Path, help="run folders (default: a temporary folder)")
    args = parser.parse_args()
    config = load_config()
    for assignment in args.set:
        key, _, value = assignment.partition("=")
        config = config.override(key, literal(value))
    references = ({path.stem: load_reference(path) for path in args.references} if args.references
                  else {"walk_3s": plan_reference(synthetic_walk(), config)})
    out = args.output or Path(tempfile.mkdtemp(prefix="learn_track_"))
    print(f"{args.iterations} iterations on {args.envs} envs; overrides {args.set}; runs in {out}")
    print("| reference | rollout | steps | fell | base error mean (m) | yaw error mean (rad) | joint RMSE (rad) | "
          "unloaded wheels | run min |\n|---|---|---|---|---|---|---|---|---|")
    for name, reference in references.items():
        print(f"| {name} ({reference.num_frames} frames) " + row("PD replay", play_pd(reference, config)), flush=True)
        for seed in args.seeds:
            run, start = out / name / f"seed_{seed}", time.perf_counter()
            summary = train(reference, config, run, args.iterations, args.envs, seed)
            errors = play(reference, config, run / summary["checkpoint"])
            (run / "play.json").write_text(json.dumps(errors, indent=2))
            label = f"policy, seed {seed} ({summary['env_steps_per_s_with_updates']:.0f} env steps/s)"
            print(f"| {name} " + row(label, errors, (time.perf_counter() - start) / 60), flush=True)


if __name__ == "__main__":
    main()
