"""The metrics table as CSV and Markdown (per-motion rows and the macro-average summary)."""

from __future__ import annotations

import csv
import io

from r1opt.eval.executability import Executability
from r1opt.eval.metrics import METRICS, MetricSummary


def summary_markdown(summary: list[MetricSummary], n: int) -> str:
    lines = [f"Macro-average over {n} motion(s)", "", "| Metric | Mean | Std. | Range | Unit |",
             "|---|---:|---:|---|---|"]
    for m in summary:
        digits = 4 if m.unit == "m" else 2
        lines.append(f"| {m.name} | {m.mean:.{digits}f} | {m.std:.{digits}f} | "
                     f"{m.low:.{digits}f}–{m.high:.{digits}f} | {m.unit} |")
    return "\n".join(lines) + "\n"


def per_motion_csv(names: list[str], per_motion: list[dict[str, float]], summary: list[MetricSummary]) -> str:
    """One row per motion, then the summary rows ``mean``, ``std``, ``min``, ``max``."""
    buffer = io.StringIO()
    writer = csv.writer(buffer)
    writer.writerow(["motion", *METRICS])
    for name, metrics in zip(names, per_motion):
        writer.writerow([name, *(f"{metrics[k]:.6g}" for k in METRICS)])
    for label, attr in (("mean", "mean"), ("std", "std"), ("min", "low"), ("max", "high")):
        writer.writerow([label, *(f"{getattr(m, attr):.6g}" for m in summary)])
    return buffer.getvalue()


#: executability columns: field of :class:`Executability` -> header
EXECUTABILITY_COLUMNS: dict[str, str] = {
    "max_joint_step": "max step rad", "frames_step_over": "steps > 0.3 rad", "max_speed_ratio": "speed / limit",
    "base_heading_drift": "base heading drift rad", "worst_elbow_mean": "worst elbow m",
    "worst_wrist_mean": "worst wrist m", "worst_elbow_max": "worst elbow max m", "worst_wrist_max": "worst wrist max m",
    "seeded_frames": "seeded frames",
}


def executability_markdown(names: list[str], rows: list[Executability]) -> str:
    """One row per motion of :mod:`r1opt.eval.executability` (worst side = the worse arm, shoulder-relative)."""
    lines = ["| motion | " + " | ".join(EXECUTABILITY_COLUMNS.values()) + " |",
             "|---|" + "---:|" * len(EXECUTABILITY_COLUMNS)]
    for name, row in zip(names, rows):
        values = row.as_dict()
        cells = [f"{values[k]}" if isinstance(values[k], int) else f"{values[k]:.3f}" for k in EXECUTABILITY_COLUMNS]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
