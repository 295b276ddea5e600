import math

import numpy as np
import pytest

from gearsun import Backlash, InputError, ModelParams, SolverError, Trajectory, lyapunov, reference, simulate

PAPER = ModelParams.paper()


def test_closed_form_steady_state_in_permanent_contact():
    # alpha = 0 and a load large enough that contact is never lost: the dead
    # zone is x'' + 2h x' + x - 1 = f_av + f_e w^2 cos(w t).
    p = PAPER.replace(alpha=0.0, f_av=2.0, f_e=0.1, omega=0.5)
    traj = simulate(p, Backlash.deadzone(), periods=20, transient=200, x0=3.0, rtol=1e-11, atol=1e-13)
    w, h = p.omega, p.h
    amp = p.f_e * w**2 / math.hypot(1 - w**2, 2 * h * w)
    phi = math.atan2(2 * h * w, 1 - w**2)
    exact = 1 + p.f_av + amp * np.cos(w * traj.t - phi)
    assert np.max(np.abs(traj.x - exact)) <= 1e-7
    assert traj.kink_times.size == 0
    assert np.all(traj.x > 1)


def test_matches_scipy_over_ten_periods_at_chaotic_point():
    p = PAPER.replace(omega=1.05, f_e=0.1)
    traj = simulate(p, Backlash.deadzone(), periods=10, samples_per_period=16, rtol=1e-11, atol=1e-13)
    assert traj.kink_times.size > 0
    _, ref = reference.integrate(p, Backlash.deadzone(), (0.0, 0.0), 0.0, traj.t[-1], t_eval=traj.t)
    assert np.max(np.abs(traj.x - ref[0])) <= 1e-6
    assert np.max(np.abs(traj.v - ref[1])) <= 1e-6


@pytest.mark.parametrize("method", ["auto", "adams", "erk", "verner"])
@pytest.mark.parametrize(
    "b",
    [Backlash.cubic(), Backlash.modcubic(), Backlash.log(60.0), Backlash.log(685.0), Backlash.log(6980.0)],
)
def test_smooth_model_matches_scipy(b, method):
    # scipy's DOP853 at rtol 1e-12 as the independent reference for every smooth model
    p = PAPER.replace(omega=0.8)
    traj = simulate(p, b, periods=5, samples_per_period=8, rtol=1e-11, atol=1e-13, method=method)
    _, ref = reference.integrate(p, b, (0.0, 0.0), 0.0, traj.t[-1], t_eval=traj.t, rtol=1e-12, atol=1e-14)
    assert np.max(np.abs(traj.x - ref[0])) <= 1e-6
    assert np.max(np.abs(traj.v - ref[1])) <= 1e-6


def _xddot(p, backlash, t, x, v):
    c = np.cos(p.omega * t)
    return p.f_av + p.f_e * p.omega**2 * c - 2 * p.h * v - (1 + p.alpha * c) * backlash(x)


@pytest.mark.parametrize("omega", [0.5, 1.05, 1.4])
def test_kinks_and_extrema_are_located(omega):
    p = PAPER.replace(omega=omega)
    b = Backlash.deadzone()
    traj = simulate(p, b, periods=40, transient=50)
    assert traj.kink_times.size > 0 and traj.extrema_t.size > 0
    assert np.all(np.abs(np.abs(traj.kink_x) - 1) <= 1e-9)
    assert np.all(np.abs(traj.extrema_v) <= 1e-9)
    acc = _xddot(p, b, traj.extrema_t, traj.extrema_x, traj.extrema_v)
    assert np.all(acc[traj.extrema_is_max] < 0)
    assert np.all(acc[~traj.extrema_is_max] > 0)
    start = 50 * p.period
    assert traj.kink_times.min() >= start and traj.extrema_t.min() >= start
    # maxima and minima alternate
    assert np.all(np.diff(traj.extrema_is_max.astype(int)) != 0)


def test_sample_times_and_poincare():
    p = PAPER.replace(omega=0.5)
    traj = simulate(p, Backlash.deadzone(), periods=7, samples_per_period=10, transient=3)
    dt = p.period / 10
    k = np.arange(30, 101)
    np.testing.assert_array_equal(traj.t, k * dt)
    assert traj.t[-1] == pytest.approx(10 * p.period, rel=1e-15)
    np.testing.assert_allclose(traj.poincare[:, 0], traj.x[::10][:7], rtol=0, atol=0)
    assert traj.final_state == (traj.x[-1], traj.v[-1])


