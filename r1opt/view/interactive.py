"""``--interactive``: MuJoCo's own viewer (``mujoco.viewer.launch_passive``) playing the clip in real time.

The overlay is drawn into the viewer's ``user_scn`` with the same functions as the offscreen renderer.
"""

from __future__ import annotations

import os
import time

import mujoco
import mujoco.viewer
import numpy as np

from r1opt.errors import R1optError
from r1opt.view.clip import ViewClip
from r1opt.view.config import ViewConfig
from r1opt.view.overlay import HumanSkeleton, TargetTriads
from r1opt.view.scene import draw_overlay


class NoDisplayError(R1optError):
    """``--interactive`` without a display to open a window on."""


def require_display() -> None:
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise NoDisplayError("--interactive needs a display (DISPLAY / WAYLAND_DISPLAY is unset); "
                             "render offscreen instead with -o OUT.mp4 or -o OUT.png")


def play(model: mujoco.MjModel, clip: ViewClip, cfg: ViewConfig, frames: np.ndarray,
         human: HumanSkeleton | None, triads: TargetTriads | None) -> None:
    """Loop over ``frames`` at the clip's rate until the window is closed."""
    require_display()
    data = mujoco.MjData(model)
    with mujoco.viewer.launch_passive(model, data) as viewer:
        while viewer.is_running():
            for frame in frames:
                tick = time.perf_counter()
                data.qpos[:] = clip.qpos[frame]
                mujoco.mj_kinematics(model, data)
                with viewer.lock():
                    viewer.user_scn.ngeom = 0
                    draw_overlay(viewer.user_scn, cfg, float(clip.clip_time[frame]), clip.base_pose[frame],
                                 float(clip.squat_gate[frame]), human, triads)
                viewer.sync()
                if not viewer.is_running():
                    return
                time.sleep(max(0.0, 1.0 / clip.fps - (time.perf_counter() - tick)))
