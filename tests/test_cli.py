import json
import subprocess
import sys

import pytest

from gearsun.cli import main


def run(*args):
    return subprocess.run(
        [sys.executable, "-m", "gearsun", *args], capture_output=True, text=True, timeout=300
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
