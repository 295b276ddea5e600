"""Mesh stiffness and transmission error beyond the first harmonic: the
objects and their checks, the paper's model reproduced bit for bit through
the general path, the exact dead zone and a smooth model against scipy's
DOP853 with events, and the profiles carried through every saved result."""

import math
from pathlib import Path

import numpy as np
import pytest

from gearsun import (
    Backlash,
    GearPair,
    ModelParams,
    Stiffness,
    TransmissionError,
    lyapunov,
    lyapunov_map,
    reference,
    simulate,
)
from gearsun.errors import InputError
from gearsun.simulate import Trajectory

PAPER = ModelParams.paper()
DZ = Backlash.deadzone()
#: Two stiffness harmonics and two transmission-error harmonics.
REAL = PAPER.replace(
    stiffness=Stiffness.harmonics([(0.15, 0.0), (0.06, 0.7)]),
    error=TransmissionError.harmonics([(0.1, 0.0), (0.03, -1.2)]),
)


INTEGRATED = {"free_flight": False, "contact_basis": False}
EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def _as_profiles(p):
    """The paper's harmonics written as one-harmonic profiles (the general path)."""
    return p.replace(
        stiffness=Stiffness.harmonics([(p.alpha, 0.0)]), error=TransmissionError.harmonics([(p.f_e, 0.0)])
    )


def test_profiles_are_checked():
    with pytest.raises(InputError, match="positive at every phase"):
        Stiffness.harmonics([(0.6, 0.0), (0.5, math.pi)])
    with pytest.raises(InputError, match="finite"):
        Stiffness.harmonics([(math.nan, 0.0)])
    with pytest.raises(InputError, match="between 1 and 32"):
        TransmissionError.harmonics([(0.01, 0.0)] * 33)
    with pytest.raises(InputError, match="pair"):
        TransmissionError.harmonics([0.1])
    with pytest.raises(InputError, match="must be 0"):
        PAPER.replace(stiffness=Stiffness.harmonics([(0.1, 0.0)]), alpha=0.2)
    with pytest.raises(InputError, match="must be 0"):
        ModelParams(0.1, 0.0, 0.02, 0.1, 1.0, error=TransmissionError.harmonics([(0.1, 0.0)]))
    with pytest.raises(InputError, match="a stiffness is"):
        ModelParams(0.1, 0.0, 0.02, 0.1, 1.0, stiffness={"harmonic": [[0.1, 0.0]]})


def test_profiles_are_carried_by_the_parameters_and_their_dicts():
    p = PAPER.replace(stiffness=Stiffness.harmonics([(0.1, 0.0), (0.02, 1.0)]))
    assert p.alpha == 0.0 and p.f_e == PAPER.f_e
    assert ModelParams(**p.to_dict()) == p
    assert ModelParams(**REAL.to_dict()) == REAL
    # the paper's model keeps the dict (and so the store fingerprints) it had
    assert set(PAPER.to_dict()) == {"h", "alpha", "f_av", "f_e", "omega"}
    # Stiffness.harmonic is the paper's, spelled alpha
    q = PAPER.replace(stiffness=Stiffness.harmonic(0.3))
    assert q.stiffness is None and q.alpha == 0.3
    # k(t) and F(t) as the equation has them
    t = np.linspace(0.0, 10.0, 7)
    w = REAL.omega
    np.testing.assert_allclose(
        REAL.mesh_stiffness(t), 1 + 0.15 * np.cos(w * t) + 0.06 * np.cos(2 * w * t + 0.7), rtol=1e-15
    )
    np.testing.assert_allclose(
        REAL.forcing(t),
        REAL.f_av + 0.1 * w**2 * np.cos(w * t) + 0.03 * (2 * w) ** 2 * np.cos(2 * w * t - 1.2),
        rtol=1e-14,
    )


