import math

import numpy as np
import pytest

from gearsun import Backlash, InputError, ModelParams, lyapunov, simulate

PAPER = ModelParams.paper()
H = PAPER.h
DZ = Backlash.deadzone()


@pytest.mark.parametrize("omega", [0.5, 1.8])
@pytest.mark.parametrize("method", ["benettin", "tangent"])
@pytest.mark.parametrize("solver", ["adams", "erk"])
def test_periodic_points_give_minus_h(omega, method, solver):
    # complex Floquet multipliers of modulus exp(-h T): both exponents are -h
    r = lyapunov(PAPER.replace(omega=omega), DZ, method=method, solver=solver)
    assert r.value == pytest.approx(-H, abs=1e-3)
    assert r.periods_done == 500 and r.running.size == 300


@pytest.mark.parametrize("omega", [0.5, 1.0, 1.4])
@pytest.mark.parametrize("solver", ["adams", "bdf", "erk"])
def test_spectrum_sums_to_minus_2h(omega, solver):
    r = lyapunov(PAPER.replace(omega=omega), DZ, spectrum=True, solver=solver)
    assert r.settings["method"] == "tangent"
    assert sum(r.spectrum) == pytest.approx(-2 * H, abs=1e-6)
    assert r.spectrum[0] >= r.spectrum[1]


@pytest.mark.parametrize(("omega", "chaotic"), [(1.0, True), (1.4, True), (0.5, False), (1.8, False)])
def test_paper_zones_at_fe_0_1(omega, chaotic):
    r = lyapunov(PAPER.replace(omega=omega, f_e=0.1), DZ)
    if chaotic:
        assert r.value > 0.02
    else:
        assert r.value < 0


@pytest.mark.parametrize("omega", [0.5, 1.0, 1.4, 1.8])
def test_benettin_and_tangent_agree(omega):
    p = PAPER.replace(omega=omega)
    a = lyapunov(p, DZ, method="benettin").value
    b = lyapunov(p, DZ, method="tangent").value
    if a < 0:
        assert a == pytest.approx(b, abs=2e-3)
    else:
        assert b > 0.02 and a > 0.02


@pytest.mark.parametrize("omega", [0.5, 1.8])
def test_early_stop_matches_full_length(omega):
    p = PAPER.replace(omega=omega)
    full = lyapunov(p, DZ, method="tangent")
    early = lyapunov(p, DZ, method="tangent", early_stop=True)
    assert early.orbit_period == 1
    assert early.periods_done < 150
    assert early.value == pytest.approx(full.value, abs=1e-3)
    assert sum(early.spectrum) == pytest.approx(-2 * H, abs=1e-6)


def test_early_stop_leaves_chaos_alone():
    p = PAPER.replace(omega=1.4)
    early = lyapunov(p, DZ, method="tangent", early_stop=True)
    full = lyapunov(p, DZ, method="tangent")
    assert early.orbit_period == 0 and early.periods_done == 500
    assert early.value == full.value


@pytest.mark.parametrize(("omega", "k"), [(0.7, 2), (0.8, 4)])
def test_early_stop_finds_subharmonic_orbits(omega, k):
    # the dead zone is 2T-periodic at omega = 0.7 and 4T-periodic at 0.8 (F_e = 0.1)
    p = PAPER.replace(omega=omega)
    r = lyapunov(p, DZ, early_stop=True, method="tangent")
    assert r.orbit_period == k
    full = lyapunov(p, DZ, method="tangent", transient=300, average=600)
    assert r.value == pytest.approx(full.value, abs=2e-3)
    assert r.value < 0


def _fd_poincare_jacobian(p, b, state, delta=1e-6):
    cols = []
    for e in np.eye(2):
        plus = simulate(
            p,
            b,
            periods=1,
            samples_per_period=0,
            x0=state[0] + delta * e[0],
            v0=state[1] + delta * e[1],
            rtol=1e-11,
            atol=1e-13,
        ).final_state
        minus = simulate(
            p,
            b,
            periods=1,
            samples_per_period=0,
            x0=state[0] - delta * e[0],
            v0=state[1] - delta * e[1],
            rtol=1e-11,
            atol=1e-13,
        ).final_state
        cols.append((np.array(plus) - np.array(minus)) / (2 * delta))
    return np.array(cols).T


