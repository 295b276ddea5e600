"""Running a sweep's chunks on any ``concurrent.futures.Executor``.

The default is a process pool over all cores, owned and shut down here; a
``ThreadPoolExecutor`` works as well (the C core releases the GIL); a Dask
``distributed.Client(...).get_executor()`` runs the same chunks on a cluster.
Finished chunks go to the store as they arrive, so an interrupted sweep
resumes.  A chunk whose worker dies (or that raises) is retried once; a
second failure is reported with the chunk and the sweep carries on.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Executor, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import Any

from gearsun.store import ChunkStore

Task = tuple[Any, ...]


@dataclass(frozen=True)
class ChunkFailure:
    """A chunk that failed twice: its index and what went wrong."""

    index: int
    message: str


def default_workers() -> int:
    """Worker processes of the default pool: the cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def _progress_bar(total: int, desc: str, enabled: bool) -> Any:
    from tqdm.auto import tqdm

    # disable=None: a bar (with its ETA) only on a terminal
    return tqdm(total=total, desc=desc, unit="pt", disable=None if enabled else True, smoothing=0.05)


def run_chunks(
    fn: Callable[..., dict[str, Any]],
    tasks: Sequence[Task],
    *,
    weights: Sequence[int] | None = None,
    executor: Executor | None = None,
    workers: int | None = None,
    store: ChunkStore | None = None,
    progress: bool = True,
    desc: str = "sweep",
) -> tuple[list[dict[str, Any] | None], list[ChunkFailure]]:
    """Compute ``fn(*task)`` for every task; returns the results in task order
    (None for a chunk that failed twice) and the failures."""
    weights = list(weights) if weights is not None else [1] * len(tasks)
    results: list[dict[str, Any] | None] = [None] * len(tasks)
    if store is not None:
        for i in store.done():
            if 0 <= i < len(tasks):
                results[i] = store.load(i)
    pending = [i for i in range(len(tasks)) if results[i] is None]
    failures: list[ChunkFailure] = []
    bar = _progress_bar(sum(weights), desc, progress)
    bar.update(sum(weights[i] for i in range(len(tasks)) if results[i] is not None))

    def finished(i: int, value: dict[str, Any]) -> None:
        results[i] = value
        if store is not None:
            store.save(i, value)
        bar.update(weights[i])

    try:
        if executor is None:
            _run_owned_pool(fn, tasks, pending, workers or default_workers(), finished, failures)
        else:
            _run_on_executor(fn, tasks, pending, executor, finished, failures)
    finally:
        bar.close()
    return results, failures


def _run_on_executor(
    fn: Callable[..., dict[str, Any]],
    tasks: Sequence[Task],
    pending: list[int],
    executor: Executor,
    finished: Callable[[int, dict[str, Any]], None],
    failures: list[ChunkFailure],
) -> None:
    attempts = dict.fromkeys(pending, 0)
    futures: dict[Future, int] = {}

    def submit(i: int) -> None:
        attempts[i] += 1
        try:
            futures[executor.submit(fn, *tasks[i])] = i
        except Exception as exc:  # a broken or shut-down executor refuses new work
            failures.append(ChunkFailure(i, f"could not be submitted: {exc!r}"))

    for i in pending:
        submit(i)
    try:
        while futures:
            done, _ = wait(list(futures), return_when=FIRST_COMPLETED)
            for fut in done:
                i = futures.pop(fut)
                try:
                    finished(i, fut.result())
                except Exception as exc:
                    if attempts[i] < 2:
                        submit(i)
                    else:
                        failures.append(ChunkFailure(i, f"failed twice: {exc!r}"))
    except BaseException:
        for fut in futures:
            fut.cancel()
        raise


def _run_owned_pool(
    fn: Callable[..., dict[str, Any]],
    tasks: Sequence[Task],
    pending: list[int],
    workers: int,
    finished: Callable[[int, dict[str, Any]], None],
    failures: list[ChunkFailure],
) -> None:
    """A process pool with a bounded number of chunks in flight, so that when
    a worker dies the chunks it may have been running are known; each of them
    is then retried alone in a fresh one-worker pool, which tells exactly
    which chunk kills its worker."""
    queue = list(reversed(pending))
    in_flight = 2 * workers
    while queue:
        suspects: list[int] = []
        pool = ProcessPoolExecutor(max_workers=workers)
        futures: dict[Future, int] = {}
        try:
            while queue or futures:
                while queue and len(futures) < in_flight:
                    i = queue.pop()
                    futures[pool.submit(fn, *tasks[i])] = i
                done, _ = wait(list(futures), return_when=FIRST_COMPLETED)
                broken = False
                for fut in done:
                    i = futures.pop(fut)
                    try:
                        finished(i, fut.result())
                    except BrokenProcessPool:
                        suspects.append(i)
                        broken = True
                    except Exception:
                        suspects.append(i)  # retried alone below, where its error is kept
                if broken:
                    suspects += list(futures.values())
                    futures.clear()
                    break
        except BaseException:
            pool.shutdown(wait=False, cancel_futures=True)
            raise
        pool.shutdown(wait=True, cancel_futures=True)
        for i in suspects:
            _retry_alone(fn, tasks, i, finished, failures)


def _retry_alone(
    fn: Callable[..., dict[str, Any]],
    tasks: Sequence[Task],
    i: int,
    finished: Callable[[int, dict[str, Any]], None],
    failures: list[ChunkFailure],
) -> None:
    with ProcessPoolExecutor(max_workers=1) as pool:
        try:
            finished(i, pool.submit(fn, *tasks[i]).result())
        except BrokenProcessPool:
            failures.append(ChunkFailure(i, "its worker process died twice"))
        except Exception as exc:
            failures.append(ChunkFailure(i, f"failed twice: {exc!r}"))
