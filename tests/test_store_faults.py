"""Damaged stores, dead workers in a caller's pool and full disks: nothing
crashes, nothing damaged is trusted, nothing computed is silently lost."""

import os
import shutil
import warnings
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from gearsun import Backlash, InputError, ModelParams, StoreError, lyapunov_map
from gearsun.results import load_json, save_json, save_npz
from gearsun.store import ChunkStore
from gearsun.sweep import run_chunks

OMEGA = np.array([0.5, 1.0, 1.8])
FE = np.array([0.05, 0.1, 0.15, 0.2, 0.25, 0.3])
QUICK = {"transient": 10, "average": 10, "progress": False, "workers": 1}


@pytest.fixture(scope="module")
def clean():
    return lyapunov_map(Backlash.deadzone(), OMEGA, FE, **QUICK)


def _same(a, b):
    np.testing.assert_array_equal(a.values, b.values)
    np.testing.assert_array_equal(a.status, b.status)


def _damage(chunk: Path, how: str) -> None:
    data = chunk.read_bytes()
    if how == "truncated":
        chunk.write_bytes(data[:200])
    elif how == "empty":
        chunk.write_bytes(b"")
    elif how == "flipped byte":
        i = len(data) // 2
        chunk.write_bytes(data[:i] + bytes([data[i] ^ 0xFF]) + data[i + 1 :])


@pytest.mark.parametrize("how", ["truncated", "empty", "flipped byte"])
def test_a_damaged_chunk_is_reported_and_recomputed(tmp_path, clean, how):
    store = tmp_path / "store"
    lyapunov_map(Backlash.deadzone(), OMEGA, FE, store=store, **QUICK)
    _damage(store / "chunk_000002.npz", how)
    with pytest.warns(UserWarning, match="chunk_000002.npz is not used"):
        again = lyapunov_map(Backlash.deadzone(), OMEGA, FE, store=store, **QUICK)
    _same(again, clean)
    # the recomputed chunk replaced the damaged one
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _same(lyapunov_map(Backlash.deadzone(), OMEGA, FE, store=store, **QUICK), clean)


def test_a_chunk_saved_under_another_index_or_from_another_store_is_not_trusted(tmp_path, clean):
    store, other = tmp_path / "store", tmp_path / "other"
    lyapunov_map(Backlash.deadzone(), OMEGA, FE, store=store, **QUICK)
    lyapunov_map(Backlash.deadzone(), OMEGA[:2], FE, store=other, **QUICK)  # another grid shape
    shutil.copy(store / "chunk_000000.npz", store / "chunk_000005.npz")
    shutil.copy(other / "chunk_000003.npz", store / "chunk_000003.npz")
    with pytest.warns(UserWarning) as record:
        again = lyapunov_map(Backlash.deadzone(), OMEGA, FE, store=store, **QUICK)
    messages = " ".join(str(w.message) for w in record)
    assert "chunk_000005.npz is not used, it holds chunk 0" in messages
    assert "chunk_000003.npz is not used, it belongs to another store" in messages
    _same(again, clean)


def test_a_stray_file_is_ignored_with_a_warning(tmp_path, clean):
    store = tmp_path / "store"
    lyapunov_map(Backlash.deadzone(), OMEGA, FE, store=store, **QUICK)
    (store / "chunk_abc.npz").write_bytes(b"not a chunk")
    with pytest.warns(UserWarning, match="ignoring chunk_abc.npz"):
        _same(lyapunov_map(Backlash.deadzone(), OMEGA, FE, store=store, **QUICK), clean)


def test_the_grid_decides_omega_and_f_e_not_the_base(tmp_path, clean):
    # The CLI's base has omega = 1, f_e = 0; the API's the paper's: same grid, same store.
    store = tmp_path / "store"
    cli_base = ModelParams.paper().replace(omega=1.0, f_e=0.0)
    lyapunov_map(Backlash.deadzone(), OMEGA, FE, base=cli_base, store=store, **QUICK)
    _same(lyapunov_map(Backlash.deadzone(), OMEGA, FE, store=store, **QUICK), clean)


def _die_in_chunk_two(i: int, marker: str) -> dict:
    if i == 2 and not os.path.exists(marker):
        Path(marker).touch()
        os._exit(1)  # a worker killed while it holds chunk 2
    return {"value": np.array([float(i)])}


def test_a_dead_worker_in_the_callers_pool_loses_nothing(tmp_path):
    marker = str(tmp_path / "died")
    tasks = [(i, marker) for i in range(12)]
    with ProcessPoolExecutor(2) as pool, pytest.warns(UserWarning, match="executor broke"):
        results, failures = run_chunks(_die_in_chunk_two, tasks, executor=pool, progress=False, workers=2)
    assert os.path.exists(marker)
    assert failures == []
    assert [float(r["value"][0]) for r in results] == [float(i) for i in range(12)]