# On periodic attractors the two agree tightly; on the chaotic one the finite
# difference Jacobians follow the sampled trajectory while the flow exponent
# follows its own integration, and the two drift apart after ~30 periods, so
# only finite-time statistics are compared there, over enough periods for
# their scatter (~0.025 after 150 periods) to fall below the tolerance.
@pytest.mark.parametrize(("omega", "tol", "n_iter"), [(0.5, 1e-3, 150), (0.7, 1e-3, 150), (1.4, 1e-2, 600)])
def test_stroboscopic_map_exponent_over_T_equals_flow_exponent(omega, tol, n_iter):
    p = PAPER.replace(omega=omega)
    transient = 200
    traj = simulate(p, DZ, periods=n_iter, transient=transient, samples_per_period=0, rtol=1e-11, atol=1e-13)
    q = np.eye(2)
    logs = np.zeros(2)
    for state in traj.poincare:
        q, r = np.linalg.qr(_fd_poincare_jacobian(p, DZ, state) @ q)
        logs += np.log(np.abs(np.diag(r)))
    map_exponents = np.sort(logs / n_iter)[::-1]
    flow = lyapunov(p, DZ, transient=transient, average=n_iter, spectrum=True, rtol=1e-11, atol=1e-13)
    np.testing.assert_allclose(map_exponents / p.period, flow.spectrum, atol=tol)
    assert map_exponents.sum() / p.period == pytest.approx(-2 * H, abs=1e-4)


@pytest.mark.parametrize(
    "backlash", [Backlash.cubic(), Backlash.modcubic(), Backlash.log(685.0), Backlash.linear()]
)
def test_every_model(backlash):
    r = lyapunov(PAPER, backlash, transient=50, average=50, spectrum=True)
    assert math.isfinite(r.value)
    assert sum(r.spectrum) == pytest.approx(-2 * H, abs=1e-6)


def test_linear_model_exponents_are_minus_h():
    # x'' + 2h x' + (1 + alpha cos) x = ...: a damped Mathieu oscillator away from resonance
    r = lyapunov(PAPER.replace(alpha=0.0), Backlash.linear(), transient=20, average=200, spectrum=True)
    np.testing.assert_allclose(r.spectrum, [-H, -H], atol=2e-3)


def test_benettin_against_scipy_reference():
    from gearsun import reference

    p = PAPER.replace(omega=0.5)
    ref = reference.lyapunov_benettin(p, DZ, transient=30, average=30)
    ours = lyapunov(p, DZ, transient=30, average=30, rtol=1e-10, atol=1e-12).value
    assert ours == pytest.approx(ref, abs=1e-4)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"transient": -1}, "transient"),
        ({"average": 0}, "average"),
        ({"eps0": 0.0}, "eps0"),
        ({"eps0": -1e-5}, "eps0"),
        ({"eps0": 5.0}, "eps0"),
        ({"method": "wolf"}, "method"),
        ({"renorm_periods": 0}, "renorm_periods"),
        ({"x0": float("nan")}, "x0"),
        ({"rtol": -1.0}, "rtol"),
    ],
)
def test_bad_input(kwargs, name):
    with pytest.raises(InputError, match=name):
        lyapunov(PAPER, DZ, **kwargs)


@pytest.mark.parametrize("omega", [0.5, 0.7, 1.8])
def test_free_flight_does_not_change_periodic_exponents(omega):
    p = PAPER.replace(omega=omega)
    a = lyapunov(p, DZ, method="tangent", transient=100, average=100)
    b = lyapunov(p, DZ, method="tangent", transient=100, average=100, free_flight=False)
    assert a.value == pytest.approx(b.value, abs=1e-5)
    assert a.stats["steps"] < b.stats["steps"]


@pytest.mark.parametrize("solver", ["adams", "bdf", "erk", "verner"])
@pytest.mark.parametrize(
    "backlash", [DZ, Backlash.cubic(), Backlash.modcubic(), Backlash.log(60.0), Backlash.log(6980.0)]
)
def test_every_model_with_every_integrator(backlash, solver):
    # the modified cubic's unlocated kinks at |x| = 1/a2 are the hard case for an explicit method
    for omega in (0.7, 1.0):
        r = lyapunov(
            PAPER.replace(omega=omega),
            backlash,
            method="tangent",
            solver=solver,
            transient=100,
            average=100,
            rtol=1e-8,
            atol=1e-10,
            early_stop=True,
        )
        assert math.isfinite(r.value) and r.value < 0.3


