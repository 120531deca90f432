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
import sys

from r1opt.config import load_config
from r1opt.errors import command


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m r1opt.view", description=__doc__.splitlines()[0])
    parser.add_argument("files", nargs="+", metavar="FILE", help="raw .pkl or reference .npz (several: a --sheet grid)")
    parser.add_argument("-o", "--output", help="OUT.mp4 (video) or OUT.png (frame / sheet); default <file stem>.mp4")
    parser.add_argument("--human", help="human clip to draw beside the robot (.bvh, .npz), 'source' (the clip "
                                        "named in the file's source) or a built-in clip (demo, bend, overhead, "
                                        "squat, drink)")
    parser.add_argument("--body-model", help="SMPL-X / SMPL-H body model for an AMASS human clip")
    parser.add_argument("--sheet",
                        help="ROWSxCOLS: contact sheet of equally spaced frames, or one cell per FILE (.png)")
    parser.add_argument("--frame", type=int,
                        help="the frame of a single .png or of each grid cell (default: the middle one)")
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


@command
def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    from r1opt.view.command import render_files  # after parsing: --help loads no MuJoCo

    print(render_files(args, load_config(args.config)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
