"""Periodic orbits by shooting and their continuation, against closed forms,
brute-force sweeps and finite differences."""

import json

import numpy as np
import pytest

from gearsun import (
    Backlash,
    Branch,
    ConvergenceError,
    GearPair,
    InputError,
    continuation,
    hysteresis,
    periodic_orbit,
    simulate,
)
from gearsun._core import Solver, SolverOptions
from gearsun.analysis.bifurcation import stroboscopic_period
from gearsun.cli import main

BASE = GearPair.paper().dimensionless()
DZ = Backlash.deadzone()


@pytest.fixture(scope="module")
def hysteresis_branch():
    """The dead zone's period-1 branch over the hysteresis region (no switching)."""
    return continuation(DZ, bounds=(0.40, 0.56), start=0.40, base=BASE, switch_doublings=0)


@pytest.fixture(scope="module")
def doubling_branch():
    """The dead zone from omega 0.6 to 0.9 with the period-doubling branches."""
    return continuation(DZ, bounds=(0.55, 0.90), start=0.6, base=BASE, switch_doublings=2)


def _fd_monodromy(params, backlash, z, periods, eps=1e-6):
    with Solver(params, backlash, SolverOptions(rtol=1e-11, atol=1e-13)) as s:
        cols = [
            (s.flow(*(z + eps * d), periods)[0] - s.flow(*(z - eps * d), periods)[0]) / (2 * eps)
            for d in np.eye(2)
        ]
    return np.column_stack(cols)


def test_shooting_finds_the_attractor_with_liouville_multipliers():
    p = BASE.replace(omega=0.5)
    orbit = periodic_orbit(p, DZ, transient=20)  # Newton from 20 periods after rest
    tr = simulate(p, DZ, periods=1, transient=600, samples_per_period=0)
    np.testing.assert_allclose(orbit.state, tr.poincare[-1], atol=1e-7)
    T = 2 * np.pi / p.omega
    # the flow's divergence is -2h: the multipliers multiply to exp(-2hT)
    assert np.prod(orbit.multipliers).real == pytest.approx(np.exp(-2 * p.h * T), rel=1e-9)
    assert orbit.stable
    np.testing.assert_allclose(orbit.monodromy, _fd_monodromy(p, DZ, orbit.state, 1), atol=1e-6)
    with pytest.raises(InputError, match="guess"):
        periodic_orbit(p, DZ, guess=(np.nan, 0.0))


def test_linear_branch_is_the_closed_form_response():
    base = BASE.replace(alpha=0.0)
    b = continuation(Backlash("linear"), bounds=(0.3, 2.0), start=0.3, base=base)
    assert b.stop == "parameter bound" and not b.special
    w, h = b.values, base.h
    amp = base.f_e * w**2 / np.sqrt((1 - w**2) ** 2 + (2 * h * w) ** 2)
    np.testing.assert_allclose(b.measures["max_x"], base.f_av + amp, atol=1e-9)
    np.testing.assert_allclose(b.measures["peak_to_peak"], 2 * amp, atol=1e-9)
    # multipliers exp((-h +- i sqrt(1 - h^2)) T): both of modulus exp(-hT)
    np.testing.assert_allclose(
        np.abs(b.multipliers), np.repeat(np.exp(-h * 2 * np.pi / w)[:, None], 2, axis=1), rtol=1e-7
    )
    assert b.stable.all()


def test_deadzone_folds_are_the_hysteresis_jumps(hysteresis_branch):
    b = hysteresis_branch
    folds = sorted(p.value for p in b.points("fold"))
    assert len(folds) == 2
    sweep = hysteresis(DZ, np.linspace(0.40, 0.55, 31), base=BASE)
    step = 0.005
    assert abs(folds[1] - sweep.jumps_up[0]) <= step  # 0.532 up
    assert abs(folds[0] - sweep.jumps_down[0]) <= step  # 0.463 down
    for p in b.points("fold"):
        assert np.abs(p.multipliers[0] - 1.0) < 1e-6
    # the unstable middle branch connects the two folds
    i, j = sorted(p.index for p in b.points("fold"))
    middle = slice(i + 1, j)
    assert not b.stable[middle].any()
    assert np.all((b.values[middle] > folds[0]) & (b.values[middle] < folds[1]))
    assert b.stable[: i - 3].any() and b.stable[j + 1 :].all()


def test_period_doublings_agree_with_brute_force_and_finite_differences(doubling_branch):
    b = doubling_branch
    periods = {br.period for br in b.walk()}
    assert {1, 2, 4} <= periods
    pd1 = b.points("period-doubling")[0]
    p2 = next(br for br in b.children if br.period == 2)
    pd2 = p2.points("period-doubling")[0]
    assert pd1.value < 0.7 < pd2.value < 0.8
    # brute force doubles where the continuation says
    for omega, k in ((pd1.value - 0.005, 1), (pd1.value + 0.005, 2), (0.7, 2), (0.8, 4)):
        tr = simulate(BASE.replace(omega=omega), DZ, periods=64, transient=1500, samples_per_period=0)
        assert stroboscopic_period(tr.poincare, tol=1e-5) == k, omega
    # the multiplier at -1, from finite differences of the flow
    for pd, k in ((pd1, 1), (pd2, 2)):
        m = _fd_monodromy(BASE.replace(omega=pd.value), DZ, pd.state, k)
        assert np.min(np.abs(np.linalg.eigvals(m) + 1.0)) < 1e-5

    # the located point is within 1e-8 of the parameter where the multiplier is -1
    def pd_test(omega):
        o = periodic_orbit(BASE.replace(omega=omega), DZ, guess=pd1.state)
        return np.linalg.det(o.monodromy + np.eye(2))

    assert pd_test(pd1.value - 1e-8) * pd_test(pd1.value + 1e-8) < 0


