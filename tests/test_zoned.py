"""The log model at large a1 in the dead zone's closed forms outside its
bands: where a1 |x -/+ 1| > 40 its f and f' are the dead zone's in double
precision, so a track there is evaluated by the free flight and the contact
basis and integrated only inside the bands |x -/+ 1| <= 40 / a1. Checked
against the same model integrated throughout (``free_flight=False,
contact_basis=False``) and against scipy's DOP853, on trajectories, extrema,
exponents, periodic orbits and a rectangular stiffness; a continuation integrates
it throughout, its special points checked on the zoned flows."""

import numpy as np
import pytest

from gearsun import Backlash, ModelParams, Stiffness, lyapunov, periodic_orbit, reference, simulate

PAPER = ModelParams.paper()
INTEGRATED = {"free_flight": False, "contact_basis": False}
TIGHT = {"rtol": 1e-12, "atol": 1e-14}


@pytest.mark.parametrize("a1", [685.0, 6980.0])
def test_only_the_bands_are_integrated(a1):
    b = Backlash.log(a1)
    zoned = simulate(PAPER, b, periods=20)
    plain = simulate(PAPER, b, periods=20, **INTEGRATED)
    assert zoned.stats["closed_form_steps"] > 0 and plain.stats["closed_form_steps"] == 0
    assert zoned.stats["steps"] < 0.6 * plain.stats["steps"]
    # a band's edge is no kink of the model
    assert zoned.kink_times.size == 0 and zoned.stats["kinks"] == 0
    # smaller a1 (wider bands) is integrated throughout
    assert simulate(PAPER, Backlash.log(60.0), periods=5).stats["closed_form_steps"] == 0


@pytest.mark.parametrize("a1", [685.0, 6980.0])
@pytest.mark.parametrize(("omega", "periods"), [(0.5, 20), (1.05, 6), (1.8, 20)])
def test_trajectories_match_the_integrated_model_and_scipy(a1, omega, periods):
    b, p = Backlash.log(a1), PAPER.replace(omega=omega)
    zoned = simulate(p, b, periods=periods, samples_per_period=16, **TIGHT)
    plain = simulate(p, b, periods=periods, samples_per_period=16, **TIGHT, **INTEGRATED)
    assert np.max(np.abs(zoned.x - plain.x)) < 1e-9 and np.max(np.abs(zoned.v - plain.v)) < 1e-9
    # the extrema (the bifurcation diagram's points) in the closed forms and in the bands alike
    assert zoned.extrema_x.size == plain.extrema_x.size > 0
    np.testing.assert_allclose(zoned.extrema_x, plain.extrema_x, atol=1e-9)
    np.testing.assert_allclose(zoned.extrema_t, plain.extrema_t, atol=1e-7)
    _, ref = reference.integrate(p, b, (0.0, 0.0), 0.0, zoned.t[-1], t_eval=zoned.t)
    assert np.max(np.abs(zoned.x - ref[0])) < 1e-7


@pytest.mark.parametrize("a1", [685.0, 6980.0])
@pytest.mark.parametrize("omega", [0.5, 1.8])
def test_exponents_match_the_integrated_model(a1, omega):
    b, p = Backlash.log(a1), PAPER.replace(omega=omega)
    opts = {"transient": 200, "average": 300, "method": "tangent", "spectrum": True, **TIGHT}
    zoned = lyapunov(p, b, **opts)
    plain = lyapunov(p, b, **opts, **INTEGRATED)
    assert zoned.stats["closed_form_steps"] > 0
    assert zoned.value < 0 and zoned.value == pytest.approx(plain.value, abs=1e-7)
    assert sum(zoned.spectrum) == pytest.approx(-2 * p.h, abs=1e-9)
    # the early stop finds the same orbit and its Floquet exponent
    early = lyapunov(p, b, method="tangent", early_stop=True)
    early_plain = lyapunov(p, b, method="tangent", early_stop=True, **INTEGRATED)
    assert early.orbit_period == early_plain.orbit_period >= 1
    assert early.value == pytest.approx(early_plain.value, abs=1e-7)
    # the paper's two trajectories: one integrated pair in the bands (apart,
    # their own band errors would be a tenth of their distance), each in its
    # closed form while both are outside them
    ben = lyapunov(p, b, transient=200, average=300, **TIGHT)
    ben_plain = lyapunov(p, b, transient=200, average=300, **TIGHT, **INTEGRATED)
    assert ben.stats["closed_form_steps"] > 0 and ben.value == pytest.approx(ben_plain.value, abs=1e-7)
    default = lyapunov(p, b, transient=200, average=300)
    assert default.value == pytest.approx(ben_plain.value, abs=2e-5)


