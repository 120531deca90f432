"""The clips of a batch: discovery under a dataset root, or the entries of a fixed motion set (manifest).

A clip is named by its dataset-relative path (POSIX, from the input root); its first component is the
dataset (paper Table filter_summary groups by it). Outputs keep that path under the output root with the
input suffix replaced: ``<stem>.raw.pkl`` (raw contract), ``<stem>.ref.npz`` (reference), ``<stem>.report.json``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath

from r1opt.errors import MissingFileError

#: input suffixes the loaders read (``r1opt.human.load_motion``)
MOTION_SUFFIXES = (".npz", ".bvh")


@dataclass(frozen=True)
class Clip:
    """One input of a batch: where it is, its dataset-relative name, and an optional frame range and label."""

    relpath: str  # dataset-relative path of the input (or the manifest's path when the file is missing)
    path: Path | None  # the input file; None when a manifest entry matches no file
    frames: tuple[int, int] | None = None  # [start, stop) at [human] target_fps, from a manifest
    label: str = ""  # manifest id (e.g. "A") or empty
    info: dict = field(default_factory=dict)  # manifest metadata (dataset, subject, action)

    @property
    def dataset(self) -> str:
        return PurePosixPath(self.relpath).parts[0] if "/" in self.relpath else "(root)"

    @property
    def stem(self) -> str:
        """``relpath`` without the input suffix: the common name of the outputs."""
        path = PurePosixPath(self.relpath)
        return str(path.with_suffix("")) if path.suffix.lower() in MOTION_SUFFIXES else str(path)


@dataclass(frozen=True)
class ClipOutputs:
    """The three output files of a clip under the output root."""

    raw: Path
    reference: Path
    report: Path

    @classmethod
    def of(cls, clip: Clip, out_dir: Path) -> "ClipOutputs":
        base = out_dir / clip.stem
        return cls(base.with_name(base.name + ".raw.pkl"), base.with_name(base.name + ".ref.npz"),
                   base.with_name(base.name + ".report.json"))


def discover_clips(input_dir: Path, exclude_suffixes: list[str], skip: tuple[Path, ...] = ()) -> list[Clip]:
    """Every ``.npz`` / ``.bvh`` under ``input_dir`` (sorted), except names ending in ``exclude_suffixes``
    (AMASS ``_stagei.npz`` shape files), hidden files and temporaries, and anything under ``skip`` (the output root)."""
    input_dir = input_dir.resolve()
    if not input_dir.is_dir():
        raise MissingFileError(f"{input_dir}: input folder not found")
    skip = tuple(p.resolve() for p in skip)
    clips = []
    for path in sorted(input_dir.rglob("*")):
        name = path.name
        if (not path.is_file() or path.suffix.lower() not in MOTION_SUFFIXES or name.startswith(".")
                or any(name.endswith(s) for s in exclude_suffixes) or any(path.is_relative_to(s) for s in skip)):
            continue
        clips.append(Clip(path.relative_to(input_dir).as_posix(), path))
    return clips


def select_clips(clips: list[Clip], shard: tuple[int, int] | None = None, limit: int | None = None) -> list[Clip]:
    """Shard ``(k, n)`` of the clips: every ``n``-th one from the ``k``-th (``1 <= k <= n``; round robin over the
    sorted list, so the ``n`` shards differ by at most one clip and together hold each clip once); then, with
    ``limit``, the first ``limit`` of those."""
    if shard is not None:
        k, n = shard
        clips = clips[k - 1::n]
    return clips if limit is None else clips[:limit]
