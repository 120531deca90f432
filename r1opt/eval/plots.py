"""Plots of the metrics (matplotlib, Agg) and the per-link errors the ablation figures need.

* :func:`plot_metrics`: the metrics table per motion: one panel per metric of
  :data:`~r1opt.eval.metrics.METRICS`, a bar per motion and a last bar with the macro mean, its std as
  the error bar and the min–max range as whiskers.
* :func:`link_errors`: per link and motion, errors by reference frame (long table ``link_errors.csv``):
  ``shoulder``-relative position of the elbow / wrist links (``‖(p_j − p_s) − (p*_j − p*_s)‖``, same side),
  ``ground`` rotation (``∠(R_jᵀ R*_j)``), and ``pelvis``-relative position and rotation of every link
  (``‖R_0ᵀ(p_j − p_0) − R*_0ᵀ(p*_j − p*_0)‖``, ``∠((R_0ᵀR_j)ᵀ (R*_0ᵀR*_j))``, 0 = the root task link).
* :func:`plot_arm_ablation`: paper Fig. 3 layout: a panel per motion, baseline bar = 1, ablation bar
  ``E_ablation / E_baseline`` for LEP/LER/REP/RER/LWP/LWR/RWP/RWR, labels with the physical values
  (position in integer cm, rotation in degrees with one decimal), an independent y limit per panel.
* :func:`plot_improvement_heatmap`: paper Fig. 5 layout: motions × links, cell
  ``I = 100 (E_no-norm − E_can) / E_no-norm`` of the pelvis-relative mean error, position and rotation side by side.
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from r1opt.errors import R1optError  # noqa: E402
from r1opt.eval.config import EvalConfig  # noqa: E402
from r1opt.eval.metrics import METRICS, LinkTrajectories, rotation_error_deg  # noqa: E402
from r1opt.io.atomic import atomic_write_bytes  # noqa: E402

#: summary rows of ``metrics.csv`` (``r1opt.eval.report.per_motion_csv``)
SUMMARY_ROWS = ("mean", "std", "min", "max")
#: the x-axis of the arm-scaling figure: (label, link group, reference, kind)
ARM_BARS = tuple((f"{side}{joint[0].upper()}{kind[0].upper()}", joint, side, kind)
                 for joint in ("elbow", "wrist") for side in ("L", "R") for kind in ("pos", "rot"))
BASELINE_RGB, ABLATION_RGB = "#d62728", "#1f77b4"


class PlotInputError(R1optError):
    """A metrics / link-error file that cannot be plotted; the message names the file and the problem."""


@dataclass(frozen=True)
class LinkError:
    """One row of ``link_errors.csv``: a motion's mean error of one link in one reference frame."""

    motion: str
    link: str
    reference: str  # "shoulder", "ground" or "pelvis"
    kind: str  # "pos" (m) or "rot" (deg)
    value: float


def link_errors(motion: str, traj: LinkTrajectories, cfg: EvalConfig, root_link: str) -> list[LinkError]:
    """Per-link means over the frames of one motion (see the module docstring for the three references)."""
    rows = []
    rot_ground = rotation_error_deg(traj.robot_rot, traj.target_rot).mean(axis=0)
    for links in (cfg.elbow_links, cfg.wrist_links):
        for link, shoulder in zip(links, cfg.shoulder_links):
            j, s = traj.column(link), traj.column(shoulder)
            rel = (traj.robot_pos[:, j] - traj.robot_pos[:, s]) - (traj.target_pos[:, j] - traj.target_pos[:, s])
            rows.append(LinkError(motion, link, "shoulder", "pos", float(np.linalg.norm(rel, axis=-1).mean())))
            rows.append(LinkError(motion, link, "ground", "rot", float(rot_ground[j])))
    r = traj.column(root_link)
    def in_root(pos, rot):
        R0 = rot[:, r]
        return np.einsum("tji,tlj->tli", R0, pos - pos[:, r:r + 1]), np.einsum("tji,tljk->tlik", R0, rot)
    p, R = in_root(traj.robot_pos, traj.robot_rot)
    p_star, R_star = in_root(traj.target_pos, traj.target_rot)
    pos_err = np.linalg.norm(p - p_star, axis=-1).mean(axis=0)
    rot_err = rotation_error_deg(R, R_star).mean(axis=0)
    for k, link in enumerate(traj.link_names):
        if k != r:
            rows += [LinkError(motion, link, "pelvis", "pos", float(pos_err[k])),
                     LinkError(motion, link, "pelvis", "rot", float(rot_err[k]))]
    return rows


