"""The metrics table as CSV and Markdown (per-motion rows and the macro-average summary)."""

from __future__ import annotations

import csv
import io

from r1opt.eval.metrics import METRICS, MetricSummary


def summary_markdown(summary: list[MetricSummary], n: int) -> str:
    lines = [f"Macro-average over {n} motion(s)", "", "| Metric | Mean | Std. | Range | Unit |", "|---|---:|---:|---|---|"]
    for m in summary:
        digits = 4 if m.unit == "m" else 2
        lines.append(f"| {m.name} | {m.mean:.{digits}f} | {m.std:.{digits}f} | {m.low:.{digits}f}–{m.high:.{digits}f} | {m.unit} |")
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