@pytest.mark.parametrize(
    ("backlash", "options"),
    [
        (DZ, {}),
        (DZ, {"free_flight": False, "contact_basis": False}),
        (Backlash.log(685.0), {}),
        (Backlash.modcubic(), {}),
    ],
)
def test_one_harmonic_profiles_reproduce_the_paper_model_bit_for_bit(backlash, options):
    for p in (PAPER, PAPER.replace(omega=0.5)):
        a = simulate(p, backlash, periods=20, samples_per_period=16, **options)
        b = simulate(_as_profiles(p), backlash, periods=20, samples_per_period=16, **options)
        assert np.array_equal(a.x, b.x) and np.array_equal(a.v, b.v)
        assert np.array_equal(a.kink_times, b.kink_times)


def test_one_harmonic_profiles_give_the_paper_models_exponents_bit_for_bit():
    for method in ("benettin", "tangent"):
        a = lyapunov(PAPER, DZ, transient=50, average=50, method=method)
        b = lyapunov(_as_profiles(PAPER), DZ, transient=50, average=50, method=method)
        assert a.value == b.value and np.array_equal(a.running, b.running)


@pytest.mark.parametrize(("omega", "periods"), [(0.5, 30), (1.05, 8), (1.6, 8)])
def test_dead_zone_with_higher_harmonics_matches_scipy_with_events(omega, periods):
    # 0.5 settles on a periodic orbit, 1.05 is chaotic (a short window), 1.6 impacts on both flanks
    p = REAL.replace(omega=omega)
    traj = simulate(p, DZ, periods=periods, samples_per_period=16, rtol=1e-11, atol=1e-13)
    assert traj.kink_times.size > 0
    _, ref = reference.integrate(p, DZ, (0.0, 0.0), 0.0, traj.t[-1], t_eval=traj.t)
    assert np.max(np.abs(traj.x - ref[0])) <= 1e-6
    assert np.max(np.abs(traj.v - ref[1])) <= 1e-6
    # the closed forms and the contact basis against the integrated dead zone
    plain = simulate(p, DZ, periods=periods, samples_per_period=16, rtol=1e-11, atol=1e-13, **INTEGRATED)
    assert np.max(np.abs(traj.x - plain.x)) <= 1e-6


@pytest.mark.parametrize("backlash", [Backlash.log(60.0), Backlash.cubic(), Backlash.modcubic()])
def test_smooth_models_with_higher_harmonics_match_scipy(backlash):
    p = REAL.replace(omega=0.8)
    traj = simulate(p, backlash, periods=5, samples_per_period=8, rtol=1e-11, atol=1e-13)
    t1 = traj.t[-1]
    _, ref = reference.integrate(p, backlash, (0.0, 0.0), 0.0, t1, t_eval=traj.t, rtol=1e-12, atol=1e-14)
    assert np.max(np.abs(traj.x - ref[0])) <= 1e-6
    assert np.max(np.abs(traj.v - ref[1])) <= 1e-6


def test_the_higher_harmonics_change_the_answer_and_keep_the_exponents_sum():
    # the trace of the Jacobian is still -2h whatever k(t) is
    res = lyapunov(REAL, DZ, transient=100, average=200, method="tangent", spectrum=True)
    assert sum(res.spectrum) == pytest.approx(-2 * REAL.h, abs=1e-6)
    a = simulate(PAPER, DZ, periods=5, samples_per_period=8)
    b = simulate(REAL, DZ, periods=5, samples_per_period=8)
    assert np.max(np.abs(a.x - b.x)) > 1e-2


def test_a_map_and_a_saved_trajectory_carry_the_profiles(tmp_path):
    m = lyapunov_map(DZ, omega=[0.5, 1.05], f_e=[0.0], base=REAL, transient=50, average=50, progress=False)
    for j, w in enumerate((0.5, 1.05)):
        one = lyapunov(REAL.replace(omega=w), DZ, transient=50, average=50)
        assert m.values[0, j] == one.value
    assert m.base == REAL
    traj = simulate(REAL, DZ, periods=2, samples_per_period=8)
    traj.save(tmp_path / "t.npz")
    assert Trajectory.load(tmp_path / "t.npz").params == REAL


