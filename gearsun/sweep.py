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

An owned pool's workers ignore SIGINT (the terminal sends it to the whole
process group; the parent decides) and die with their parent, even a
parent killed with SIGKILL.  An interrupted sweep terminates its workers
before the interrupt goes on, so no chunk keeps running behind it.

Sweeps that run in waves (each waiting for its slowest chunk before the
next) leave cores idle; :func:`run_concurrently` runs several of them at
once, in threads, on one :class:`SharedPool`.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
import warnings
from collections.abc import Callable, Sequence
from concurrent.futures import (
    FIRST_COMPLETED,
    FIRST_EXCEPTION,
    Executor,
    Future,
    ProcessPoolExecutor,
    ThreadPoolExecutor,
    wait,
)
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import Any, TypeVar

from gearsun import _validate
from gearsun.errors import InputError, SolverError, StoreError
from gearsun.store import ChunkStore, StoreSubset

Task = tuple[Any, ...]
T = TypeVar("T")


@dataclass(frozen=True)
class ChunkFailure:
    """A chunk that failed twice: its index and what went wrong."""

    index: int
    message: str


def failure_lines(failures: Sequence[ChunkFailure], rows: Callable[[int], str]) -> list[str]:
    """One line per failed chunk: its index, what it held (``rows(index)``) and why."""
    return [f"chunk {f.index} ({rows(f.index)}): {f.message}" for f in failures]


