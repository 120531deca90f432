"""Fixed motion sets (the paper's A–U and B1–B5, Appendix tables) as TOML manifests.

Format (``manifests/*.toml``)::

    name = "A-U"
    description = "..."
    [[motion]]
    id = "A"                                             # label used in tables
    path = "BMLmovi/Subject_1_F_MoSh/Subject_1_F_20"     # dataset-relative, with or without a suffix
    dataset = "BMLmovi"                                  # optional metadata: dataset, subject, action
    frames = [0, 300]                                    # optional [start, stop) at [human] target_fps

A path without a suffix is resolved under the dataset root by trying ``[batch] manifest_suffixes`` in
order (``_stageii.npz`` for AMASS SMPL-X stage-II files, …); an entry that matches no file is kept as a
missing clip (recorded by the batch, not fatal).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from r1opt.batch.clips import MOTION_SUFFIXES, Clip
from r1opt.config import read_toml
from r1opt.io import ContractError

_ENTRY_KEYS = {"id", "path", "dataset", "subject", "action", "frames"}


@dataclass(frozen=True)
class MotionEntry:
    """One motion of a fixed set."""

    id: str
    path: str
    frames: tuple[int, int] | None = None
    info: dict = field(default_factory=dict)


@dataclass(frozen=True)
class MotionSet:
    """A named fixed evaluation set."""

    name: str
    description: str
    entries: tuple[MotionEntry, ...]

    def clips(self, root: Path, suffixes: list[str]) -> list[Clip]:
        """The entries as batch clips under the dataset ``root``; unresolved ones have ``path=None``."""
        clips = []
        for entry in self.entries:
            path = resolve_entry(root, entry.path, suffixes)
            relpath = path.relative_to(root).as_posix() if path is not None else entry.path
            clips.append(Clip(relpath, path, entry.frames, entry.id, entry.info))
        return clips


def resolve_entry(root: Path, relpath: str, suffixes: list[str]) -> Path | None:
    """The file a manifest path names: itself with a motion suffix, else the first existing ``relpath + suffix``."""
    candidates = [relpath] if Path(relpath).suffix.lower() in MOTION_SUFFIXES else [relpath + s for s in suffixes]
    return next((root / c for c in candidates if (root / c).is_file()), None)


def _entry(raw: object, path: Path, k: int) -> MotionEntry:
    where = f"{path}: motion[{k}]"
    if not isinstance(raw, dict) or not isinstance(raw.get("id"), str) or not isinstance(raw.get("path"), str):
        raise ContractError(f"{where}: expected a table with string 'id' and 'path', got {raw!r}")
    if unknown := set(raw) - _ENTRY_KEYS:
        raise ContractError(f"{where}: unknown keys {sorted(unknown)} (expected {sorted(_ENTRY_KEYS)})")
    if raw["path"].startswith("/") or ".." in Path(raw["path"]).parts:
        raise ContractError(f"{where}: key 'path': expected a dataset-relative path, got {raw['path']!r}")
    frames = raw.get("frames")
    if frames is not None and not (isinstance(frames, list) and len(frames) == 2
                                   and all(isinstance(f, int) for f in frames) and 0 <= frames[0] < frames[1]):
        raise ContractError(f"{where}: key 'frames': expected [start, stop) with 0 <= start < stop, got {frames!r}")
    info = {key: raw[key] for key in ("dataset", "subject", "action") if key in raw}
    return MotionEntry(raw["id"], raw["path"], tuple(frames) if frames else None, info)


def load_motion_set(path: str | Path) -> MotionSet:
    """Read and check a manifest; errors name the file, the entry and the key."""
    path = Path(path)
    data = read_toml(path, "manifest", ContractError)
    motions = data.get("motion")
    if not isinstance(data.get("name"), str) or not isinstance(motions, list) or not motions:
        raise ContractError(f"{path}: expected a string 'name' and at least one [[motion]] table")
    entries = tuple(_entry(raw, path, k) for k, raw in enumerate(motions))
    ids = [e.id for e in entries]
    if len(set(ids)) != len(ids):
        raise ContractError(f"{path}: key 'id': expected unique ids, got {ids}")
    return MotionSet(data["name"], str(data.get("description", "")), entries)
