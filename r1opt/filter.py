"""``python -m r1opt.filter REF.npz [...] [-o DIR] [--rollout] [--config F]``: screen planned references.

Runs the ``[feasibility]`` chain on each reference, prints each report and, with ``-o``, writes it as
``DIR/<name>.report.json`` (atomically). A reference that cannot be read is reported on stderr (one line) and
the others are still screened. Exit status 0 if every reference passes, 1 if one is rejected, 2 if a reference
or the config could not be read.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from r1opt.config import load_config
from r1opt.errors import R1optError, command, print_error


@command
def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m r1opt.filter", description=__doc__.splitlines()[0])
    parser.add_argument("references", nargs="+", type=Path, help="reference .npz files written by r1opt.plan")
    parser.add_argument("-o", "--output-dir", type=Path, help="write <name>.report.json here")
    parser.add_argument("--rollout", action="store_true", help="append the MuJoCo dynamics rollout layer")
    parser.add_argument("--config", type=Path, help="config TOML (default: configs/r1pro.toml)")
    args = parser.parse_args(argv)
    from r1opt.feasibility import with_rollout  # after the arguments are parsed: --help loads nothing heavy
    from r1opt.io import load_reference, save_report
    from r1opt.pipeline import Pipeline

    config = load_config(args.config)
    pipeline = Pipeline(with_rollout(config) if args.rollout else config)
    unreadable, passed = 0, True
    for path in args.references:
        try:
            report = pipeline.screen(load_reference(path))
        except R1optError as exc:
            print_error(exc)
            unreadable += 1
            continue
        passed = passed and report.passed
        print(f"{path}:\n{report.to_json()}")
        if args.output_dir is not None:
            save_report(args.output_dir / f"{path.stem}.report.json", report)
    if unreadable:
        print(f"error: {unreadable} of {len(args.references)} references could not be read", file=sys.stderr)
        return 2
    return 0 if passed else 1


if __name__ == "__main__":
    sys.exit(main())