def default_workers() -> int:
    """Worker processes of the default pool: the cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def resolve_workers(workers: int | str | None, chunks: int | None = None) -> int:
    """The number of worker processes: ``workers`` >= 1, or None / ``"auto"``
    for :func:`default_workers`; never more than ``chunks`` (an idle worker
    costs a process and its start-up)."""
    if workers is None or (isinstance(workers, str) and workers.strip().lower() == "auto"):
        n = default_workers()
    elif isinstance(workers, str):
        try:
            n = int(workers)
        except ValueError:
            raise InputError(f"workers must be a whole number >= 1 or 'auto', got {workers!r}") from None
    else:
        n = workers  # type: ignore[assignment]
    n = _validate.count("workers", n, minimum=1)
    return max(1, min(n, chunks)) if chunks is not None else n


def _die_with_parent(parent: int) -> None:
    """Worker start-up: leave SIGINT to the parent, die on SIGTERM (a forked
    worker inherits the command line's handler, which would raise), and
    exit when the parent is gone."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    watched = _kill_on_parent_death()
    # With a forkserver the worker's parent is the server, not ``parent``;
    # with fork, a different parent means it died before prctl took effect.
    ppid = os.getppid()
    if ppid != parent and not _alive(parent):
        os._exit(1)
    if watched:
        return

    def watch() -> None:  # without prctl: notice the parent's death within a second
        while True:
            threading.Event().wait(1.0)
            if os.getppid() != ppid:
                os._exit(1)

    threading.Thread(target=watch, name="gearsun-parent-watch", daemon=True).start()


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _kill_on_parent_death() -> bool:
    """Linux's PR_SET_PDEATHSIG: the kernel sends SIGKILL when the parent dies."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        import ctypes

        PR_SET_PDEATHSIG = 1
        return ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def _new_pool(workers: int) -> ProcessPoolExecutor:
    return ProcessPoolExecutor(max_workers=workers, initializer=_die_with_parent, initargs=(os.getpid(),))


def _stop_pool(pool: ProcessPoolExecutor) -> None:
    """Shut the pool down now: its workers are terminated, not waited for
    (they may be minutes into a chunk).  A second interrupt while this runs
    is held back until it is done."""
    main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
    try:
        processes = list((getattr(pool, "_processes", None) or {}).values())
        for proc in processes:
            with contextlib.suppress(OSError, AttributeError):
                proc.terminate()
        pool.shutdown(wait=False, cancel_futures=True)
        for proc in processes:
            proc.join(timeout=5.0)
    finally:
        if main:
            signal.signal(signal.SIGINT, previous)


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
    workers: int | str | None = None,
    store: ChunkStore | StoreSubset | None = None,
    progress: bool = True,
    desc: str = "sweep",
) -> tuple[list[dict[str, Any] | None], list[ChunkFailure]]:
    """Compute ``fn(*task)`` for every task; returns the results in task order
    (None for a chunk that failed twice) and the failures."""
    weights = list(weights) if weights is not None else [1] * len(tasks)
    n_workers = resolve_workers(workers)
    results: list[dict[str, Any] | None] = [None] * len(tasks)
    if store is not None:
        for i in store.done():
            if 0 <= i < len(tasks):
                results[i] = store.load(i)
    pending = [i for i in range(len(tasks)) if results[i] is None]
    reused = len(tasks) - len(pending)
    if reused and progress:
        print(
            f"{desc}: {reused} of {len(tasks)} chunks reused from the store {store.path}, "  # type: ignore[union-attr]
            f"{len(pending)} to compute",
            file=sys.stderr,
        )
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
            _run_owned_pool(fn, tasks, pending, resolve_workers(n_workers, len(pending)), finished, failures)
        else:
            left = _run_on_executor(fn, tasks, pending, executor, finished, failures)
            if left:
                warnings.warn(
                    f"the executor broke (a worker process died); its {len(left)} unfinished chunks "
                    "run on a process pool of the sweep's own",
                    stacklevel=2,
                )
                _run_owned_pool(fn, tasks, left, resolve_workers(n_workers, len(left)), finished, failures)
    finally:
        bar.close()
    return results, failures


def run_all(
    fn: Callable[..., dict[str, Any]],
    tasks: Sequence[Task],
    failed: Callable[[int], str],
    *,
    executor: Executor | None = None,
    workers: int | str | None = None,
    store: ChunkStore | StoreSubset | None = None,
    progress: bool = False,
    desc: str = "tasks",
) -> list[dict[str, Any]]:
    """:func:`run_chunks` for work whose every task must succeed: the results
    in task order; a task that failed twice raises SolverError, ``failed(index)``
    saying what failed."""
    results, failures = run_chunks(
        fn, tasks, executor=executor, workers=workers, store=store, progress=progress, desc=desc
    )
    if failures:
        raise SolverError(f"{failed(failures[0].index)}: {failures[0].message}")
    return results  # type: ignore[return-value]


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
        pool = _new_pool(workers)
        futures: dict[Future, int] = {}
        try:
            while queue or futures:
                refused = False
                while queue and len(futures) < in_flight:
                    i = queue.pop()
                    try:
                        futures[pool.submit(fn, *tasks[i])] = i
                    except BrokenProcessPool:
                        # a worker died since the last wait; this chunk never ran
                        queue.append(i)
                        refused = True
                        break
                done, _ = wait(list(futures), return_when=FIRST_COMPLETED)
                broken = refused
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
            _stop_pool(pool)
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
    pool = _new_pool(1)
    stopped = False
    try:
        value = pool.submit(fn, *tasks[i]).result()
    except BrokenProcessPool:
        failures.append(ChunkFailure(i, "its worker process died twice"))
        return
    except Exception as exc:
        failures.append(ChunkFailure(i, f"failed twice: {exc!r}"))
        return
    except BaseException:
        stopped = True
        _stop_pool(pool)
        raise
    finally:
        if not stopped:
            # Waited for (its one task is over): a pool left to wind down
            # on its own can still be winding down at interpreter exit,
            # where Python 3.11 writes to its closed wake-up pipe and prints
            # an OSError traceback.
            pool.shutdown(wait=True)
    finished(i, value)


def _noop() -> None:
    """A task that only makes a pool start its workers."""


class Stopped(BaseException):
    """A :class:`SharedPool`'s work after :meth:`SharedPool.stop`.  A
    BaseException, as KeyboardInterrupt is, so that no sweep takes it for
    a failed chunk to retry or for a broken pool to replace with its own."""


class SharedPool(Executor):
    """One process pool of the sweep's kind (workers that ignore SIGINT and
    die with their parent) for several sweeps in threads at once.

    :meth:`stop` ends it at once: its workers are terminated, and every
    future it gave out that is not done, and every later submit, raises
    :class:`Stopped`, so the threads waiting on them end too.  A worker that
    dies breaks the pool as it would a ``ProcessPoolExecutor``: each sweep
    then finishes its chunks on a pool of its own.

    Its workers are started at once, by the thread that makes the pool
    (which must outlive it): Linux sends the parent-death signal when the
    *thread* that forked a worker ends, so workers forked by a sweep's
    thread on its first submit would be killed when that thread ends, one
    of them perhaps holding the task queue's lock, on which the others and
    the pool's shutdown would then wait forever."""

    def __init__(self, workers: int) -> None:
        self._pool = _new_pool(workers)
        # one no-op per worker: a fork pool starts them all on its first
        # submit, a spawn or forkserver pool one per submit while none is idle
        try:
            for fut in [self._pool.submit(_noop) for _ in range(workers)]:
                fut.result()
        except BaseException:
            _stop_pool(self._pool)
            raise
        self._lock = threading.Lock()
        self._open: set[Future] = set()
        self.stopped = False

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future:
        outer: Future = Future()
        outer.set_running_or_notify_cancel()  # before stop() can see it and end it
        with self._lock:
            if self.stopped:
                raise Stopped("the shared pool was stopped")
            inner = self._pool.submit(fn, *args, **kwargs)
            self._open.add(outer)

        def copy(done: Future) -> None:
            with self._lock:
                if outer not in self._open:  # already ended by stop()
                    return
                self._open.discard(outer)
            if done.cancelled():
                outer.set_exception(Stopped("the shared pool was stopped"))
            elif done.exception() is not None:
                outer.set_exception(done.exception())
            else:
                outer.set_result(done.result())

        inner.add_done_callback(copy)
        return outer

    def stop(self) -> None:
        """Terminate the workers; every open future raises :class:`Stopped`."""
        with self._lock:
            self.stopped = True
            left, self._open = self._open, set()
        _stop_pool(self._pool)
        for fut in left:
            fut.set_exception(Stopped("the shared pool was stopped"))

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        self._pool.shutdown(wait=wait, cancel_futures=cancel_futures)


