"""The dead zone's contact phases from the Floquet basis against integrated ones."""

import math

import numpy as np
import pytest

from gearsun import Backlash, ModelParams, lyapunov, reference, simulate

PAPER = ModelParams.paper()
DZ = Backlash.deadzone()
TIGHT = {"rtol": 1e-11, "atol": 1e-13}


def _both(p, **kw):
    args = {"periods": 10, "samples_per_period": 32, **TIGHT, **kw}
    return simulate(p, DZ, **args), simulate(p, DZ, contact_basis=False, **args)


@pytest.mark.parametrize("omega", [0.2, 0.5, 1.05, 1.4, 2.0])
def test_matches_integrated_contact(omega):
    a, b = _both(PAPER.replace(omega=omega))
    assert np.max(np.abs(a.x - b.x)) <= 1e-8
    assert np.max(np.abs(a.v - b.v)) <= 1e-8
    np.testing.assert_allclose(a.kink_times, b.kink_times, atol=1e-8)
    np.testing.assert_allclose(a.extrema_x, b.extrema_x, atol=1e-8)
    assert a.stats["steps"] == 0 < b.stats["steps"]


def test_both_flanks_match_scipy():
    p = PAPER.replace(omega=0.6, f_e=0.5)  # back-side impacts (x = -1) too
    traj = simulate(p, DZ, periods=8, samples_per_period=16, **TIGHT)
    assert np.any(traj.kink_x < 0) and np.any(traj.kink_x > 0)
    _, ref = reference.integrate(p, DZ, (0.0, 0.0), 0.0, traj.t[-1], t_eval=traj.t)
    assert np.max(np.abs(traj.x - ref[0])) <= 1e-6
    assert np.max(np.abs(traj.v - ref[1])) <= 1e-6


def test_contact_over_many_periods_with_stiffness_variation():
    # Contact never lost: one contact phase spans all 60 periods, through
    # Phi(T)^m, with a strongly varying mesh stiffness.
    p = PAPER.replace(alpha=0.3, f_av=2.0, omega=0.5)
    a, b = _both(p, periods=60, samples_per_period=8, x0=3.0)
    assert a.kink_times.size == 0
    assert np.max(np.abs(a.x - b.x)) <= 1e-8


def test_parametrically_unstable_contact():
    # Near the principal parametric resonance (omega = 2) with alpha = 0.9 and
    # little damping, Phi(T) has a multiplier outside the unit circle: the
    # contact motion grows until the teeth separate.
    p = PAPER.replace(alpha=0.9, h=0.01, f_av=2.0, f_e=0.0, omega=2.0)
    a, b = _both(p, periods=12, samples_per_period=16, x0=3.01)
    assert np.max(np.abs(a.x - 3.0)) > 0.1
    assert np.max(np.abs(a.x - b.x)) <= 1e-7 * np.max(np.abs(b.x))


@pytest.mark.parametrize("extrema", [True, False])
@pytest.mark.parametrize("depth", [1e-4, 1e-8])
def test_catches_grazing_separation(depth, extrema):
    # alpha = 0, started on the contact steady state z = f_av + A cos(w t - phi)
    # with f_av = A - depth: z dips below 0 by `depth` once per period, between
    # two evaluation points. Every extremum in contact is located and tested,
    # so even a separation of 1e-8 is found, with contact's steps longer than
    # the fixed ones where a bound on |v'| shows that v keeps its sign (extrema
    # recorded) or that x cannot reach the flank (not recorded).
    w, h = 1.0, PAPER.h
    f_e = 0.2
    amp = f_e * w**2 / math.hypot(1 - w**2, 2 * h * w)
    phi = math.atan2(2 * h * w, 1 - w**2)
    p = PAPER.replace(alpha=0.0, f_av=amp - depth, f_e=f_e, omega=w)
    z0, v0 = p.f_av + amp * math.cos(-phi), -amp * w * math.sin(-phi)
    traj = simulate(p, DZ, periods=1, samples_per_period=0, x0=1 + z0, v0=v0, extrema=extrema)
    assert traj.kink_times.size >= 2
    assert np.all(np.abs(np.abs(traj.kink_x) - 1) <= 1e-9)
    t_min = (math.pi + phi) / w
    assert traj.kink_times[0] == pytest.approx(t_min, abs=2 * math.sqrt(2 * depth / (amp * w**2)) + 1e-6)


