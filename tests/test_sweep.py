"""The sweep runner: worker deaths are retried once and then reported with their chunk;
sweeps run at once on one shared pool, and stopped together."""

import multiprocessing
import os
import signal
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from functools import partial
from pathlib import Path

import numpy as np
import pytest

from gearsun.errors import SolverError
from gearsun.store import ChunkStore, count_chunks
from gearsun.sweep import SharedPool, Stopped, run_all, run_chunks, run_concurrently


def square(marker_dir: str, i: int, mode: str) -> dict:
    """Dies (the whole worker process) according to ``mode``."""
    marker = Path(marker_dir) / f"seen_{i}"
    first = not marker.exists()
    marker.touch()
    if mode == "die_once" and first:
        os._exit(3)
    if mode == "die_always":
        os._exit(3)
    if mode == "raise_once" and first:
        raise RuntimeError("flaky")
    return {"value": np.array([i * i])}


@pytest.mark.parametrize("executor_kind", ["owned", "threads"])
def test_retry_once_then_report(tmp_path, executor_kind):
    modes = [
        "ok",
        "die_once" if executor_kind == "owned" else "raise_once",
        "ok",
        "die_always" if executor_kind == "owned" else "raise_always",
        "ok",
        "ok",
    ]
    tasks = [(str(tmp_path), i, m) for i, m in enumerate(modes)]
    if executor_kind == "owned":
        results, failures = run_chunks(square, tasks, workers=2, progress=False)
    else:
        with ThreadPoolExecutor(2) as pool:
            results, failures = run_chunks(_raising_square, tasks, executor=pool, progress=False)
    assert [f.index for f in failures] == [3]
    assert "twice" in failures[0].message
    for i in (0, 1, 2, 4, 5):
        assert results[i]["value"][0] == i * i
    assert results[3] is None


def _raising_square(marker_dir: str, i: int, mode: str) -> dict:
    if mode == "raise_always":
        raise RuntimeError("always")
    return square(marker_dir, i, mode)


def test_run_all_returns_every_result_or_names_the_task_that_failed(tmp_path):
    tasks = [(str(tmp_path), i, m) for i, m in enumerate(["ok", "raise_once", "ok"])]
    with ThreadPoolExecutor(2) as pool:
        results = run_all(_raising_square, tasks, lambda i: f"task {i} failed", executor=pool)
    assert [r["value"][0] for r in results] == [0, 1, 4]  # the flaky one retried
    tasks = [(str(tmp_path / "b"), i, m) for i, m in enumerate(["ok", "ok", "raise_always"])]
    (tmp_path / "b").mkdir()
    with ThreadPoolExecutor(2) as pool, pytest.raises(SolverError, match=r"^task 2 failed: .*always"):
        run_all(_raising_square, tasks, lambda i: f"task {i} failed", executor=pool)


def test_count_chunks_counts_every_store_below_but_the_skipped_one(tmp_path):
    assert count_chunks(tmp_path / "none") == 0
    for name, n in (("a", 2), ("b/c", 3), ("steps", 4)):
        store = ChunkStore(tmp_path / name, {"kind": "test", "name": name})
        for i in range(n):
            store.save(i, {"value": np.array([i])})
    (tmp_path / "a" / "chunk_notes.npz").write_bytes(b"")  # not a chunk's name, as done() has it
    assert count_chunks(tmp_path) == 9
    assert count_chunks(tmp_path, skip=tmp_path / "steps") == 5


def test_store_skips_finished_chunks(tmp_path):
    store = ChunkStore(tmp_path / "s", {"kind": "test", "n": 3})
    store.save(1, {"value": np.array([100])})
    calls = []

    def record(i: int) -> dict:
        calls.append(i)
        return {"value": np.array([i])}

    with ThreadPoolExecutor(1) as pool:
        results, failures = run_chunks(record, [(0,), (1,), (2,)], executor=pool, store=store, progress=False)
    assert sorted(calls) == [0, 2] and not failures
    assert results[1]["value"][0] == 100
    assert store.done() == [0, 1, 2]


# -- several sweeps at once on one shared pool --------------------------------


def _nap(i: int, seconds: float) -> dict:
    time.sleep(seconds)
    return {"value": np.array([i * i])}


def test_sweeps_run_at_once_each_get_their_own_results_in_order():
    both_running = threading.Barrier(2, timeout=30)

    def sweep(k: int):
        def call(executor):
            # run one by one, the first call would wait here for the second forever
            both_running.wait()
            return run_chunks(_nap, [(10 * k + i, 0.0) for i in range(5)], executor=executor, progress=False)

        return call

    out = run_concurrently([sweep(0), sweep(1)], workers=2)
    assert [[r["value"][0] for r in results] for results, _ in out] == [
        [i * i for i in range(5)],
        [(10 + i) ** 2 for i in range(5)],
    ]
    assert [failures for _, failures in out] == [[], []]
    assert not multiprocessing.active_children()  # the shared pool is shut down