def test_poincare_phase():
    p = PAPER.replace(omega=0.5)
    traj = simulate(p, Backlash.deadzone(), periods=4, samples_per_period=4, poincare_phase=0.5)
    np.testing.assert_allclose(traj.poincare[:, 0], traj.x[2::4], rtol=1e-12, atol=1e-12)


def test_one_periodic_orbit_repeats():
    traj = simulate(
        PAPER.replace(omega=0.5), Backlash.deadzone(), periods=20, transient=300, samples_per_period=0
    )
    assert np.ptp(traj.poincare[:, 0]) < 1e-8
    assert traj.t.size == 0


def test_every_model_runs():
    for b in (Backlash.cubic(), Backlash.log(6980.0), Backlash.linear()):
        traj = simulate(PAPER, b, periods=3)
        assert np.all(np.isfinite(traj.x)) and traj.kink_times.size == 0
    # the modified cubic's kinks |a2 x| = 1 are root-located like the dead zone's
    b = Backlash.modcubic()
    traj = simulate(PAPER, b, periods=3)
    assert traj.kink_times.size > 0
    np.testing.assert_allclose(np.abs(b.a2 * traj.kink_x), 1.0, atol=1e-9)


@pytest.mark.parametrize("method", ["bdf", "erk", "verner"])
def test_other_integrators_match_scipy(method):
    p = PAPER.replace(omega=1.05)
    traj = simulate(
        p, Backlash.deadzone(), periods=10, samples_per_period=16, rtol=1e-11, atol=1e-13, method=method
    )
    _, ref = reference.integrate(p, Backlash.deadzone(), (0.0, 0.0), 0.0, traj.t[-1], t_eval=traj.t)
    assert np.max(np.abs(traj.x - ref[0])) <= 1e-6
    assert np.all(np.abs(np.abs(traj.kink_x) - 1) <= 1e-9)


def test_erk_failure_names_the_arkode_flag():
    with pytest.raises(SolverError) as info:
        # One output per period: a whole period needs far more than 10 steps
        # whatever the SUNDIALS version's step-size controller.
        simulate(PAPER, Backlash.log(60.0), periods=50, samples_per_period=1, max_steps=10, method="erk")
    assert info.value.flag == "ARK_TOO_MUCH_WORK"


@pytest.mark.parametrize("backlash", [Backlash.cubic(), Backlash.log(60.0)])
def test_erk_rejects_few_step_attempts_on_every_sundials_build(backlash):
    # ERKStep's step-size control is SUNDIALS 6.x's on every build: with 7's
    # own defaults (an I controller, no error bias, no kept-step band) these
    # points take 8.3-9.6 evaluations a step (a third of the attempts
    # rejected), with 6.x's about 6.5 (6 a step attempt, few rejected)
    p = PAPER.replace(omega=1.05, f_e=0.1)
    r = lyapunov(p, backlash, transient=20, average=30, solver="erk", rtol=1e-8, atol=1e-10)
    assert r.stats["rhs_evals"] / r.stats["steps"] < 7.5


@pytest.mark.parametrize("omega", [0.5, 1.05, 1.8])
def test_verner_pair_takes_fewer_steps_and_lands_nearer_on_every_sundials_build(omega):
    # Verner's 7(6) pair is not first-same-as-last, but its last c is 1:
    # ERKStep before SUNDIALS 7 then started each step from the last stage's
    # f, and the pair took 2-3 times Dormand-Prince's steps and landed about
    # 100 times further from a tight run. At the same tolerance it takes
    # fewer than half the steps and lands nearer.
    p = PAPER.replace(omega=omega, f_e=0.1)
    b = Backlash.cubic()
    kw = {"periods": 20, "samples_per_period": 1, "extrema": False, "kinks": False}
    tight = simulate(p, b, method="erk", rtol=1e-13, atol=1e-15, **kw)
    err, steps = {}, {}
    for method in ("erk", "verner"):
        tr = simulate(p, b, method=method, rtol=1e-8, atol=1e-10, **kw)
        err[method] = max(np.max(np.abs(tr.x - tight.x)), np.max(np.abs(tr.v - tight.v)))
        steps[method] = tr.stats["steps"]
    assert steps["verner"] < 0.5 * steps["erk"]
    assert err["verner"] < err["erk"]