def _ringing_contact(omega, ring, **kw):
    # alpha = 0, deep in contact (f_av = 3): z = 3 + cos(w t + theta) + a decaying
    # free oscillation of amplitude `ring` at the natural frequency 1. Where the
    # two parts' slopes about cancel, v = z' dips across zero and back: a close
    # pair of extrema, born at one amplitude.
    d = complex(1 - omega**2, 2 * PAPER.h * omega)
    p = PAPER.replace(alpha=0.0, omega=omega, f_e=abs(d) / omega**2, f_av=3.0)
    th = math.atan2(d.imag, d.real)
    x0, v0 = 4.0 + math.cos(th) + ring, omega * math.sin(th)
    return simulate(p, DZ, periods=3, samples_per_period=0, x0=x0, v0=v0, **kw)


@pytest.mark.parametrize("above", [1e-3, 1e-5, 1e-7])
def test_keeps_a_close_pair_of_extrema_within_one_fixed_step(above):
    # The pair is found from the integrated contact (CVODE's root on v, at a
    # tight tolerance): the amplitude where it is born by bisection on the
    # number of extrema, then `above` past it the pair is 0.15 to 0.33 fixed
    # evaluation steps apart. The closed form steps only where the bound on
    # |v'| rules out a pair hiding between the step's ends (with the fixed
    # step alone both extrema were lost at all three, measured).
    omega = 0.3
    dt = 2 * math.pi / omega / 64
    lo, hi = 0.85, 0.95
    n_lo = _ringing_contact(omega, lo, contact_basis=False, **TIGHT).extrema_t.size
    assert _ringing_contact(omega, hi, contact_basis=False, **TIGHT).extrema_t.size == n_lo + 2
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        n = _ringing_contact(omega, mid, contact_basis=False, **TIGHT).extrema_t.size
        lo, hi = (mid, hi) if n == n_lo else (lo, mid)
    ring = hi + above
    b = _ringing_contact(omega, ring, contact_basis=False, **TIGHT)
    a = _ringing_contact(omega, ring, **TIGHT)
    assert b.extrema_t.size == n_lo + 2 and np.min(np.diff(b.extrema_t)) < 0.4 * dt
    assert a.kink_times.size == 0 and a.stats["steps"] == 0
    np.testing.assert_allclose(a.extrema_t, b.extrema_t, atol=1e-8)
    np.testing.assert_allclose(a.extrema_x, b.extrema_x, atol=1e-9)


@pytest.mark.parametrize("omega", [0.5, 0.7, 1.8])
def test_exponents_match_integrated_contact(omega):
    p = PAPER.replace(omega=omega)
    for method in ("benettin", "tangent"):
        kw = {"method": method, "transient": 100, "average": 100, **TIGHT}
        a = lyapunov(p, DZ, **kw)
        b = lyapunov(p, DZ, contact_basis=False, **kw)
        assert a.value == pytest.approx(b.value, abs=1e-7)
        assert a.stats["steps"] == 0
    s = lyapunov(p, DZ, spectrum=True, transient=100, average=100)
    assert sum(s.spectrum) == pytest.approx(-2 * p.h, abs=1e-6)


def test_a_grazing_touch_of_the_flank_is_the_same_on_every_path():
    # A period-4 orbit on the dead zone's grazing curve: its maximum at t = 3.993
    # reaches x = 1 to rounding (crossing speed 8e-15). The contact phase entered
    # there exactly on the flank used to run on below it (the Floquet basis then
    # stopped with "region could not be kept"; an integrated contact started on
    # the flank missed its exit, and the flow went to another state, 0.7298).
    p = PAPER.replace(omega=0.921937829080606, f_e=0.10375000000000001)
    start = {"x0": 0.7145649192589912, "v0": 0.0006765007285562725}
    opts = {"periods": 1, "samples_per_period": 1, "rtol": 1e-10, "atol": 1e-12, **start}
    ends = []
    for free_flight, contact_basis in ((True, True), (True, False), (False, False)):
        tr = simulate(p, DZ, free_flight=free_flight, contact_basis=contact_basis, **opts)
        assert tr.extrema_x.max() == pytest.approx(1.0, abs=1e-9)
        assert tr.kink_times[-1] == pytest.approx(6.247043, abs=1e-5)  # the one real impact
        ends.append((tr.x[-1], tr.v[-1]))
    np.testing.assert_allclose(ends, [ends[2]] * 3, atol=1e-7)


