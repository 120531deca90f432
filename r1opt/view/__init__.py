"""Rendering of robot and human (``python -m r1opt.view``): videos, single frames, contact sheets, viewer.

Headless by default: without a display, ``MUJOCO_GL`` defaults to ``egl`` (set before MuJoCo is imported).
"""

import os

if "MUJOCO_GL" not in os.environ and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
    os.environ["MUJOCO_GL"] = "egl"

from r1opt._lazy import lazy_exports

_EXPORTS = {
    "clip": ["ViewClip", "load_clip"],
    "output": ["contact_sheet", "sheet_frames", "video_frames", "write_png", "write_video"],
    "overlay": ["HumanSkeleton", "TargetTriads", "human_skeleton", "triads_from_human", "triads_from_raw"],
    "render": ["ClipRenderer", "camera_right"],
}
__all__ = [name for names in _EXPORTS.values() for name in names]
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
