"""The benchmarks' hand-written yardstick integrates what gearsun does: its
three variants (the paper's two trajectories apart or sharing one step
sequence, and the tangent method) against closed forms and gearsun."""

import importlib.util
import sys
from pathlib import Path

import pytest

from gearsun import Backlash, ModelParams, lyapunov

BENCH = Path(__file__).parent.parent / "benchmarks"


@pytest.fixture(scope="module")
def peers(tmp_path_factory):
    sys.path.insert(0, str(BENCH))
    try:
        spec = importlib.util.spec_from_file_location("bench_peers", BENCH / "bench_peers.py")
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
    finally:
        sys.path.remove(str(BENCH))
    return mod, mod.yardstick(tmp_path_factory.mktemp("yard") / "libdopri5.so")


def test_every_variant_gives_the_linear_oscillators_exponent(peers):
    # the linear model away from its parametric tongues: a complex pair of
    # multipliers, both exponents -h
    mod, lib = peers
    p = ModelParams.paper().replace(omega=0.7, f_e=0.1)
    for variant in ("apart", "shared", "tangent"):
        r = mod.run_yardstick(lib, Backlash.linear(), p, variant)
        assert r["value"] == pytest.approx(-p.h, abs=2e-4), variant


@pytest.mark.parametrize("omega", [0.5, 1.8])
def test_the_shared_yardstick_agrees_with_gearsun_on_a_periodic_point(peers, omega):
    mod, lib = peers
    p = ModelParams.paper().replace(omega=omega, f_e=0.1)
    b = Backlash.log(685.0)
    g = lyapunov(p, b, transient=mod.TRANSIENT, average=mod.AVERAGE, rtol=mod.RTOL, atol=mod.ATOL)
    shared = mod.run_yardstick(lib, b, p, "shared")
    tangent = mod.run_yardstick(lib, b, p, "tangent")
    assert shared["value"] == pytest.approx(g.value, abs=1e-3)
    assert tangent["value"] == pytest.approx(g.value, abs=1e-3)
    # one step sequence for both trajectories: about half the steps of two apart
    apart = mod.run_yardstick(lib, b, p, "apart")
    assert shared["steps_per_period"] < 0.7 * apart["steps_per_period"]


@pytest.mark.parametrize("omega", [0.5, 1.05])
def test_the_kink_locating_yardstick_agrees_with_gearsun_on_the_modified_cubic(peers, omega):
    # both locate |a2 x| = 1 and integrate each branch smoothly: the same
    # exponent at a periodic point to well below the plain yardstick's error,
    # and almost no rejected step where the plain one straddles kinks
    mod, lib = peers
    p = ModelParams.paper().replace(omega=omega, f_e=0.1)
    b = Backlash.modcubic()
    g = lyapunov(p, b, transient=mod.TRANSIENT, average=mod.AVERAGE, rtol=mod.RTOL, atol=mod.ATOL)
    plain = mod.run_yardstick(lib, b, p, "shared")
    for variant in ("kinks", "tangent kinks"):
        r = mod.run_yardstick(lib, b, p, variant)
        assert r["value"] == pytest.approx(g.value, abs=2e-5), variant
        assert r["rejected_per_period"] < 0.25 * plain["rejected_per_period"], variant
