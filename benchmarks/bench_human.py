"""Human-input benchmark: load + canonical FK + resample + centre, per format, in frames per second.

    python benchmarks/bench_human.py [--frames N]

Rows: the synthetic demo clip; each CMU BVH clip in ../shared/motions/cmu_bvh (when present); an AMASS
SMPL-X clip of N frames at 120 Hz with a full-size synthetic body model (V = 10475, B = 400, 55 joints,
the real array layout; model loading is timed separately). Wall time of one process, best of 3.
"""

from __future__ import annotations

import argparse
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from rich.console import Console
from rich.table import Table

from r1opt.config import load_config
from r1opt.human import load_body_model, load_motion, make_demo_motion
from r1opt.human.skeleton import SMPLX_BODY_PARENTS

sys.path.insert(0, str(Path(__file__).resolve().parent))
from clips import CMU_DIR  # noqa: E402


def best_of(fn, repeats: int = 3) -> tuple[float, object]:
    times, result = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - start)
    return min(times), result


def full_size_amass(folder: Path, frames: int) -> tuple[Path, Path]:
    """A body model with SMPL-X's array sizes and a random stage-II clip (shapes only matter for timing)."""
    rng = np.random.default_rng(0)
    V, J, B = 10475, 55, 400
    parents = list(SMPLX_BODY_PARENTS) + [20 + (k % 2) for k in range(J - 22)]
    regressor = np.zeros((J, V))
    regressor[np.arange(J)[:, None], rng.integers(0, V, (J, 20))] = 1 / 20
    model = folder / "SMPLX_NEUTRAL.npz"
    np.savez(model, v_template=rng.normal(0, 0.3, (V, 3)), shapedirs=rng.normal(0, 0.01, (V, 3, B)),
             J_regressor=regressor, kintree_table=np.array([[-1] + parents[1:], list(range(J))]))
    clip = folder / "clip_stageii.npz"
    np.savez(clip, poses=rng.normal(0, 0.3, (frames, 165)), trans=rng.normal(0, 0.1, (frames, 3)),
             betas=rng.normal(0, 1, 16), mocap_frame_rate=np.float64(120.0), gender=np.str_("neutral"))
    return model, clip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--frames", type=int, default=3000, help="frames of the synthetic AMASS clip")
    args = parser.parse_args()
    cfg = load_config()
    table = Table(title=f"r1opt.human input ({platform.processor() or platform.machine()})")
    for column in ("clip", "source frames", "output frames (30 Hz)", "wall ms", "source frames/s"):
        table.add_column(column, justify="right" if column != "clip" else "left")

    seconds, demo = best_of(lambda: make_demo_motion(config=cfg.human))
    table.add_row("demo (14 s, generated)", "-", str(demo.num_frames), f"{seconds * 1e3:.1f}", "-")
    for path in sorted(CMU_DIR.glob("*.bvh")) if CMU_DIR.is_dir() else []:
        seconds, motion = best_of(lambda: load_motion(path, cfg.human))
        src = motion.source["resampling"]["source_frames"]
        table.add_row(f"BVH {path.name}", str(src), str(motion.num_frames), f"{seconds * 1e3:.1f}",
                      f"{src / seconds:,.0f}")
    with tempfile.TemporaryDirectory() as tmp:
        model, clip = full_size_amass(Path(tmp), args.frames)
        seconds, _ = best_of(lambda: load_body_model(model))
        table.add_row("SMPL-X body model load (V=10475, B=400)", "-", "-", f"{seconds * 1e3:.1f}", "-")
        seconds, motion = best_of(lambda: load_motion(clip, cfg.human, body_model=model))
        table.add_row("AMASS SMPL-X (incl. model load)", str(args.frames), str(motion.num_frames),
                      f"{seconds * 1e3:.1f}", f"{args.frames / seconds:,.0f}")
    Console().print(table)


if __name__ == "__main__":
    main()