def test_grazing_is_the_orbit_touching_the_kink(hysteresis_branch):
    g = hysteresis_branch.points("grazing")[0]
    tr = simulate(
        BASE.replace(omega=g.value),
        DZ,
        periods=1,
        transient=0,
        x0=g.state[0],
        v0=g.state[1],
        samples_per_period=0,
    )
    # an extremum of x (x' = 0 there) sits on |x| = 1
    assert np.min(np.abs(np.abs(tr.extrema_x) - 1.0)) < 1e-6
    assert "0 -> 2" in g.note

    # located to 1e-8 in omega: the orbits 1e-8 to either side differ in their kink crossings
    def crossings(omega):
        o = periodic_orbit(BASE.replace(omega=omega), DZ, guess=g.state)
        t = simulate(o.params, DZ, periods=1, transient=0, x0=o.state[0], v0=o.state[1], samples_per_period=0)
        return t.kink_times.size

    assert crossings(g.value - 1e-8) != crossings(g.value + 1e-8)


def test_log_folds_converge_to_the_deadzone(hysteresis_branch):
    from gearsun.study.folds import fold_convergence

    ref = sorted(p.value for p in hysteresis_branch.points("fold"))
    # each model's continuation a task on the pool; the dead zone's with its doubled branches
    conv = fold_convergence(BASE, a1_values=(60.0, 685.0, 6980.0), bounds=(0.40, 0.56), workers=2)
    # the doubled branches leave the period-1 folds as they are, to the bit
    assert conv["deadzone"] == ref
    assert conv["branch"].children and sorted(p.value for p in conv["branch"].points("fold")) == ref
    err = []
    for row in conv["log"]:
        assert len(row["folds"]) == 2
        err.append(max(abs(f - r) for f, r in zip(row["folds"], ref, strict=True)))
        assert row["distance"] == err[-1]
    assert [row["a1"] for row in conv["log"]] == [60.0, 685.0, 6980.0]
    assert err[0] > err[1] > err[2]
    assert err[2] < 1e-4


def test_other_parameters_and_stops():
    b = continuation(
        DZ,
        parameter="f_e",
        bounds=(0.02, 0.12),
        start=0.1,
        base=BASE.replace(omega=0.5),
        direction=-1,
        max_points=8,
        progress=True,
    )
    assert b.stop == "most points" and len(b) == 8 and b.values[1] < b.values[0]
    b = continuation(
        Backlash.log(60.0),
        parameter="a1",
        bounds=(60.0, 200.0),
        start=60.0,
        base=BASE.replace(omega=0.5),
        step=1.0,
        max_step=20.0,
    )
    assert b.stop == "parameter bound" and b.values.max() == pytest.approx(200.0, abs=1e-12)  # on the bound
    with pytest.raises(InputError, match="parameter"):
        continuation(DZ, parameter="mu")
    with pytest.raises(InputError, match="outside"):
        continuation(DZ, bounds=(0.4, 0.5), start=0.6)
    with pytest.raises(ConvergenceError):
        periodic_orbit(BASE.replace(omega=1.05), DZ, guess=(5.0, 5.0), max_iter=2)


def test_branch_saves_loads_and_plots(doubling_branch, tmp_path):
    b = doubling_branch
    for name in ("b.npz", "b.json"):
        back = Branch.load(b.save(tmp_path / name))
        assert [br.period for br in back.walk()] == [br.period for br in b.walk()]
        np.testing.assert_array_equal(back.values, b.values)
        np.testing.assert_array_equal(back.multipliers, b.multipliers)
        assert [p.note for p in back.special] == [p.note for p in b.special]
    b.plot(tmp_path / "b.png")
    assert (tmp_path / "b.png").stat().st_size > 20000
    with pytest.raises(InputError, match="measure"):
        b.plot(tmp_path / "c.png", measure="energy")


def test_cli_continuation(tmp_path, capsys):
    assert (
        main(
            [
                "continuation",
                "--bounds",
                "0.45:0.55",
                "--start",
                "0.45",
                "--doublings",
                "0",
                "--json",
                "--out",
                str(tmp_path / "b.npz"),
                "--plot",
                str(tmp_path / "b.png"),
            ]
        )
        == 0
    )
    data = json.loads(capsys.readouterr().out)
    kinds = [p["kind"] for p in data["branches"][0]["special"]]
    assert kinds.count("fold") == 2
    assert Branch.load(tmp_path / "b.npz").points("fold")
    assert main(["continuation", "--bounds", "0.5:0.4"]) == 2
    assert "increasing" in capsys.readouterr().err
    # without --start the branch starts at the lower bound, whatever --omega is
    assert main(["continuation", "--model", "linear", "--bounds", "0.5:0.6", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["branches"][0]["range"][0] == 0.5


def test_both_ways_and_clean_stops():
    p = BASE.replace(omega=0.5)
    b = continuation(
        DZ, parameter="f_e", bounds=(0.05, 0.15), start=0.1, base=p, direction=0, switch_doublings=0
    )
    assert b.values.min() < 0.06 and b.values.max() > 0.14  # through the start, both ways
    assert b.stop == "parameter bound (one way), parameter bound (the other)"
    for s in b.special:  # each special point is the branch point it names
        assert b.values[s.index] == s.value
        np.testing.assert_array_equal(b.states[s.index], s.state)
    # steps that cannot follow the branch end the run cleanly, saying why
    short = continuation(
        DZ,
        bounds=(0.40, 0.56),
        start=0.40,
        base=BASE,
        step=0.5,
        min_step=0.3,
        max_step=0.5,
        switch_doublings=0,
    )
    assert short.stop in ("step-size floor", "failed Newton") and len(short) >= 1
