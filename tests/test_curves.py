"""Bifurcation curves in two parameters: folds, period doublings and grazings
of the dead zone against one-parameter runs, a Duffing cusp against harmonic
balance, the flow's volume contraction, the CLI."""

import itertools
import json
import math
from functools import partial
from types import SimpleNamespace

import numpy as np
import pytest

from gearsun import Backlash, ModelParams, continuation
from gearsun.cli import main
from gearsun.errors import InputError
from gearsun.orbits.curves import Curve, bifurcation_curve, curve_distance
from gearsun.orbits.curveset import CurveSet, bifurcation_curves, contour_midpoints

DZ = Backlash.deadzone()
WINDOW = ((0.3, 0.8), (0.02, 0.3))


@pytest.fixture(scope="module")
def seeds():
    b = continuation(DZ, bounds=(0.40, 0.60), start=0.40)
    return {(s.kind, round(s.value, 6)): s for s in b.special}


def _at(curve, f_e):
    """omega where the curve's polyline crosses F_e = ``f_e``."""
    p = curve.points
    out = []
    for a, b in itertools.pairwise(p):
        if (a[1] - f_e) * (b[1] - f_e) <= 0 and a[1] != b[1]:
            out.append(a[0] + (f_e - a[1]) * (b[0] - a[0]) / (b[1] - a[1]))
    return np.array(out)


def _one_parameter(kind, f_e, lo=0.40, hi=0.60, backlash=DZ):
    b = continuation(backlash, bounds=(lo, hi), start=lo, base=ModelParams.paper().replace(f_e=f_e))
    return np.array([s.value for s in b.special if s.kind == kind])


