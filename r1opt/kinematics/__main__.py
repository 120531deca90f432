"""``python -m r1opt.kinematics [--config F] [--mesh-dir D]``: print a summary of the robot model."""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING

import numpy as np
from rich.console import Console
from rich.table import Table

from r1opt.config import load_config
from r1opt.errors import command
from r1opt.kinematics.joints import IK_COORDS

if TYPE_CHECKING:
    from r1opt.kinematics.robot import RobotModel


def summary_table(robot: RobotModel) -> Table:
    """Per-coordinate limits of the IK model."""
    lower, upper = robot.position_limits()
    vmax = robot.velocity_limits()
    table = Table(title=f"IK model: nq = nv = {robot.nq}")
    for col in ("coordinate", "lower", "upper", "max speed"):
        table.add_column(col, justify="right" if col != "coordinate" else "left")
    for i, name in enumerate(IK_COORDS):
        table.add_row(name, f"{lower[i]:.4f}", f"{upper[i]:.4f}", f"{vmax[i]:.3f}")
    return table


@command
def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m r1opt.kinematics", description=__doc__)
    parser.add_argument("--config", help="config TOML (default configs/r1pro.toml)")
    parser.add_argument("--mesh-dir", help="folder with official <link>.STL meshes (overrides robot.mesh_dir)")
    args = parser.parse_args(argv)
    from r1opt.kinematics.mujoco_model import load_mujoco_model  # after parsing: --help loads no Pinocchio
    from r1opt.kinematics.robot import RobotModel

    console = Console()
    cfg = load_config(args.config)
    robot = RobotModel.ik(cfg.robot.urdf)
    full = RobotModel.full(cfg.robot.urdf)
    sim = load_mujoco_model(cfg.robot.mjcf, args.mesh_dir or cfg.robot.mesh_dir)
    q = robot.neutral()
    robot.update(q)
    console.print(f"R1 Pro model {cfg.robot.urdf}")
    console.print(f"  links {len(robot.link_names)}, total mass {robot.total_mass:.4f} kg, "
                  f"wheel radius {robot.wheel_radius} m")
    console.print(f"  full model nq = {full.nq}, nv = {full.nv}; MuJoCo nq = {sim.nq}, nv = {sim.nv}, "
                  f"actuators {sim.nu}, self-collision pairs {sim.npair}, mass {float(np.sum(sim.body_mass)):.4f} kg")
    console.print(f"  COM at q = 0: {np.round(robot.com(q), 4)}")
    console.print(f"  support polygon (wheel contacts, xy): {np.round(robot.support_polygon(), 5).tolist()}")
    for link in ("torso_link4", "left_arm_link2", "left_arm_link4", "left_arm_link7"):
        console.print(f"  {link:16s} at q = 0: {np.round(robot.frame_pose(link)[0], 5)}")
    console.print(summary_table(robot))
    return 0


if __name__ == "__main__":
    sys.exit(main())
