import os
import signal
import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pytest

from gearsun import Backlash, InputError, LyapunovMap, ModelParams, lyapunov, lyapunov_map
from gearsun.maps import WORKER_FAILED

OMEGA = np.array([0.5, 0.8, 1.0, 1.4, 1.8])
FE = np.array([0.05, 0.1, 0.2])
QUICK = {"transient": 40, "average": 40, "progress": False}


@pytest.fixture(scope="module")
def serial_map():
    with ThreadPoolExecutor(1) as pool:
        return lyapunov_map(Backlash.deadzone(), OMEGA, FE, executor=pool, chunk_rows=3, **QUICK)


def _same(a: LyapunovMap, b: LyapunovMap) -> None:
    np.testing.assert_array_equal(a.values, b.values)
    np.testing.assert_array_equal(a.second, b.second)
    np.testing.assert_array_equal(a.status, b.status)
    np.testing.assert_array_equal(a.periods_done, b.periods_done)


def test_map_matches_single_points(serial_map):
    i, j = 1, 3
    r = lyapunov(
        ModelParams.paper().replace(f_e=FE[i], omega=OMEGA[j]), Backlash.deadzone(), transient=40, average=40
    )
    assert serial_map.values[i, j] == r.value
    assert serial_map.values.shape == (3, 5)
    assert np.all(serial_map.status == 0)


def test_default_process_pool_and_chunking(serial_map):
    _same(serial_map, lyapunov_map(Backlash.deadzone(), OMEGA, FE, **QUICK))
    _same(serial_map, lyapunov_map(Backlash.deadzone(), OMEGA, FE, workers=1, chunk_rows=2, **QUICK))


def test_thread_and_user_process_pools(serial_map):
    with ThreadPoolExecutor(3) as pool:
        _same(serial_map, lyapunov_map(Backlash.deadzone(), OMEGA, FE, executor=pool, **QUICK))
    with ProcessPoolExecutor(2) as pool:
        _same(serial_map, lyapunov_map(Backlash.deadzone(), OMEGA, FE, executor=pool, chunk_rows=2, **QUICK))


def test_dask_local_cluster(serial_map):
    distributed = pytest.importorskip("distributed", exc_type=ImportError)
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        result = lyapunov_map(Backlash.deadzone(), OMEGA, FE, executor=client.get_executor(), **QUICK)
    _same(serial_map, result)


def test_save_load_and_plot(serial_map, tmp_path):
    path = serial_map.save(tmp_path / "map.npz")
    back = LyapunovMap.load(path)
    _same(serial_map, back)
    assert back.backlash == serial_map.backlash and back.settings == serial_map.settings
    serial_map.plot(path=tmp_path / "map.png")
    assert (tmp_path / "map.png").stat().st_size > 10000
    s = serial_map.summary()
    assert s["points"] == 15 and s["failed"] == 0 and 0 < s["chaotic_fraction"] < 1


def test_store_resumes_and_refuses_other_parameters(serial_map, tmp_path):
    store = tmp_path / "store"
    first = lyapunov_map(Backlash.deadzone(), OMEGA, FE, store=store, **QUICK)
    _same(serial_map, first)
    assert len(list(store.glob("chunk_*.npz"))) == 3
    # a second run reads every chunk from the store and computes nothing
    again = lyapunov_map(Backlash.deadzone(), OMEGA, FE, store=store, **QUICK)
    _same(first, again)
    with pytest.raises(InputError, match="other parameters"):
        lyapunov_map(Backlash.log(60.0), OMEGA, FE, store=store, **QUICK)
    with pytest.raises(InputError, match="transient"):
        lyapunov_map(Backlash.deadzone(), OMEGA, FE, store=store, **{**QUICK, "transient": 41})


def test_kill_and_resume(tmp_path):
    store, out = tmp_path / "store", tmp_path / "map.npz"
    args = [
        sys.executable,
        "-m",
        "gearsun",
        "map",
        "--omega",
        "0.4:1.9:12",
        "--fe",
        "0.02:0.3:8",
        "--transient",
        "60",
        "--average",
        "60",
        "--workers",
        "2",
        "--store",
        str(store),
        "--out",
        str(out),
        "--quiet",
    ]
    # outside the source tree, so that the installed package (with its compiled core) is imported
    proc = subprocess.Popen(
        args, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=tmp_path
    )
    deadline = time.time() + 120
    while len(list(store.glob("chunk_*.npz"))) < 2 and time.time() < deadline and proc.poll() is None:
        time.sleep(0.02)
    assert proc.poll() is None, "the run ended before it could be killed"
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    done_before = len(list(store.glob("chunk_*.npz")))
    assert 2 <= done_before < 8, "the run was not interrupted mid-way"
    assert not out.exists()
    assert subprocess.run(args, timeout=300, cwd=tmp_path).returncode == 0
    resumed = LyapunovMap.load(out)
    fresh = lyapunov_map(
        Backlash.deadzone(),
        np.linspace(0.4, 1.9, 12),
        np.linspace(0.02, 0.3, 8),
        transient=60,
        average=60,
        progress=False,
    )
    _same(fresh, resumed)