@pytest.mark.parametrize(
    ("backlash", "free_flight"),
    [
        (Backlash.cubic(), True),
        (Backlash.modcubic(), True),
        (Backlash.log(60.0), True),
        (Backlash.log(685.0), True),
        (Backlash.log(685.0), False),
    ],
)
def test_auto_is_the_integrator_resolved_method_names(backlash, free_flight):
    # Python's account of "auto" (which the study's report and the flags'
    # names rely on) is the C library's choice: the same bits, and not those
    # of the other explicit pair
    from gearsun._core import resolved_method

    p = PAPER.replace(omega=1.05, f_e=0.1)
    kw = {"transient": 10, "average": 20, "rtol": 1e-8, "atol": 1e-10, "free_flight": free_flight}
    named = resolved_method("auto", backlash, free_flight=free_flight)
    assert named in ("erk", "verner")
    auto = lyapunov(p, backlash, solver="auto", **kw)
    same = lyapunov(p, backlash, solver=named, **kw)
    other = lyapunov(p, backlash, solver="erk" if named == "verner" else "verner", **kw)
    assert auto.value == same.value and auto.stats == same.stats
    assert auto.stats["steps"] != other.stats["steps"]


@pytest.mark.parametrize(
    "backlash, options, method, exponent_method",
    [
        (Backlash.deadzone(), {}, "adams", "adams"),
        (Backlash.cubic(), {}, "erk", "verner"),
        (Backlash.modcubic(), {}, "erk", "verner"),  # its kinks' states from landed steps
        (Backlash.log(60.0), {}, "erk", "verner"),
        (Backlash.log(685.0), {}, "erk", "erk"),  # zoned: integrated band by band
        (Backlash.log(685.0), {"free_flight": False}, "erk", "verner"),
        (Backlash.log(685.0), {"contact_basis": False}, "erk", "verner"),
        (Backlash.cubic(), {"method": "bdf"}, "bdf", "bdf"),
        (Backlash.deadzone(), {"method": "verner"}, "verner", "verner"),
    ],
)
def test_a_handle_names_the_integrators_auto_resolved_to(backlash, options, method, exponent_method):
    # The library's own account of "auto", read back from the handle
    from gearsun._core import Solver, SolverOptions, resolved_method

    opts = SolverOptions(**options)
    with Solver(PAPER, backlash, opts) as s:
        assert (s.method, s.exponent_method) == (method, exponent_method)
    assert resolved_method(opts.method, backlash, opts.free_flight, opts.contact_basis) == exponent_method


@pytest.mark.parametrize("backlash", [Backlash.cubic(), Backlash.log(60.0), Backlash.log(685.0)])
def test_a_tracks_step_control_is_its_own_whatever_ran_before(backlash):
    # The continuation's flows keep ERKStep's kept-step band (Newton differences
    # them in the parameters); the exponents' tracks do not. Each start sets its
    # own, so neither result depends on what the solver ran before: the early
    # stop's Floquet matrix is integrated on the flows' track.
    from gearsun._core import Solver, SolverOptions
    from gearsun.lyapunov import lyapunov_settings

    p, opts = PAPER.replace(omega=0.5, f_e=0.1), SolverOptions(method="erk", rtol=1e-8, atol=1e-10)
    early = lyapunov_settings(100, 100, method="tangent", early_stop=True)
    plain = lyapunov_settings(0, 50, method="tangent")
    with Solver(p, backlash, opts) as s:
        alone = [s.lyapunov(early, 0), s.lyapunov(plain, 0)]
    with Solver(p, backlash, opts) as s:
        flow_alone = s.flow(0.3, 0.0, 50)
    with Solver(p, backlash, opts) as s:
        s.flow(0.3, 0.0, 50)
        after_flow = [s.lyapunov(early, 0), s.lyapunov(plain, 0)]
        flow_after = s.flow(0.3, 0.0, 50)
    for a, b in zip(alone, after_flow, strict=True):
        np.testing.assert_equal([a["lambda1"], a["lambda2"]], [b["lambda1"], b["lambda2"]])  # NaN: no second
        assert a["stats"] == b["stats"]
    assert alone[0]["orbit_period"] == 1
    np.testing.assert_array_equal(flow_after[0], flow_alone[0])
    np.testing.assert_array_equal(flow_after[1], flow_alone[1])
    assert flow_after[2] == flow_alone[2]
    # the exponents' lean control costs fewer right-hand sides than the band over the
    # same 50 periods from rest where the whole period is integrated (log a1 = 685
    # integrates only inside its bands, a few steps after each restart: there both
    # cost about as much)
    with Solver(p, backlash, opts) as s:
        work_flow = s.flow(0.0, 0.0, 50)[2]["rhs_evals"]
        work_lyap = s.lyapunov(plain, 0)["stats"]["rhs_evals"]
    if backlash.a1 < 500:
        assert work_lyap < 0.95 * work_flow


