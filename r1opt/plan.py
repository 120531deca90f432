"""``python -m r1opt.plan RAW.pkl -o REF.npz [--planner reactive|mpc] [--config F]``: raw clip → reference."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from r1opt.config import ConfigError, load_config
from r1opt.io import ContractError, load_raw, save_reference
from r1opt.planner import plan_reference


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m r1opt.plan", description=__doc__)
    parser.add_argument("raw", type=Path, help="raw .pkl written by r1opt.retarget")
    parser.add_argument("-o", "--output", type=Path, required=True, help="reference .npz to write")
    parser.add_argument("--planner", choices=("reactive", "mpc"), help="base planner (default: planner.kind)")
    parser.add_argument("--config", type=Path, help="config TOML (default: configs/r1pro.toml)")
    args = parser.parse_args(argv)
    try:
        config = load_config(args.config)
        reference = plan_reference(load_raw(args.raw), config, args.planner)
    except (ConfigError, ContractError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    save_reference(args.output, reference)
    scaling, tracking = reference.meta["time_scaling"], reference.meta["tracking"]
    print(f"{args.output}: {reference.num_frames} frames at {reference.fps:g} fps, planner {reference.meta['planner']}, "
          f"max base error {tracking['max_position_error_m']:.4f} m, slowdown {scaling['slowdown']:.3f}")
    if not scaling["feasible"]:
        print(f"warning: {args.raw}: infeasible within the planner limits (slowdown {scaling['slowdown']:.3f} > "
              f"planner.toppra.max_slowdown {config.planner.toppra.max_slowdown}); written at its own timing",
              file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
