"""Defects of the second newcomer and fault-injection pass: each test fails
without its fix (signals to real process groups, the CLI against the API,
failures that must not pass as success)."""

import importlib
import itertools
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest

from gearsun import Backlash, GearPair, InputError, ModelParams, lyapunov_map
from gearsun.cli import main
from gearsun.coexistence.attractors import basins, multistability
from gearsun.maps import LyapunovMap
from gearsun.params import PARAMETERS
from gearsun.sweep import resolve_workers

GRIDS = {
    "omega": "0.9:1.3:2",
    "f_e": "0.06:0.1:2",
    "f_av": "0.02:0.03:2",
    "h": "0.05:0.09:2",
    "alpha": "0.05:0.1:2",
    "a1": "60:100:2",
    "contact_ratio": "1.4:1.7:2",
    "stiffness_scale": "0.5:1.5:2",
}
#: The paper's gear under its rectangular stiffness, whose contact ratio and scale are parameters.
RECTANGULAR = Path(__file__).resolve().parent.parent / "examples" / "gear-rectangular.toml"
SHORT = ["--transient", "20", "--average", "20", "--quiet", "--workers", "1"]


def _cli(*args, timeout=120, **kw):
    return subprocess.run(
        [sys.executable, "-m", "gearsun", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=tempfile.gettempdir(),
        **kw,
    )


# -- maps over other axes: the parameters that are not axes come from the gear --


@pytest.mark.parametrize("axes", list(itertools.combinations(PARAMETERS, 2)))
def test_cli_map_equals_the_api_for_every_axis_pair(axes, tmp_path, capsys):
    out = tmp_path / "m.npz"
    args = ["map", "--model", "log", "--a1", "60", "--axes", ",".join(axes)]
    args += ["--x", GRIDS[axes[0]], "--y", GRIDS[axes[1]], *SHORT, "--out", str(out)]
    gear = GearPair.paper()
    if {"contact_ratio", "stiffness_scale"} & set(axes):
        args += ["--toml", str(RECTANGULAR)]
        gear = GearPair.from_toml(RECTANGULAR)
        if "alpha" in axes:  # alpha is the harmonic stiffness's: beside a profile it is refused
            assert main(args) == 2
            assert "alpha" in capsys.readouterr().err
            return
    assert main(args) == 0
    cli = LyapunovMap.load(out)
    grid = {k: np.linspace(*map(float, v.split(":")[:2]), 2) for k, v in GRIDS.items()}
    api = lyapunov_map(
        Backlash.log(60.0),
        grid[axes[0]],
        grid[axes[1]],
        base=gear.dimensionless(),
        axes=axes,
        transient=20,
        average=20,
        progress=False,
        workers=1,
    )
    # the base is the paper's gear (F_e = 0.1, omega = 1.05), not F_e = 0, omega = 1
    for name in ("f_e", "omega", "h", "alpha", "f_av"):
        if name not in axes:
            assert getattr(cli.base, name) == getattr(gear.dimensionless(), name)
    np.testing.assert_array_equal(cli.values, api.values)


def test_cli_map_takes_fe_and_omega_as_single_values_off_the_axes(tmp_path, capsys):
    out = tmp_path / "m.npz"
    args = ["map", "--axes", "h,alpha", "--x", "0.05:0.09:2", "--y", "0.05:0.1:2"]
    assert main([*args, "--fe", "0.2", "--omega", "0.8", *SHORT, "--out", str(out)]) == 0
    m = LyapunovMap.load(out)
    assert (m.base.f_e, m.base.omega) == (0.2, 0.8)
    api = lyapunov_map(
        Backlash.deadzone(),
        [0.05, 0.09],
        [0.05, 0.1],
        base=ModelParams.paper().replace(f_e=0.2, omega=0.8),
        axes=("h", "alpha"),
        transient=20,
        average=20,
        progress=False,
        workers=1,
    )
    np.testing.assert_array_equal(m.values, api.values)
    # a range for a parameter that is not an axis, or a value for one that is
    assert main([*args, "--fe", "0:0.2:3", *SHORT]) == 2
    assert main(["map", "--axes", "omega,h", "--x", "1:2:2", "--y", "0.05:0.09:2", "--omega", "1"]) == 2


def test_cli_multistability_uses_the_gear_off_the_axes(capsys):
    args = ["multistability", "--axes", "omega,h", "--x", "0.45:0.5:2", "--y", "0.08:0.09:2"]
    assert main([*args, "--transient", "50", "--record", "8", "--workers", "1", "--quiet", "--json"]) == 0
    api = multistability(
        Backlash.deadzone(),
        [0.45, 0.5],
        [0.08, 0.09],
        axes=("omega", "h"),
        transient=50,
        record=8,
        progress=False,
        workers=1,
    )
    assert json.loads(capsys.readouterr().out)["counts"] == api.counts.tolist()


# -- interruption: any number of signals ends a pool command, no orphan --------


def _children(pid):
    # from /proc, not ps: a minimal machine may lack procps
    kids = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except (FileNotFoundError, ProcessLookupError, IndexError):
            continue
        if int(fields[1]) == pid and fields[0] != "Z":
            kids.append(int(stat.parent.name))
    return kids


def _alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split()[2] != "Z"
    except FileNotFoundError:
        return False


# 60 chunks (rows) of 120 points: seconds of work after the first chunk, so
# that the signals find the map running (with 40 points a row it could end
# between its first chunk and the signal on a fast build)
_MAP = ("map", "--omega", "0.2:2:120", "--fe", "0:0.4:60")


def _spawn(cmd):
    """``cmd`` in its own process group (as a terminal's job), its output piped."""
    return subprocess.Popen(
        cmd,
        start_new_session=True,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=tempfile.gettempdir(),
    )


def _start_map(store, cmd=None):
    """The map of _MAP into ``store`` on two workers (or ``cmd``, which runs
    it), once its workers run and its first chunk is written."""
    if cmd is None:
        cmd = [sys.executable, "-m", "gearsun", *_MAP, "--store", str(store), "--quiet", "--workers", "2"]
    proc = _spawn(cmd)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        # a finished chunk (written to a temporary name, then renamed to chunk_NNNNNN.npz)
        if len(_children(proc.pid)) >= 2 and any(store.glob("chunk_*.npz")):
            return proc, _children(proc.pid)
        time.sleep(0.05)
    proc.kill()
    raise AssertionError("the map did not start its workers")


@pytest.mark.parametrize(
    ("signals", "status", "word"),
    [
        (["INT"], 130, "interrupted"),
        (["INT", "INT", "INT"], 130, "interrupted"),
        (["TERM"], 143, "terminated"),
        (["TERM", "INT", "TERM"], 143, "terminated"),
    ],
)
def test_signals_end_a_pool_command_within_seconds(signals, status, word, tmp_path):
    store = tmp_path / "store"
    store.mkdir()
    proc, workers = _start_map(store)
    t0 = time.monotonic()
    for name in signals:
        if name == "INT":  # Ctrl-C: the terminal signals the whole process group
            os.killpg(proc.pid, signal.SIGINT)
        else:
            os.kill(proc.pid, signal.SIGTERM)
        time.sleep(0.2)
    try:
        _, err = proc.communicate(timeout=15)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        raise AssertionError("the command hung after the signals") from None
    assert proc.returncode == status
    assert "Traceback" not in err and word in err
    assert time.monotonic() - t0 < 15
    deadline = time.monotonic() + 5
    while any(_alive(w) for w in workers) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not any(_alive(w) for w in workers)
    # the store is intact: a rerun loads (and so checks) every chunk, reuses
    # them all and says so before it computes anything
    done = len(list(store.glob("chunk_*.npz")))
    assert 0 < done < 60 and not list(store.glob("*.tmp*"))
    assert f"{done} of 60 chunks reused" in _first_words_of_a_rerun(store)


def _first_words_of_a_rerun(store):
    """What a rerun of _MAP on ``store`` prints before its first result: the
    store's reading is done by then, and the rest of the map (a minute on a
    slow machine, tested to completion by test_maps' kill-and-resume) is cut."""
    proc = _spawn([sys.executable, "-m", "gearsun", *_MAP, "--store", str(store), "--workers", "2"])
    try:
        # text mode splits at the progress bar's carriage returns as at newlines
        lines = []
        for line in proc.stderr:
            lines.append(line)
            if "chunks reused" in line or "Traceback" in line:
                break
        return "".join(lines)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate(timeout=30)  # reaps it and closes both pipes


# A stop that cannot finish, injected two ways: the pool's clean-up blocks
# forever, or a non-daemon thread never ends, which the interpreter's exit
# would wait for (under heavy load the signal tests above were seen to hang
# after Ctrl-C, where was not found).
_STUCK = {
    "cleanup": (
        "import threading, gearsun.sweep as sw\nsw._stop_pool = lambda pool: threading.Event().wait()\n"
    ),
    "exit": "import threading\nthreading.Thread(target=threading.Event().wait, name='stuck').start()\n",
}


@pytest.mark.parametrize("where", sorted(_STUCK))
def test_an_interrupted_command_ends_even_if_its_stop_hangs(where, tmp_path):
    store = tmp_path / "store"
    store.mkdir()
    script = tmp_path / "stuck.py"
    script.write_text(
        _STUCK[where] + "import sys\nfrom gearsun.cli import entry\n"
        f"sys.argv = ['gearsun', *{list(_MAP)!r}, '--store', {str(store)!r}, '--quiet', '--workers', '2']\n"
        "entry()\n"
    )
    proc, workers = _start_map(store, [sys.executable, str(script)])
    t0 = time.monotonic()
    os.killpg(proc.pid, signal.SIGINT)
    try:
        _, err = proc.communicate(timeout=20)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        raise AssertionError("the command hung after Ctrl-C") from None
    assert proc.returncode == 130 and "Traceback" not in err and "interrupted" in err
    # the blocked clean-up is cut short by the grace period; the stuck
    # thread does not delay the exit at all
    assert ("still stopping" in err) == (where == "cleanup")
    assert time.monotonic() - t0 < (15 if where == "cleanup" else 5)
    deadline = time.monotonic() + 5
    while any(_alive(w) for w in workers) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not any(_alive(w) for w in workers)


def test_workers_die_with_a_killed_parent(tmp_path):
    store = tmp_path / "store"
    store.mkdir()
    proc, workers = _start_map(store)
    os.kill(proc.pid, signal.SIGKILL)
    proc.communicate(timeout=10)
    deadline = time.monotonic() + 5
    while any(_alive(w) for w in workers) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not any(_alive(w) for w in workers)


# -- failures are not success; workers one rule --------------------------------


@pytest.mark.parametrize(
    "args",
    [
        ["bifurcation", "--omega", "0.5:0.6:3", "--rtol", "1"],
        ["bifurcation", "--parameter", "h", "--values=-0.1:0.1:3"],
        ["basins", "--rtol", "1", "--x0", "0:1:2", "--v0", "0:1:2"],
        ["multistability", "--rtol", "1", "--omega", "0.4:0.5:2", "--fe", "0.1:0.2:2"],
        ["multistability", "--axes", "omega,h", "--x", "0.4:0.5:2", "--y=-0.1:0.1:2"],
        ["regimes", "--record", "100000000", "--rpm", "1000:2000:2", "--torque", "5:10:2"],
        ["regimes", "--rtol", "1", "--rpm", "1000:2000:2", "--torque", "5:10:2"],
    ],
)
def test_inputs_workers_would_reject_are_refused_before_the_pool(args, capsys):
    assert main(args) == 2
    assert "error" in capsys.readouterr().err


def test_bad_initial_states_are_refused():
    with pytest.raises(InputError, match="NaN"):
        multistability(Backlash.deadzone(), [0.5], [0.1], initial_conditions=[[np.nan, 0.0]], progress=False)


def _boom(*args):
    raise RuntimeError("injected")


@pytest.mark.parametrize(
    ("module", "fn", "args"),
    [
        ("gearsun.analysis.bifurcation", "_bifurcation_chunk", ["bifurcation", "--omega", "0.5:0.6:3"]),
        ("gearsun.coexistence.attractors", "_end_records", ["basins", "--x0", "0:1:2", "--v0", "0:1:2"]),
        (
            "gearsun.coexistence.attractors",
            "_count_chunk",
            ["multistability", "--omega", "0.4:0.5:2", "--fe", "0.1:0.2:2"],
        ),
        ("gearsun.regimes", "_regime_chunk", ["regimes", "--rpm", "1000:2000:2", "--torque", "5:10:2"]),
    ],
)
def test_failed_chunks_exit_1_with_their_rows(module, fn, args, monkeypatch, capsys):
    # the pool's workers are forked from this process, so they see the patch
    monkeypatch.setattr(importlib.import_module(module), fn, _boom)
    assert main([*args, "--workers", "1", "--quiet", "--json"]) == 1
    err = capsys.readouterr().err
    assert "chunk(s) failed" in err and "chunk 0 (" in err and "injected" in err


def test_workers_rule():
    assert resolve_workers("auto") >= 1 and resolve_workers(None) == resolve_workers("auto")
    assert resolve_workers(100000, chunks=4) == 4
    for bad in (0, -1, "x", 1.5):
        with pytest.raises(InputError):
            resolve_workers(bad)
    with pytest.raises(InputError, match="workers"):
        basins(ModelParams.paper(), Backlash.deadzone(), [0.0], [0.0], workers=-1, progress=False)


@pytest.mark.parametrize("value", ["0", "-1", "many"])
def test_cli_workers_below_one_exit_2(value):
    for cmd in (["regimes"], ["basins"], ["multistability"], ["bifurcation"], ["map"]):
        res = _cli(*cmd, f"--workers={value}")
        assert res.returncode == 2 and "Traceback" not in res.stderr and "--workers" in res.stderr


def test_huge_worker_counts_are_capped_at_the_chunks(capsys):
    args = ["regimes", "--rpm", "1000:2000:2", "--torque", "5:10:2", "--transient", "5"]
    t0 = time.monotonic()
    assert main([*args, "--record", "5", "--average", "5", "--workers", "100000", "--quiet", "--json"]) == 0
    assert time.monotonic() - t0 < 60


# -- continuation ------------------------------------------------------------


def test_continuation_overlay_for_every_parameter(tmp_path, capsys):
    plot = tmp_path / "c.png"
    args = ["continuation", "--parameter", "f_e", "--bounds", "0.05:0.08", "--omega", "0.5"]
    assert main([*args, "--overlay", "4", "--plot", str(plot), "--quiet", "--doublings", "0"]) == 0
    assert plot.stat().st_size > 10000


def test_continuation_json_multipliers_are_complex_and_the_branch_ends_on_its_bound(capsys):
    assert main(["continuation", "--bounds", "0.40:0.56", "--quiet", "--json", "--doublings", "0"]) == 0
    data = json.loads(capsys.readouterr().out)
    br = data["branches"][0]
    assert br["stop"] == "parameter bound" and br["range"][1] == pytest.approx(0.56, abs=1e-12)
    kinds = {p["kind"]: p["multipliers"][0] for p in br["special"]}
    assert kinds["fold"][0] == pytest.approx(1.0, abs=1e-6)
    assert kinds["period-doubling"][0] == pytest.approx(-1.0, abs=1e-6)


@pytest.mark.parametrize("a1", [685.0, 6980.0])
def test_log_model_bubbles_close_as_bubbles(a1):
    from gearsun import continuation

    b = continuation(Backlash.log(a1), parameter="omega", bounds=(0.40, 0.56), start=0.40, switch_doublings=1)
    assert len(b.children) == 1  # the bubble is switched onto once
    child = b.children[0]
    assert child.stop == "rejoined the branch of half the period"
    assert not child.points("fold")
    assert "a bubble closes" in child.special[-1].note
    for br in b.walk():  # no point both a fold and a period doubling
        folds = [p.value for p in br.points("fold")]
        assert all(abs(f - p.value) > 1e-6 for f in folds for p in br.points("period-doubling"))


def test_continuation_stops_on_the_bound_not_past_it():
    from gearsun import continuation

    b = continuation(Backlash.deadzone(), bounds=(0.40, 0.50), start=0.40, switch_doublings=0)
    assert b.stop == "parameter bound" and b.values.max() == pytest.approx(0.50, abs=1e-12)


# -- gear files ----------------------------------------------------------------


@pytest.mark.parametrize(
    ("content", "words"),
    [
        (bytes(range(256)) * 4, "not UTF-8"),
        (b"[gear]\nz1 = " + b"[" * 3000 + b"]" * 3000 + b"\n", "too deeply"),
        (b"gear = 5\n", "must be a table"),
        (b"[gear]\nmodule = 1e300\n", "out of range"),
        (b"[gear]\nz1 = true\n", "whole number"),
        (b"[gear]\nz1 = 14\n[stiffnes]\na = 1\n", "stiffnes"),
        (b"[gear]\nz1 = 14\n" + b"#" * (2 << 20) + b"\n", "bytes"),
    ],
)
def test_gear_files_are_refused_with_one_line(content, words, tmp_path):
    from gearsun.params import GearPair

    path = tmp_path / "gear.toml"
    path.write_bytes(content)
    with pytest.raises(InputError, match=words):
        GearPair.from_toml(path)
    res = _cli("params", "--toml", str(path))
    assert res.returncode == 2 and "Traceback" not in res.stderr and words in res.stderr


# -- saved branches --------------------------------------------------------------


@pytest.fixture(scope="module")
def saved_branch(tmp_path_factory):
    from gearsun import continuation

    b = continuation(Backlash.deadzone(), bounds=(0.40, 0.44), start=0.40, switch_doublings=0)
    d = tmp_path_factory.mktemp("branch")
    return b, b.save(d / "b.npz"), b.save(d / "b.json")


def test_branch_round_trip(saved_branch):
    from gearsun.orbits import Branch

    b, npz, js = saved_branch
    for path in (npz, js):
        back = Branch.load(path)
        np.testing.assert_array_equal(back.values, b.values)
        np.testing.assert_array_equal(back.multipliers, b.multipliers)


def _bad_files(npz, js, tmp):
    data = npz.read_bytes()
    (tmp / "trunc.npz").write_bytes(data[: len(data) // 2])
    (tmp / "empty.npz").write_bytes(b"")
    np.save(tmp / "arr.npy", np.zeros(3))
    (tmp / "arr.npy").rename(tmp / "renamed.npz")
    (tmp / "bad.json").write_text("{not json")
    (tmp / "nokey.json").write_text(json.dumps({"parameter": "omega"}))
    (tmp / "list.json").write_text("[1, 2]")
    d = json.loads(js.read_text())
    d["states"] = d["states"][:-1]
    (tmp / "lengths.json").write_text(json.dumps(d))
    return ["trunc.npz", "empty.npz", "renamed.npz", "bad.json", "nokey.json", "list.json", "lengths.json"]


def test_bad_branch_files_are_input_errors_naming_the_file(saved_branch, tmp_path):
    from gearsun.orbits import Branch

    _, npz, js = saved_branch
    for name in _bad_files(npz, js, tmp_path):
        with pytest.raises(InputError, match=name.split(".")[0]):
            Branch.load(tmp_path / name)


_BOMB = """
import resource, sys, zipfile
import numpy as np
resource.setrlimit(resource.RLIMIT_AS, (3 * 2**30, resource.RLIM_INFINITY))
from gearsun import InputError
from gearsun.orbits import Branch
path = sys.argv[1]
try:
    Branch.load(path)
except InputError as exc:
    print("refused:", exc)
"""


def test_an_archive_declaring_gigabytes_is_refused_before_reading(tmp_path):
    import io
    import zipfile

    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_STORED) as z:
        meta = io.BytesIO()
        np.save(meta, np.array(json.dumps({"kind": "branch", "branch": {}})))
        z.writestr("_meta.npy", meta.getvalue())
        z.writestr("x.npy", b"\0" * 64)
    data = bytearray(buf.getvalue())
    # the central directory's uncompressed size of x.npy: 4 GiB declared
    at = data.rindex(b"PK\x01\x02")
    data[at + 24 : at + 28] = (0xFFFFFFF0).to_bytes(4, "little")
    path = tmp_path / "bomb.npz"
    path.write_bytes(bytes(data))
    res = subprocess.run(
        [sys.executable, "-c", _BOMB, str(path)], capture_output=True, text=True, timeout=60, cwd=tmp_path
    )
    assert res.returncode == 0 and "refused:" in res.stdout and "GiB" in res.stdout, res.stderr


# -- continuation and shooting input ---------------------------------------------


def test_continuation_in_h_from_zero_uses_a_one_sided_difference():
    from gearsun import continuation

    base = ModelParams.paper().replace(omega=0.5)
    b = continuation(
        Backlash.deadzone(),
        parameter="h",
        bounds=(0.0, 0.1),
        start=0.0,
        base=base,
        switch_doublings=0,
        max_points=6,
    )
    assert b.values[0] == 0.0 and len(b) >= 2


@pytest.mark.parametrize(
    "kwargs",
    [
        {"tol": float("nan")},
        {"tol": 0.0},
        {"tol": -1.0},
        {"tol": 1e6},
        {"transient": float("nan")},
        {"transient": 1e30},
        {"transient": -5},
        {"bounds": (0.4,)},
        {"bounds": "abc"},
        {"bounds": ("a", "b")},
        {"guess": "abc"},
        {"guess": [1.0]},
        {"backlash": "log"},
        {"direction": -1, "start": 0.40},
        {"direction": True},
    ],
)
def test_continuation_refuses_bad_input(kwargs):
    from gearsun import continuation

    args = {"backlash": Backlash.deadzone(), "bounds": (0.40, 0.56), "start": 0.40, **kwargs}
    with pytest.raises(InputError):
        continuation(**args)


@pytest.mark.parametrize("kwargs", [{"max_iter": -1}, {"tol": 1e6}, {"transient": -5}, {"guess": "ab"}])
def test_periodic_orbit_refuses_bad_input(kwargs):
    from gearsun import periodic_orbit

    with pytest.raises(InputError):
        periodic_orbit(ModelParams.paper().replace(omega=0.5), Backlash.deadzone(), **kwargs)


def test_a_period_two_search_on_a_t_periodic_orbit_reports_period_one():
    from gearsun import periodic_orbit

    params = ModelParams.paper().replace(omega=0.5)
    one = periodic_orbit(params, Backlash.deadzone())
    two = periodic_orbit(params, Backlash.deadzone(), period=2)
    assert (one.period, two.period, two.settings["period_asked"]) == (1, 1, 2)
    np.testing.assert_allclose(two.state, one.state, atol=1e-8)


def test_cli_continuation_down_starts_at_the_upper_bound_and_takes_negative_values(capsys):
    assert main(["continuation", "--direction", "-1", "--quiet", "--json", "--doublings", "0"]) == 0
    br = json.loads(capsys.readouterr().out)["branches"][0]
    assert len(br["special"]) >= 2 and br["range"] == pytest.approx([0.40, 0.56], abs=1e-12)
    # negative values need no '=' form
    res = _cli(
        "continuation",
        "--parameter",
        "f_av",
        "--bounds",
        "-0.01:0.03",
        "--start",
        "0.02",
        "--omega",
        "0.5",
        "--quiet",
        "--doublings",
        "0",
        "--guess",
        "-0.5,0.1",
    )
    assert "unrecognized" not in res.stderr and "expected one argument" not in res.stderr


# -- the sign rule of a1 belongs to the model -------------------------------------


def test_maps_and_diagrams_over_the_cubics_negative_a1():
    from gearsun.analysis.bifurcation import bifurcation

    cubic = Backlash.cubic()
    m = lyapunov_map(
        cubic,
        [1.0, 1.3],
        [-0.2, -0.1],
        axes=("omega", "a1"),
        transient=20,
        average=20,
        progress=False,
        workers=1,
    )
    assert np.isfinite(m.values).all()
    d = bifurcation(
        cubic, parameter="a1", values=[-0.2, -0.1], transient=20, record=10, progress=False, workers=1
    )
    assert (d.status == 0).all()
    with pytest.raises(InputError, match="log model"):
        bifurcation(Backlash.log(60.0), parameter="a1", values=[-0.2, 60.0], progress=False)


# -- one Solver handle, one caller at a time -----------------------------------------


def test_a_solver_used_from_two_threads_refuses_the_second():
    import threading

    from gearsun._core import Solver, SolverOptions

    options = SolverOptions()
    solver = Solver(ModelParams.paper(), Backlash.log(60.0), options)
    result = []
    worker = threading.Thread(target=lambda: result.append(solver.flow(0.5, 0.0, 1000)[0]))
    worker.start()
    while not solver._lock.locked() and worker.is_alive():
        time.sleep(0.0005)
    # the first call is under way in the worker (the C core released the GIL)
    with pytest.raises(InputError, match="another thread"):
        solver.flow(0.5, 0.0, 1)
    worker.join()
    # the first call's answer is untouched by the refused one
    reference = Solver(ModelParams.paper(), Backlash.log(60.0), options).flow(0.5, 0.0, 1000)[0]
    np.testing.assert_array_equal(result[0], reference)


def test_a_closed_solver_is_an_input_error():
    from gearsun._core import Solver, SolverOptions

    solver = Solver(ModelParams.paper(), Backlash.deadzone(), SolverOptions())
    solver.close()
    solver.close()
    with pytest.raises(InputError, match="closed"):
        solver.flow(0.0, 0.0, 1)


_DOUBLE_FREE = """
from gearsun._gearsun_cffi import ffi, lib
from gearsun import ModelParams, Backlash
from gearsun._core import SolverOptions, _params, _backlash, _options
out = ffi.new("gs_solver_t **")
assert lib.gs_solver_new(_params(ModelParams.paper()), _backlash(Backlash.deadzone()),
                         _options(SolverOptions()), out) == lib.GS_OK
lib.gs_solver_free(out[0])
lib.gs_solver_free(out[0])
lib.gs_solver_free(ffi.cast("gs_solver_t *", 12345))
print("survived")
"""


def test_c_double_free_of_a_handle_is_ignored():
    res = subprocess.run(
        [sys.executable, "-c", _DOUBLE_FREE],
        capture_output=True,
        text=True,
        timeout=60,
        cwd=tempfile.gettempdir(),
    )
    assert res.returncode == 0 and "survived" in res.stdout, res.stderr


# -- summaries, stats and reprs that say what they mean -------------------------------


def test_dead_zone_stats_count_the_closed_forms_and_agree_with_the_kinks():
    from gearsun import simulate

    traj = simulate(ModelParams.paper(), Backlash.deadzone(), periods=300, transient=200)
    s = traj.stats
    assert s["steps"] == 0 and s["closed_form_steps"] > 1000  # no integrator step, but work done
    assert s["kinks"] == traj.kink_times.size  # the recorded window's
    assert s["kinks_with_transient"] > s["kinks"]
    assert "restarts" in s and "reinits" not in s
    quiet = simulate(ModelParams.paper(), Backlash.deadzone(), periods=300, transient=200, kinks=False)
    assert quiet.kink_times.size == 0 and quiet.stats["kinks"] == s["kinks"]


def test_long_series_are_summarised_by_their_range(capsys):
    from gearsun.cli.common import print_text

    print_text({"npsi": [1] * 5 + [101] + [1] * 54})
    assert "min 1, max 101" in capsys.readouterr().out


def test_every_result_has_a_short_repr():
    from gearsun import continuation, lyapunov, simulate

    b = continuation(Backlash.deadzone(), bounds=(0.45, 0.55), start=0.45)
    text = repr(b)
    assert len(text) < 300 and "period=1" in text and "fold" in text and "stop='parameter bound'" in text
    assert len(repr(b.children)) < 300
    t = simulate(ModelParams.paper(), Backlash.deadzone(), periods=100)
    assert len(repr(t)) < 1000 and "<array 6401 float64>" in repr(t)
    assert len(repr(lyapunov(ModelParams.paper(), Backlash.deadzone(), transient=10, average=10))) < 1000


def test_spectrum_json_names_its_peaks_and_the_history_figure_is_announced(tmp_path, capsys):
    plot = tmp_path / "s.png"
    args = ["spectrum", "--transient", "10", "--window", "40", "--peaks", "2", "--plot", str(plot)]
    assert main([*args, "--json", "--history", "5"]) == 0
    out = capsys.readouterr()
    peaks = json.loads(out.out)["peaks"]["deadzone"]
    assert set(peaks[0]) == {"frequency", "amplitude"}
    assert "s-history.png" in out.err and (tmp_path / "s-history.png").exists()


def test_spectrum_result_plots(tmp_path):
    from gearsun import spectrum

    s = spectrum(ModelParams.paper(), Backlash.deadzone(), window=40, transient=10)
    s.plot(tmp_path / "s.png")
    assert (tmp_path / "s.png").stat().st_size > 5000


def test_the_comparison_table_defines_its_marks():
    from gearsun.study.compare import TABLE_MARKS, Comparison

    table = Comparison("deadzone", [], {}).table()
    assert TABLE_MARKS in table and "`*`" in TABLE_MARKS


def test_one_rtol_range_in_help_and_error():
    res = _cli("simulate", "--help")
    assert "[1e-14, 0.01]" in " ".join(res.stdout.split())
    bad = _cli("simulate", "--rtol", "1")
    assert bad.returncode == 2 and "[1e-14, 0.01]" in bad.stderr


def test_hysteresis_is_a_parameter_sweep_not_a_continuation():
    res = _cli("hysteresis", "--help")
    assert "continuation" not in res.stdout and "state carried" in " ".join(res.stdout.split())


# -- first steps -----------------------------------------------------------------


def test_every_subcommand_help_ends_with_examples_that_parse():
    import shlex

    from gearsun.cli import EXAMPLES, build_parser
    from gearsun.cli.common import _join_negative_values

    parser, commands = build_parser()
    assert set(EXAMPLES) == set(commands)
    for name, examples in EXAMPLES.items():
        assert 2 <= len(examples) <= 3
        for example in examples:
            argv = shlex.split(example)
            assert argv[:2] == ["gearsun", name]
            parser.parse_args(_join_negative_values(argv[1:]))  # exits on an argument it does not know
        res = _cli(name, "--help")
        assert res.stdout.rstrip().splitlines()[-1].strip() == examples[-1]


def test_the_parser_and_version_import_neither_scipy_nor_matplotlib():
    code = (
        "import sys; from gearsun.cli import build_parser; build_parser(); import gearsun; "
        "gearsun.__version__; print(sorted(m for m in ('scipy', 'matplotlib', 'pywt') if m in sys.modules))"
    )
    res = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=tempfile.gettempdir()
    )
    assert res.returncode == 0 and res.stdout.strip() == "[]", res.stderr


def test_the_source_tree_shadowing_the_package_says_so(tmp_path):
    import shutil

    # a copy of the source folder without its compiled core, first on the path
    src = Path(__file__).resolve().parents[1] / "gearsun"
    shutil.copytree(src, tmp_path / "gearsun", ignore=shutil.ignore_patterns("*.so", "__pycache__"))
    # as from the repository's root with an ordinary install (an editable
    # install's finder, which would take precedence, is set aside)
    code = (
        "import sys; sys.meta_path = [f for f in sys.meta_path if 'mesonpy' not in repr(f).lower()]; "
        "sys.path.insert(0, ''); import gearsun"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path)
    assert res.returncode == 1 and "source tree" in res.stderr and "another directory" in res.stderr
    assert "ModuleNotFoundError" not in res.stderr


def test_plots_reach_nothing_above_them():
    src = (Path(__file__).resolve().parents[1] / "gearsun" / "plots.py").read_text()
    assert "gearsun.study" not in src and "gearsun.regimes" not in src


# -- the reproduction's estimate of the time left ------------------------------------


def test_the_time_left_is_costed_per_kind_of_step():
    from gearsun.study.reproduce import _Steps

    now = [0.0]
    steps = _Steps(
        [("maps", 100.0, True), ("sections", 10.0, False), ("fig7", 50.0, True), ("probes", 20.0, False)],
        enabled=False,
        clock=lambda: now[0],
    )
    steps.next()  # maps start
    now[0] = 200.0  # the pool's steps run at half the quiet machine's speed
    steps.next()  # sections start: nothing serial measured yet, the pool's speed stands in
    assert steps.remaining() == pytest.approx(2.0 * (10 + 50 + 20))
    now[0] = 215.0  # serial steps at 1.5x their weight
    steps.next()
    assert steps.remaining() == pytest.approx(2.0 * 50 + 1.5 * 20)


def test_a_forked_worker_dies_on_sigterm_under_the_inherited_handler(tmp_path):
    # a pool worker forked from the command line inherits its SIGTERM handler
    # until its start-up resets it; terminated in that window, it must exit
    # quietly (status 143), not raise the parent's clean-up exception
    script = tmp_path / "fork.py"
    script.write_text(
        "import os, signal, sys, time\n"
        "import gearsun.cli as cli\n"
        "cli._HANDLER_PID = os.getpid()\n"
        "signal.signal(signal.SIGTERM, cli._on_sigterm)\n"
        "pid = os.fork()\n"
        "if pid == 0:\n"
        "    time.sleep(30)\n"
        "    os._exit(0)\n"
        "time.sleep(0.3)\n"
        "os.kill(pid, signal.SIGTERM)\n"
        "_, status = os.waitpid(pid, 0)\n"
        "print(os.waitstatus_to_exitcode(status))\n"
    )
    out = subprocess.run(
        [sys.executable, str(script)], capture_output=True, text=True, timeout=60, cwd=tmp_path, check=True
    )
    assert out.stdout.strip() == "143" and "Traceback" not in out.stderr