def test_bdf_agrees_with_adams():
    a = simulate(PAPER.replace(omega=0.5), Backlash.deadzone(), periods=5, rtol=1e-10, atol=1e-12)
    b = simulate(
        PAPER.replace(omega=0.5), Backlash.deadzone(), periods=5, rtol=1e-10, atol=1e-12, method="bdf"
    )
    assert np.max(np.abs(a.x - b.x)) < 1e-6


def test_many_events_grow_the_buffers():
    # high-frequency forcing with many extrema per period exceeds the first buffer guess
    traj = simulate(PAPER.replace(omega=0.05, f_e=0.0), Backlash.linear(), periods=2, x0=5.0)
    assert traj.extrema_t.size > 16


def test_save_load_roundtrip(tmp_path):
    traj = simulate(PAPER, Backlash.log(685.0), periods=3)
    path = traj.save(tmp_path / "run.npz")
    back = Trajectory.load(path)
    assert back.params == traj.params and back.backlash == traj.backlash
    np.testing.assert_array_equal(back.x, traj.x)
    np.testing.assert_array_equal(back.extrema_is_max, traj.extrema_is_max)
    assert back.settings == traj.settings


def test_plot_renders(tmp_path):
    traj = simulate(PAPER, Backlash.deadzone(), periods=5)
    traj.plot(tmp_path / "run.png")
    assert (tmp_path / "run.png").stat().st_size > 10000


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"periods": 0}, "periods"),
        ({"periods": 2.5}, "periods"),
        ({"transient": -1}, "transient"),
        ({"samples_per_period": -4}, "samples_per_period"),
        ({"x0": float("nan")}, "x0"),
        ({"v0": float("inf")}, "v0"),
        ({"rtol": 0.0}, "rtol"),
        ({"atol": -1.0}, "atol"),
        ({"method": "rk4"}, "method"),
        ({"poincare_phase": 1.0}, "poincare_phase"),
    ],
)
def test_bad_input(kwargs, name):
    args = {"periods": 2, **kwargs}
    with pytest.raises(InputError, match=name):
        simulate(PAPER, Backlash.deadzone(), **args)


def test_solver_failure_is_reported():
    with pytest.raises(SolverError) as info:
        simulate(PAPER, Backlash.deadzone(), periods=50, max_steps=10)
    assert info.value.flag == "CV_TOO_MUCH_WORK"
    assert info.value.time > 0


def test_divergence_is_reported():
    # a negative-stiffness linear spring escapes to infinity
    with pytest.raises(SolverError, match="diverged"):
        simulate(PAPER.replace(f_av=1.0), Backlash.cubic(a1=-1.0, a2=0.0), periods=500, rtol=1e-6)


@pytest.mark.parametrize("omega", [0.5, 1.05, 1.4])
def test_closed_form_free_flight_matches_integrated_flight(omega):
    p = PAPER.replace(omega=omega)
    a = simulate(p, Backlash.deadzone(), periods=10, samples_per_period=16, rtol=1e-11, atol=1e-13)
    b = simulate(
        p, Backlash.deadzone(), periods=10, samples_per_period=16, rtol=1e-11, atol=1e-13, free_flight=False
    )
    assert np.max(np.abs(a.x - b.x)) <= 1e-7
    np.testing.assert_allclose(a.kink_times, b.kink_times, atol=1e-7)
    np.testing.assert_allclose(a.extrema_t, b.extrema_t, atol=1e-6)
    assert a.stats["steps"] < b.stats["steps"]


