"""``python -m r1opt.track REF.npz -o RUN_DIR [--iterations N] [--envs M] [--backend mujoco|warp] [--seed S]
[--config F]``: PPO training
(``--resume RUN_DIR`` instead of ``-o``: continue a run from its last checkpoint);
``python -m r1opt.track REF.npz --play CHECKPOINT -o ERRORS.json``: one rollout of a trained policy, its errors as JSON;
``--play pd``: the same rollout with no policy (PD replay of the reference: the baseline); ``--export-onnx F.onnx``
with ``--play CHECKPOINT``: also write the checkpoint's actor as ONNX.

``python -m r1opt.track eval REF... -o DIR [--checkpoints CKPT...] [--ablation TURN_REF]``: the evaluation
protocol (:mod:`r1opt.track.evaluate`): a policy per reference (trained into ``DIR/runs``, or loaded) and the PD
replay side by side in ``DIR/eval.md`` / ``DIR/eval.json``; the planner-and-contact ablation on ``TURN_REF``."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from r1opt.config import Config, load_config
from r1opt.errors import command


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m r1opt.track", description=__doc__)
    parser.add_argument("reference", type=Path, help="reference .npz written by r1opt.plan")
    parser.add_argument("-o", "--output", type=Path,
                        help="run folder to train into, or (with --play) the errors JSON to write")
    parser.add_argument("--resume", type=Path, metavar="RUN_DIR",
                        help="continue training RUN_DIR from its last checkpoint")
    parser.add_argument("--export-onnx", type=Path, metavar="ONNX",
                        help="with --play CHECKPOINT: write its actor as ONNX")
    parser.add_argument("--play", type=Path, metavar="CHECKPOINT",
                        help="evaluate this checkpoint instead of training; 'pd': the PD replay baseline (no policy)")
    return _training_options(parser)


def _training_options(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """The options training and eval share: iterations, environments, physics backend, seed, config."""
    parser.add_argument("--iterations", type=int, help="PPO iterations per run (default: track.ppo.iterations)")
    parser.add_argument("--envs", type=int, help="environments (default: track.num_envs)")
    parser.add_argument("--backend", choices=["mujoco", "warp"],
                        help="training physics: CPU MuJoCo or MuJoCo Warp worlds (default: track.backend)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--config", type=Path, help="config TOML (default: configs/r1pro.toml)")
    return parser


def _eval_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m r1opt.track eval", description=__doc__)
    parser.add_argument("references", type=Path, nargs="+", help="reference .npz files written by r1opt.plan")
    parser.add_argument("-o", "--output", type=Path, required=True, help="folder of the table and the runs")
    parser.add_argument("--checkpoints", type=Path, nargs="+", metavar="CKPT",
                        help="one policy per reference (in their order) instead of training")
    parser.add_argument("--ablation", type=Path, metavar="TURN_REF",
                        help="also the planner-and-contact ablation on this (turning) reference")
    return _training_options(parser)


def _positive_counts(args: argparse.Namespace) -> bool:
    for name in ("iterations", "envs"):
        if getattr(args, name) is not None and getattr(args, name) < 1:
            print(f"error: --{name} must be at least 1, got {getattr(args, name)}", file=sys.stderr)
            return False
    return True


def _config(args: argparse.Namespace) -> Config:
    """The config file's settings, with ``--backend`` over ``track.backend``."""
    config = load_config(args.config)
    return config if args.backend is None else config.override("track.backend", args.backend)


def eval_main(argv: list[str]) -> int:
    args = _eval_parser().parse_args(argv)
    if not _positive_counts(args):
        return 2
    from r1opt.io import load_reference
    from r1opt.track.evaluate import TABLE_MD, evaluate, reference_names

    config = _config(args)
    references = dict(zip(reference_names(args.references), map(load_reference, args.references)))
    ablation = load_reference(args.ablation) if args.ablation is not None else None
    table = evaluate(references, config, args.output, args.iterations or config.track.ppo.iterations,
                     args.envs or config.track.num_envs, args.seed, args.checkpoints, ablation)
    falls = sum(row["policy"]["fell"] for row in table["references"])
    print(f"{args.output / TABLE_MD}: {len(references)} references, policy fell on {falls}")
    return 0


@command
def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["eval"]:
        return eval_main(argv[1:])
    args = _parser().parse_args(argv)
    if (args.output is None) == (args.resume is None) or (args.resume is not None and args.play is not None):
        print("error: give -o OUTPUT (training or --play) or --resume RUN_DIR (training), not both", file=sys.stderr)
        return 2
    if args.export_onnx is not None and (args.play is None or args.play == Path("pd")):
        print("error: --export-onnx needs --play CHECKPOINT (the policy to export)", file=sys.stderr)
        return 2
    if not _positive_counts(args):
        return 2
    from r1opt.io import atomic_write_bytes, load_reference  # after parsing: --help loads no torch
    from r1opt.track.train import export_onnx, play, play_pd, train

    config = _config(args)
    reference = load_reference(args.reference)
    if args.play == Path("pd"):
        errors = play_pd(reference, config)
    elif args.play is not None:
        errors = play(reference, config, args.play)
        if args.export_onnx is not None:
            export_onnx(reference, config, args.play, args.export_onnx)
    else:
        summary = train(reference, config, args.output or args.resume, args.iterations or config.track.ppo.iterations,
                        args.envs or config.track.num_envs, args.seed, resume=args.resume is not None)
    if args.play is not None:
        atomic_write_bytes(args.output, json.dumps(errors, indent=2).encode())
        print(f"{args.output}: {errors['steps']} steps, fell {errors['fell']}, base error mean "
              f"{errors['base_position_error_m']['mean']:.3f} m, joint RMSE {errors['joint_rmse_rad']:.3f} rad")
    else:
        print(f"{args.output or args.resume}: {summary['iterations']} iterations on {summary['num_envs']} envs, "
              f"{summary['env_steps_per_s_with_updates']:.0f} env steps/s, last checkpoint {summary['checkpoint']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
