import json
import subprocess
import sys
import tempfile

import numpy as np
import pytest

from gearsun.cli import main


def run(*args):
    # outside the source tree, so that the installed package (with its compiled core) is imported
    return subprocess.run(
        [sys.executable, "-m", "gearsun", *args],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=tempfile.gettempdir(),
    )


def test_params_json(capsys):
    assert main(["params", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["dimensionless"]["h"] == pytest.approx(0.08984, abs=1e-4)
    assert data["physical"]["z1"] == 14


def test_simulate_writes_files(tmp_path, capsys):
    out, plot = tmp_path / "run.npz", tmp_path / "run.png"
    assert (
        main(
            [
                "simulate",
                "--periods",
                "5",
                "--transient",
                "10",
                "--out",
                str(out),
                "--plot",
                str(plot),
                "--json",
            ]
        )
        == 0
    )
    data = json.loads(capsys.readouterr().out)
    assert data["n_samples"] == 5 * 64 + 1
    assert out.exists() and plot.stat().st_size > 10000


def test_module_entry_point_and_help():
    res = run("--help")
    assert res.returncode == 0 and "simulate" in res.stdout
    for cmd in ("params", "simulate"):
        assert run(cmd, "--help").returncode == 0


@pytest.mark.parametrize(
    "args",
    [
        ["simulate", "--periods", "0"],
        ["simulate", "--omega", "-1"],
        ["simulate", "--omega", "abc"],
        ["simulate", "--model", "spline"],
        ["simulate", "--model", "log", "--a1", "-3"],
        ["simulate", "--model", "deadzone", "--a1", "3"],
        ["simulate", "--rtol", "0"],
        ["params", "--toml", "/nonexistent/gear.toml"],
        ["nosuchcommand"],
    ],
)
def test_bad_input_exits_2_with_one_line(args):
    res = run(*args)
    assert res.returncode == 2
    assert "Traceback" not in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1


def test_solver_failure_exit_1(capsys):
    # an escaping negative-stiffness spring
    code = main(
        [
            "simulate",
            "--model",
            "cubic",
            "--a1",
            "-1",
            "--a2",
            "0",
            "--periods",
            "300",
            "--transient",
            "0",
            "--rtol",
            "1e-6",
        ]
    )
    assert code == 1
    assert "diverged" in capsys.readouterr().err


def test_lle_json(capsys):
    assert (
        main(["lle", "--omega", "0.5", "--transient", "100", "--average", "100", "--spectrum", "--json"]) == 0
    )
    data = json.loads(capsys.readouterr().out)
    assert data["value"] == pytest.approx(-0.0898, abs=2e-3)
    assert sum(data["spectrum"]) == pytest.approx(-2 * data["params"]["h"], abs=1e-6)


def test_lle_dead_zone_modes(capsys):
    args = ["lle", "--omega", "1.8", "--transient", "100", "--average", "100", "--json", "--rtol", "1e-11"]
    values = []
    for mode in ("basis", "flight", "integrate"):
        assert main([*args, "--dead-zone", mode]) == 0
        data = json.loads(capsys.readouterr().out)
        assert data["settings"]["contact_basis"] == (mode == "basis")
        assert data["settings"]["free_flight"] == (mode != "integrate")
        assert (data["stats"]["steps"] == 0) == (mode == "basis")
        values.append(data["value"])
    assert values[0] == pytest.approx(-data["params"]["h"], abs=1e-3)
    np.testing.assert_allclose(values, values[0], atol=1e-6)


def test_map_command(tmp_path, capsys):
    out, plot = tmp_path / "m.npz", tmp_path / "m.png"
    assert (
        main(
            [
                "map",
                "--omega",
                "0.5:1.5:3",
                "--fe",
                "0.1:0.2:2",
                "--transient",
                "20",
                "--average",
                "20",
                "--workers",
                "1",
                "--out",
                str(out),
                "--plot",
                str(plot),
                "--json",
                "--quiet",
            ]
        )
        == 0
    )
    data = json.loads(capsys.readouterr().out)
    assert data["points"] == 6 and data["failed"] == 0
    assert out.exists() and plot.exists()


@pytest.mark.parametrize(
    "args",
    [
        ["lle", "--transient", "-1"],
        ["lle", "--eps0", "0"],
        ["lle", "--method", "wolf"],
        ["map", "--omega", "0:1:3"],
        ["map", "--fe", "0:0.2"],
        ["map", "--omega", "0.5:1:0"],
        ["map", "--omega", "0.5:1:2", "--fe", "0.1", "--workers", "0"],
        [
            "map",
            "--omega",
            "0.5:1:2",
            "--fe",
            "0.1",
            "--scheduler",
            "tcp://127.0.0.1:9",
            "--connect-timeout",
            "1",
        ],
    ],
)
def test_lyapunov_bad_input_exits_2(args):
    res = run(*args)
    assert res.returncode == 2, res.stderr
    assert "Traceback" not in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize(
    "args",
    [
        [
            "bifurcation",
            "--omega",
            "0.5:0.7:2",
            "--transient",
            "50",
            "--record",
            "20",
            "--workers",
            "1",
            "--quiet",
        ],
        [
            "bifurcation",
            "--model",
            "log",
            "--parameter",
            "a1",
            "--values",
            "60:685:2",
            "--at-omega",
            "0.5",
            "--transient",
            "50",
            "--record",
            "20",
            "--workers",
            "1",
            "--quiet",
        ],
        [
            "spectrum",
            "--omega",
            "0.5",
            "--window",
            "30",
            "--transient",
            "10",
            "--with-deadzone",
            "--model",
            "log",
            "--history",
            "5",
        ],
        ["wavelet", "--omega", "0.5", "--window", "20", "--n", "256", "--transient", "10"],
        [
            "poincare",
            "--points",
            "300",
            "--transient",
            "20",
            "--corrdim",
            "--with-deadzone",
            "--model",
            "log",
            "--a1",
            "685",
        ],
    ],
)
def test_analysis_commands(tmp_path, capsys, args):
    out, plot = tmp_path / "r.npz", tmp_path / "r.png"
    assert main([*args, "--out", str(out), "--plot", str(plot), "--json"]) == 0
    json.loads(capsys.readouterr().out)
    assert out.exists() and plot.exists()


@pytest.mark.parametrize(
    "args",
    [
        ["bifurcation", "--omega", "0:1:3"],
        ["bifurcation", "--parameter", "a1"],
        ["spectrum", "--window", "1"],
        ["wavelet", "--wavelet", "db4", "--window", "10", "--n", "256"],
        ["poincare", "--points", "0"],
        ["poincare", "--points", "20", "--corrdim"],
    ],
)
def test_analysis_bad_input_exits_2(args):
    res = run(*args)
    assert res.returncode == 2, res.stderr
    assert "Traceback" not in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1


def test_negative_range_values_and_help_defaults(capsys):
    # "--x0 -2:2:3" was taken for an option; --help shows defaults
    assert (
        main(
            [
                "basins",
                "--omega",
                "0.5",
                "--x0",
                "-2:2:3",
                "--v0",
                "-0.5:0.5:2",
                "--transient",
                "10",
                "--json",
            ]
        )
        == 0
    )
    assert len(json.loads(capsys.readouterr().out)["attractors"]) >= 1  # exit 2 had the range been refused
    with pytest.raises(SystemExit):
        main(["lle", "--help"])
    text = capsys.readouterr().out
    assert "Lyapunov exponents at one point" in text and "default 1e-9" in text


def test_map_writes_only_what_is_asked(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert (
        main(
            [
                "map",
                "--omega",
                "0.5:1.5:3",
                "--fe",
                "0.1",
                "--transient",
                "5",
                "--average",
                "5",
                "--workers",
                "1",
                "--quiet",
                "--json",
            ]
        )
        == 0
    )
    assert list(tmp_path.iterdir()) == []


def test_text_output_shows_the_key_results(capsys):
    assert main(["spectrum", "--transient", "10", "--window", "40", "--peaks", "2"]) == 0
    out = capsys.readouterr().out
    assert "peaks:" in out and "frequency=" in out and "amplitude=" in out
    assert main(["hysteresis", "--values", "0.45:0.55:3", "--transient", "10"]) == 0
    assert "jumps_up:" in capsys.readouterr().out
