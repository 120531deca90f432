"""``python -m r1opt.filter REF.npz [...] [-o DIR] [--rollout] [--config F]``: screen planned references.

Runs the ``[feasibility]`` chain on each reference, prints each report and, with ``-o``, writes it as
``DIR/<name>.report.json`` (atomically). Exit status 0 if every reference passes, 1 if one is rejected,
2 on unreadable input or config.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from r1opt.config import ConfigError, load_config
from r1opt.feasibility import FeasibilityFilter, with_rollout
from r1opt.io import ContractError, load_reference, save_report


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m r1opt.filter", description=__doc__.splitlines()[0])
    parser.add_argument("references", nargs="+", type=Path, help="reference .npz files written by r1opt.plan")
    parser.add_argument("-o", "--output-dir", type=Path, help="write <name>.report.json here")
    parser.add_argument("--rollout", action="store_true", help="append the MuJoCo dynamics rollout layer")
    parser.add_argument("--config", type=Path, help="config TOML (default: configs/r1pro.toml)")
    args = parser.parse_args(argv)
    try:
        config = load_config(args.config)
        config = with_rollout(config) if args.rollout else config
        screen = FeasibilityFilter(config)
        reports = [(path, screen.screen(load_reference(path))) for path in args.references]
    except (ConfigError, ContractError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    for path, report in reports:
        print(f"{path}:\n{report.to_json()}")
        if args.output_dir is not None:
            save_report(args.output_dir / f"{path.stem}.report.json", report)
    return 0 if all(report.passed for _, report in reports) else 1


if __name__ == "__main__":
    sys.exit(main())