def link_errors_csv(rows: list[LinkError]) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer)
    writer.writerow(["motion", "link", "reference", "kind", "value"])
    writer.writerows([r.motion, r.link, r.reference, r.kind, f"{r.value:.6g}"] for r in rows)
    return buffer.getvalue()


def _read_csv(path: Path, header: list[str]) -> list[dict[str, str]]:
    try:
        with open(path, newline="") as handle:
            reader = csv.DictReader(handle)
            missing = [k for k in header if k not in (reader.fieldnames or [])]
            if missing:
                raise PlotInputError(f"{path}: columns {missing}: expected present (header {header}), "
                                     f"got {reader.fieldnames}")
            rows = list(reader)
    except FileNotFoundError:
        raise PlotInputError(f"{path}: file not found") from None
    if not rows:
        raise PlotInputError(f"{path}: expected at least one data row, got none")
    return rows


def _number(path: Path, row: dict[str, str], key: str) -> float:
    try:
        return float(row[key])
    except (TypeError, ValueError):
        raise PlotInputError(f"{path}: column '{key}' of row {row.get('motion', row.get('link'))!r}: "
                             f"expected a number, got {row[key]!r}") from None


def read_link_errors(path: str | Path) -> list[LinkError]:
    path = Path(path)
    rows = _read_csv(path, ["motion", "link", "reference", "kind", "value"])
    return [LinkError(r["motion"], r["link"], r["reference"], r["kind"], _number(path, r, "value")) for r in rows]


def read_metrics_csv(path: str | Path) -> tuple[list[str], np.ndarray, dict[str, np.ndarray]]:
    """``metrics.csv`` -> motion names, per-motion values (N, 8) in :data:`METRICS` order, summary rows."""
    path = Path(path)
    rows = _read_csv(path, ["motion", *METRICS])
    table = {r["motion"]: np.array([_number(path, r, k) for k in METRICS]) for r in rows}
    names = [name for name in table if name not in SUMMARY_ROWS]
    if not names:
        raise PlotInputError(f"{path}: expected per-motion rows besides {SUMMARY_ROWS}, got only {list(table)}")
    return names, np.array([table[n] for n in names]), {k: table[k] for k in SUMMARY_ROWS if k in table}


def save_figure(fig: plt.Figure, path: str | Path, dpi: int = 100) -> None:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    atomic_write_bytes(path, buffer.getvalue())


def _grid(n: int, max_cols: int = 4) -> tuple[int, int]:
    cols = min(n, max_cols)
    return -(-n // cols), cols


def plot_metrics(names: list[str], values: np.ndarray, path: str | Path) -> None:
    """Per-motion bars of every metric, then the macro mean ± std with the min–max range."""
    rows, cols = _grid(len(METRICS))
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.6 * rows), squeeze=False)
    x = np.arange(len(names) + 1)
    for k, (ax, (metric, unit)) in enumerate(zip(axes.flat, METRICS.items())):
        v = values[:, k]
        ax.bar(x[:-1], v, color="#8c9fca")
        ax.bar(x[-1], v.mean(), yerr=v.std(), capsize=4, color="#444444")
        ax.plot([x[-1]] * 2, [v.min(), v.max()], color="#d62728", linewidth=1.0, marker="_", markersize=14)
        ax.set_title(metric.replace("_", " "), fontsize=9)
        ax.set_ylabel(unit, fontsize=8)
        ax.set_xticks(x, [*names, "mean"], rotation=90, fontsize=7)
    for ax in axes.flat[len(METRICS):]:
        ax.set_visible(False)
    fig.suptitle(f"Per-motion metrics (n = {len(names)}); last bar: mean ± std, red: range", fontsize=10)
    fig.tight_layout()
    save_figure(fig, path)


