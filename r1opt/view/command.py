"""The work of ``python -m r1opt.view`` (:mod:`r1opt.view.__main__` parses the arguments)."""

from __future__ import annotations

import argparse
import dataclasses
import string
import time
from collections.abc import Iterator
from pathlib import Path

import mujoco
import numpy as np

from r1opt.config import Config
from r1opt.errors import R1optError
from r1opt.human import HumanInputError, HumanMotion, load_motion
from r1opt.human.synthetic import BUILTIN_CLIPS, builtin_motion
from r1opt.kinematics.mujoco_model import load_mujoco_model
from r1opt.view.clip import ViewClip, load_clip
from r1opt.view.interactive import play, require_display
from r1opt.view.output import contact_sheet, frame_range, parse_grid, sheet_frames, video_frames, write_png, write_video
from r1opt.view.overlay import HumanSkeleton, TargetTriads, human_skeleton, triads_from_human, triads_from_raw
from r1opt.view.render import ClipRenderer, camera_right


def load_human(spec: str, clip: ViewClip, file: str, cfg: Config, body_model: str | None) -> HumanMotion:
    """``demo``, ``source`` (the demo clip or the path recorded in the file's source) or a clip path."""
    if spec == "source":
        if clip.source.get("format") == "demo":  # the demo or a synthetic clip: made again by name
            return builtin_motion(clip.source.get("clip", "demo"), fps=cfg.human.target_fps, config=cfg.human)
        recorded = clip.source.get("path")
        if not recorded or not Path(recorded).is_file():
            raise HumanInputError(f"{file}: field 'source.path': expected the human clip the file was made from, "
                                  f"got {recorded!r} (not a file here): pass --human CLIP")
        spec = recorded
    if spec in BUILTIN_CLIPS:
        return builtin_motion(spec, fps=cfg.human.target_fps, config=cfg.human)
    return load_motion(spec, cfg.human, body_model=body_model)


def overlays(clip: ViewClip, file: str, cfg: Config,
             args: argparse.Namespace) -> tuple[HumanSkeleton | None, TargetTriads | None]:
    """The skeleton (with ``--human``) beside the robot, and the triads: the file's own targets, else rebuilt."""
    motion = load_human(args.human, clip, file, cfg, args.body_model) if args.human else None
    if motion is not None and clip.source_frames is not None:  # a re-timed raw file: the human at its frames
        shown = np.clip(np.rint(clip.source_frames), 0, motion.num_frames - 1).astype(int)
        motion = dataclasses.replace(motion, positions=motion.positions[shown], rotations=motion.rotations[shown])
    skeleton = human_skeleton(motion, cfg.view.human_offset * camera_right(cfg.view.camera_azimuth)) if motion else None
    if clip.targets is not None:
        return skeleton, triads_from_raw(clip.targets, clip.fps)
    return skeleton, triads_from_human(motion, cfg.retarget) if motion else None


def check_output(args: argparse.Namespace) -> tuple[Path, str]:
    """The output path and kind (``.mp4`` / ``.png``), and the option combinations each allows."""
    output = Path(args.output or f"{Path(args.files[0]).stem}.mp4")
    kind = output.suffix.lower()
    if kind not in (".mp4", ".png"):
        raise R1optError(f"-o {output}: expected an .mp4 or .png output, got suffix {kind or '(none)'!r}")
    if args.sheet and kind != ".png":
        raise R1optError(f"--sheet writes a .png, got -o {output}")
    if len(args.files) > 1 and not (args.sheet and not args.interactive):
        raise R1optError(f"{len(args.files)} files: several files make one --sheet grid (.png), one cell per file")
    return output, kind


def chosen_frames(args: argparse.Namespace, clip: ViewClip, kind: str, video_fps: float) -> list[int]:
    """The sheet's equally spaced frames, the one ``.png`` frame (default: middle of the range), or the video's."""
    if args.sheet and len(args.files) == 1:
        return list(sheet_frames(clip.num_frames, *parse_grid(args.sheet), args.start, args.stop))
    if kind == ".png":
        start, stop = frame_range(clip.num_frames, args.start, args.stop)
        frame = args.frame if args.frame is not None else (start + stop - 1) // 2
        frame_range(clip.num_frames, frame, frame + 1)
        return [frame]
    return list(video_frames(clip.num_frames, clip.fps, video_fps, args.start, args.stop))


def prepare(model: mujoco.MjModel, file: str, cfg: Config, args: argparse.Namespace,
            letter: str | None = None) -> tuple[ViewClip, HumanSkeleton | None, TargetTriads | None]:
    """A file's clip (its label prefixed by ``letter`` in a grid) and its overlays."""
    clip = load_clip(file, model)
    if letter is not None:
        clip = dataclasses.replace(clip, label=f"{letter}  {clip.label}")
    return (clip, *overlays(clip, file, cfg, args))


def rendered(model: mujoco.MjModel, view: tuple, cfg: Config, size: tuple[int, int],
             frames: list[int]) -> Iterator[np.ndarray]:
    """The images of ``frames``, one at a time (the renderer lives while they are consumed)."""
    with ClipRenderer(model, view[0], cfg.view, *size, *view[1:]) as renderer:
        for k in frames:
            yield renderer.render(k)


def render_files(args: argparse.Namespace, cfg: Config) -> str:
    """Render what the arguments ask for; returns the summary line."""
    output, kind = check_output(args)
    size = (args.width or cfg.view.width, args.height or cfg.view.height)
    if args.interactive:
        require_display()
    elif kind == ".mp4" and (size[0] % 2 or size[1] % 2):
        raise R1optError(f"--width/--height: an .mp4 (yuv420p) needs even sizes, got {size[0]}x{size[1]}")
    rows, cols = parse_grid(args.sheet) if args.sheet else (1, 1)
    if len(args.files) > rows * cols:
        raise R1optError(f"--sheet {args.sheet}: {len(args.files)} files do not fit {rows * cols} cells")
    model = load_mujoco_model(cfg.robot.mjcf, None if args.primitives else args.mesh_dir or cfg.robot.mesh_dir)
    letters = [None] if len(args.files) == 1 else string.ascii_uppercase
    views = [prepare(model, file, cfg, args, letter) for file, letter in zip(args.files, letters)]
    if args.interactive:
        clip = views[0][0]
        frames = video_frames(clip.num_frames, clip.fps, clip.fps, args.start, args.stop)
        play(model, clip, cfg.view, frames, *views[0][1:])
        return f"{args.files[0]}: viewer closed"
    video_fps = args.fps or cfg.view.fps
    tick = time.perf_counter()
    if len(views) > 1:  # the grid: one cell per file, blank cells after the last file
        cells = [list(rendered(model, v, cfg, size, chosen_frames(args, v[0], kind, video_fps)))[0] for v in views]
        write_png(output, contact_sheet(cells + [np.full_like(cells[0], 255)] * (rows * cols - len(cells)), rows, cols))
        count = len(cells)
    else:
        images = rendered(model, views[0], cfg, size, chosen_frames(args, views[0][0], kind, video_fps))
        if kind == ".mp4":
            count = write_video(output, images, video_fps)
        else:
            images = list(images)
            write_png(output, contact_sheet(images, rows, cols) if args.sheet else images[0])
            count = len(images)
    rate = count / (time.perf_counter() - tick)
    return f"wrote {output}: {count} frame(s) at {size[0]}x{size[1]}, {rate:.0f} frames/s rendered and written"