@pytest.mark.parametrize("kind", ["harmonics", "rectangular"])
def test_a_periodic_orbit_and_its_monodromy_with_higher_harmonics(kind):
    from gearsun import continuation, periodic_orbit

    p = REAL.replace(omega=0.5)
    if kind == "rectangular":  # the monodromy through the closed-form pieces and their switches
        p = p.replace(stiffness=RECT)
    orb = periodic_orbit(p, DZ)
    # det M = exp(-2 h T) for any k(t): the flow's volume contraction
    assert np.linalg.det(orb.monodromy) == pytest.approx(math.exp(-2 * p.h * p.period), rel=1e-6)
    # the monodromy against finite differences of the stroboscopic map (scipy's flow)
    eps, y0 = 1e-6, np.asarray(orb.state, dtype=float)
    cols = []
    for d in np.eye(2):
        hi, _ = reference.integrate(p, DZ, tuple(y0 + eps * d), 0.0, p.period)
        lo, _ = reference.integrate(p, DZ, tuple(y0 - eps * d), 0.0, p.period)
        cols.append((hi - lo) / (2 * eps))
    np.testing.assert_allclose(orb.monodromy, np.array(cols).T, atol=1e-5)
    # a branch in omega keeps the profiles at every point
    b = continuation(DZ, bounds=(0.5, 0.52), start=0.5, base=p)
    assert b.base.replace(omega=REAL.omega) == p.replace(omega=REAL.omega) and len(b) > 2
    assert b.values[0] == 0.5
    np.testing.assert_allclose(b.states[0], orb.state, atol=1e-7)
    # and its points are orbits of the model with them: det M = exp(-2 h T) at each
    for w, mu in zip(b.values, b.multipliers, strict=True):
        assert np.prod(mu).real == pytest.approx(math.exp(-4 * math.pi * p.h / w), rel=1e-6)


def test_a_gear_file_with_profile_tables(tmp_path, capsys):
    from gearsun.cli import main

    f = tmp_path / "g.toml"
    f.write_text(
        "c0 = 5.03e8\n\n[stiffness]\nharmonics = [[3.27e7, 0.0], [1.2e7, 0.7]]\n\n"
        "[transmission_error]\nharmonics = [[1e-5, 0.0], [3e-6, -1.2]]\n"
    )
    g = GearPair.from_toml(f)
    p = g.dimensionless()
    assert p.alpha == 0.0 and p.f_e == 0.0
    assert p.stiffness.terms == ((3.27e7 / 5.03e8, 0.0), (1.2e7 / 5.03e8, 0.7))
    assert p.error.terms == ((1e-5 / g.L_Z, 0.0), (3e-6 / g.L_Z, -1.2))
    assert GearPair(**g.to_dict()) == g
    assert main(["params", "--toml", str(f), "--json"]) == 0
    import json

    out = json.loads(capsys.readouterr().out)
    assert out["dimensionless"]["stiffness"]["harmonics"][1] == [1.2e7 / 5.03e8, 0.7]
    assert out["physical"]["error_harmonics"] == [[1e-5, 0.0], [3e-6, -1.2]]
    assert main(["params", "--toml", str(f)]) == 0
    assert "stiffness" in capsys.readouterr().out
    bad = tmp_path / "bad.toml"
    bad.write_text("[stiffness]\nharmonics = [[6e8, 0.0]]\n")
    assert main(["params", "--toml", str(bad)]) == 2
    assert "positive at every phase" in capsys.readouterr().err
    bad.write_text("[stiffness]\nshape = 'triangular'\n")
    assert main(["params", "--toml", str(bad)]) == 2
    # the paper's gear file is unchanged
    assert GearPair.from_toml(EXAMPLES / "gear.toml") == GearPair.paper()


RECT = Stiffness.rectangular(1.6, 1.8, phase=0.3)