def test_failed_points_are_isolated():
    # a softening spring escapes at large forcing: that row fails, the other does not
    m = lyapunov_map(
        Backlash.cubic(a1=1.0, a2=-0.05), [0.9, 1.0], [0.01, 5.0], transient=20, average=20, progress=False
    )
    assert np.all(m.status[0] == 0) and np.all(np.isfinite(m.values[0]))
    assert np.all(m.status[1] < 0) and np.all(np.isnan(m.values[1]))
    assert m.summary()["failed"] == 2


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"omega": []}, "omega"),
        ({"f_e": []}, "f_e"),
        ({"omega": [0.5, float("nan")]}, "omega"),
        ({"omega": [0.0, 1.0]}, "omega"),
        ({"omega": [[0.5, 1.0]]}, "omega"),
        ({"transient": -1}, "transient"),
        ({"eps0": 0.0}, "eps0"),
        ({"chunk_rows": 0}, "chunk_rows"),
        ({"workers": 0}, "workers"),
    ],
)
def test_bad_input(kwargs, name):
    args = {"omega": [0.5], "f_e": [0.1], "progress": False, **kwargs}
    with pytest.raises(InputError, match=name):
        lyapunov_map(Backlash.deadzone(), **args)


def test_worker_failure_marks_its_chunk(monkeypatch):
    from gearsun import maps

    def fake_run_chunks(*args, **kwargs):
        from gearsun.sweep import ChunkFailure

        return [None, None, None], [ChunkFailure(1, "its worker process died twice")]

    monkeypatch.setattr(maps, "run_chunks", fake_run_chunks)
    m = lyapunov_map(Backlash.deadzone(), OMEGA, FE, **QUICK)
    assert np.all(m.status == WORKER_FAILED)
    assert "chunk 1 (f_e rows 1-1)" in m.failures[0]


@pytest.mark.parametrize("solver", ["adams", "bdf", "erk", "verner"])
@pytest.mark.parametrize(
    ("backlash", "method"), [(Backlash.log(60.0), "benettin"), (Backlash.cubic(), "tangent")]
)
def test_every_solver_is_independent_of_chunking_and_neighbours(solver, backlash, method):
    # One reused C handle per chunk: nothing of one point (ERK's last step size,
    # CVODE's history) may leak into the next, so chunk rows 1 and 3 and a
    # single-point call all give the same bits.
    omega, fe = np.array([0.6, 1.4]), np.array([0.05, 0.1, 0.2])
    kw = {"transient": 10, "average": 10, "progress": False, "solver": solver, "method": method}
    with ThreadPoolExecutor(1) as pool:
        rows1 = lyapunov_map(backlash, omega, fe, executor=pool, chunk_rows=1, **kw)
        rows3 = lyapunov_map(backlash, omega, fe, executor=pool, chunk_rows=3, **kw)
    _same(rows1, rows3)
    for i, j in [(0, 0), (2, 1)]:
        one = lyapunov(
            ModelParams.paper().replace(f_e=fe[i], omega=omega[j]),
            backlash,
            transient=10,
            average=10,
            solver=solver,
            method=method,
        )
        assert rows3.values[i, j] == one.value


def test_maps_over_other_parameters(tmp_path):
    base = ModelParams.paper()
    # swapping the axes transposes the map, bit for bit
    m = lyapunov_map(Backlash.deadzone(), OMEGA[:3], FE[:2], workers=1, **QUICK)
    t = lyapunov_map(Backlash.deadzone(), FE[:2], OMEGA[:3], workers=1, axes=("f_e", "omega"), **QUICK)
    np.testing.assert_array_equal(t.values, m.values.T)
    assert t.axes == ("f_e", "omega") and t.x is t.omega
    # a1 of the log model and the damping as axes: each point is the single-point exponent
    a1 = lyapunov_map(Backlash.log(60.0), [0.5, 1.4], [60.0, 685.0], axes=("omega", "a1"), workers=1, **QUICK)
    hf = lyapunov_map(
        Backlash.deadzone(),
        [0.05, 0.12],
        [0.01, 0.03],
        axes=("h", "f_av"),
        base=base.replace(omega=0.8),
        workers=1,
        store=tmp_path / "s",
        **QUICK,
    )
    for i, a in enumerate([60.0, 685.0]):
        for j, w in enumerate([0.5, 1.4]):
            r = lyapunov(base.replace(omega=w), Backlash.log(a), transient=40, average=40)
            assert a1.values[i, j] == r.value
    for i, fav in enumerate([0.01, 0.03]):
        for j, h in enumerate([0.05, 0.12]):
            r = lyapunov(
                base.replace(omega=0.8, h=h, f_av=fav), Backlash.deadzone(), transient=40, average=40
            )
            assert hf.values[i, j] == r.value
    back = LyapunovMap.load(hf.save(tmp_path / "hf.npz"))
    assert back.axes == ("h", "f_av")
    hf.plot(path=tmp_path / "hf.png")
    # the store knows its axes: the same grids over other axes are refused
    with pytest.raises(InputError):
        lyapunov_map(
            Backlash.deadzone(),
            [0.05, 0.12],
            [0.01, 0.03],
            axes=("h", "alpha"),
            base=base.replace(omega=0.8),
            workers=1,
            store=tmp_path / "s",
            **QUICK,
        )
    for bad in (("omega", "omega"), ("omega", "mu"), ("omega",)):
        with pytest.raises(InputError, match=r"axes|parameter"):
            lyapunov_map(Backlash.deadzone(), [0.5], [0.1], axes=bad, **QUICK)
    with pytest.raises(InputError, match="a1"):
        lyapunov_map(Backlash.deadzone(), [0.5], [1.0], axes=("omega", "a1"), **QUICK)


def test_multistability_over_other_parameters():
    from gearsun import multistability

    kw = {"transient": 60, "record": 16, "progress": False, "workers": 1}
    m = multistability(Backlash.deadzone(), [0.45, 0.5], [0.05, 0.1], **kw)
    t = multistability(Backlash.deadzone(), [0.05, 0.1], [0.45, 0.5], axes=("f_e", "omega"), **kw)
    np.testing.assert_array_equal(t.counts, m.counts.T)
    assert t.axes == ("f_e", "omega")
