"""The sweep runner: worker deaths are retried once and then reported with their chunk."""

import os
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from gearsun.errors import SolverError
from gearsun.store import ChunkStore, count_chunks
from gearsun.sweep import run_all, run_chunks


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