def test_the_rectangular_stiffness_is_checked_and_has_a_mean_of_one():
    theta = np.linspace(0.0, 2 * math.pi, 200001)[:-1]
    assert np.mean(RECT.at(theta)) == pytest.approx(1.0, abs=1e-5)
    assert RECT.high / RECT.low == pytest.approx(1.8)
    # high over 60 % of the period (contact ratio 1.6), starting at the phase
    assert np.mean(RECT.at(theta) == RECT.high) == pytest.approx(0.6, abs=1e-5)
    assert RECT.at(np.array([0.31]))[0] == RECT.high and RECT.at(np.array([0.29]))[0] == RECT.low
    assert Stiffness.from_dict(RECT.to_dict()) == RECT
    assert ModelParams(**PAPER.replace(stiffness=RECT).to_dict()).stiffness == RECT
    for bad in ((0.9, 1.5), (3.0, 1.5), (1.5, 0.0), (math.nan, 1.5), (1.5, -2.0)):
        with pytest.raises(InputError):
            Stiffness.rectangular(*bad)
    np.testing.assert_allclose(
        RECT.switch_times(1.0, 0.0, 10.0), [0.3, 0.3 + 1.2 * math.pi, 0.3 + 2 * math.pi], rtol=1e-15
    )


def _affine_flow(k, h, f, tau):
    """x'' + 2h x' + k x = f over tau: y -> E (y - y_s) + y_s, y_s = (f / k, 0)."""
    from scipy.linalg import expm

    e = expm(np.array([[0.0, 1.0], [-k, -2 * h]]) * tau)
    ys = np.array([f / k, 0.0])
    return e, ys - e @ ys


def test_the_linear_model_with_a_rectangular_stiffness_against_its_closed_form_floquet_solution():
    from gearsun import periodic_orbit

    lin = Backlash.linear()
    p = PAPER.replace(omega=0.9, f_e=0.0, f_av=0.3, stiffness=RECT)
    T = p.period
    # the period's pieces from t = 0: low until the phase, high for 60 %, low again
    t_on, t_off = RECT.phase / p.omega, (RECT.phase + RECT.width) / p.omega
    m, b = np.eye(2), np.zeros(2)
    for k, tau in ((RECT.low, t_on), (RECT.high, t_off - t_on), (RECT.low, T - t_off)):
        e, c = _affine_flow(k, p.h, p.f_av, tau)
        m, b = e @ m, e @ b + c
    fixed = np.linalg.solve(np.eye(2) - m, b)
    orb = periodic_orbit(p, lin)
    np.testing.assert_allclose(orb.state, fixed, atol=1e-8)
    np.testing.assert_allclose(orb.monodromy, m, atol=1e-8)
    expected = np.sort_complex(np.linalg.eigvals(m))
    np.testing.assert_allclose(np.sort_complex(orb.multipliers), expected, atol=1e-8)
    # every switch a stop: two per period
    traj = simulate(p, lin, periods=10, samples_per_period=8)
    assert traj.stats["switches"] == 20  # (the phase 0.3 puts none at t = 0 or at the end)


@pytest.mark.parametrize(("omega", "periods"), [(0.5, 30), (1.05, 8), (1.6, 8)])
@pytest.mark.parametrize("phase", [0.3, 0.0])
def test_dead_zone_with_a_rectangular_stiffness_matches_scipy_with_events(omega, periods, phase):
    # phase 0 puts a switch at every output time (the stroboscopic points)
    stiffness = Stiffness.rectangular(RECT.contact_ratio, RECT.ratio, phase)
    p = PAPER.replace(
        omega=omega, stiffness=stiffness, error=TransmissionError.harmonics([(0.1, 0.0), (0.03, -1.2)])
    )
    traj = simulate(p, DZ, periods=periods, samples_per_period=16, rtol=1e-11, atol=1e-13)
    assert traj.kink_times.size > 0 and traj.stats["switches"] > 0
    _, ref = reference.integrate(p, DZ, (0.0, 0.0), 0.0, traj.t[-1], t_eval=traj.t)
    assert np.max(np.abs(traj.x - ref[0])) <= 1e-6
    assert np.max(np.abs(traj.v - ref[1])) <= 1e-6
    plain = simulate(p, DZ, periods=periods, samples_per_period=16, rtol=1e-11, atol=1e-13, **INTEGRATED)
    assert np.max(np.abs(traj.x - plain.x)) <= 1e-6
    # and a smooth model with the same stops
    log = Backlash.log(60.0)
    traj = simulate(p, log, periods=4, samples_per_period=8, rtol=1e-11, atol=1e-13)
    _, ref = reference.integrate(p, log, (0.0, 0.0), 0.0, traj.t[-1], t_eval=traj.t)
    assert np.max(np.abs(traj.x - ref[0])) <= 1e-6