def _by_key(rows: list[LinkError], reference: str, kind: str) -> dict[tuple[str, str], float]:
    return {(r.motion, r.link): r.value for r in rows if r.reference == reference and r.kind == kind}


def _paired_motions(base: list[LinkError], other: list[LinkError], what: str) -> list[str]:
    names = list(dict.fromkeys(r.motion for r in base))
    common = [n for n in names if n in {r.motion for r in other}]
    if not common:
        raise PlotInputError(f"{what}: the two link-error files share no motion (baseline has {names})")
    return common


def arm_ablation_values(base: list[LinkError], ablation: list[LinkError],
                        cfg: EvalConfig) -> tuple[list[str], np.ndarray, np.ndarray]:
    """Motions, baseline and ablation values (N, 8) in :data:`ARM_BARS` order (position in m, rotation in deg)."""
    motions = _paired_motions(base, ablation, "--arm-ablation")
    side = dict(zip(("L", "R"), range(len(cfg.shoulder_links))))
    group = {"elbow": cfg.elbow_links, "wrist": cfg.wrist_links}
    def table(rows):
        pos, rot = _by_key(rows, "shoulder", "pos"), _by_key(rows, "ground", "rot")
        try:
            return np.array([[(pos if kind == "pos" else rot)[(m, group[joint][side[s]])]
                              for _, joint, s, kind in ARM_BARS]
                             for m in motions])
        except KeyError as exc:
            raise PlotInputError(f"--arm-ablation: no per-side value for (motion, link) {exc.args[0]}") from None
    return motions, table(base), table(ablation)


def plot_arm_ablation(motions: list[str], base: np.ndarray, ablation: np.ndarray, path: str | Path,
                      labels: tuple[str, str] = ("shoulder-rooted", "uniform root")) -> None:
    """Paper Fig. 3: per motion, red baseline bars at 1 and blue ratio bars, physical values as labels."""
    rows, cols = _grid(len(motions), 4)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 2.4 * rows), squeeze=False)
    x = np.arange(len(ARM_BARS))
    is_pos = np.array([kind == "pos" for *_, kind in ARM_BARS])
    def label(v):
        return [f"{100 * e:.0f}" if p else f"{e:.1f}" for e, p in zip(v, is_pos)]
    for ax, name, b, a in zip(axes.flat, motions, base, ablation):
        ratio = np.divide(a, b, out=np.full_like(a, np.nan), where=b > 0)
        bars_b = ax.bar(x - 0.2, np.ones_like(b), 0.4, color=BASELINE_RGB, label=labels[0])
        bars_a = ax.bar(x + 0.2, ratio, 0.4, color=ABLATION_RGB, label=labels[1])
        ax.bar_label(bars_b, label(b), fontsize=6, padding=1)
        ax.bar_label(bars_a, label(a), fontsize=6, padding=1)
        ax.set_ylim(0, 1.2 * max(1.0, np.nanmax(ratio)))
        ax.set_xticks(x, [lab for lab, *_ in ARM_BARS], fontsize=7)
        ax.set_title(name, fontsize=9)
    for ax in axes.flat[len(motions):]:
        ax.set_visible(False)
    axes.flat[0].legend(fontsize=7, loc="upper left")
    fig.suptitle("Relative error (baseline = 1); labels: position cm, rotation deg", fontsize=10)
    fig.tight_layout()
    save_figure(fig, path)