@pytest.mark.parametrize("extrema", [True, False])
@pytest.mark.parametrize("depth", [1e-4, 1e-8])
def test_free_flight_catches_grazing_contact(depth, extrema):
    # No load, no stiffness variation, started on the free-flight steady state
    # x = A sin(w t - phi) with A = 1 + depth: x only grazes the flank, by
    # `depth`, once per period. Every extremum of the flight is located and
    # tested, so even a penetration of 1e-8 is found, with the flight's steps
    # longer than the fixed ones wherever a bound on |v'| shows that v keeps
    # its sign (extrema recorded) or that x cannot reach a flank (not recorded).
    p = PAPER.replace(f_av=0.0, alpha=0.0, omega=1.0)
    w, k = p.omega, 2 * p.h
    f_e = (1 + depth) * math.hypot(w, k) / w
    b = f_e * w**2
    P, Q = k * b / (w**2 + k**2), w * b / (w**2 + k**2)
    traj = simulate(
        p.replace(f_e=f_e),
        Backlash.deadzone(),
        periods=1,
        samples_per_period=0,
        x0=-Q / w,
        v0=P,
        extrema=extrema,
    )
    assert traj.kink_times.size >= 2
    assert np.all(np.abs(np.abs(traj.kink_x) - 1) <= 1e-9)
    t_max = (math.atan2(Q, P) + math.pi / 2) / w  # v = P cos + Q sin turns negative: the peak
    assert traj.kink_times[0] == pytest.approx(t_max, abs=2 * math.sqrt(2 * depth) / w + 1e-6)


@pytest.mark.parametrize("omega", [0.5, 1.0, 1.5, 2.0])
@pytest.mark.parametrize("ratio", [0.9, 0.99, 0.995, 0.999, 0.9999, 0.999999])
def test_the_flights_long_steps_keep_a_close_pair_of_extrema(omega, ratio):
    # Started on its steady state, the flight's v = a_k + A w cos(w t - psi)
    # with a_k = ratio A w dips below zero once a period: x has a maximum and
    # a minimum 2 acos(ratio) / w apart (9 fixed evaluation steps down to 0.03
    # of one here). The flight steps past the fixed step only within |v| / M
    # of where v is known, M a bound on |v'|; with a bound four times too small
    # the steps cross such pairs, and both extrema are lost (measured). A pair
    # within one fixed step is kept because a step whose ends leave v the time
    # to reach zero and come back is halved (with the fixed step alone, 8 of
    # the 12 closest pairs were lost, measured).
    A, k = 0.15, 2 * PAPER.h
    a_k = ratio * A * omega
    b = A * omega * math.hypot(omega, k)  # f_e omega^2: v's oscillation has amplitude A omega
    P, Q = k * b / (omega**2 + k**2), omega * b / (omega**2 + k**2)
    p = PAPER.replace(alpha=0.0, omega=omega, f_e=b / omega**2, f_av=a_k * k)
    traj = simulate(p, Backlash.deadzone(), periods=1, samples_per_period=0, x0=-0.5, v0=a_k + P)
    psi, d, T = math.atan2(Q, P), math.acos(-ratio), 2 * math.pi / omega
    assert traj.kink_times.size == 0
    np.testing.assert_allclose(
        traj.extrema_t, sorted(((psi + s * d) / omega) % T for s in (1, -1)), atol=1e-9
    )


@pytest.mark.parametrize("free_flight", [True, False])
@pytest.mark.parametrize(("x0", "v0"), [(1.0, 0.0), (-1.0, 0.0), (1.0, -0.1), (-1.0, 0.1)])
def test_start_exactly_on_a_kink(x0, v0, free_flight):
    # the region is decided by the velocity, or with v = 0 by the acceleration;
    # a wrong region would leave the gear flying through the flank for ever
    traj = simulate(
        PAPER, Backlash.deadzone(), periods=20, x0=x0, v0=v0, samples_per_period=8, free_flight=free_flight
    )
    assert np.max(np.abs(traj.x)) < 3
    _, ref = reference.integrate(PAPER, Backlash.deadzone(), (x0, v0), 0.0, traj.t[7], t_eval=traj.t[:8])
    assert np.max(np.abs(traj.x[:8] - ref[0])) < 1e-6