def test_exponents_with_a_rectangular_stiffness_keep_their_sum_on_every_path():
    for stiffness in (RECT, GearPair.paper().iso_stiffness()):
        p = PAPER.replace(stiffness=stiffness)
        res = lyapunov(p, DZ, transient=100, average=200, method="tangent", spectrum=True)
        assert sum(res.spectrum) == pytest.approx(-2 * p.h, abs=1e-6)
        # the closed-form pieces and the integrated contact agree (a periodic attractor here)
        ben = lyapunov(p, DZ, transient=100, average=200)
        plain = lyapunov(p, DZ, transient=100, average=200, **INTEGRATED)
        assert ben.value == pytest.approx(plain.value, abs=1e-5)


def test_a_gears_rectangular_stiffness_from_its_geometry(tmp_path):

    # two 20-tooth wheels on a 20 degree rack: (2 sqrt(11^2 - (10 cos 20)^2) - 20 sin 20) / (pi cos 20)
    assert GearPair(z1=20, z2=20, module=1e-3).contact_ratio == pytest.approx(1.5568383, abs=1e-7)
    g = GearPair.paper()
    s = g.iso_stiffness()
    assert s.contact_ratio == pytest.approx(g.contact_ratio) and 1.6 < s.contact_ratio < 1.7
    # the mean is ISO 6336-1's c_gamma_alpha when one pair alone is c'
    f = s.contact_ratio - 1
    mean = g.single_pair_stiffness * ((1 - f) + s.ratio * f)
    assert mean == pytest.approx(g.mesh_stiffness_iso, rel=1e-12)
    f_toml = tmp_path / "g.toml"
    f_toml.write_text('[gear]\nz1 = 14\n\n[stiffness]\nshape = "rectangular"\nphase = 0.5\n')
    p = GearPair.from_toml(f_toml).dimensionless()
    assert p.stiffness == Stiffness.rectangular(s.contact_ratio, s.ratio, 0.5) and p.alpha == 0.0
    with pytest.raises(InputError, match="contact ratio"):
        GearPair(z1=200, z2=200, addendum=3.0).iso_stiffness()


def test_a_table_of_a_sampled_harmonic_profile_is_that_profile():
    theta = np.linspace(0.0, 2 * math.pi, 33, endpoint=False)
    values = 5e8 * (1 + 0.2 * np.cos(theta) + 0.05 * np.cos(2 * theta + 1.0))
    s = Stiffness.table(theta, values)
    terms = np.array(s.terms)
    np.testing.assert_allclose(terms[:2], [[0.2, 0.0], [0.05, 1.0]], atol=1e-12)
    assert np.abs(terms[2:, 0]).max() < 1e-12
    fine = np.linspace(0, 2 * math.pi, 1001)
    np.testing.assert_allclose(s.at(fine), 1 + 0.2 * np.cos(fine) + 0.05 * np.cos(2 * fine + 1.0), atol=1e-12)
    a = simulate(PAPER.replace(stiffness=s), DZ, periods=10, samples_per_period=8)
    b = simulate(
        PAPER.replace(stiffness=Stiffness.harmonics([(0.2, 0.0), (0.05, 1.0)])),
        DZ,
        periods=10,
        samples_per_period=8,
    )
    assert np.max(np.abs(a.x - b.x)) < 1e-8
    assert Stiffness.from_dict(s.to_dict()) == s
    # a closing sample that repeats the first is the same table
    closed = Stiffness.table(np.r_[theta, 2 * math.pi], np.r_[values, values[0]])
    assert closed.terms == s.terms
    with pytest.raises(InputError, match="periodic"):
        Stiffness.table(np.r_[theta, 2 * math.pi], np.r_[values, 1.1 * values[0]])
    with pytest.raises(InputError, match="finite"):
        Stiffness.table(theta, np.r_[values[:-1], math.nan])
    with pytest.raises(InputError, match="positive"):
        Stiffness.table(theta, -values)
    with pytest.raises(InputError, match="increase"):
        Stiffness.table(theta[::-1], values)
    with pytest.raises(InputError, match="one value per phase"):
        Stiffness.table(theta, values[:-1])