def test_shared_pool_workers_outlive_the_thread_that_submits_first():
    # Linux's parent-death signal follows the forking thread: workers forked
    # by a sweep's thread on its first submit died when that thread ended,
    # and the run's shutdown could then wait forever on the queue's lock.
    pool = SharedPool(2)
    try:
        first = threading.Thread(target=lambda: pool.submit(_nap, 1, 0.0).result(timeout=30))
        first.start()
        first.join()
        time.sleep(0.5)  # a SIGKILL sent at the thread's end has arrived
        assert len(multiprocessing.active_children()) >= 2
        assert pool.submit(_nap, 3, 0.0).result(timeout=30)["value"][0] == 9
    finally:
        pool.stop()


def test_the_first_call_that_raises_stops_the_others_and_the_pool():
    def long_sweep(executor):
        return run_chunks(_nap, [(i, 60.0) for i in range(4)], executor=executor, progress=False)

    def fails(executor):
        time.sleep(1.0)  # the long sweep's chunks are running by now
        raise ValueError("bad input")

    t0 = time.monotonic()
    with pytest.raises(ValueError, match="bad input"):
        run_concurrently([long_sweep, fails], workers=2)
    assert time.monotonic() - t0 < 30
    deadline = time.monotonic() + 5
    while multiprocessing.active_children() and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not multiprocessing.active_children()


def test_a_stopped_shared_pool_ends_what_waits_on_it_and_refuses_work():
    pool = SharedPool(1)
    running = pool.submit(_nap, 1, 60.0)
    queued = pool.submit(_nap, 2, 60.0)
    pool.stop()
    for fut in (running, queued):
        with pytest.raises(Stopped):
            fut.result(timeout=10)
    with pytest.raises(Stopped):
        pool.submit(_nap, 3, 0.0)
    # a sweep takes Stopped neither for a chunk to retry nor for a broken pool to replace
    with pytest.raises(Stopped):
        run_chunks(_nap, [(0, 0.0)], executor=pool, progress=False)


def test_a_worker_death_in_the_shared_pool_moves_each_sweep_to_a_pool_of_its_own(tmp_path):
    def sweep(sub: str, modes: list[str]):
        (tmp_path / sub).mkdir()
        tasks = [(str(tmp_path / sub), i, m) for i, m in enumerate(modes)]
        return partial(run_chunks, square, tasks, workers=1, progress=False)

    with pytest.warns(UserWarning, match="executor broke"):
        out = run_concurrently([sweep("a", ["ok", "die_once", "ok"]), sweep("b", ["ok"] * 4)], workers=2)
    assert [[r["value"][0] for r in results] for results, _ in out] == [[0, 1, 4], [0, 1, 4, 9]]
    assert [failures for _, failures in out] == [[], []]


_INTERRUPTED = """
import signal, sys, time
import numpy as np
from gearsun.sweep import run_chunks, run_concurrently

# Python's own handler, as from a terminal: a suite started in the background
# of a shell without job control inherits SIGINT ignored, and so would this
signal.signal(signal.SIGINT, signal.default_int_handler)

def nap(i):
    time.sleep(60)
    return {"value": np.array([i])}

def sweep(executor):
    return run_chunks(nap, [(i,) for i in range(4)], executor=executor, progress=False)

if __name__ == "__main__":
    try:
        run_concurrently([sweep, sweep, sweep], workers=2)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        raise SystemExit(130) from None
"""


def test_an_interrupt_ends_sweeps_run_at_once_and_their_workers_within_seconds(tmp_path):
    script = tmp_path / "at_once.py"
    script.write_text(_INTERRUPTED)
    proc = subprocess.Popen(
        [sys.executable, str(script)], start_new_session=True, stderr=subprocess.PIPE, text=True
    )
    deadline = time.monotonic() + 60
    workers: list[str] = []
    while len(workers) < 2 and time.monotonic() < deadline:
        time.sleep(0.1)
        children = subprocess.run(["pgrep", "-P", str(proc.pid)], capture_output=True, text=True)
        workers = children.stdout.split()
    assert len(workers) == 2, "the pool's workers did not start"
    time.sleep(0.5)  # every sweep's chunks submitted and running
    t0 = time.monotonic()
    os.killpg(proc.pid, signal.SIGINT)  # Ctrl-C: the whole process group
    try:
        _, err = proc.communicate(timeout=20)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        raise AssertionError("the sweeps run at once hung after Ctrl-C") from None
    assert proc.returncode == 130 and "interrupted" in err and "Traceback" not in err
    assert time.monotonic() - t0 < 10
    time.sleep(0.5)
    assert not [w for w in workers if Path(f"/proc/{w}").exists()]


def test_a_pool_that_breaks_between_two_submits_is_replaced(monkeypatch):
    # A worker that dies while the sweep hands out chunks makes the pool
    # refuse the next submit before any future says it broke.
    import gearsun.sweep as sw

    pools = []
    real = sw._new_pool

    def new_pool(workers):
        pool = real(workers)
        if not pools:
            submit, calls = pool.submit, []

            def refusing(fn, *args):
                calls.append(args)
                if len(calls) == 2:
                    raise BrokenProcessPool("a child process terminated abruptly")
                return submit(fn, *args)

            pool.submit = refusing
        pools.append(pool)
        return pool

    monkeypatch.setattr(sw, "_new_pool", new_pool)
    results, failures = run_chunks(_nap, [(i, 0.0) for i in range(5)], workers=2, progress=False)
    assert [r["value"][0] for r in results] == [0, 1, 4, 9, 16] and not failures
    assert len(pools) == 2  # the rest ran on a fresh pool
