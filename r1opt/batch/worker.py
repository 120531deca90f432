"""One clip through the whole pipeline: load → retarget → plan → screen, outputs written atomically.

:func:`process_clip` is what the local process pool and Ray both run. It never raises for a bad clip: any
error is caught and recorded with the stage it happened in (``load``, ``length``, ``retarget``, ``plan``,
``filter``), the clip's report (status ``failed``) is written, and the batch goes on. A clip the planner
marks infeasible (``meta.time_scaling.feasible`` false: beyond ``planner.toppra.max_slowdown``) keeps its
raw and reference files but fails at ``plan`` without screening.

Resume rule: a clip is skipped when its report exists, was made with the same hash of the sections the batch
reads (``stage_hash(config, "batch")``: editing ``[view]``, ``[eval]`` or ``[track]`` redoes nothing), for the
same input (size and modification time) and frame range, and every output it lists exists. The report is
written last, so a clip killed mid-way has no report and is redone.
"""

from __future__ import annotations

import dataclasses
import functools
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from r1opt.batch.clips import Clip, ClipOutputs
from r1opt.config import Config, stage_hash
from r1opt.errors import one_line
from r1opt.io import ContractError, FeasibilityReport, load_report, save_raw, save_reference, save_report
from r1opt.pipeline import Pipeline

if TYPE_CHECKING:  # the scheduling process imports no stage: the pipeline loads them in the workers
    from r1opt.feasibility import FeasibilityFilter
    from r1opt.human import HumanMotion

#: the first-failure category of a clip that was never screened (paper: "skipped/failed retargeting or length limits")
SKIP = "skip"

_PIPELINES: dict[str, Pipeline] = {}  # per worker process, by the batch stage's config hash


@dataclass(frozen=True)
class ClipJob:
    """Everything a worker needs for one clip (picklable for process pools and Ray)."""

    clip: Clip
    out_dir: Path
    config: Config
    body_model: str | None = None
    force: bool = False  # redo even when the outputs are complete


@dataclass(frozen=True)
class ClipRecord:
    """A clip's line in the batch manifest."""

    path: str
    dataset: str
    label: str
    status: str  # passed | rejected | failed | missing
    first_failure: str | None  # layer name, or the stage that failed
    category: str | None  # summary category: the layer name, "skip" for failed / missing, None if passed
    reason: str
    frames: int  # of the report: the re-timed reference's once planned, else the input's
    processing_time_s: float
    resumed: bool
    outputs: dict
    input_frames: int = 0  # at [human] target_fps, as loaded (0: never loaded)
    cpu_time_s: float = 0.0  # the worker's CPU time on the clip (all its threads), load to report

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def _input_identity(clip: Clip) -> dict:
    stat = clip.path.stat()
    return {"size": stat.st_size, "mtime_ns": stat.st_mtime_ns, "frames": list(clip.frames) if clip.frames else None}


def _record(clip: Clip, report: FeasibilityReport, outputs: dict, resumed: bool) -> ClipRecord:
    category = None if report.passed else (report.first_failure if report.status == "rejected" else SKIP)
    return ClipRecord(clip.relpath, clip.dataset, clip.label, report.status, report.first_failure, category,
                      report.reason, report.num_frames, report.processing_time_s, resumed, outputs,
                      report.batch.get("input_frames", 0), report.batch.get("cpu_time_s", 0.0))


def missing_record(clip: Clip) -> ClipRecord:
    """The record of a manifest entry that matches no input file."""
    return ClipRecord(clip.relpath, clip.dataset, clip.label, "missing", "load", SKIP,
                      f"{clip.relpath}: no input file found", 0, 0.0, False, {})


def _finished(clip: Clip, outputs: ClipOutputs, out_dir: Path, digest: str) -> ClipRecord | None:
    """The stored record of a clip whose outputs are complete for this config and input, else None."""
    try:
        report = load_report(outputs.report)
    except ContractError:
        return None
    listed = report.batch.get("outputs", {})
    complete = all((out_dir / rel).is_file() for rel in listed.values())
    if report.config_hash != digest or report.batch.get("input") != _input_identity(clip) or not complete:
        return None
    return _record(clip, report, listed, resumed=True)


