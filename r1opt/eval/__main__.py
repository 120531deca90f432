"""``python -m r1opt.eval RAW.pkl [RAW.pkl ...] [-o DIR] [--config F]``: the paper's metrics table.

Prints the macro-averaged table (mean, std, range over motions) and, with ``-o``, writes
``metrics.csv`` (per-motion rows + summary) and ``metrics.md``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from r1opt.config import ConfigError, load_config
from r1opt.eval.metrics import link_trajectories, macro_average, motion_metrics
from r1opt.eval.report import per_motion_csv, summary_markdown
from r1opt.io.atomic import atomic_write_bytes
from r1opt.io.raw import ContractError, load_raw
from r1opt.kinematics.robot import RobotModel


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m r1opt.eval", description=__doc__.splitlines()[0])
    parser.add_argument("raw", nargs="+", help="raw .pkl files written by python -m r1opt.retarget")
    parser.add_argument("-o", "--out-dir", help="write metrics.csv and metrics.md here")
    parser.add_argument("--config", help="config TOML (default configs/r1pro.toml)")
    args = parser.parse_args(argv)
    try:
        cfg = load_config(args.config)
        robot = RobotModel.ik(cfg.robot.urdf)
        raws = [load_raw(p) for p in args.raw]
        per_motion = [motion_metrics(link_trajectories(raw, robot), cfg.eval) for raw in raws]
    except (ConfigError, ContractError, ValueError, KeyError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    summary = macro_average(per_motion)
    table = summary_markdown(summary, len(raws))
    print(table, end="")
    if args.out_dir:
        out = Path(args.out_dir)
        names = [Path(p).stem for p in args.raw]
        atomic_write_bytes(out / "metrics.csv", per_motion_csv(names, per_motion, summary).encode())
        atomic_write_bytes(out / "metrics.md", table.encode())
        print(f"wrote {out / 'metrics.csv'} and {out / 'metrics.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