def test_a_full_disk_stops_the_sweep_with_store_error(tmp_path, monkeypatch):
    store = ChunkStore(tmp_path / "store", {"kind": "test"})

    def full(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("gearsun.store.save_npz", full)
    calls = []

    def work(i):
        calls.append(i)
        return {"value": np.array([i])}

    with pytest.raises(StoreError, match="No space left"):
        run_chunks(work, [(i,) for i in range(5)], executor=_Inline(), store=store, progress=False)
    assert calls == list(range(5))  # each computed once: a chunk that cannot be kept is not retried


class _Inline:
    """An executor that runs each task at submission (for the disk test)."""

    def submit(self, fn, *args):
        from concurrent.futures import Future

        fut = Future()
        try:
            fut.set_result(fn(*args))
        except BaseException as exc:
            fut.set_exception(exc)
        return fut


def test_results_honour_the_umask(tmp_path):
    old = os.umask(0o022)
    try:
        path = save_npz(tmp_path / "r.npz", "test", {}, {"a": np.zeros(2)})
        store = ChunkStore(tmp_path / "store", {"kind": "test"})
    finally:
        os.umask(old)
    assert path.stat().st_mode & 0o777 == 0o644
    assert (store.path / "store.json").stat().st_mode & 0o777 == 0o644


def test_a_json_result_is_written_atomically_and_read_only_as_its_kind(tmp_path, monkeypatch):
    old = os.umask(0o022)
    try:
        path = save_json(tmp_path / "r.json", "curves", {"a": [1.0, 2.0]})
    finally:
        os.umask(old)
    assert path.stat().st_mode & 0o777 == 0o644
    assert load_json(path, "curves")["a"] == [1.0, 2.0]
    with pytest.raises(InputError, match="holds a 'curves' result"):
        load_json(path, "basins")
    for text in ("", "[1, 2]", "{not json"):
        (tmp_path / "bad.json").write_text(text)
        with pytest.raises(InputError):
            load_json(tmp_path / "bad.json", "curves")
    with pytest.raises(InputError, match="no such file"):
        load_json(tmp_path / "none.json", "curves")

    # a write that fails half-way leaves the old file whole and no temporary behind
    def broken(fd):
        raise OSError("disk full")

    monkeypatch.setattr("gearsun.results.os.fsync", broken)
    with pytest.raises(OSError):
        save_json(path, "curves", {"a": [3.0]})
    assert load_json(path, "curves")["a"] == [1.0, 2.0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.json", "r.json"]


def _step_results():
    # what steps return: numpy values, NaN, nested dicts and lists
    return {"value": np.float64(1.5), "points": np.arange(3.0), "nan": float("nan"), "by": {"a": [1, 2]}}


@pytest.fixture
def step(tmp_path):
    """A step that counts its computations, and the figure it draws."""
    calls = []

    def compute():
        calls.append(1)
        return _step_results()

    figure = tmp_path / "fig.png"
    figure.write_bytes(b"drawn")
    return compute, calls, figure


def test_a_finished_step_is_kept_and_not_computed_again(tmp_path, capsys, step):
    from gearsun.study.step_store import StepStore

    compute, calls, figure = step
    meta = {"steps": ["a", "b"], "resolution": {"n": 3}}
    first = StepStore(tmp_path / "steps", meta).run(2, compute, [figure])
    resumed = StepStore(tmp_path / "steps", meta, progress=True)
    again = resumed.run(2, compute, [figure])
    assert len(calls) == 1 and StepStore(tmp_path / "steps", meta).done() == [2]
    # the resume says what it took, and how long the run that computed it took over it
    assert resumed.kept == [2] and 0 < resumed.kept_seconds < 1
    assert "step 2: results reused from the store" in capsys.readouterr().err
    # the first run returns what a resume reads: the JSON round trip, NaN included
    assert first["points"] == [0.0, 1.0, 2.0] and first["value"] == 1.5 and np.isnan(first["nan"])
    assert again["points"] == first["points"] and again["by"] == first["by"] and np.isnan(again["nan"])


def test_a_step_whose_figure_is_gone_or_whose_chunk_is_damaged_is_computed_again(tmp_path, step):
    from gearsun.study.step_store import StepStore

    compute, calls, figure = step
    store = StepStore(tmp_path / "steps", {"steps": ["a"]})
    store.run(1, compute, [figure])
    figure.unlink()  # the results are kept, but the figure needs the step's objects
    store.run(1, compute, [figure])
    assert len(calls) == 2
    _damage(tmp_path / "steps" / "chunk_000001.npz", "truncated")
    with pytest.warns(UserWarning, match="not used"):
        store.run(1, compute, [])
    assert len(calls) == 3
    store.run(1, compute, [])
    assert len(calls) == 3


def test_steps_kept_under_another_resolution_are_refused(tmp_path):
    from gearsun.study.step_store import StepStore

    StepStore(tmp_path / "steps", {"steps": ["a"], "resolution": {"n": 3}}).run(1, _step_results)
    with pytest.raises(InputError, match=r"other parameters.*resolution\.n"):
        StepStore(tmp_path / "steps", {"steps": ["a"], "resolution": {"n": 4}})