def test_a_periodic_orbits_monodromy_against_scipys_flow():
    b, p = Backlash.log(685.0), PAPER.replace(omega=0.5)
    orb = periodic_orbit(p, b)
    end = reference.integrate(p, b, tuple(orb.state), 0.0, p.period)[0]
    np.testing.assert_allclose(end, orb.state, atol=1e-8)
    # the monodromy by central differences of scipy's flow (DOP853, rtol 1e-12)
    d = 1e-5
    columns = []
    for e in np.eye(2):
        plus = reference.integrate(p, b, tuple(orb.state + d * e), 0.0, p.period)[0]
        minus = reference.integrate(p, b, tuple(orb.state - d * e), 0.0, p.period)[0]
        columns.append((plus - minus) / (2 * d))
    np.testing.assert_allclose(orb.monodromy, np.column_stack(columns), atol=1e-6)


def test_a_rectangular_stiffness_in_the_bands_and_the_closed_forms():
    b = Backlash.log(6980.0)
    p = PAPER.replace(omega=0.8, stiffness=Stiffness.rectangular(1.6, 1.75, 0.3))
    zoned = simulate(p, b, periods=10, samples_per_period=16, **TIGHT)
    assert zoned.stats["closed_form_steps"] > 0 and zoned.stats["switches"] > 0
    _, ref = reference.integrate(p, b, (0.0, 0.0), 0.0, zoned.t[-1], t_eval=zoned.t)
    assert np.max(np.abs(zoned.x - ref[0])) < 1e-7


def test_a_long_transient_is_bounded_per_period_not_in_all():
    # 300 periods of transient at omega = 0.35: about 101,000 steps in all, over
    # max_steps (100,000), which bounds the work between two outputs
    from gearsun import GearPair

    gear = GearPair.paper()
    p = gear.dimensionless().replace(stiffness=gear.iso_stiffness(), omega=0.35)
    b = Backlash.log(685.0)
    orb = periodic_orbit(p, b, transient=300)
    end = reference.integrate(p, b, tuple(orb.state), 0.0, p.period * orb.period)[0]
    np.testing.assert_allclose(end, orb.state, atol=1e-7)


def test_a_continuation_integrates_the_log_model_throughout_and_its_points_are_the_zoned_flows():
    # a continuation's flows change the parameter at nearly every call, and
    # the closed forms' contact basis would be built again for each one
    from gearsun import _core, continuation
    from gearsun.orbits.shooting import StroboscopicMap, multipliers, solver_options

    b = Backlash.log(685.0)
    assert not solver_options(1e-10, 1e-12, continued=b).contact_basis
    assert solver_options(1e-10, 1e-12, continued=Backlash.deadzone()).contact_basis
    assert solver_options(1e-10, 1e-12).contact_basis  # one orbit at one parameter point
    run = continuation(b, bounds=(0.44, 0.54), start=0.44)
    assert {"fold", "period-doubling"} <= {s.kind for s in run.special}
    # each special point is one of the zoned flows too: a multiplier at +1 or -1
    zoned = _core.SolverOptions(rtol=1e-10, atol=1e-12)
    with StroboscopicMap(PAPER, b, "omega", 1, zoned) as fmap:
        for s in run.special:
            end, jac = fmap(s.state, s.value)
            np.testing.assert_allclose(end, s.state, atol=1e-9)  # measured 4e-11
            mu = multipliers(jac)
            target = 1.0 if s.kind == "fold" else -1.0
            assert np.min(np.abs(mu - target)) < 1e-7, (s.kind, s.value, mu)  # measured 6e-9
