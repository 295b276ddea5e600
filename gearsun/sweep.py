"""Running a sweep's chunks on any ``concurrent.futures.Executor``.

The default is a process pool over all cores, owned and shut down here; a
``ThreadPoolExecutor`` works as well (the C core releases the GIL); a Dask
``distributed.Client(...).get_executor()`` runs the same chunks on a cluster.
Finished chunks go to the store as they arrive, so an interrupted sweep
resumes.  A chunk whose worker dies (or that raises) is retried once; a
second failure is reported with the chunk and the sweep carries on.  When a
caller's process pool breaks (one of its workers died), the chunks it still
held finish on a process pool of the sweep's own, under the same rules.  A
chunk that cannot be written to the store stops the sweep (StoreError).
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Executor, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import Any

from gearsun.errors import StoreError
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


def progress_bar(total: int | None, desc: str, enabled: bool, done: int = 0, unit: str = "pt") -> Any:
    """A tqdm bar on a terminal (``total`` None: a counter), disabled elsewhere."""
    from tqdm.auto import tqdm

    # disable=None: a bar (with its ETA) only on a terminal.  initial: the points
    # a resumed sweep loads from its store count as done, but not in the rate.
    return tqdm(
        total=total, initial=done, desc=desc, unit=unit, disable=None if enabled else True, smoothing=0.05
    )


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
    loaded = sum(weights[i] for i in range(len(tasks)) if results[i] is not None)
    bar = progress_bar(sum(weights), desc, progress, done=loaded)

    def finished(i: int, value: dict[str, Any]) -> None:
        results[i] = value
        if store is not None:
            try:
                store.save(i, value)
            except OSError as exc:
                raise StoreError(f"chunk {i} could not be saved to the store {store.path}: {exc}") from None
        bar.update(weights[i])

    try:
        if executor is None:
            _run_owned_pool(fn, tasks, pending, workers or default_workers(), finished, failures)
        else:
            left = _run_on_executor(fn, tasks, pending, executor, finished, failures)
            if left:
                warnings.warn(
                    f"the executor broke (a worker process died); its {len(left)} unfinished chunks "
                    "run on a process pool of the sweep's own",
                    stacklevel=2,
                )
                _run_owned_pool(fn, tasks, left, workers or default_workers(), finished, failures)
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
) -> list[int]:
    """Run the pending chunks on the caller's executor; returns the chunks
    left unfinished because the executor broke (a process pool whose worker
    died refuses all further work), for the caller to run elsewhere."""
    attempts = dict.fromkeys(pending, 0)
    futures: dict[Future, int] = {}
    left: list[int] = []

    def submit(i: int) -> None:
        attempts[i] += 1
        try:
            futures[executor.submit(fn, *tasks[i])] = i
        except BrokenProcessPool:
            left.append(i)
        except Exception as exc:  # a shut-down executor refuses new work
            failures.append(ChunkFailure(i, f"could not be submitted: {exc!r}"))

    for i in pending:
        if left:
            left.append(i)
        else:
            submit(i)
    try:
        while futures:
            done, _ = wait(list(futures), return_when=FIRST_COMPLETED)
            for fut in done:
                i = futures.pop(fut)
                try:
                    value = fut.result()
                except BrokenProcessPool:
                    left.append(i)
                    continue
                except Exception as exc:
                    if attempts[i] < 2 and not left:
                        submit(i)
                    elif attempts[i] < 2:
                        left.append(i)
                    else:
                        failures.append(ChunkFailure(i, f"failed twice: {exc!r}"))
                    continue
                finished(i, value)
    except BaseException:
        for fut in futures:
            fut.cancel()
        raise
    return sorted(left)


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
                        value = fut.result()
                    except BrokenProcessPool:
                        suspects.append(i)
                        broken = True
                        continue
                    except Exception:
                        suspects.append(i)  # retried alone below, where its error is kept
                        continue
                    finished(i, value)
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
            value = pool.submit(fn, *tasks[i]).result()
        except BrokenProcessPool:
            failures.append(ChunkFailure(i, "its worker process died twice"))
            return
        except Exception as exc:
            failures.append(ChunkFailure(i, f"failed twice: {exc!r}"))
            return
    finished(i, value)