def _frame_range(motion: HumanMotion, clip: Clip) -> HumanMotion:
    source = {**motion.source, "relative_path": clip.relpath, "dataset": motion.source.get("dataset") or clip.dataset}
    if clip.frames is None:
        return dataclasses.replace(motion, source=source)
    start, stop = clip.frames
    if stop > motion.num_frames:
        raise ContractError(f"{clip.path}: frames [{start}, {stop}) outside the clip's {motion.num_frames} frames")
    return dataclasses.replace(motion, positions=motion.positions[start:stop], rotations=motion.rotations[start:stop],
                               source={**source, "frames": [start, stop]})


def pipeline_for(config: Config, digest: str | None = None) -> Pipeline:
    """This process's :class:`Pipeline` of ``config`` (``digest``: its ``stage_hash(config, "batch")`` when already
    computed), built on first use (models, compiled kernels, constraints)."""
    digest = digest or stage_hash(config, "batch")
    if digest not in _PIPELINES:
        _PIPELINES[digest] = Pipeline(config)
    return _PIPELINES[digest]


def warm_up(config: Config) -> None:
    """Build this process's pipeline now (a worker's start-up), so that no clip's time includes it. A stage
    that cannot be built is left to the clips: each records the error as its failure."""
    try:
        pipeline_for(config).build()
    except Exception:  # noqa: BLE001 -- reported by every clip that needs the stage
        pass


def _failed_report(screen: FeasibilityFilter, stage: str, exc: Exception, frames: int, fps: float) -> FeasibilityReport:
    s = screen.settings
    reason = one_line(f"{stage}: {type(exc).__name__}: {exc}")
    return FeasibilityReport(status="failed", first_failure=stage, reason=reason, num_frames=frames, fps=fps,
                             layers=[], support_scale=s.support_scale, failure_tolerance=s.failure_tolerance,
                             code_version=screen.code_version, config_hash=screen.config_hash, processing_time_s=0.0)


def process_clip(job: ClipJob) -> ClipRecord:
    """Run one clip (see the module docstring); returns its record, never raises for a bad clip."""
    clip, config, out_dir = job.clip, job.config, job.out_dir
    if clip.path is None:
        return missing_record(clip)
    digest = stage_hash(config, "batch")
    outputs = ClipOutputs.of(clip, out_dir)
    if not job.force and (done := _finished(clip, outputs, out_dir, digest)) is not None:
        return done  # before any stage is built: a resumed clip needs none
    pipeline = pipeline_for(config, digest)
    start, cpu_start = time.perf_counter(), time.process_time()
    identity = _input_identity(clip)
    stage, frames, fps, input_frames = "load", 0, 0.0, 0
    written: dict[str, str] = {}
    files = {"retarget": ("raw", outputs.raw, save_raw),
             "plan": ("reference", outputs.reference, functools.partial(save_reference, raw_file=outputs.raw))}

    def started(name: str) -> None:
        nonlocal stage
        stage = name

    def finished(name: str, output) -> None:
        nonlocal frames
        if name in files:
            key, path, save = files[name]
            save(path, output)
            written[key] = path.relative_to(out_dir).as_posix()
        if name == "plan":
            frames = output.num_frames

    try:
        motion = _frame_range(pipeline.load(clip.path, job.body_model), clip)
        frames = input_frames = motion.num_frames
        fps = motion.fps
        stage = "length"
        limits = config.batch
        if not limits.min_frames <= frames <= limits.max_frames:
            raise ContractError(f"{clip.path}: {frames} frames, expected [batch] min_frames {limits.min_frames} "
                                f"to max_frames {limits.max_frames}")
        report = pipeline.run(motion, on_start=started, on_output=finished).report
    except Exception as exc:  # noqa: BLE001 -- a failing clip is recorded with its reason; the batch goes on
        report = _failed_report(pipeline.filter, stage, exc, frames, fps)
    for key, path, _ in files.values():
        if key not in written:  # an earlier run's file, not this config's: the report would not list it
            path.unlink(missing_ok=True)
    written["report"] = outputs.report.relative_to(out_dir).as_posix()
    batch = {"input": identity, "relative_path": clip.relpath, "label": clip.label, "outputs": written,
             "input_frames": input_frames, "cpu_time_s": time.process_time() - cpu_start}
    report = dataclasses.replace(report, processing_time_s=time.perf_counter() - start, batch=batch,
                                 config_hash=digest)
    save_report(outputs.report, report)
    return _record(clip, report, written, resumed=False)
