"""A whole batch: run the clips, then write the summary table and the manifest."""

from __future__ import annotations

import time
from pathlib import Path

from r1opt.batch.clips import Clip
from r1opt.batch.runner import Backend, run_jobs
from r1opt.batch.summary import write_outputs
from r1opt.batch.worker import SKIP, ClipJob, ClipRecord
from r1opt.config import Config, stage_hash
from r1opt.io import code_version


def _collisions(clips: list[Clip]) -> tuple[list[Clip], list[tuple[int, ClipRecord]]]:
    """Clips whose outputs would overwrite an earlier clip's (``a.bvh`` and ``a.npz``) are not run but recorded."""
    seen: dict[str, str] = {}
    runnable, collided = [], []
    for k, clip in enumerate(clips):
        if clip.path is not None and clip.stem in seen:
            collided.append((k, ClipRecord(clip.relpath, clip.dataset, clip.label, "failed", "outputs", SKIP,
                                           f"outputs: {clip.relpath} has the output name of {seen[clip.stem]}",
                                           0, 0.0, False, {})))
        else:
            seen.setdefault(clip.stem, clip.relpath)
            runnable.append(clip)
    return runnable, collided


def run_batch(clips: list[Clip], out_dir: Path, config: Config, workers: int, backend: Backend = "local",
              address: str | None = None, body_model: str | None = None, progress: bool = True,
              run_info: dict | None = None, force: bool = False, tag: str = "") -> list[ClipRecord]:
    """Run the clips, write the summary and manifest (their names tagged with ``tag``), return every clip's
    record in input order."""
    start = time.perf_counter()
    runnable, collided = _collisions(clips)
    jobs = [ClipJob(clip, out_dir, config, body_model, force) for clip in runnable]
    records = run_jobs(jobs, workers, backend, address, progress)
    for k, record in collided:
        records.insert(k, record)
    info = {"code_version": code_version(), "config_hash": stage_hash(config, "batch"), "backend": backend,
            "workers": workers, "wall_time_s": time.perf_counter() - start, **(run_info or {})}
    write_outputs(out_dir, records, info, tag)
    return records


