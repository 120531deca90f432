"""Running clip jobs: a local process pool (``concurrent.futures``) or Ray, with a progress bar.

Both backends run :func:`~r1opt.batch.worker.process_clip` on the same jobs and return the records in job
order, so the manifest does not depend on the backend or on completion order. The local pool is given at
most one clip per worker at a time, so a worker process that dies (segfault, OOM kill) breaks the pool with
only the clips in flight: those are recorded as failed (stage ``worker``, no report, so a rerun redoes them)
and a fresh pool carries on with the rest.
"""

from __future__ import annotations

import multiprocessing
from collections import deque
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Literal

from tqdm import tqdm

from r1opt.errors import R1optError
from r1opt.batch.worker import SKIP, ClipJob, ClipRecord, process_clip

Backend = Literal["local", "ray"]


def _crashed(job: ClipJob, exc: BaseException) -> ClipRecord:
    return ClipRecord(job.clip.relpath, job.clip.dataset, job.clip.label, "failed", "worker", SKIP,
                      f"worker: {type(exc).__name__}: {exc}", 0, 0.0, False, {})


def _local(jobs: list[ClipJob], workers: int, function: Callable[[ClipJob], ClipRecord] = process_clip
           ) -> Iterator[tuple[int, ClipRecord]]:
    queue = deque(range(len(jobs)))
    while queue:
        # spawn: fresh interpreters, no forked MuJoCo / OpenMP state
        with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn")) as pool:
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
        pending = {remote.remote(job): k for k, job in enumerate(jobs)}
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
    """Every job's record, in job order; a progress bar counts clips (and passes) as they finish."""
    records: list[ClipRecord | None] = [None] * len(jobs)
    stream = _local(jobs, workers) if backend == "local" else _ray(jobs, workers, address)
    passed = 0
    with tqdm(total=len(jobs), disable=not progress, unit="clip", desc=f"batch ({backend})") as bar:
        for k, record in stream:
            records[k] = record
            passed += record.status == "passed"
            bar.set_postfix(passed=passed, refresh=False)
            bar.update()
    return records