def test_every_sweep_carries_the_profiles():
    from gearsun import basins, bifurcation, hysteresis

    p = PAPER.replace(omega=0.5, stiffness=RECT)
    # a bifurcation diagram's maxima are those of the trajectory with the profile
    d = bifurcation(DZ, omega=[0.5], base=p, transient=100, record=20, progress=False, workers=1)
    traj = simulate(p, DZ, transient=100, periods=20, samples_per_period=0)
    maxima = traj.extrema_x[traj.extrema_is_max]
    np.testing.assert_allclose(np.sort(d.maxima[0]), np.sort(maxima), atol=1e-9)
    assert d.base.stiffness == RECT
    h = hysteresis(DZ, values=[0.45, 0.5], base=p, transient=50, record=10)
    assert h.base.stiffness == RECT
    b = basins(p, DZ, x0=[-1.0, 1.5], v0=[0.0], transient=50, record=16, progress=False, workers=1)
    assert b.params == p and len(b.attractors) >= 1


def test_the_contact_ratio_as_an_axis():
    from gearsun import bifurcation

    p = PAPER.replace(stiffness=RECT)
    m = lyapunov_map(
        DZ,
        omega=[0.5, 1.3],
        f_e=[1.3, 1.7],
        axes=("omega", "contact_ratio"),
        base=p,
        transient=50,
        average=50,
        progress=False,
    )
    for i, cr in enumerate((1.3, 1.7)):
        for j, w in enumerate((0.5, 1.3)):
            q = p.replace(omega=w, stiffness=Stiffness.rectangular(cr, RECT.ratio, RECT.phase))
            assert m.values[i, j] == lyapunov(q, DZ, transient=50, average=50).value
    d = bifurcation(
        DZ,
        parameter="contact_ratio",
        values=[1.2, 1.8],
        base=p,
        transient=50,
        record=10,
        progress=False,
        workers=1,
    )
    assert d.values.tolist() == [1.2, 1.8]
    with pytest.raises(InputError, match="rectangular stiffness"):
        lyapunov_map(DZ, omega=[0.5], f_e=[1.5], axes=("omega", "contact_ratio"), progress=False)


def test_a_gear_file_with_a_stiffness_table(tmp_path):
    theta = np.linspace(0.0, 2 * math.pi, 9, endpoint=False)
    values = 5.03e8 * (1 + 0.065 * np.cos(theta))
    f = tmp_path / "g.toml"
    f.write_text(f"[stiffness]\nphases = {theta.tolist()}\nvalues = {values.tolist()}\n")
    p = GearPair.from_toml(f).dimensionless()
    assert p.stiffness.kind == "table" and p.alpha == 0.0
    np.testing.assert_allclose(p.stiffness.terms[0], (0.065, 0.0), atol=1e-12)
    assert GearPair(**GearPair.from_toml(f).to_dict()) == GearPair.from_toml(f)
    f.write_text("[stiffness]\nphases = [0.0, 1.0, 2.0]\nvalues = [1.0, -1.0, 1.0]\n")
    with pytest.raises(InputError, match="positive"):
        GearPair.from_toml(f)


def test_the_stiffness_scale_scales_every_shape_about_its_mean():
    import dataclasses

    theta = np.linspace(0.0, 2 * math.pi, 1000, endpoint=False)
    table = Stiffness.table(theta[::100], 2.0 + np.cos(theta[::100]) + 0.3 * np.sin(2 * theta[::100]))
    for shape in (RECT, Stiffness.harmonics([(0.15, 0.0), (0.06, 0.7)]), table):
        for scale in (0.0, 0.4, -0.7, 1.6):
            scaled = dataclasses.replace(shape, scale=scale)
            np.testing.assert_allclose(scaled.at(theta), 1 + scale * (shape.at(theta) - 1), atol=1e-14)
            assert np.mean(scaled.at(theta)) == pytest.approx(1.0, abs=2e-3)  # the wave's edges
            assert Stiffness.from_dict(scaled.to_dict()) == scaled
            assert ModelParams(**PAPER.replace(stiffness=scaled).to_dict()).stiffness == scaled
        # scale 1 is the shape itself, bit for bit, and its saved form has no scale
        same = dataclasses.replace(shape, scale=1.0)
        assert (same.high, same.low, same.series) == (shape.high, shape.low, shape.terms)
        assert "scale" not in same.to_dict()
    # too large a scale makes the stiffness negative somewhere
    with pytest.raises(InputError, match="positive at every phase"):
        dataclasses.replace(RECT, scale=4.0)
    with pytest.raises(InputError, match="positive at every phase"):
        Stiffness([(0.5, 0.0)], scale=3.0)
    with pytest.raises(InputError, match="scale"):
        Stiffness([(0.5, 0.0)], scale=math.nan)