def run_concurrently(
    calls: Sequence[Callable[..., T]],
    workers: int | str | None = None,
    progress: bool = False,
    desc: str = "runs",
) -> list[T]:
    """``[call(executor=pool) for call in calls]``, the calls at once in
    threads on one :class:`SharedPool` of ``workers`` processes: for sweeps
    whose chunks come in waves, so that one's wait for its slowest chunk is
    another's time to compute.  Each result is the call's own, as if run
    alone (a sweep's result does not depend on its executor).  The first
    call that raises, or an interrupt, stops the pool and the others, and
    goes on.

    Examples
    --------
    >>> from functools import partial
    >>> from gearsun import Backlash
    >>> from gearsun.orbits.curveset import bifurcation_curves
    >>> window = ((0.45, 0.55), (0.09, 0.15))
    >>> sets = run_concurrently([partial(bifurcation_curves, m, window=window, rows=[0.1],
    ...                                  kinds=("fold",), progress=False)
    ...                          for m in (Backlash.deadzone(), Backlash.log(60.0))], workers=2)
    >>> [len(cs.curves) for cs in sets]
    [2, 2]
    """
    pool = SharedPool(resolve_workers(workers))
    threads = ThreadPoolExecutor(max_workers=max(1, len(calls)), thread_name_prefix="gearsun-run")
    bar = progress_bar(len(calls), desc, progress, unit="run")
    try:
        futures = [threads.submit(call, executor=pool) for call in calls]
        for fut in futures:
            fut.add_done_callback(lambda _: bar.update(1))
        # any call's error ends them all now, not once the calls before it are done
        done, _ = wait(futures, return_when=FIRST_EXCEPTION)
        for fut in done:
            fut.result()  # raises a failed call's error
        results = [fut.result() for fut in futures]
    except BaseException:
        pool.stop()
        # the threads end within moments: all they wait on raises Stopped
        threads.shutdown(wait=True, cancel_futures=True)
        raise
    finally:
        bar.close()
    threads.shutdown(wait=True)
    pool.shutdown(wait=True)
    return results
