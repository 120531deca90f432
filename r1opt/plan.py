"""``python -m r1opt.plan RAW.pkl -o REF.npz [--planner reactive|mpc] [--config F]``: raw clip → reference."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from r1opt.config import Config, load_config
from r1opt.errors import command

if TYPE_CHECKING:
    from r1opt.io import Reference


def reference_summary(path: Path, reference: Reference, config: Config, source: object) -> tuple[str, str | None]:
    """The line printed for a reference written to ``path`` from ``source`` (the input file), and a warning
    when its timing is infeasible (else None)."""
    scaling, tracking = reference.meta["time_scaling"], reference.meta["tracking"]
    summary = (f"{path}: {reference.num_frames} frames at {reference.fps:g} fps, planner {reference.meta['planner']}, "
               f"max base error {tracking['max_position_error_m']:.4f} m, slowdown {scaling['slowdown']:.3f}")
    from r1opt.pipeline import timing_problem

    problem = timing_problem(reference, config.planner.toppra.max_slowdown)
    if problem is None:
        return summary, None
    return summary, f"warning: {source}: infeasible within the limits ({problem}); written as it is"


@command
def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m r1opt.plan", description=__doc__)
    parser.add_argument("raw", type=Path, help="raw .pkl written by r1opt.retarget")
    parser.add_argument("-o", "--output", type=Path, required=True, help="reference .npz to write")
    parser.add_argument("--planner", choices=("reactive", "mpc"), help="base planner (default: planner.kind)")
    parser.add_argument("--config", type=Path, help="config TOML (default: configs/r1pro.toml)")
    args = parser.parse_args(argv)
    from r1opt.io import load_raw, save_reference  # after the arguments are parsed: --help loads nothing heavy
    from r1opt.pipeline import Pipeline

    config = load_config(args.config)
    config = config.override("planner.kind", args.planner) if args.planner else config
    reference = Pipeline(config).plan(load_raw(args.raw))
    save_reference(args.output, reference, raw_file=args.raw)
    summary, warning = reference_summary(args.output, reference, config, args.raw)
    print(summary)
    if warning:
        print(warning, file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
