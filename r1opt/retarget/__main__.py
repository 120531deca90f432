"""``python -m r1opt.retarget CLIP [-o OUT.pkl] [--config F] [--solver NAME] [--body-model P]``

Retarget a human clip (AMASS SMPL-X/SMPL-H ``.npz``, ``.bvh``, or a human ``.npz`` of
``python -m r1opt.human``) onto the R1 Pro and write the raw ``.pkl`` contract. ``--demo`` runs on the
demo clip made by our own code (walk a curve, reach, bend, squat).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from r1opt.config import Config, load_config
from r1opt.errors import command
from r1opt.io.raw import RawMotion
from r1opt.qp.config import BACKENDS


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m r1opt.retarget", description=__doc__.splitlines()[0])
    parser.add_argument("clip", nargs="?", help="input clip (.npz AMASS / human, .bvh)")
    parser.add_argument("-o", "--output", help="raw .pkl to write (default: <clip stem>_r1pro.pkl here)")
    parser.add_argument("--config", help="config TOML (default configs/r1pro.toml)")
    parser.add_argument("--solver", help=f"QP backend, overrides qp.backend: {', '.join(BACKENDS)}")
    parser.add_argument("--mode", choices=("weighted", "hierarchical"), help="overrides qp.mode")
    parser.add_argument("--arm-scaling", choices=("shoulder_rooted", "uniform"), help="overrides retarget.arm_scaling")
    parser.add_argument("--no-canonical-shape", action="store_true",
                        help="FK with the clip's own β / measured BVH lengths "
                             "(sets human.canonical_shape = false; ablation)")
    parser.add_argument("--no-trajectory", action="store_true",
                        help="save the per-frame IK's output without the trajectory stage "
                             "(sets retarget.trajectory.enabled = false; ablation)")
    parser.add_argument("--body-model", help="SMPL-X / SMPL-H body model file for AMASS clips")
    parser.add_argument("--demo", nargs="?", const="demo", metavar="NAME",
                        help="retarget a built-in clip: the demo (default) or a synthetic one: "
                             "bend, overhead, squat, drink")
    parser.add_argument("--reference",
                        help="also plan the base and wheels and write this reference .npz (as r1opt.plan)")
    parser.add_argument("--planner", choices=("reactive", "mpc"), help="with --reference: overrides planner.kind")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    if (args.clip is None) == (args.demo is None):
        parser.error("give a CLIP or --demo (not both)")
    return args


def effective_config(args: argparse.Namespace) -> Config:
    """The config file with the command-line overrides applied (they enter the config hash)."""
    cfg = load_config(args.config)
    overrides = {"qp.backend": args.solver, "qp.mode": args.mode, "retarget.arm_scaling": args.arm_scaling,
                 "human.canonical_shape": False if args.no_canonical_shape else None, "planner.kind": args.planner,
                 "retarget.trajectory.enabled": False if args.no_trajectory else None}
    for field, value in overrides.items():
        if value is not None:
            cfg = cfg.override(field, value)
    return cfg


def summary_line(raw: RawMotion, path: Path) -> str:
    errors = raw.meta["per_frame"]["task_errors"]
    pos = errors[..., 0].mean()
    rot = np.degrees(errors[..., 1].mean())
    return (f"{path}: {raw.num_frames} frames, {raw.meta['frames_per_second']:.0f} frames/s "
            f"({raw.meta['solver']}), mean task error {pos:.3f} m / {rot:.1f} deg, "
            f"{raw.meta['squat_frames']} squat frames, {raw.meta['qp_fallbacks']} QP fallbacks"
            + trajectory_summary(raw.meta.get("trajectory", {})))


def trajectory_summary(meta: dict) -> str:
    """``, trajectory stage: slowdown k (…)`` from ``meta["trajectory"]``, empty when the stage was off; with the
    counts of output frames its elastic rows left unbalanced or over effort, where there are any."""
    if not meta.get("enabled"):
        return ""
    outside = ", ".join(f"{len(meta[key])} {label}" for key, label in
                        (("unbalanced_frames", "frames unbalanced"), ("over_effort_frames", "over effort"))
                        if len(meta.get(key, ())))
    return (f", trajectory stage: slowdown {meta['slowdown']:.2f} (needed up to {meta['required_slowdown']:.2f}: "
            f"{meta['binding']}), {meta['seconds']:.2f} s" + (f", {outside}" if outside else ""))


@command
def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    # imported after the arguments are parsed: --help loads no numerical library
    from r1opt.human import load_motion
    from r1opt.human.synthetic import builtin_motion
    from r1opt.io import save_raw, save_reference
    from r1opt.pipeline import Pipeline
    from r1opt.plan import reference_summary

    cfg = effective_config(args)
    if args.demo:
        motion = builtin_motion(args.demo, fps=cfg.human.target_fps, config=cfg.human)
        output = Path(args.output or f"{args.demo}_r1pro.pkl")
    else:
        motion = load_motion(args.clip, cfg.human, body_model=args.body_model)
        output = Path(args.output or f"{Path(args.clip).stem}_r1pro.pkl")
    result = Pipeline(cfg).run(motion, until="plan" if args.reference else "retarget",
                               progress=not args.no_progress and sys.stderr.isatty())
    save_raw(output, result.raw)
    print(summary_line(result.raw, output))
    if args.reference:
        save_reference(Path(args.reference), result.reference, raw_file=output)
        summary, warning = reference_summary(Path(args.reference), result.reference, cfg,
                                             args.clip or args.demo)
        print(summary)
        if warning:
            print(warning, file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
