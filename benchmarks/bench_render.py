"""Render benchmark: frames per second of ``r1opt.view`` at 640x480 (target >= 60 with the render meshes, shadows and
reflections off).

    MUJOCO_GL=egl python benchmarks/bench_render.py [--frames N] [--repeats R] [--width W --height H] [--mesh-dir D]

The demo clip is retargeted once (``r1opt.retarget``); then, on the same ``ClipRenderer`` setup as
``python -m r1opt.view`` (``[view]`` config: shadows, reflections and skybox off):

* ``scene + render``: ``mj_kinematics`` + ``update_scene`` + ``render`` only, MSAA ``[view] multisamples``;
* ``+ overlay``: with the human skeleton, 8 target triads and the label (what a video frame costs);
* ``MSAA 4``: the bare render again with 4x multisampling, for comparison;
* ``+ overlay + mp4``: the full frame piped into imageio/ffmpeg (libx264).

Each row is measured twice, with the render meshes (``robot.mesh_dir``, the decimated ``models/r1pro/meshes``
by default; ``--mesh-dir`` e.g. the full official meshes) and with the primitives (``python -m r1opt.view
--primitives``). Rates are the best of ``--repeats`` runs over ``--frames`` frames (wall clock, one process),
printed with the GL backend and the renderer string so numbers from different machines are not confused.
"""

from __future__ import annotations

import argparse
import os

os.environ.setdefault("MUJOCO_GL", "egl")

import platform  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import mujoco  # noqa: E402
from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402

from r1opt.config import load_config  # noqa: E402
from r1opt.human import make_demo_motion  # noqa: E402
from r1opt.kinematics.mujoco_model import load_mujoco_model  # noqa: E402
from r1opt.pipeline import Pipeline  # noqa: E402
from r1opt.view import ClipRenderer, camera_right, human_skeleton, triads_from_raw, write_video  # noqa: E402
from r1opt.view.clip import clip_from_raw  # noqa: E402


def best_rate(run, frames: int, repeats: int) -> tuple[float, float]:
    """Best frames per wall-clock second and per CPU second (all threads of this process) over ``repeats`` runs.

    The CPU rate does not drop when other processes share the cores; on an idle machine the wall rate is at
    least the CPU rate (the work runs in this process, on one or more threads)."""
    wall = cpu = float("inf")
    for _ in range(repeats):
        start, start_cpu = time.perf_counter(), time.process_time()
        run()
        wall, cpu = min(wall, time.perf_counter() - start), min(cpu, time.process_time() - start_cpu)
    return frames / wall, frames / cpu


def gl_renderer_string() -> str:
    """``GL_RENDERER`` of the current context (e.g. ``llvmpipe`` or the GPU's name), when PyOpenGL can ask."""
    try:
        from OpenGL import GL
        return GL.glGetString(GL.GL_RENDERER).decode()
    except Exception:  # PyOpenGL missing or no current context: the backend name alone is reported
        return "unknown"


def geometry_rows(cfg, raw, motion, mesh_dir, args, size) -> tuple[list[tuple[str, tuple[float, float]]], str, int]:
    """The four rates with one geometry (``mesh_dir`` meshes, or the primitives when ``None``), the GL renderer
    string and the model's mesh triangles."""
    model = load_mujoco_model(cfg.robot.mjcf, mesh_dir)
    clip = clip_from_raw(raw, model, Path("demo.pkl"))
    frames = [k % clip.num_frames for k in range(args.frames)]
    skeleton = human_skeleton(motion, cfg.view.human_offset * camera_right(cfg.view.camera_azimuth))
    triads = triads_from_raw(raw.targets, raw.fps)
    rows = []

    def bare(renderer: ClipRenderer) -> None:
        for k in frames:
            renderer.set_frame(k)
            renderer.renderer.update_scene(renderer.data, renderer.camera)
            renderer.renderer.render()

    with ClipRenderer(model, clip, cfg.view, *size) as renderer:
        bare(renderer)  # warm-up: first frames compile shaders / upload meshes
        gl = gl_renderer_string()
        rows.append((f"scene + render (MSAA {cfg.view.multisamples})",
                     best_rate(lambda: bare(renderer), len(frames), args.repeats)))
    with ClipRenderer(model, clip, cfg.view, *size, human=skeleton, triads=triads) as renderer:
        rows.append(("+ overlay (skeleton, triads, label)",
                     best_rate(lambda: [renderer.render(k) for k in frames], len(frames), args.repeats)))
        with tempfile.TemporaryDirectory() as folder:
            rows.append(("+ overlay + mp4 (libx264)", best_rate(
                lambda: write_video(Path(folder) / "bench.mp4", (renderer.render(k) for k in frames), cfg.view.fps),
                len(frames), args.repeats)))
    msaa = cfg.view.replace(multisamples=4)
    with ClipRenderer(load_mujoco_model(cfg.robot.mjcf, mesh_dir), clip, msaa, *size) as renderer:
        bare(renderer)
        rows.append(("scene + render (MSAA 4)", best_rate(lambda: bare(renderer), len(frames), args.repeats)))
    return rows, gl, int(model.mesh_facenum.sum())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=200)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--width", type=int, default=640)
    parser.add_argument("--height", type=int, default=480)
    parser.add_argument("--mesh-dir", help="<link>.STL render meshes (default robot.mesh_dir: models/r1pro/meshes)")
    args = parser.parse_args()
    cfg = load_config()
    motion = make_demo_motion(config=cfg.human)
    raw = Pipeline(cfg).retarget(motion)
    size = (args.width, args.height)
    mesh_dir = args.mesh_dir or cfg.robot.mesh_dir
    (meshes, gl, triangles), (primitives, _, _) = (geometry_rows(cfg, raw, motion, geometry, args, size)
                                                     for geometry in (mesh_dir, None))
    table = Table(title=f"r1opt.view at {args.width}x{args.height}, {args.frames} frames, best of {args.repeats}")
    table.add_column("stage")
    for column in ("meshes: frames/s wall", "per CPU s", "primitives: wall", "per CPU s"):
        table.add_column(column, justify="right")
    for (name, with_meshes), (_, with_primitives) in zip(meshes, primitives):
        table.add_row(name, *(f"{rate:.0f}" for rate in (*with_meshes, *with_primitives)))
    console = Console()
    console.print(table)
    console.print(f"meshes: {mesh_dir} ({triangles} triangles)")
    console.print(f"MUJOCO_GL={os.environ['MUJOCO_GL']}, GL_RENDERER={gl}, mujoco {mujoco.__version__}, "
                  f"{platform.processor() or platform.machine()}, {os.cpu_count()} CPUs")


if __name__ == "__main__":
    main()