@pytest.mark.parametrize("solver", ["adams", "erk", "verner"])
@pytest.mark.parametrize(("backlash", "omega"), [(Backlash.log(60.0), 0.5), (Backlash.cubic(), 1.4)])
def test_smooth_benettin_in_one_integrator_against_scipy(backlash, omega, solver):
    # A smooth model's two trajectories share one integrator (and its steps);
    # scipy integrates them apart, period by period, as the paper describes.
    from gearsun import reference

    p = PAPER.replace(omega=omega)
    ref = reference.lyapunov_benettin(p, backlash, transient=20, average=20, rtol=1e-11, atol=1e-13)
    ours = lyapunov(p, backlash, transient=20, average=20, rtol=1e-10, atol=1e-12, solver=solver)
    assert ours.value == pytest.approx(ref, abs=1e-5)
    assert ours.stats["restarts"] == 39  # one restart per renormalisation: one integrator, not two


def test_modified_cubic_kinks_are_located_for_both_trajectories():
    # |a2 x| = 1 is root-located for the reference and the paired partner, so
    # no step straddles a jump of f'; the exponent matches scipy's, which
    # integrates the two trajectories apart through the kinks at rtol 1e-11.
    from gearsun import reference

    b = Backlash.modcubic()
    p = PAPER.replace(omega=0.7)
    ref = reference.lyapunov_benettin(p, b, transient=20, average=20, rtol=1e-11, atol=1e-13)
    ours = lyapunov(p, b, transient=20, average=20, rtol=1e-10, atol=1e-12)
    assert ours.value == pytest.approx(ref, abs=1e-5)
    assert ours.stats["kinks"] > 0
    # the tangent vectors need no error test of their own at the kinks any more:
    # the spectrum keeps its invariant with the state-only weights
    spec = lyapunov(p, b, transient=20, average=20, spectrum=True)
    assert sum(spec.spectrum) == pytest.approx(-2 * H, abs=1e-6)
    assert spec.stats["kinks"] > 0


@pytest.mark.parametrize("omega", [0.5, 1.05, 1.8])
def test_the_exponents_tracks_find_every_kink_the_trajectory_does(omega):
    # The exponents' tracks look for their kinks themselves between ARKODE's
    # steps (a quintic in x, then ARKODE's interpolant); a trajectory finds
    # them by ARKODE's root finding.  The same orbit crosses |a2 x| = 1 as
    # often in both, by either method of the exponents.
    p = PAPER.replace(omega=omega, f_e=0.1)
    b = Backlash.modcubic()
    opts = {"transient": 20, "average": 30, "rtol": 1e-10, "atol": 1e-12}
    benettin = lyapunov(p, b, method="benettin", **opts)
    tangent = lyapunov(p, b, method="tangent", early_stop=False, **opts)
    trajectory = simulate(p, b, periods=50, rtol=1e-10, atol=1e-12, method="erk")
    assert trajectory.stats["kinks"] > 50
    assert benettin.stats["kinks"] == tangent.stats["kinks"] == trajectory.stats["kinks"]


@pytest.mark.parametrize("solver", ["auto", "erk", "verner"])
def test_a_grazing_maximum_past_a_kink_inside_one_step_is_two_kinks(solver):
    # In the fifth period of the transient at omega 1.4, F_e 0.1 the maximum
    # of x passes the modified cubic's kink by 0.0016 and turns back within
    # one of Verner's steps at rtol 1e-8: both ends of the step lie below the
    # kink, and the pair was lost (and with it the Benettin exponent, 2e-4
    # from a tight run's). The extremum between the ends shows the pair.
    p = PAPER.replace(omega=1.4, f_e=0.1)
    b = Backlash.modcubic()
    trajectory = simulate(p, b, periods=6, rtol=1e-12, atol=1e-14, method="erk")
    short = lyapunov(p, b, transient=5, average=1, rtol=1e-8, atol=1e-10, solver=solver)
    assert short.stats["kinks"] == trajectory.stats["kinks"] > 0
    default = lyapunov(p, b, rtol=1e-8, atol=1e-10, solver=solver)
    tight = lyapunov(p, b, rtol=1e-11, atol=1e-13, solver="erk")
    assert default.value == pytest.approx(tight.value, abs=1e-7)


