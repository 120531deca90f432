"""Rendering of robot and human (``python -m r1opt.view``): videos, single frames, contact sheets, viewer.

Headless by default: without a display, ``MUJOCO_GL`` defaults to ``egl`` (set before MuJoCo is imported).
"""

import os

if "MUJOCO_GL" not in os.environ and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
    os.environ["MUJOCO_GL"] = "egl"

from r1opt.view.clip import ViewClip, load_clip  # noqa: E402
from r1opt.view.output import contact_sheet, sheet_frames, video_frames, write_png, write_video  # noqa: E402
from r1opt.view.overlay import HumanSkeleton, TargetTriads, human_skeleton, triads_from_human, triads_from_raw  # noqa: E402
from r1opt.view.render import ClipRenderer, camera_right  # noqa: E402

__all__ = [
    "ViewClip", "load_clip", "ClipRenderer", "camera_right", "HumanSkeleton", "TargetTriads", "human_skeleton",
    "triads_from_human", "triads_from_raw", "contact_sheet", "sheet_frames", "video_frames", "write_png",
    "write_video",
]
