"""``python -m r1opt.view FILE [-o OUT.mp4|OUT.png] [--human CLIP] [--sheet ROWSxCOLS] [--interactive]``

Render a raw ``.pkl`` (python -m r1opt.retarget) or a reference ``.npz`` (python -m r1opt.plan) with the
project's MJCF: the robot posed frame by frame, the human skeleton beside it (``--human``: the clip the
file was made from, or ``demo``), the IK target triads, a red marker while the squat gate is active, and
the frame index and time on the image. ``.mp4`` renders the frame range as a video, ``.png`` one frame
(``--frame``, default the middle one) or, with ``--sheet``, a contact sheet of equally spaced frames.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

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
    parser.add_argument("file", help="raw .pkl or reference .npz")
    parser.add_argument("-o", "--output", help="OUT.mp4 (video) or OUT.png (frame / sheet); default <file stem>.mp4")
    parser.add_argument("--human", help="human clip to draw beside the robot (.bvh, .npz) or 'demo' for the demo clip")
    parser.add_argument("--body-model", help="SMPL-X / SMPL-H body model for an AMASS --human clip")
    parser.add_argument("--sheet", help="ROWSxCOLS: contact sheet of equally spaced frames (.png output)")
    parser.add_argument("--frame", type=int, help="the frame of a single .png (default: middle of the range)")
    parser.add_argument("--start", type=int, default=0, help="first frame (default 0)")
    parser.add_argument("--stop", type=int, help="one past the last frame (default: the clip's end)")
    parser.add_argument("--width", type=int, help="px per frame / sheet cell (default [view] width)")
    parser.add_argument("--height", type=int, help="px per frame / sheet cell (default [view] height)")
    parser.add_argument("--fps", type=float, help="video frame rate (default [view] fps)")
    parser.add_argument("--mesh-dir", help="official <link>.STL meshes (default robot.mesh_dir; primitives if unset)")
    parser.add_argument("--config", help="config TOML (default configs/r1pro.toml)")
    parser.add_argument("--interactive", action="store_true", help="open MuJoCo's viewer instead (needs a display)")
    return parser.parse_args(argv)


def load_human(spec: str, cfg: Config, body_model: str | None) -> HumanMotion:
    return make_demo_motion(config=cfg.human) if spec == "demo" else load_motion(spec, cfg.human, body_model=body_model)


def overlays(clip: ViewClip, cfg: Config, args: argparse.Namespace) -> tuple[HumanSkeleton | None, TargetTriads | None]:
    """The skeleton (with ``--human``) beside the robot, and the triads: the file's own targets, else rebuilt."""
    motion = load_human(args.human, cfg, args.body_model) if args.human else None
    skeleton = human_skeleton(motion, cfg.view.human_offset * camera_right(cfg.view.camera_azimuth)) if motion else None
    if clip.targets is not None:
        return skeleton, triads_from_raw(clip.targets, clip.fps)
    return skeleton, triads_from_human(motion, cfg.retarget) if motion else None


def output_kind(args: argparse.Namespace) -> tuple[Path, str]:
    output = Path(args.output or f"{Path(args.file).stem}.mp4")
    kind = output.suffix.lower()
    if kind not in (".mp4", ".png"):
        raise ValueError(f"-o {output}: expected an .mp4 or .png output, got suffix {kind or '(none)'!r}")
    if args.sheet and kind != ".png":
        raise ValueError(f"--sheet writes a .png, got -o {output}")
    return output, kind


def chosen_frames(args: argparse.Namespace, clip: ViewClip, kind: str, video_fps: float) -> list[int]:
    """The sheet's equally spaced frames, the one ``.png`` frame (default: middle of the range), or the video's."""
    if args.sheet:
        return list(sheet_frames(clip.num_frames, *parse_grid(args.sheet), args.start, args.stop))
    if kind == ".png":
        start, stop = frame_range(clip.num_frames, args.start, args.stop)
        frame = args.frame if args.frame is not None else (start + stop - 1) // 2
        frame_range(clip.num_frames, frame, frame + 1)
        return [frame]
    return list(video_frames(clip.num_frames, clip.fps, video_fps, args.start, args.stop))


def render_file(args: argparse.Namespace, cfg: Config) -> str:
    """Render what the arguments ask for; returns the summary line."""
    output, kind = output_kind(args)
    width, height = args.width or cfg.view.width, args.height or cfg.view.height
    if args.interactive:
        require_display()
    elif kind == ".mp4" and (width % 2 or height % 2):
        raise ValueError(f"--width/--height: an .mp4 (yuv420p) needs even sizes, got {width}x{height}")
    model = load_mujoco_model(cfg.robot.mjcf, args.mesh_dir or cfg.robot.mesh_dir)
    clip = load_clip(args.file, model)
    human, triads = overlays(clip, cfg, args)
    if args.interactive:
        play(model, clip, cfg.view, video_frames(clip.num_frames, clip.fps, clip.fps, args.start, args.stop), human, triads)
        return f"{args.file}: viewer closed"
    video_fps = args.fps or cfg.view.fps
    frames = chosen_frames(args, clip, kind, video_fps)
    tick = time.perf_counter()
    with ClipRenderer(model, clip, cfg.view, width, height, human, triads) as renderer:
        if kind == ".mp4":
            count = write_video(output, (renderer.render(k) for k in frames), video_fps)
        else:
            images = [renderer.render(k) for k in frames]
            write_png(output, contact_sheet(images, *parse_grid(args.sheet)) if args.sheet else images[0])
            count = len(images)
    rate = count / (time.perf_counter() - tick)
    return f"wrote {output}: {count} frame(s) at {width}x{height}, {rate:.0f} frames/s rendered and written"


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    try:
        print(render_file(args, load_config(args.config)))
    except (ConfigError, ContractError, HumanInputError, NoDisplayError, FileNotFoundError, ValueError, KeyError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