@pytest.mark.parametrize("omega", [0.5, 1.05, 1.8])
def test_a_kinks_state_on_verners_pair_is_the_pairs_own(omega):
    # A kink inside one of Verner's steps starts the next branch from the
    # state there: from ARKODE's interpolant, which misses the pair's
    # solution between its long steps by about 1e-7, the Benettin exponent
    # (a separation of 1e-5) landed 8e-9 to 2.8e-8 from a tight run at rtol
    # 1e-8; from a step of the pair landed on the kink, within 2e-9.
    p = PAPER.replace(omega=omega, f_e=0.1)
    b = Backlash.modcubic()
    ours = lyapunov(p, b, rtol=1e-8, atol=1e-10, solver="verner")
    tight = lyapunov(p, b, rtol=1e-11, atol=1e-13, solver="erk")
    assert ours.stats["kinks"] > 0
    assert ours.value == pytest.approx(tight.value, abs=4e-9)


def test_a_step_through_a_band_and_past_its_far_edge_is_located():
    # At rtol 1e-6 one step of log a1 = 6980 (bands 0.0057 wide) runs from
    # contact through the band and out of its inner edge: the edge it leaves
    # contact by must be placed inside the step, not at its end (where the
    # trajectory is already in the flight and its region would be lost).
    p = PAPER.replace(omega=0.6262589118729796, f_e=0.23286481442574714)
    b = Backlash.log(6980.0)
    coarse = lyapunov(p, b, transient=20, average=30, rtol=1e-6, atol=1e-8, method="benettin")
    fine = lyapunov(p, b, transient=20, average=30, rtol=1e-9, atol=1e-11, method="benettin")
    assert coarse.stats["closed_form_steps"] > 0
    assert coarse.value == pytest.approx(fine.value, abs=2e-3)


def test_a_short_excursion_past_a_band_edge_is_seen():
    # At rtol 1e-6 the partner of log a1 = 6980 leaves its band into contact
    # so slowly that the interpolant sits on the outer edge to rounding, and
    # returns into the band within the next step: the edge's root must leave
    # the state strictly past the edge, or the return goes unseen (found by
    # the reproduction's work-precision step, its 86th random point).
    p = PAPER.replace(omega=1.522070429219713, f_e=0.06682117151290888)
    r = lyapunov(p, Backlash.log(6980.0), rtol=1e-6, atol=1e-8, method="benettin", early_stop=False)
    assert math.isfinite(r.value) and r.value > 0  # chaotic, as at rtol 1e-9
    assert r.stats["closed_form_steps"] > 0


@pytest.mark.parametrize(
    "backlash",
    [
        Backlash.deadzone(),
        Backlash.cubic(),
        Backlash.modcubic(),
        Backlash.log(60.0),
        Backlash.log(685.0),
        Backlash.log(6980.0),
    ],
    ids=lambda b: b.name,
)
@pytest.mark.parametrize("omega", [0.5, 1.8])
def test_periodic_points_at_the_default_tolerance_agree_with_a_tight_run(backlash, omega):
    # every speed lever (the softplus beyond |z| = 40, short vectors, the
    # closed forms) must leave a periodic point's exponent where a run at
    # rtol 1e-11 puts it. The worst measured: log a1 = 6980 at omega = 0.5,
    # 6e-7 on Debian's SUNDIALS 6.4 and 1.6e-5 on 7.5 (the same with and
    # without the softplus lever: 7.5's default integration there), so the
    # bound is 2e-5, twice #21's 1e-5
    p = ModelParams.paper().replace(omega=omega, f_e=0.1)
    default = lyapunov(p, backlash)
    tight = lyapunov(p, backlash, rtol=1e-11, atol=1e-13)
    assert default.value < 0 and tight.value < 0  # periodic: the test is about them
    assert abs(default.value - tight.value) < 2e-5
