"""``python -m r1opt.view FILE [FILE ...] [-o OUT.mp4|OUT.png] [--human CLIP|source|demo] [--sheet ROWSxCOLS]``

Render a raw ``.pkl`` (python -m r1opt.retarget) or a reference ``.npz`` (python -m r1opt.plan) with the
project's MJCF: the robot posed frame by frame, the human skeleton beside it (``--human``: a clip, ``source``
for the clip recorded in the file's source, or ``demo``), the IK target triads, a red marker while the
squat gate is active, and the frame index and time on the image. ``.mp4`` renders the frame range as a
video, ``.png`` one frame (``--frame``, default the middle one) or, with ``--sheet``, a contact sheet of
equally spaced frames. Several FILEs with ``--sheet`` make the paper's A–U grid: one cell per file (its
middle frame, or ``--frame``), lettered A, B, … row by row. ``--interactive`` opens MuJoCo's viewer.
"""

from __future__ import annotations

import argparse
import dataclasses
import string
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import mujoco
import numpy as np

from r1opt.config import Config, ConfigError, load_config
from r1opt.human import HumanInputError, HumanMotion, load_motion, make_demo_motion
from r1opt.io.raw import ContractError
from r1opt.kinematics.mujoco_model import load_mujoco_model
from r1opt.view.clip import ViewClip, load_clip
from r1opt.view.interactive import NoDisplayError, play, require_display
from r1opt.view.output import contact_sheet, frame_range, parse_grid, sheet_frames, video_frames, write_png, write_video
from r1opt.view.overlay import HumanSkeleton, TargetTriads, human_skeleton, triads_from_human, triads_from_raw
from r1opt.view.render import ClipRenderer, camera_right


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m r1opt.view", description=__doc__.splitlines()[0])
    parser.add_argument("files", nargs="+", metavar="FILE", help="raw .pkl or reference .npz (several: a --sheet grid)")
    parser.add_argument("-o", "--output", help="OUT.mp4 (video) or OUT.png (frame / sheet); default <file stem>.mp4")
    parser.add_argument("--human", help="human clip to draw beside the robot (.bvh, .npz), 'source' (the clip "
                                        "named in the file's source) or 'demo' (the demo clip)")
    parser.add_argument("--body-model", help="SMPL-X / SMPL-H body model for an AMASS human clip")
    parser.add_argument("--sheet", help="ROWSxCOLS: contact sheet of equally spaced frames, or one cell per FILE (.png)")
    parser.add_argument("--frame", type=int, help="the frame of a single .png or of each grid cell (default: the middle one)")
    parser.add_argument("--start", type=int, default=0, help="first frame (default 0)")
    parser.add_argument("--stop", type=int, help="one past the last frame (default: the clip's end)")
    parser.add_argument("--width", type=int, help="px per frame / sheet cell (default [view] width)")
    parser.add_argument("--height", type=int, help="px per frame / sheet cell (default [view] height)")
    parser.add_argument("--fps", type=float, help="video frame rate (default [view] fps)")
    geometry = parser.add_mutually_exclusive_group()
    geometry.add_argument("--mesh-dir", help="<link>.STL render meshes (default robot.mesh_dir: models/r1pro/meshes)")
    geometry.add_argument("--primitives", action="store_true",
                          help="draw the primitive collision geometry instead of the meshes")
    parser.add_argument("--config", help="config TOML (default configs/r1pro.toml)")
    parser.add_argument("--interactive", action="store_true", help="open MuJoCo's viewer instead (needs a display)")
    return parser.parse_args(argv)


def load_human(spec: str, clip: ViewClip, file: str, cfg: Config, body_model: str | None) -> HumanMotion:
    """``demo``, ``source`` (the demo clip or the path recorded in the file's source) or a clip path."""
    if spec == "source":
        if clip.source.get("format") == "demo":
            return make_demo_motion(config=cfg.human)
        recorded = clip.source.get("path")
        if not recorded or not Path(recorded).is_file():
            raise HumanInputError(f"{file}: field 'source.path': expected the human clip the file was made from, "
                                  f"got {recorded!r} (not a file here): pass --human CLIP")
        spec = recorded
    if spec == "demo":
        return make_demo_motion(config=cfg.human)
    return load_motion(spec, cfg.human, body_model=body_model)


def overlays(clip: ViewClip, file: str, cfg: Config, args: argparse.Namespace) -> tuple[HumanSkeleton | None, TargetTriads | None]:
    """The skeleton (with ``--human``) beside the robot, and the triads: the file's own targets, else rebuilt."""
    motion = load_human(args.human, clip, file, cfg, args.body_model) if args.human else None
    skeleton = human_skeleton(motion, cfg.view.human_offset * camera_right(cfg.view.camera_azimuth)) if motion else None
    if clip.targets is not None:
        return skeleton, triads_from_raw(clip.targets, clip.fps)
    return skeleton, triads_from_human(motion, cfg.retarget) if motion else None


def check_output(args: argparse.Namespace) -> tuple[Path, str]:
    """The output path and kind (``.mp4`` / ``.png``), and the option combinations each allows."""
    output = Path(args.output or f"{Path(args.files[0]).stem}.mp4")
    kind = output.suffix.lower()
    if kind not in (".mp4", ".png"):
        raise ValueError(f"-o {output}: expected an .mp4 or .png output, got suffix {kind or '(none)'!r}")
    if args.sheet and kind != ".png":
        raise ValueError(f"--sheet writes a .png, got -o {output}")
    if len(args.files) > 1 and not (args.sheet and not args.interactive):
        raise ValueError(f"{len(args.files)} files: several files make one --sheet grid (.png), one cell per file")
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


def rendered(model: mujoco.MjModel, view: tuple, cfg: Config, size: tuple[int, int], frames: list[int]) -> Iterator[np.ndarray]:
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
        raise ValueError(f"--width/--height: an .mp4 (yuv420p) needs even sizes, got {size[0]}x{size[1]}")
    rows, cols = parse_grid(args.sheet) if args.sheet else (1, 1)
    if len(args.files) > rows * cols:
        raise ValueError(f"--sheet {args.sheet}: {len(args.files)} files do not fit {rows * cols} cells")
    model = load_mujoco_model(cfg.robot.mjcf, None if args.primitives else args.mesh_dir or cfg.robot.mesh_dir)
    letters = [None] if len(args.files) == 1 else string.ascii_uppercase
    views = [prepare(model, file, cfg, args, letter) for file, letter in zip(args.files, letters)]
    if args.interactive:
        clip = views[0][0]
        play(model, clip, cfg.view, video_frames(clip.num_frames, clip.fps, clip.fps, args.start, args.stop), *views[0][1:])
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


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    try:
        print(render_files(args, load_config(args.config)))
    except (ConfigError, ContractError, HumanInputError, NoDisplayError, FileNotFoundError, ValueError, KeyError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