def _kink_gaps(curve, kink=1.0, samples=5):
    """At about ``samples`` points along the curve, the gap between the
    orbit's extrema nearest a kink and the kink |x| = ``kink``."""
    from gearsun.simulate import simulate

    gaps = []
    for k in range(0, len(curve), max(1, len(curve) // samples)):
        params = curve.base.replace(omega=curve.points[k, 0], f_e=curve.points[k, 1])
        x0, v0 = curve.states[k]
        tr = simulate(params, curve.backlash, periods=1, samples_per_period=0, x0=x0, v0=v0)
        gaps.append(np.min(np.abs(np.abs(tr.extrema_x) - kink)))
    return np.array(gaps)


def _line_curve(kind, period, points, backlash=DZ):
    n = len(points)
    return Curve(
        kind,
        period,
        ("omega", "f_e"),
        np.asarray(points, dtype=float),
        np.zeros((n, 2)),
        np.ones((n, 2), complex),
        np.zeros(n, int),
        [],
        ["", ""],
        backlash,
        ModelParams.paper(),
    )


def test_the_dead_zones_folds_lie_on_its_fold_curves(seeds):
    for w in (0.531709, 0.463572):
        s = seeds["fold", w]
        c = bifurcation_curve(DZ, "fold", (s.value, 0.1), s.state, window=WINDOW)
        assert np.min(np.abs(_at(c, 0.1) - s.value)) < 1e-6
        # every point's multiplier at +1; the other is det M = exp(-2 h T) in (0, 1)
        mu = c.multipliers
        assert np.min(np.abs(mu - 1.0), axis=1).max() < 1e-8
        period = 2 * np.pi / c.points[:, 0]
        np.testing.assert_allclose(
            np.prod(mu, axis=1).real, np.exp(-2 * ModelParams.paper().h * period), rtol=1e-6
        )
        # a curve point at another F_e is where a one-parameter run there finds its fold
        k = int(np.argmin(np.abs(c.points[:, 1] - 0.12)))
        found = _one_parameter("fold", float(c.points[k, 1]))
        assert np.min(np.abs(found - c.points[k, 0])) < 1e-7


def test_the_upper_fold_curve_ends_where_it_meets_grazing(seeds):
    s = seeds["fold", 0.531709]
    c = bifurcation_curve(DZ, "fold", (s.value, 0.1), s.state, window=WINDOW)
    assert "meets grazing (a nonsmooth codimension-two point)" in c.stop
    (p,) = [p for p in c.special if p["kind"] == "fold-grazing"]
    # there the orbit's extremum is on the kink |x| = 1
    from gearsun.simulate import simulate

    params = ModelParams.paper().replace(omega=p["x"], f_e=p["y"])
    tr = simulate(params, DZ, periods=1, samples_per_period=0, x0=p["state"][0], v0=p["state"][1])
    assert np.min(np.abs(np.abs(tr.extrema_x) - 1.0)) < 1e-4


def test_both_period_doublings_lie_on_one_period_doubling_curve(seeds):
    s = seeds["period-doubling", 0.515991]
    c = bifurcation_curve(DZ, "period-doubling", (s.value, 0.1), s.state, window=WINDOW)
    assert np.min(np.abs(c.multipliers + 1.0), axis=1).max() < 1e-8
    # the other doubling at F_e = 0.1 seeds the same curve
    other = seeds["period-doubling", 0.527154]
    again = bifurcation_curve(DZ, "period-doubling", (other.value, 0.1), other.state, window=WINDOW)
    # (up to the chords' sagitta where the curve turns: two distinct curves would be 0.01 apart here)
    assert curve_distance(c, again) < 2e-3
    k = int(np.argmin(np.abs(c.points[:, 1] - 0.09)))
    found = _one_parameter("period-doubling", float(c.points[k, 1]), 0.45, 0.62)
    assert np.min(np.abs(found - c.points[k, 0])) < 1e-7


def test_where_a_period_doubling_curve_meets_grazing_does_not_depend_on_the_step(seeds):
    # the curve turns at a period-doubling-grazing point (a corner): the
    # default steps cross it, smaller ones end at it, and both put it at the
    # end of the side they leave, where the orbit's gap to the kink closes
    s = seeds["period-doubling", 0.527154]
    found = []
    for step, max_step in ((0.01, 0.02), (0.0025, 0.005)):
        c = bifurcation_curve(
            DZ, "period-doubling", (s.value, 0.1), s.state, window=WINDOW, step=step, max_step=max_step
        )
        found.append(sorted((p["x"], p["y"]) for p in c.special if p["kind"] == "period-doubling-grazing"))
    default, smaller = found
    assert len(default) == len(smaller) == 2
    np.testing.assert_allclose(default, smaller, atol=1e-5)


def test_a_grazing_curve_keeps_an_extremum_on_the_kink(seeds):
    s = seeds["grazing", 0.439963]
    c = bifurcation_curve(DZ, "grazing", (s.value, 0.1), s.state, window=WINDOW)
    assert _kink_gaps(c).max() < 1e-8
    with pytest.raises(InputError):
        bifurcation_curve(Backlash.log(60.0), "grazing", (0.44, 0.1), s.state)


def test_the_modified_cubics_grazing_curve_does_not_depend_on_the_step():
    # the modified cubic's kinks are at |x| = 1/a2, not 1: the curve must keep
    # an extremum there, and steps 4x smaller must trace the same curve
    mc = Backlash.modcubic()
    kink = 1.0 / mc.a2
    (s,) = [s for s in continuation(mc, bounds=(0.3, 0.4), start=0.3).special if s.kind == "grazing"]
    default, smaller = (
        bifurcation_curve(mc, "grazing", (s.value, 0.1), s.state, window=WINDOW, step=step, max_step=2 * step)
        for step in (0.01, 0.0025)
    )
    assert len(smaller) > 3 * len(default)
    # two curves a default step apart would be 1e-2 apart; measured 2.3e-8
    assert curve_distance(default, smaller) < 1e-6
    assert _kink_gaps(default, kink).max() < 1e-8
    # and at another F_e (the curve runs from F_e = 0.04 to 0.10) a
    # one-parameter run finds its grazing on the curve
    k = int(np.argmin(np.abs(default.points[:, 1] - 0.06)))
    w = default.points[k, 0]
    found = _one_parameter("grazing", float(default.points[k, 1]), w - 0.02, w + 0.02, mc)
    assert np.min(np.abs(np.array(found) - w)) < 1e-7


def test_a_duffing_cusp_where_harmonic_balance_puts_it():
    # x'' + 2h x' + x + beta x^3 = F_e omega^2 cos(omega t): the cubic model with
    # a1 = 1, a2 = beta, alpha = F_av = 0. Harmonic balance's cusp, where the two
    # folds of the frequency response merge: omega_c^2 - sqrt(12) h omega_c - 1 = 0
    h, beta = 0.0898, 0.1
    wc = (math.sqrt(12) * h + math.sqrt(12 * h * h + 4)) / 2
    a = 4 * h * wc / (beta * math.sqrt(27 / 16))  # beta A^2 at the cusp
    y = -0.375 * beta * a
    fec = math.sqrt((y * y + 4 * h * h * wc * wc) * a) / wc**2
    base = ModelParams.paper().replace(h=h, alpha=0.0, f_av=0.0, f_e=1.6 * fec)
    model = Backlash.cubic(1.0, beta)
    b = continuation(model, bounds=(0.8, 2.0), start=0.8, base=base, max_step=0.01)
    fold = min((s for s in b.special if s.kind == "fold"), key=lambda s: s.value)
    c = bifurcation_curve(
        model, "fold", (fold.value, base.f_e), fold.state, base=base, window=((0.8, 2.0), (0.0, 1.0))
    )
    (cusp,) = [p for p in c.special if p["kind"] == "cusp"]
    assert cusp["x"] == pytest.approx(wc, rel=2e-3)
    assert cusp["y"] == pytest.approx(fec, rel=1e-2)


def test_the_linear_model_has_no_curves_and_input_is_checked():
    cs = bifurcation_curves(
        Backlash.linear(), window=((0.4, 0.6), (0.05, 0.2)), rows=[0.1], progress=False, workers=1
    )
    assert cs.curves == [] and cs.codim2 == [] and cs.failures == []
    for bad in (
        {"axes": ("omega", "omega")},
        {"window": ((0.6, 0.4), (0.0, 0.1))},
        {"rows": [0.9]},
        {"kinds": ("hopf",)},
        {"axes": ("omega", "a1")},  # the dead zone has no a1
    ):
        with pytest.raises(InputError):
            bifurcation_curves(DZ, **bad, progress=False)


def test_curves_save_load_and_their_distance(tmp_path, seeds):
    s = seeds["fold", 0.463572]
    c = bifurcation_curve(DZ, "fold", (s.value, 0.1), s.state, window=WINDOW)
    again = Curve.load(c.save(tmp_path / "c.json"))
    np.testing.assert_array_equal(again.points, c.points)
    np.testing.assert_array_equal(again.multipliers, c.multipliers)
    assert curve_distance(c, again) < 1e-15  # rounding in the segment projections
    # the smoothing's displacement of the curve: small at large a1, and no larger than the
    # horizontal offset of the folds at F_e = 0.1 at that row (the distance is the nearest one)
    model = Backlash.log(685.0)
    b = continuation(model, bounds=(0.40, 0.60), start=0.40)
    f = min((p for p in b.special if p.kind == "fold"), key=lambda p: p.value)
    log = bifurcation_curve(model, "fold", (f.value, 0.1), f.state, window=WINDOW)
    assert 0 < curve_distance(c, log) < 1e-3
    k = int(np.argmin(np.abs(log.points[:, 1] - 0.1)))
    assert curve_distance(c, log) >= np.min(np.linalg.norm(c.points - log.points[k], axis=1)) - 1e-3
    (tmp_path / "bad.json").write_text("{}")
    with pytest.raises(InputError):
        Curve.load(tmp_path / "bad.json")
    with pytest.raises(InputError, match="not a 'bifurcation-curves'"):
        CurveSet.load(tmp_path / "c.json")  # one curve is not a set


def test_contour_share_of_a_map_whose_zero_contour_is_a_curve():
    w = np.linspace(0.3, 0.8, 51)
    f = np.linspace(0.02, 0.3, 29)
    line = 0.5 * w - 0.1  # lambda changes sign across F_e = 0.5 omega - 0.1
    lam = f[:, None] - line[None, :]
    lmap = SimpleNamespace(values=lam, omega=w, f_e=f, axes=("omega", "f_e"))
    pts = contour_midpoints(lmap)
    assert np.max(np.abs(pts[:, 1] - (0.5 * pts[:, 0] - 0.1))) < 0.011
    on = _line_curve("fold", 1, np.c_[w, line])
    off = _line_curve("grazing", 1, np.c_[w, line + 0.1])
    cs = CurveSet([on, off], [], [], ("omega", "f_e"), WINDOW, DZ, ModelParams.paper())
    share = cs.contour_share(lmap, distance=0.05)
    assert share["fold"] == 1.0 and share["grazing"] == 0.0 and share["any"] == 1.0


def test_curves_cli(tmp_path, capsys):
    store = tmp_path / "store"
    out = tmp_path / "c.json"
    args = [
        "curves",
        "--kinds",
        "fold",
        "--rows",
        "0.1",
        "--x",
        "omega:0.4:0.6",
        "--y",
        "f_e:0.05:0.2",
        "--workers",
        "1",
        "--store",
        str(store),
        "--out",
        str(out),
        "--plot",
        str(tmp_path / "c.png"),
        "--json",
    ]
    assert main(args) == 0
    data = json.loads(capsys.readouterr().out)
    assert [c["kind"] for c in data["curves"]] == ["fold", "fold"]
    assert data["codim2"][0]["kind"] == "fold-grazing"
    assert len(CurveSet.load(out).curves) == 2 and (tmp_path / "c.png").exists()
    chunks = sorted(p.name for p in store.rglob("chunk_*.npz"))
    # one row's seeds from each end, and one chunk per seed not on a curve already made
    assert len(chunks) == 2 + sum(not s["on_curve"] for s in CurveSet.load(out).seeds)
    assert main(args) == 0  # resumed from the store: the same chunks, none added
    assert sorted(p.name for p in store.rglob("chunk_*.npz")) == chunks
    assert json.loads(capsys.readouterr().out)["curves"] == data["curves"]
    for bad in (["--x", "omega:1:0.5"], ["--kinds", "foo"], ["--rows", "a,b"], ["--x", "q:0:1"]):
        assert main(["curves", *bad]) == 2


def test_displacement_matches_curves_by_kind_and_period():
    from gearsun.orbits.curveset import displacement

    w = np.linspace(0.3, 0.8, 51)

    def curve(kind, period, y):
        return _line_curve(kind, period, np.c_[w, y])

    ref = CurveSet(
        [curve("fold", 1, 0.1 + 0 * w), curve("period-doubling", 2, 0.2 + 0 * w)],
        [],
        [],
        ("omega", "f_e"),
        WINDOW,
        DZ,
        ModelParams.paper(),
    )
    moved = CurveSet(
        [
            curve("period-doubling", 2, 0.203 + 0 * w),
            curve("fold", 1, 0.101 + 0 * w),
            curve("fold", 2, 0.1 + 0 * w),
        ],
        [],
        [],
        ("omega", "f_e"),
        WINDOW,
        DZ,
        ModelParams.paper(),
    )
    d = displacement(ref, moved)
    assert [x["matched"] for x in d] == [1, 0]
    assert d[0]["distance"] == pytest.approx(0.001) and d[1]["distance"] == pytest.approx(0.003)
    alone = CurveSet(
        [curve("grazing", 1, 0.1 + 0 * w)], [], [], ("omega", "f_e"), WINDOW, DZ, ModelParams.paper()
    )
    assert displacement(alone, moved)[0]["distance"] == math.inf


def test_a_grazing_seed_where_forward_differences_straddle_the_kink():
    # A period-4 grazing found by a one-parameter run at F_e = 0.2025: Newton with
    # forward differences diverges there (the residual grows 1.7x an iteration),
    # since an orbit that crosses the kink depends on the state like a square root;
    # the corrector's second try, with backward differences, converges.
    from gearsun.orbits import curves
    from gearsun.orbits.shooting import ConvergenceError

    window = ((0.2, 2.0), (0.005, 0.4))
    sys = curves._System(ModelParams.paper(), DZ, ("omega", "f_e"), window, 4, "grazing", 1e-10, 1e-12)
    q0 = sys.q(np.array([1.1130893268498525, 0.05419518849289137, 0.4071541774151558, 0.2025]))
    held = np.array([0.0, 0.0, 0.0, 1.0])
    try:
        real = sys.kink
        sys.kink = None  # no second try: forward differences only
        with pytest.raises(ConvergenceError):
            curves._correct(sys, q0, held, 1e-10)
        sys.kink = real
        q, _, _, _ = curves._correct(sys, q0, held, 1e-10)
        assert sys.grazing_distance(q) < 1e-7
        assert np.linalg.norm(sys.flow(sys.u(q))[0] - sys.u(q)[:2]) < 1e-9
    finally:
        sys.close()


def test_seeds_on_a_curve_already_made_are_not_continued_again(tmp_path):
    store = tmp_path / "s"
    kw = {"window": ((0.4, 0.6), (0.05, 0.2)), "kinds": ("fold",), "progress": False, "workers": 2}
    cs = bifurcation_curves(DZ, rows=[0.1, 0.12], store=store, **kw)
    first = [s for s in cs.seeds if s["period"] == 1 and s["y"] == 0.1]
    again = [s for s in cs.seeds if s["period"] == 1 and s["y"] == 0.12]
    assert len(first) == 2 and not any(s["on_curve"] for s in first)
    assert len(again) == 2 and all(s["on_curve"] for s in again)  # the row-0.1 curves pass through them
    computed = sum(not s["on_curve"] for s in cs.seeds)
    assert len(list((store / "curves").glob("chunk_*.npz"))) == computed
    # every seed once: the two ends' continuations found each point twice
    pts = [(s["kind"], s["period"], round(s["x"], 6), s["y"]) for s in cs.seeds]
    assert len(pts) == len(set(pts))
    # a fold curve that reaches grazing without crossing stops there, as a codimension-two point
    for c in cs.curves:
        for s in c.special:
            if s["kind"] == "fold-grazing":
                assert s["index"] in (0, len(c) - 1)
                np.testing.assert_array_equal([s["x"], s["y"]], c.points[s["index"]])


def test_explain_map_finds_the_curve_at_each_zone_edge_of_a_row():
    from gearsun.study.curve_study import explain_map, row_edges

    w = np.linspace(0.3, 0.8, 101)
    f = np.linspace(0.02, 0.3, 29)
    # chaotic between two vertical boundaries at omega = 0.45 and 0.6 (a band), regular elsewhere
    lam = np.where((w > 0.45) & (w < 0.6), 0.05, -0.05)[None, :] * np.ones((f.size, 1))
    lmap = SimpleNamespace(values=lam, omega=w, f_e=f, axes=("omega", "f_e"))
    edges = row_edges(lmap, 0.1)
    assert [e["starts"] for e in edges] == [True, False]
    assert edges[0]["omega"] == pytest.approx(0.4525, abs=3e-3) and edges[1]["omega"] == pytest.approx(
        0.5975, abs=3e-3
    )
    pd = _line_curve("period-doubling", 2, [[0.452, 0.02], [0.452, 0.3]])
    fold = _line_curve("fold", 1, [[0.7, 0.02], [0.7, 0.3]])
    cs = CurveSet([pd, fold], [], [], ("omega", "f_e"), WINDOW, DZ, ModelParams.paper())
    ex = explain_map(cs, lmap, row=0.1)
    first, second = ex["edges"]
    assert first["curve"] == "period-doubling (period 2)" and first["gap"] < 1e-3
    assert second["curve"] == "fold (period 1)" and second["gap"] > 0.1  # no curve at 0.6: the nearest is far
    assert ex["edges_explained"] == 1
    assert ex["contour_share_by_period"]["period-doubling 2"] == pytest.approx(0.5, abs=0.05)
    assert ex["contour_share_by_period"]["fold 1"] == 0.0


def test_curve_shift_recovers_a_known_power_law_in_a1():
    from gearsun.study.curve_study import curve_shift

    def shifted(d):
        return CurveSet(
            [
                _line_curve("fold", 1, [[0.4 + d, 0.05], [0.5 + d, 0.25]]),
                _line_curve("period-doubling", 1, [[0.6, 0.05 + 2 * d], [0.7, 0.25 + 2 * d]]),
            ],
            [],
            [],
            ("omega", "f_e"),
            WINDOW,
            DZ,
            ModelParams.paper(),
        )

    ref = shifted(0.0)
    family = {"a": 60.0, "b": 685.0, "c": 6980.0}
    others = {k: shifted(3.0 * a1**-1.5) for k, a1 in family.items()}
    others["no period doubling"] = CurveSet(
        [ref.curves[0]], [], [], ("omega", "f_e"), WINDOW, DZ, ModelParams.paper()
    )
    out = curve_shift(ref, others, family)
    assert out["scaling"]["fold"]["exponent_of_median"] == pytest.approx(-1.5, abs=0.02)
    assert out["scaling"]["period-doubling"]["exponent_per_curve"] == pytest.approx(-1.5, abs=0.02)
    # the horizontal shift d of a slanted line is a distance d sin(atan(2)) = d 2/sqrt(5) in the plane
    d = 3.0 * 685.0**-1.5
    assert out["models"]["b"]["by_kind"]["fold"]["median"] == pytest.approx(d * 2 / np.sqrt(5), rel=0.02)
    gone = out["models"]["no period doubling"]["by_kind"]["period-doubling"]
    assert gone["matched"] == 0 and gone["median"] == np.inf
    with pytest.raises(InputError):
        curve_shift(ref, {})


def test_a_stiff_models_seed_is_refined_at_a_tighter_tolerance(monkeypatch):
    # log a1 = 6980's fold at F_e = 0.1, omega = 0.4636: on Debian's SUNDIALS 6.4
    # det(M - I) carries 4e-7 of noise at rtol 1e-10, more than the condition's
    # tolerance, and the seed is refined again 10x tighter (7.5 converges at 1e-10).
    # The mechanism itself, on either build: a corrector that fails above rtol
    # 1e-11 is tried again there at the seed, and only at the seed.
    from gearsun.orbits import curves

    model = Backlash.log(6980.0)
    b = continuation(model, bounds=(0.45, 0.55), start=0.45)
    f = min((p for p in b.special if p.kind == "fold"), key=lambda p: p.value)
    window = ((0.45, 0.55), (0.09, 0.15))
    c = bifurcation_curve(model, "fold", (f.value, 0.1), f.state, window=window)
    assert c.settings["rtol"] in (1e-10, pytest.approx(1e-11)) and len(c) > 5
    assert np.max(np.abs(np.abs(c.multipliers[:, 0]) - 1.0)) < 1e-6
    real = curves.augmented_newton

    def noisy(jacobian, *args, **kw):
        if sys.rtol > 1.5e-11:
            raise curves.ConvergenceError("the corrector did not converge")
        return real(jacobian, *args, **kw)

    monkeypatch.setattr(curves, "augmented_newton", noisy)
    sys = curves._System(ModelParams.paper(), model, ("omega", "f_e"), window, 1, "fold", 1e-10, 1e-12)
    try:
        q0 = sys.q(np.array([*f.state, f.value, 0.1]))
        held = np.array([0.0, 0.0, 0.0, 1.0])
        with pytest.raises(curves.ConvergenceError):
            curves._correct(sys, q0, held, 1e-10)  # along a curve: no tightening
        assert sys.rtol == 1e-10
        q, _, _, _ = curves._correct(sys, q0, held, 1e-10, may_tighten=True)
        assert sys.rtol == pytest.approx(1e-11) and sys.atol == pytest.approx(1e-13)
        assert abs(np.linalg.det(sys.flow(sys.u(q))[1] - np.eye(2))) < 1e-6
    finally:
        sys.close()


def test_a_corrector_iterate_outside_the_models_domain_is_a_failed_correction():
    # a diverging Newton iterate (omega = 1.2e6 was seen on a period-2 dead-zone
    # fold seed) ends that correction, which the corrector retries and the step
    # control shortens, not the seed's whole curve by the model's InputError
    from gearsun.orbits import curves

    sys = curves._System(ModelParams.paper(), DZ, ("omega", "f_e"), WINDOW, 1, "fold", 1e-10, 1e-12)
    try:
        for omega, f_e in ((1.2e6, 0.1), (1e-7, 0.1)):
            with pytest.raises(curves.ConvergenceError, match="left the parameters' range"):
                sys.residual(sys.q(np.array([0.9, 0.1, omega, f_e])))
        assert np.all(np.isfinite(sys.residual(sys.q(np.array([0.9, 0.1, 0.5, 0.1])))[0]))
    finally:
        sys.close()


def test_curve_distance_has_no_floor_from_the_curves_point_spacing():
    # two concentric arcs 1e-7 apart, points 0.05 rad apart (a chord's sagitta is
    # 3e-5 there) and staggered: the distance is the arcs', not the chords'
    t = np.arange(0.0, 2.0, 0.05)
    arc = lambda r, t: np.c_[0.5 + r * np.cos(t), 0.2 + r * np.sin(t)]  # noqa: E731
    a = _line_curve("fold", 1, arc(0.1, t))
    b = _line_curve("fold", 1, arc(0.1 + 1e-7, t[:-1] + 0.025))
    assert curve_distance(a, b) == pytest.approx(1e-7, rel=0.2)


def test_curve_sets_computed_at_once_on_one_pool_equal_each_computed_alone():
    # the reproduction's curves step runs its sets this way
    from gearsun.sweep import run_concurrently

    kw = {"window": ((0.45, 0.55), (0.09, 0.15)), "rows": [0.1], "kinds": ("fold",), "progress": False}
    models = [DZ, Backlash.log(60.0)]
    alone = [bifurcation_curves(m, workers=2, **kw) for m in models]
    at_once = run_concurrently([partial(bifurcation_curves, m, **kw) for m in models], workers=2)
    for a, b in zip(alone, at_once, strict=True):
        assert b.backlash == a.backlash and len(a.curves) >= 2
        assert [(c.kind, c.period) for c in b.curves] == [(c.kind, c.period) for c in a.curves]
        for c, d in zip(a.curves, b.curves, strict=True):
            np.testing.assert_array_equal(d.points, c.points)
            np.testing.assert_array_equal(d.states, c.states)
        assert b.seeds == a.seeds and b.codim2 == a.codim2 and not a.failures and not b.failures