def test_a_start_nudged_off_the_grazing_touch_is_the_same_on_every_path():
    # The same orbit from starts 1-8 ulps and 1e-15 to 3e-6 off: the touch
    # becomes an excursion past the flank a few ulps deep or more (or none).
    # An integrated contact phase started on the flank (its root function
    # zero, inactive until it moves away) missed the exit of an excursion a
    # few ulps deep within its first step, and went to another state (2e-2
    # away, at 8 of the 17 ulp nudges and 4 of the offsets); an excursion at
    # most 1e-12 deep is now a touch, and every path ends in the same state.
    p = PAPER.replace(omega=0.921937829080606, f_e=0.10375000000000001)
    x0, v0 = 0.7145649192589912, 0.0006765007285562725
    opts = {"periods": 1, "samples_per_period": 1, "rtol": 1e-10, "atol": 1e-12, "v0": v0}
    starts = [x0 + k * np.spacing(x0) for k in range(-8, 9)]
    starts += [x0 + sign * c * 10.0**e for e in range(-15, -5) for c in (1, 3) for sign in (1, -1)]
    for start in starts:
        ends = []
        for free_flight, contact_basis in ((True, True), (True, False), (False, False)):
            tr = simulate(p, DZ, free_flight=free_flight, contact_basis=contact_basis, x0=start, **opts)
            ends.append((tr.x[-1], tr.v[-1]))
        np.testing.assert_allclose(ends, [ends[2]] * 3, atol=1e-7, err_msg=f"x0 = {start!r}")


def test_a_flow_starting_on_the_grazing_curve_does_not_crawl(tmp_path):
    # A Newton iterate on the dead zone's period-1 grazing curve (found by
    # the reproduction's curves step): the flow reaches the flank's extremum
    # with v a rounding away from zero, and the close-pair test, which asks
    # whether v has the time to reach zero and come back, halved every step
    # after it down to an ulp: the flow crawled for hours. A pair whose
    # excursion is at most 1e-12 is a touch, and the flow takes milliseconds
    # and ends where the integrated one does. (In a child process, so that
    # a crawl fails the test instead of hanging the suite.)
    import json
    import subprocess
    import sys

    code = """
import json
from gearsun import Backlash, ModelParams
from gearsun._core import Solver, SolverOptions
p = ModelParams.paper().replace(omega=0.48672907799680254, f_e=0.1363709368756392)
out = []
for ff, cb in ((True, True), (True, False), (False, False)):
    opts = SolverOptions(rtol=1e-10, atol=1e-12, free_flight=ff, contact_basis=cb)
    with Solver(p, Backlash.deadzone(), opts) as s:
        end, jac, stats = s.flow(1.0897717929579476, 0.007565024086974755, 1)
    out.append([float(end[0]), float(end[1]), stats["kinks"], bool((abs(jac) < 1e300).all())])
print(json.dumps(out))
"""
    # (run outside the source tree: "-c" puts the working directory first on
    # the path, where the sources without their compiled library would shadow
    # the installed package)
    run = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, cwd=tmp_path
    )
    assert run.returncode == 0, run.stderr
    rows = json.loads(run.stdout)
    assert all(kinks > 0 and finite for _, _, kinks, finite in rows)
    # (the end states only: on the grazing curve the monodromy matrix is
    # singular in the start, a square root of its distance to the graze, so
    # the paths' Jacobians differ by their roundings' share of it, 2e-4)
    ends = [row[:2] for row in rows]
    np.testing.assert_allclose(ends, [ends[2]] * 3, atol=1e-8)
