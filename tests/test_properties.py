"""Property-based tests: any value of any public argument gives a result, an
InputError or a SolverError, never another exception and never a hang."""

import math
import os
import time

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gearsun import Backlash, InputError, ModelParams, SolverError, lyapunov, lyapunov_map, simulate
from gearsun.cli import main

# Fixed examples in CI (derandomize), random ones on a developer's machine;
# HYPOTHESIS_PROFILE=long for a longer hunt.
settings.register_profile(
    "default", max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile("ci", settings.get_profile("default"), derandomize=True, database=None)
settings.register_profile("long", settings.get_profile("default"), max_examples=2000)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci" if os.environ.get("CI") else "default"))
SECONDS = 30.0  # far above any bounded run here; a hang would exceed it

reals = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 1e-320, 1e-300, 1e-7, 1e-6, 1e6, 1e7, 1e300, -1.0, 3.0]),
    st.floats(min_value=-5.0, max_value=5.0),
)
counts = st.one_of(st.integers(min_value=-3, max_value=4), st.sampled_from([0, 10**10]))
backlashes = st.one_of(
    st.just(("deadzone", ())),
    st.tuples(st.just("cubic"), st.tuples(reals, reals)),
    st.tuples(st.just("modcubic"), st.tuples(reals, reals, reals)),
    st.tuples(st.just("log"), st.tuples(reals)),
    st.just(("linear", ())),
)


def _model(h, alpha, f_av, f_e, omega, backlash):
    name, coefficients = backlash
    return ModelParams(h, alpha, f_av, f_e, omega), getattr(Backlash, name)(*coefficients)


def _bounded(call):
    t0 = time.perf_counter()
    try:
        return call()
    except (InputError, SolverError):
        return None
    finally:
        assert time.perf_counter() - t0 < SECONDS


@given(reals, reals, reals, reals, reals, backlashes, counts, counts, reals, reals, reals)
def test_simulate_any_input(h, alpha, f_av, f_e, omega, backlash, periods, transient, x0, v0, rtol):
    def call():
        p, b = _model(h, alpha, f_av, f_e, omega, backlash)
        traj = simulate(
            p, b, periods=periods, transient=transient, x0=x0, v0=v0, rtol=rtol, samples_per_period=8
        )
        assert np.all(np.isfinite(traj.x)) and np.all(np.isfinite(traj.v))
        if b.model == "deadzone":
            # every recorded kink sits on a boundary of the backlash
            np.testing.assert_allclose(np.abs(traj.kink_x), 1.0, atol=1e-3)
        return traj

    _bounded(call)


@given(
    reals,
    reals,
    reals,
    backlashes,
    counts,
    counts,
    reals,
    st.sampled_from(["benettin", "tangent"]),
    st.booleans(),
)
def test_lyapunov_any_input(f_e, omega, alpha, backlash, transient, average, eps0, method, early_stop):
    def call():
        p, b = _model(0.08984, alpha, 0.02499, f_e, omega, backlash)
        r = lyapunov(
            p, b, transient=transient, average=average, eps0=eps0, method=method, early_stop=early_stop
        )
        assert math.isfinite(r.value)
        return r

    _bounded(call)


@settings(max_examples=20)
@given(st.lists(reals, min_size=1, max_size=3), st.lists(reals, min_size=1, max_size=2), backlashes)
def test_lyapunov_map_any_grid(omega, f_e, backlash):
    def call():
        _, b = _model(0.08984, 0.065, 0.025, 0.1, 1.0, backlash)
        m = lyapunov_map(b, omega, f_e, transient=3, average=3, progress=False, workers=1)
        # a failed point is marked, never a NaN passed off as a result
        assert np.all(np.isfinite(m.values[m.status == 0]))
        return m

    _bounded(call)


@settings(max_examples=25)
@given(
    st.sampled_from(["simulate", "lle"]),
    st.lists(
        st.sampled_from(["--omega", "--fe", "--periods", "--transient", "--rtol", "--x0"]),
        min_size=1,
        max_size=3,
        unique=True,
    ),
    st.lists(
        st.sampled_from(["nan", "inf", "-1", "0", "1e-320", "1e300", "abc", "2", "0.5"]),
        min_size=3,
        max_size=3,
    ),
)
def test_cli_any_value_exits_0_1_or_2(command, options, values):
    argv = [command]
    for opt, val in zip(options, values, strict=False):
        if command == "lle" and opt == "--periods":
            opt = "--average"
        argv.append(f"{opt}={val}")
    if command == "simulate":
        argv += ["--samples", "4", "--periods=2"] if "--periods" not in options else ["--samples", "4"]
    else:
        argv += [] if "--transient" in options else ["--transient", "3"]
        argv += [] if "--periods" in options else ["--average", "3"]
    t0 = time.perf_counter()
    try:
        status = main(argv)
    except SystemExit as exc:  # argparse's own usage errors
        status = exc.code
    assert status in (0, 1, 2)
    assert time.perf_counter() - t0 < SECONDS
