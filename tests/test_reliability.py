"""Defects of a fault-injection pass, each kept out by a test that fails without its fix:
hangs on extreme frequencies, the dead zone's region lost at extreme forcing,
unbounded basis memory, garbage tolerances and coefficients."""

import math
import subprocess
import sys
import tempfile
import time

import numpy as np
import pytest
from gearsun._gearsun_cffi import ffi, lib

from gearsun import Backlash, InputError, ModelParams, SolverError, lyapunov, lyapunov_map, simulate

PAPER = ModelParams.paper()
DZ = Backlash.deadzone()
MODES = [{}, {"contact_basis": False}, {"free_flight": False, "contact_basis": False}]


def _c_params(omega):
    return ffi.new("gs_params_t *", {"h": 0.09, "alpha": 0.065, "f_av": 0.025, "f_e": 0.1, "omega": omega})


@pytest.mark.parametrize("omega", [1e-320, 1e-300, 1e-7, 1e7, math.inf])
def test_frequencies_whose_period_is_not_representable_are_refused(omega):
    # 1e-320 made T = 2 pi / omega infinite and gs_simulate spun forever with
    # SIGINT ignored; 1e-300 overflowed a cast of T / 0.1.
    assert lib.gs_params_check(_c_params(omega)) == lib.GS_ERR_PARAMS
    with pytest.raises(InputError, match="omega"):
        ModelParams.paper().replace(omega=omega)
    with pytest.raises(InputError, match="omega"):
        lyapunov_map(DZ, [1.0, omega] if math.isfinite(omega) else [1.0, 1e300], [0.1], progress=False)


def test_cli_refuses_a_tiny_omega_at_once():
    t0 = time.perf_counter()
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "gearsun",
            "simulate",
            "--omega=1e-320",
            "--periods",
            "1",
            "--transient",
            "0",
            "--samples",
            "0",
        ],
        capture_output=True,
        text=True,
        timeout=60,
        cwd=tempfile.gettempdir(),
    )
    assert out.returncode == 2 and "omega" in out.stderr and "Traceback" not in out.stderr
    assert time.perf_counter() - t0 < 30


@pytest.mark.parametrize("mode", MODES)
def test_forcing_beyond_the_root_tolerance_is_an_error_not_a_wrong_answer(mode):
    # F_e = 1e12 at the paper's gear: |v| times the root tolerance in t exceeds
    # the band width, and the kinks were reported at x = -2.2, 86, -525 with
    # max|x|/F_e = 27.5 instead of the linear model's 5.15.
    with pytest.raises(SolverError, match="kink"):
        simulate(PAPER.replace(f_e=1e12), DZ, periods=20, transient=100, **mode)


@pytest.mark.parametrize("mode", MODES)
def test_large_forcing_that_can_be_resolved_matches_the_linear_model(mode):
    # Far outside the backlash the dead zone is the linear model shifted by 1:
    # the relative amplitude agrees with it to the backlash's share.
    p = PAPER.replace(f_e=1e4)
    dz = simulate(p, DZ, periods=5, transient=100, **mode)
    lin = simulate(p, Backlash.linear(), periods=5, transient=100)
    assert np.max(np.abs(dz.x)) / np.max(np.abs(lin.x)) == pytest.approx(1.0, abs=1e-3)


def test_parametrically_unstable_contact_is_not_frozen_in_the_wrong_region():
    # alpha = 3 makes the stiffness negative over part of the period: x grew to
    # 2.3e15 and stayed there in region 0 (the free flight) with rc 0.
    with pytest.raises(SolverError):
        simulate(PAPER.replace(alpha=3.0), DZ, periods=50)
    with pytest.raises(SolverError):
        lyapunov(PAPER.replace(alpha=3.0), DZ, transient=20, average=30)


def test_long_periods_use_a_bounded_contact_basis():
    # The basis allocated ceil(T / 0.1) intervals: omega = 1e-6 took 106 s and
    # 8.9 GB. Now it is capped (longer periods integrate the contact phases),
    # and the step limit stops a period that needs too many steps.
    code = (
        "import resource\n"
        "from gearsun import simulate, Backlash, ModelParams, SolverError\n"
        "p = ModelParams.paper().replace(omega=1e-6)\n"
        "try:\n"
        "    simulate(p, Backlash.deadzone(), periods=1, transient=0, samples_per_period=0)\n"
        "except SolverError as exc:\n"
        "    print('solver error', exc)\n"
        "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)\n"
    )
    t0 = time.perf_counter()
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=tempfile.gettempdir()
    )
    assert out.returncode == 0, out.stderr
    assert "CV_TOO_MUCH_WORK" in out.stdout
    assert int(out.stdout.split()[-1]) < 400 * 1024  # kB: the interpreter and numpy, no basis of GB
    assert time.perf_counter() - t0 < 60
    # A period the basis still covers runs on it.
    traj = simulate(PAPER.replace(omega=1e-3), DZ, periods=1, samples_per_period=0)
    assert traj.stats["steps"] == 0


