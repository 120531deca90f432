"""The fixed clips every benchmark runs: the demo clip (our own code) and the CMU BVH clips of ../shared."""

from __future__ import annotations

from pathlib import Path

from r1opt.config import Config
from r1opt.human import HumanMotion, load_motion, make_demo_motion
from r1opt.human.synthetic import SYNTHETIC_CLIPS, make_synthetic_motion

CMU_DIR = Path(__file__).resolve().parents[2] / "shared" / "motions" / "cmu_bvh"


def benchmark_clips(names: list[str], cfg: Config) -> dict[str, HumanMotion]:
    """``"demo"``, ``"cmu"`` (every ``*.bvh`` of ``CMU_DIR``, skipped when it is absent) and/or ``"synthetic"`` (the
    bend / overhead / squat / drink clips of :mod:`r1opt.human.synthetic`), loaded as the IK sees them."""
    out: dict[str, HumanMotion] = {}
    if "demo" in names:
        out["demo"] = make_demo_motion(config=cfg.human)
    if "cmu" in names and CMU_DIR.is_dir():
        for path in sorted(CMU_DIR.glob("*.bvh")):
            out[path.stem] = load_motion(path, cfg.human)
    if "synthetic" in names:
        for name in SYNTHETIC_CLIPS:
            out[name] = make_synthetic_motion(name, config=cfg.human)
    return out


class MarkdownTable:
    """A Markdown table printed row by row as it is measured, then whole (and written to ``path`` when given)."""

    def __init__(self, columns: tuple[str, ...] | list[str]):
        self.lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]

    def add(self, cells: list[str]) -> None:
        self.lines.append("| " + " | ".join(cells) + " |")
        print(self.lines[-1], flush=True)

    def finish(self, path: str | None = None) -> None:
        if path:
            Path(path).write_text("\n".join(self.lines) + "\n")
        print("\n".join(self.lines))
