"""Running clip jobs: a local process pool (``concurrent.futures``) or Ray, with a progress bar.

Both backends run :func:`~r1opt.batch.worker.process_clip` on the same jobs and return the records in job
order, so the manifest does not depend on the backend or on completion order; they hand the clips out largest
input first (:func:`longest_first`). Local workers start once, build
their pipeline as they start (:func:`~r1opt.batch.worker.warm_up`: models, compiled kernels) and then take clip
after clip. They are forked from a fork server that has imported the stage modules once
(:data:`~r1opt.pipeline.STAGE_MODULES`, ≈ 1.6 CPU-s: SciPy, TOPP-RA and Matplotlib, numba, Pinocchio, MuJoCo), so a
worker starts with them loaded instead of importing them itself; where the platform has no fork server, each
worker is a fresh (spawned) interpreter. Neither forks this process (no MuJoCo / OpenMP / thread state is
copied: the server has only imported modules). Each worker is given at most one clip at a time, so a worker
process that dies (segfault, OOM kill) breaks the pool with only the clips in flight: those are recorded as
failed (stage ``worker``, no report, so a rerun redoes them) and a fresh pool carries on with the rest. The
progress bar counts clips (with the ETA) and shows the input frames per second and the passes so far.
"""

from __future__ import annotations

import functools
import multiprocessing
import multiprocessing.context
import multiprocessing.forkserver
from collections import deque
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Literal

from tqdm import tqdm

from r1opt.batch.worker import SKIP, ClipJob, ClipRecord, process_clip, warm_up
from r1opt.errors import R1optError
from r1opt.pipeline import STAGE_MODULES

Backend = Literal["local", "ray"]


def _crashed(job: ClipJob, exc: BaseException) -> ClipRecord:
    return ClipRecord(job.clip.relpath, job.clip.dataset, job.clip.label, "failed", "worker", SKIP,
                      f"worker: {type(exc).__name__}: {exc}", 0, 0.0, False, {})


def worker_context() -> multiprocessing.context.BaseContext:
    """The start method of local workers: a fork server preloading :data:`~r1opt.pipeline.STAGE_MODULES` where
    the platform has one (Linux, macOS), else spawn."""
    if "forkserver" not in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("spawn")
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload(list(STAGE_MODULES))
    return context


def start_worker_server() -> None:
    """Start the fork server now (it imports the stage modules in the background while this process goes on
    reading its config and finding the clips); the pool's workers are forked from it. No-op without one."""
    if worker_context().get_start_method() == "forkserver":
        multiprocessing.forkserver.ensure_running()


def longest_first(jobs: list[ClipJob]) -> list[int]:
    """The order jobs are handed out: by input file size, largest first (a missing file counts as empty). Longest
    processing time first: the clip that would otherwise start last and finish alone on one worker while the others
    idle starts first (a dataset's clips differ in length by minutes)."""
    def size(k: int) -> int:
        path = jobs[k].clip.path
        return path.stat().st_size if path is not None and path.is_file() else 0
    return sorted(range(len(jobs)), key=lambda k: -size(k))


def _local(jobs: list[ClipJob], workers: int, function: Callable[[ClipJob], ClipRecord] = process_clip,
           warm: Callable[[], None] | None = None) -> Iterator[tuple[int, ClipRecord]]:
    """Records as clips finish; ``warm`` runs once in each worker process as it starts."""
    queue = deque(longest_first(jobs))
    while queue:
        with ProcessPoolExecutor(max_workers=workers, mp_context=worker_context(), initializer=warm) as pool:
            running: dict[Future, int] = {}
            broken = False
            while (queue or running) and not broken:
                while queue and len(running) < workers:
                    k = queue.popleft()
                    running[pool.submit(function, jobs[k])] = k
                done, _ = wait(running, return_when=FIRST_COMPLETED)
                for future in done:
                    k = running.pop(future)
                    try:
                        yield k, future.result()
                    except Exception as exc:  # noqa: BLE001 -- BrokenProcessPool and the like: record, go on
                        broken = broken or isinstance(exc, BrokenProcessPool)
                        yield k, _crashed(jobs[k], exc)
            for future, k in running.items():  # in flight when the pool broke
                yield k, _crashed(jobs[k], BrokenProcessPool("a worker process died while this clip was in flight"))


def _ray(jobs: list[ClipJob], workers: int, address: str | None) -> Iterator[tuple[int, ClipRecord]]:
    try:
        import ray
    except ImportError:
        raise R1optError("--backend ray needs the optional extra: pip install 'r1opt[cluster]'") from None
    started = not ray.is_initialized()
    if started:
        ray.init(address=address, num_cpus=None if address else workers, include_dashboard=False,
                 log_to_driver=False)
    try:
        remote = ray.remote(num_cpus=1, max_retries=0)(process_clip)
        pending = {remote.remote(jobs[k]): k for k in longest_first(jobs)}
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            k = pending.pop(done[0])
            try:
                yield k, ray.get(done[0])
            except Exception as exc:  # noqa: BLE001 -- a dead Ray worker: record, go on
                yield k, _crashed(jobs[k], exc)
    finally:
        if started:
            ray.shutdown()


def run_jobs(jobs: list[ClipJob], workers: int, backend: Backend = "local", address: str | None = None,
             progress: bool = True) -> list[ClipRecord]:
    """Every job's record, in job order; a progress bar counts clips (ETA), input frames/s and passes."""
    records: list[ClipRecord | None] = [None] * len(jobs)
    if backend == "local":
        stream = _local(jobs, workers, warm=functools.partial(warm_up, jobs[0].config) if jobs else None)
    else:
        stream = _ray(jobs, workers, address)
    passed = frames = 0
    with tqdm(total=len(jobs), disable=not progress, unit="clip", desc=f"batch ({backend})") as bar:
        for k, record in stream:
            records[k] = record
            passed += record.status == "passed"
            frames += record.input_frames
            elapsed = bar.format_dict["elapsed"]
            bar.set_postfix_str(f"{frames / elapsed if elapsed else 0:.0f} frames/s, {passed} passed", refresh=False)
            bar.update()
    return records
