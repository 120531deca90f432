"""``python -m r1opt.human CLIP -o human.npz``: read a clip (or ``demo``), write the HumanMotion contract."""

from __future__ import annotations

import argparse
import sys

from r1opt.config import load_config
from r1opt.errors import command
from r1opt.human.motion import HumanMotion


def summary(motion: HumanMotion) -> str:
    """Frames, rate, duration, first-frame joint height span and the source's identity."""
    z = motion.positions[0, :, 2]
    src = motion.source
    return (f"frames {motion.num_frames}  fps {motion.fps:.3f}  duration {(motion.num_frames - 1) / motion.fps:.2f} s  "
            f"height {z.max() - z.min():.2f} m (joint span, frame 0)  source {src.get('format', '?')} "
            f"{src.get('path') or src.get('dataset', '')}")


@command
def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m r1opt.human", description=__doc__)
    parser.add_argument("clip", help="a .bvh, AMASS SMPL-X/SMPL-H .npz or human .npz file, or 'demo'")
    parser.add_argument("-o", "--output", required=True, help="human .npz to write")
    parser.add_argument("--config", default=None, help="config TOML (default configs/r1pro.toml)")
    parser.add_argument("--fps", type=float, default=None, help="target rate (default [human] target_fps)")
    parser.add_argument("--no-center", action="store_true", help="skip planar centering (paper §5.2)")
    parser.add_argument("--body-model", default=None, help="SMPL-X/SMPL-H body model .npz / .pkl, or a folder "
                                                           "picked by the clip's gender (or $R1OPT_BODY_MODEL)")
    args = parser.parse_args(argv)
    if args.fps is not None and not args.fps > 0:
        parser.error(f"--fps: expected a positive frame rate, got {args.fps}")
    from r1opt.human.demo import make_demo_motion  # after parsing: --help loads no SciPy
    from r1opt.human.human_file import save_human
    from r1opt.human.load import load_motion
    from r1opt.human.preprocess import center_planar

    config = load_config(args.config)
    center = config.human.center and not args.no_center
    if args.clip == "demo":
        motion = make_demo_motion(fps=args.fps or config.human.target_fps, config=config.human, center=False)
        motion = center_planar(motion) if center else motion
    else:
        motion = load_motion(args.clip, config, body_model=args.body_model, fps=args.fps, center=center)
    save_human(args.output, motion)
    print(summary(motion))
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