def improvement(no_norm: list[LinkError], canonical: list[LinkError],
                kind: str) -> tuple[list[str], list[str], np.ndarray]:
    """Motions, links and ``I = 100 (E_no-norm − E_can) / E_no-norm`` (M, L) of the pelvis-relative errors."""
    motions = _paired_motions(no_norm, canonical, "--canonical-ablation")
    e0, e1 = _by_key(no_norm, "pelvis", kind), _by_key(canonical, "pelvis", kind)
    links = list(dict.fromkeys(link for (m, link) in e0 if (m, link) in e1))
    if not links:
        raise PlotInputError(f"--canonical-ablation: no pelvis-relative '{kind}' errors common to both files")
    E0 = np.array([[e0.get((m, link), np.nan) for link in links] for m in motions])
    E1 = np.array([[e1.get((m, link), np.nan) for link in links] for m in motions])
    return motions, links, 100.0 * np.divide(E0 - E1, E0, out=np.full_like(E0, np.nan), where=E0 > 0)


def plot_improvement_heatmap(no_norm: list[LinkError], canonical: list[LinkError], path: str | Path) -> None:
    """Paper Fig. 5: position and rotation improvement heatmaps side by side, cells annotated in %."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 0.5 * len({r.motion for r in no_norm}) + 2.5))
    for ax, kind, title in zip(axes, ("pos", "rot"), ("position", "rotation")):
        motions, links, percent = improvement(no_norm, canonical, kind)
        limit = max(1.0, float(np.nanmax(np.abs(percent))))
        image = ax.imshow(percent, cmap="RdYlGn", vmin=-limit, vmax=limit, aspect="auto")
        for (row, col), value in np.ndenumerate(percent):
            ax.text(col, row, f"{value:.0f}", ha="center", va="center", fontsize=7)
        ax.set_xticks(range(len(links)), links, rotation=45, ha="right", fontsize=7)
        ax.set_yticks(range(len(motions)), motions, fontsize=8)
        ax.set_title(f"pelvis-relative {title}: I (%)", fontsize=10)
        fig.colorbar(image, ax=ax, fraction=0.046)
    fig.suptitle("Canonical-shape improvement 100 (E_no-norm − E_can) / E_no-norm; positive: lower error", fontsize=10)
    fig.tight_layout()
    save_figure(fig, path)


def write_plots(out: Path, cfg, names: list[str], values: np.ndarray | None, trajectories: list[LinkTrajectories],
                metrics_csv: str | None = None, arm_ablation: list[str] | None = None,
                canonical_ablation: list[str] | None = None) -> list[Path]:
    """What ``python -m r1opt.eval ... --plot DIR`` writes; returns the paths written.

    From RAW files: ``metrics.png`` and ``link_errors.csv``; from ``--metrics-csv``: ``metrics.png``;
    from ``--arm-ablation BASE ABL``: ``arm_root_ablation.png``; from ``--canonical-ablation NO_NORM CAN``:
    ``canonical_shape_improvement.png`` (both pairs are ``link_errors.csv`` files of earlier runs).
    """
    written = []
    if metrics_csv is not None:
        names, values, _ = read_metrics_csv(metrics_csv)
    if values is not None:
        plot_metrics(names, values, out / "metrics.png")
        written.append(out / "metrics.png")
    if trajectories:
        root = next(t.link for t in cfg.retarget.tasks if t.human == cfg.retarget.root_human)
        rows = [row for name, traj in zip(names, trajectories) for row in link_errors(name, traj, cfg.eval, root)]
        atomic_write_bytes(out / "link_errors.csv", link_errors_csv(rows).encode())
        written.append(out / "link_errors.csv")
    if arm_ablation is not None:
        motions, base, abl = arm_ablation_values(*(read_link_errors(p) for p in arm_ablation), cfg.eval)
        plot_arm_ablation(motions, base, abl, out / "arm_root_ablation.png")
        written.append(out / "arm_root_ablation.png")
    if canonical_ablation is not None:
        plot_improvement_heatmap(*(read_link_errors(p) for p in canonical_ablation),
                                 out / "canonical_shape_improvement.png")
        written.append(out / "canonical_shape_improvement.png")
    return written
