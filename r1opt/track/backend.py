"""The tracking env of the configured physics backend (``track.backend``): CPU MuJoCo or MuJoCo Warp."""

from __future__ import annotations

from r1opt.config import Config
from r1opt.io import Reference
from r1opt.kinematics import RobotModel
from r1opt.track.env import TrackingEnv


def make_env(reference: Reference, config: Config, num_envs: int, seed: int = 0, robot: RobotModel | None = None):
    """A :class:`~r1opt.track.env.TrackingEnv` (``"mujoco"``) or a
    :class:`~r1opt.track.warp_env.WarpTrackingEnv` (``"warp"``: a one-line error where mujoco-warp is missing)."""
    if config.track.backend == "warp":
        from r1opt.track.warp_env import WarpTrackingEnv

        return WarpTrackingEnv(reference, config, num_envs, seed, robot)
    return TrackingEnv(reference, config, num_envs, seed, robot)
