"""Offscreen rendering of a :class:`ViewClip` with ``mujoco.Renderer``, driven kinematically.

Per frame: ``qpos`` is set and ``mj_kinematics`` places the bodies (no dynamics); the free camera
looks at ``(x, y, h)`` of the base (moved by half the human offset when the skeleton is drawn beside
the robot, so the pair is centred) from a fixed world azimuth, elevation and distance; the overlay
geoms are appended to the scene; shadows, reflections and the skybox are off and MSAA is
``[view] multisamples`` (the cost of software GL). The frame index, time and squat gate are written on
the image with Pillow (``mujoco.Renderer`` has no text overlay).
"""

from __future__ import annotations

import mujoco
import numpy as np
from PIL import Image, ImageDraw, ImageFont

from r1opt.view.clip import ViewClip
from r1opt.view.config import ViewConfig
from r1opt.view.overlay import HumanSkeleton, TargetTriads
from r1opt.view.scene import draw_overlay

_OFF_FLAGS = (mujoco.mjtRndFlag.mjRND_SHADOW, mujoco.mjtRndFlag.mjRND_REFLECTION, mujoco.mjtRndFlag.mjRND_SKYBOX)


def camera_right(azimuth_deg: float) -> np.ndarray:
    """Unit vector to the right of the image on the floor for a free camera at ``azimuth`` (deg).

    MuJoCo's free camera looks along ``f = (cos el cos az, cos el sin az, sin el)``; right is ``f × z``.
    """
    az = np.radians(azimuth_deg)
    return np.array([np.sin(az), -np.cos(az), 0.0])


class ClipRenderer:
    """Renders frames of one clip; use as a context manager (it owns a GL context).

    Sets the model's offscreen MSAA, primitive tessellation, headlight and buffer size from ``[view]``.
    """

    def __init__(self, model: mujoco.MjModel, clip: ViewClip, cfg: ViewConfig, width: int, height: int,
                 human: HumanSkeleton | None = None, triads: TargetTriads | None = None) -> None:
        model.vis.quality.offsamples = cfg.multisamples
        model.vis.quality.numslices, model.vis.quality.numstacks = cfg.primitive_slices, cfg.primitive_stacks
        model.vis.headlight.ambient[:] = cfg.headlight_ambient
        model.vis.headlight.diffuse[:] = cfg.headlight_diffuse
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
        model.vis.global_.offheight = max(model.vis.global_.offheight, height)
        self.model, self.clip, self.cfg = model, clip, cfg
        self.human, self.triads = human, triads
        self.data = mujoco.MjData(model)
        self.renderer = mujoco.Renderer(model, height=height, width=width)
        for flag in _OFF_FLAGS:
            self.renderer.scene.flags[flag] = 0
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        self.camera.distance, self.camera.elevation = cfg.camera_distance, cfg.camera_elevation
        self.camera.azimuth = cfg.camera_azimuth
        # font_size is for the [view] height
        self.font = ImageFont.load_default(size=max(8, round(cfg.font_size * height / cfg.height)))
        # with the skeleton beside the robot, look at the middle of the pair
        self.lookat_shift = 0.5 * human.offset if human is not None else np.zeros(3)

    def __enter__(self) -> "ClipRenderer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        self.renderer.close()

    def set_frame(self, frame: int) -> None:
        """Pose the model at ``frame`` (kinematics only) and point the camera at its base (and the human beside it)."""
        self.data.qpos[:] = self.clip.qpos[frame]
        mujoco.mj_kinematics(self.model, self.data)
        x, y, _ = self.clip.base_pose[frame]
        self.camera.lookat[:] = np.array([x, y, self.cfg.lookat_height]) + self.lookat_shift

    def render(self, frame: int) -> np.ndarray:
        """(H, W, 3) uint8 image of ``frame`` with overlay and label."""
        clip = self.clip
        self.set_frame(frame)
        self.renderer.update_scene(self.data, self.camera)
        draw_overlay(self.renderer.scene, self.cfg, float(clip.clip_time[frame]), clip.base_pose[frame],
                     float(clip.squat_gate[frame]), self.human, self.triads)
        return self.annotate(self.renderer.render(), frame)

    def clip_time_note(self, frame: int) -> str:
        """`` (clip s)`` where a re-timed reference shows another instant of the original clip than ``t``."""
        shown = float(self.clip.clip_time[frame])
        return f" (clip {shown:.2f} s)" if abs(shown - frame / self.clip.fps) > 0.5 / self.clip.fps else ""

    def annotate(self, pixels: np.ndarray, frame: int) -> np.ndarray:
        """Write the clip label, ``frame k/T  t s`` and, while the gate is on, ``squat rho`` onto the image.

        Only the label's band is handed to Pillow; it is darkened to 45 % behind the text so white text
        reads on any background (cheaper than stroked text).
        """
        clip, cfg = self.clip, self.cfg
        lines = [(clip.label, cfg.text_rgb),
                 (f"frame {frame}/{clip.num_frames - 1}  t = {frame / clip.fps:.2f} s" + self.clip_time_note(frame),
                  cfg.text_rgb)]
        if clip.squat_gate[frame] > 0.0:
            lines.append((f"squat rho = {clip.squat_gate[frame]:.2f}", tuple(int(255 * c) for c in cfg.squat_rgba[:3])))
        step = int(self.font.size * 1.25)
        height = min(pixels.shape[0], 8 + step * len(lines))
        width = min(pixels.shape[1], 12 + int(max(self.font.getlength(text) for text, _ in lines)))
        pixels[:height, :width] = (pixels[:height, :width] * 0.45).astype(np.uint8)
        band = Image.fromarray(pixels[:height])
        draw = ImageDraw.Draw(band)
        for i, (text, rgb) in enumerate(lines):
            draw.text((6, 4 + i * step), text, fill=rgb, font=self.font)
        pixels[:height] = np.asarray(band)
        return pixels