def test_the_stiffness_scale_as_an_axis():
    import dataclasses

    from gearsun import bifurcation, continuation, periodic_orbit
    from gearsun.params import model_at, parameter_value

    # a one-harmonic profile scaled is the paper's alpha, through the general path bit for bit
    one = PAPER.replace(stiffness=Stiffness.harmonics([(0.2, 0.0)]))
    opts = {"transient": 50, "average": 50, "progress": False}
    scaled = lyapunov_map(
        DZ, omega=[0.5, 1.3], f_e=[0.25, 0.5], axes=("omega", "stiffness_scale"), base=one, **opts
    )
    alpha = lyapunov_map(DZ, omega=[0.5, 1.3], f_e=[0.05, 0.1], axes=("omega", "alpha"), **opts)
    assert scaled.values.tolist() == alpha.values.tolist()
    # beside the contact ratio (either order of the axes) each point is its own profile
    p = PAPER.replace(stiffness=RECT)
    for axes in (("stiffness_scale", "contact_ratio"), ("contact_ratio", "stiffness_scale")):
        xs, ys = ([0.5, 1.5], [1.3, 1.7]) if axes[0] == "stiffness_scale" else ([1.3, 1.7], [0.5, 1.5])
        m = lyapunov_map(DZ, omega=xs, f_e=ys, axes=axes, base=p, workers=2, **opts)
        for i, y in enumerate(ys):
            for j, x in enumerate(xs):
                values = dict(zip(axes, (x, y), strict=True))
                profile = Stiffness.rectangular(values["contact_ratio"], RECT.ratio, RECT.phase)
                q = p.replace(stiffness=dataclasses.replace(profile, scale=values["stiffness_scale"]))
                assert m.values[i, j] == lyapunov(q, DZ, transient=50, average=50).value
    # the figure's title names the profile within the figure's width
    from gearsun import plots

    title = plots.lyapunov_map_figure(m).axes[0].get_title()
    assert "rectangular stiffness" in title and max(map(len, title.splitlines())) <= 60
    d = bifurcation(
        DZ, parameter="stiffness_scale", values=[0.5, 1.5], base=p, transient=50, record=10, progress=False
    )
    assert d.values.tolist() == [0.5, 1.5]
    # the value is absolute: setting it twice is setting it once
    q, _ = model_at(*model_at(p, DZ, "stiffness_scale", 0.5), "stiffness_scale", 0.7)
    assert parameter_value(q, DZ, "stiffness_scale") == 0.7 and q.stiffness.scale == 0.7
    # continued from a scale other than the profile's, the orbits are those of their scales
    br = continuation(
        DZ, parameter="stiffness_scale", bounds=(0.6, 0.8), start=0.7, base=p.replace(omega=0.5), direction=0
    )
    assert br.values.min() == pytest.approx(0.6) and br.values.max() == pytest.approx(0.8)
    for i in (0, len(br) - 1):
        q = p.replace(omega=0.5, stiffness=dataclasses.replace(RECT, scale=float(br.values[i])))
        np.testing.assert_allclose(periodic_orbit(q, DZ, guess=br.states[i]).state, br.states[i], atol=1e-8)
    # without a profile the scale has nothing to scale
    with pytest.raises(InputError, match="alpha"):
        lyapunov_map(DZ, omega=[0.5], f_e=[1.0], axes=("omega", "stiffness_scale"), progress=False)
