"""The batch summary (paper Table filter_summary) and the manifest of every clip, written atomically.

Per dataset (first path component): number of inputs (every clip found or listed, whatever happened to
it), passes, pass rate, the count of each first-failure category (a screening layer, or ``skip`` for a clip
that was never screened) and the dominant rejection — the two most frequent categories, ``"ZMP / collision"``.
A ``Total`` row closes the table.
"""

from __future__ import annotations

import csv
import io
import json
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

from r1opt.batch.worker import SKIP, ClipRecord
from r1opt.io import atomic_write_bytes

#: table names of the first-failure categories, in chain order
CATEGORY_LABELS = {"com": "COM", "zmp": "ZMP", "collision": "collision", "rollout": "rollout", SKIP: "skip"}


@dataclass(frozen=True)
class SummaryRow:
    dataset: str
    inputs: int
    passed: int
    categories: dict[str, int]

    @property
    def pass_rate(self) -> float:
        return self.passed / self.inputs if self.inputs else 0.0

    @property
    def dominant(self) -> str:
        ranked = [c for c, n in Counter(self.categories).most_common() if n > 0][:2]
        return " / ".join(CATEGORY_LABELS[c] for c in ranked) or "--"


def summarize(records: list[ClipRecord]) -> list[SummaryRow]:
    """One row per dataset (sorted by pass rate, highest first, as the paper's table) and the total row."""
    def row(name: str, group: list[ClipRecord]) -> SummaryRow:
        counts = Counter(r.category for r in group if r.category is not None)
        return SummaryRow(name, len(group), sum(r.status == "passed" for r in group),
                          {c: counts.get(c, 0) for c in CATEGORY_LABELS})

    datasets = sorted({r.dataset for r in records})
    rows = [row(d, [r for r in records if r.dataset == d]) for d in datasets]
    rows.sort(key=lambda r: (-r.pass_rate, r.dataset))
    return rows + [row("Total", records)]


def row_cells(row: SummaryRow) -> list[str]:
    return [row.dataset, str(row.inputs), str(row.passed), f"{100 * row.pass_rate:.1f}%",
            *(str(row.categories[c]) for c in CATEGORY_LABELS), row.dominant]


HEADER = ["Dataset", "Input", "Pass", "Pass rate", *(f"first failure: {label}" for label in CATEGORY_LABELS.values()),
          "Dominant rejection"]


def to_csv(rows: list[SummaryRow]) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(HEADER)
    writer.writerows(row_cells(row) for row in rows)
    return buffer.getvalue()


def to_markdown(rows: list[SummaryRow]) -> str:
    lines = ["| " + " | ".join(HEADER) + " |", "|" + "|".join("---:" if 0 < i < len(HEADER) - 1 else "---"
                                                           for i in range(len(HEADER))) + "|"]
    lines += ["| " + " | ".join(row_cells(row)) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def write_outputs(out_dir: Path, records: list[ClipRecord], run: dict, tag: str = "") -> list[SummaryRow]:
    """``summary{tag}.csv``, ``summary{tag}.md`` and ``manifest{tag}.json`` (run info + every clip record) under
    ``out_dir`` (``tag``: ``.shard-K-of-N`` for a shard, so that shards sharing a folder keep their own)."""
    rows = summarize(records)
    atomic_write_bytes(out_dir / f"summary{tag}.csv", to_csv(rows).encode())
    atomic_write_bytes(out_dir / f"summary{tag}.md", to_markdown(rows).encode())
    manifest = {**run, "totals": {"inputs": len(records), **Counter(r.status for r in records)},
                "clips": [r.to_dict() for r in records]}
    atomic_write_bytes(out_dir / f"manifest{tag}.json", json.dumps(manifest, indent=1, sort_keys=True).encode())
    return rows