@pytest.mark.parametrize("rtol", [1e300, 0.5, 1.0])
def test_tolerances_well_below_one(rtol):
    # rtol = 1e300 gave lambda = 8.08 and x = -7e15 with rc 0.
    with pytest.raises(InputError, match="rtol"):
        lyapunov(PAPER, DZ, rtol=rtol)
    with pytest.raises(InputError, match="rtol"):
        simulate(PAPER, Backlash.log(60.0), periods=1, rtol=rtol)
    o = ffi.new("gs_options_t *")
    lib.gs_options_default(o)
    o.rtol = rtol
    assert lib.gs_options_check(o) == lib.GS_ERR_OPTIONS


@pytest.mark.parametrize("a1", [1e-12, 1e-4, 0.0, -1.0])
def test_log_a1_range(a1):
    # For a1 <= 1e-12 the two softplus terms cancelled and f = 0 where the limit is f = x.
    with pytest.raises(InputError, match="a1"):
        Backlash.log(a1)
    b = ffi.new("gs_backlash_t *", {"model": lib.GS_MODEL_LOG, "a1": a1})
    assert lib.gs_backlash_check(b) == lib.GS_ERR_BACKLASH


def test_smallest_log_a1_still_approaches_the_linear_model():
    x = np.linspace(-3, 3, 13)
    np.testing.assert_allclose(Backlash.log(1e-3)(x), x, atol=2e-3)


def _limit_memory():
    import resource

    resource.setrlimit(resource.RLIMIT_AS, (3 * 2**30, resource.RLIM_INFINITY))


def _cli(*args, timeout=120):
    # Under a 3 GiB address-space limit, as on a shared machine or a cluster node.
    return subprocess.run(
        [sys.executable, "-m", "gearsun", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=tempfile.gettempdir(),
        preexec_fn=_limit_memory,
    )


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["simulate", "--periods", "10000000", "--samples", "64"], "GiB"),
        (["map", "--omega", "0.2:2:100000000000", "--fe", "0.1"], "GiB"),
        (["map", "--omega", "0.5:1:3", "--fe", "0.1", "--scheduler", "garbage"], "scheduler"),
        (
            [
                "map",
                "--omega",
                "0.5:1:3",
                "--fe",
                "0.1",
                "--scheduler",
                "tcp://127.0.0.1:1",
                "--connect-timeout",
                "-1",
            ],
            "connect-timeout",
        ),
        (["simulate", "--periods", "2", "--plot", "x.unknownext"], "suffix"),
        (["spectrum", "--peaks", "-1"], "peaks"),
        (["map", "--omega", "0.5:1:0", "--fe", "0.1"], "number of points must be >= 1"),
    ],
)
def test_cli_errors_are_one_line_and_exit_2(args, words):
    t0 = time.perf_counter()
    out = _cli(*args)
    assert out.returncode == 2, out.stderr
    assert "Traceback" not in out.stderr and words in out.stderr
    assert len(out.stderr.strip().splitlines()) <= 3  # argparse adds its usage line
    assert time.perf_counter() - t0 < 60  # refused before computing


@pytest.mark.parametrize("mode", MODES[1:])
def test_impacts_over_a_long_output_interval_are_bounded_by_max_steps(mode):
    # Undamped, the gear bounces between the flanks forever: about 10^4 short
    # contact phases in one output interval of 62,832 time units, each under
    # the integrator's own step limit, which restarts at every kink. max_steps
    # now bounds the work between two outputs, as documented.
    p = PAPER.replace(omega=1e-4, h=0.0, f_e=0.0, f_av=0.0)
    with pytest.raises(SolverError, match="CV_TOO_MUCH_WORK"):
        simulate(p, DZ, periods=1, samples_per_period=1, v0=3.0, **mode)
    # the same work with room for it
    traj = simulate(p, DZ, periods=1, samples_per_period=1, v0=3.0, max_steps=10**7, **mode)
    assert traj.stats["kinks"] > 5000


def test_rtol_below_rounding_is_refused():
    with pytest.raises(InputError, match="rtol"):
        simulate(PAPER, DZ, periods=1, rtol=6.4e-98)
