"""The accuracy study to a referee's standard: the paper's a1 criterion read
as the paper reads it, chance-corrected agreement of the maps with intervals
from a spatial block bootstrap."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gearsun.study.optimize_a1 import (
    A1Fit,
    fit_omega1,
    paper_eq12,
    paper_eq12_a1_below,
    paper_eq12_distance,
)

# -- the paper's a1 criterion -------------------------------------------------------


def test_the_absolute_criterion_gives_the_papers_own_numbers():
    # "1 %" and "0.1 %" as 0.01 and 0.001 in omega below the asymptote 0.467
    assert paper_eq12_a1_below(0.01) == pytest.approx(684.4, abs=0.05)
    assert paper_eq12_a1_below(0.001) == pytest.approx(6979, abs=0.5)
    assert paper_eq12_distance(685.0) == pytest.approx(0.01, abs=1e-5)
    assert paper_eq12_distance(6980.0) == pytest.approx(0.001, abs=1e-6)
    a = np.geomspace(30, 400, 12)
    fit = fit_omega1(a, paper_eq12(a))
    assert fit.a1_below(0.01)[0] == pytest.approx(paper_eq12_a1_below(0.01), rel=1e-6)
    assert fit.a1_below(0.001)[0] == pytest.approx(paper_eq12_a1_below(0.001), rel=1e-6)
    # the relative reading is the other number: 99 r / q
    assert fit.a1_below(0.01, absolute=False)[0] == pytest.approx(99 * 5.451 / 0.364, rel=1e-6)


def test_the_criterions_error_propagates_the_full_covariance():
    rng = np.random.default_rng(7)
    a = np.geomspace(30, 400, 14)
    fit = fit_omega1(a, paper_eq12(a) + rng.normal(0, 0.004, a.size))
    cov = np.asarray(fit.covariance)
    assert abs(cov[0, 1]) > 0.3 * np.sqrt(cov[0, 0] * cov[1, 1])  # asymptote and half are correlated
    draws = rng.multivariate_normal([fit.asymptote, fit.half], cov, 200_000)
    for d, absolute in ((0.01, True), (0.001, True), (0.01, False)):
        err = fit.a1_below(d, absolute=absolute)[1]
        sampled = draws[:, 1] * ((draws[:, 0] - d) / d if absolute else (1 - d) / d)
        assert err == pytest.approx(sampled.std(), rel=0.03)  # first order, small errors
    # without the covariance the diagonal is used, which the correlation makes wrong here
    diag = A1Fit(fit.a1, fit.omega1, fit.asymptote, fit.asymptote_err, fit.half, fit.half_err)
    assert abs(diag.a1_below(0.01)[1] - fit.a1_below(0.01)[1]) > 0.05 * fit.a1_below(0.01)[1]


def test_both_criteria_in_the_fits_json():
    a = np.geomspace(30, 400, 12)
    d = fit_omega1(a, paper_eq12(a)).to_dict()
    assert d["a1_1pct"] == pytest.approx(684.42, abs=0.01) and d["a1_01pct"] == pytest.approx(6979, abs=0.5)
    assert d["a1_1pct_relative"] == pytest.approx(1482.5, rel=1e-3)
    assert {"a1_1pct_err", "a1_01pct_err", "a1_1pct_relative_err", "covariance"} <= set(d)


# -- accuracy against chance ------------------------------------------------------------


def _tiled_maps(rng, tiles=12, side=4, p=0.3, flip=0.15):
    """Reference and model maps made of side x side tiles, each tile chaotic
    with probability p, the model's tiles flipped with probability flip."""
    ref_t = rng.random((tiles, tiles)) < p
    val_t = ref_t ^ (rng.random((tiles, tiles)) < flip)
    up = np.ones((side, side), bool)
    return np.kron(ref_t, up).astype(bool), np.kron(val_t, up).astype(bool)


def _true_kappa(p=0.3, flip=0.15):
    p_o = 1 - flip
    p_m = p * (1 - flip) + (1 - p) * flip
    p_e = p * p_m + (1 - p) * (1 - p_m)
    return (p_o - p_e) / (1 - p_e)


def test_kappa_and_mcc_on_maps_of_known_agreement():
    from gearsun.study.agreement import agreement, kappa, mcc

    ref = np.zeros((40, 50), bool)
    ref[:, :15] = True  # 30 % chaotic
    always_periodic = np.zeros_like(ref)
    out = agreement(ref, always_periodic, n_boot=50)
    # the majority rule scores the chance accuracy and nothing beyond it
    assert out["accuracy"] == out["chance_accuracy"] == pytest.approx(0.7)
    assert out["kappa"] == 0.0 and np.isnan(out["mcc"])
    assert kappa(ref, ref) == mcc(ref, ref) == 1.0
    assert kappa(ref, ~ref) == pytest.approx(-0.724, abs=1e-3) and mcc(ref, ~ref) == -1.0
    # i.i.d. pixels with known flip rate: kappa tends to its closed form
    rng = np.random.default_rng(3)
    big_ref = rng.random((400, 400)) < 0.3
    big_val = big_ref ^ (rng.random((400, 400)) < 0.15)
    assert kappa(big_ref, big_val) == pytest.approx(_true_kappa(), abs=0.01)


def test_the_block_bootstrap_covers_the_true_kappa_where_a_pixel_bootstrap_does_not():
    from gearsun.study.agreement import agreement

    rng = np.random.default_rng(11)
    truth = _true_kappa()
    hits = {"blocks": 0, "pixels": 0}
    runs = 100
    for i in range(runs):
        ref, val = _tiled_maps(rng, tiles=24)
        auto = agreement(ref, val, n_boot=300, seed=i)
        naive = agreement(ref, val, n_boot=300, seed=i, block=1)
        assert auto["block"] >= 4  # chosen from the maps' own correlation length
        hits["blocks"] += auto["kappa_ci"][0] <= truth <= auto["kappa_ci"][1]
        hits["pixels"] += naive["kappa_ci"][0] <= truth <= naive["kappa_ci"][1]
    # nominal 90 %: the blocks come close (a moving-block bootstrap is known to
    # fall a little short), independent pixels far short
    assert hits["blocks"] / runs >= 0.8
    assert hits["pixels"] / runs <= 0.6


def test_agreement_is_deterministic_and_checks_its_input():
    from gearsun import InputError
    from gearsun.study.agreement import agreement

    ref, val = _tiled_maps(np.random.default_rng(0))
    assert agreement(ref, val, seed=5) == agreement(ref, val, seed=5)
    with pytest.raises(InputError):
        agreement(ref, val[:-1])
    with pytest.raises(InputError):
        agreement(ref, val, level=1.5)


# -- dimensions -------------------------------------------------------------------


def test_kaplan_yorke_dimension_from_known_exponents():
    from gearsun import Backlash, ModelParams
    from gearsun.study.uncertainty import kaplan_yorke, kaplan_yorke_scatter

    assert kaplan_yorke([0.1, -0.4]) == 1.25 and kaplan_yorke([-0.4, 0.1]) == 1.25
    assert kaplan_yorke([-0.1, -0.2]) == 0.0 and kaplan_yorke([0.3, -0.1]) == 2.0
    p = ModelParams.paper()
    # the linear oscillator: both exponents -h, a point attractor
    lin = kaplan_yorke_scatter(p, Backlash.linear(), starts=2, transient=20, average=50)
    assert lin["value"] == 0.0 and lin["std"] == 0.0
    # the dead zone's chaotic attractor at omega = 1.05: lambda2 = -2h - lambda1,
    # so D_KY = 1 + lambda1 / (2h + lambda1), about 1.28 beside its D2 of about 1.28
    dz = kaplan_yorke_scatter(p, Backlash.deadzone(), starts=3)
    assert 1.2 < dz["value"] < 1.35 and dz["std"] < 0.03
    from gearsun import lyapunov

    r = lyapunov(p, Backlash.deadzone(), spectrum=True)
    assert kaplan_yorke(r.spectrum) == pytest.approx(1 + r.spectrum[0] / (2 * p.h + r.spectrum[0]), abs=1e-6)


# -- the noise floor, the margin where the sign test is decided ---------------------


def test_contour_points_lie_next_to_the_zero_contour():
    from gearsun.study.compare import contour_points

    v = np.full((10, 12), -1.0)
    v[:, 7:] = 1.0
    pts = contour_points(v, 6)
    assert len(pts) == 6 and all(c in (6, 7) for _, c in pts)
    assert len({r for r, _ in pts}) >= 3  # spread along the contour
    assert contour_points(np.full((4, 4), -1.0), 5) == []


def test_the_comparison_has_a_noise_floor_and_a_margin_from_the_contour():
    from gearsun import Backlash
    from gearsun.study.compare import compare

    c = compare(
        [Backlash.log(685.0)],
        omega=np.linspace(0.8, 1.6, 8),
        f_e=np.linspace(0.05, 0.3, 5),
        bifurcation_omega=np.linspace(0.9, 1.5, 4),
        corrdim_points=300,
        contour_sample=4,
        progress=False,
        workers=1,
    )
    s = c.settings
    assert s["margin_from"] == "contour" and len(s["contour_scatter"]) == 4
    stds = [a["std"] for a in s["contour_scatter"]]
    assert s["margin"] == pytest.approx(2 * np.quantile(stds, 0.9))
    assert s["contour_margin"]["largest"] == max(stds) and s["contour_margin"]["points"] == 4
    floor = s["noise_floor"]
    assert floor["map"]["accuracy"] >= 0.8 and floor["agreement"]["kappa"] > 0.5
    d = floor["tangent_minus_eq11"]
    assert d["points"] >= 1 and d["expected_std"] > 0
    table = c.table()
    assert "recomputed by eq. (11): the noise floor" in table
    # every row has the header's number of cells
    rows = [line for line in table.splitlines() if line.startswith("| ")]
    assert len({line.count("|") for line in rows}) == 1


# -- work-precision ------------------------------------------------------------------


def test_work_precision_on_the_linear_model_against_its_closed_form(tmp_path):
    from gearsun import Backlash
    from gearsun.study.work_precision import work_precision, work_precision_figure, work_precision_table

    # the linear oscillator's exponent is -h at every point; with early stop it is
    # the Floquet exponent, so its error falls with the tolerance
    wp = work_precision(
        Backlash.linear(),
        n_points=4,
        rtols=(1e-6, 1e-8, 1e-10),
        exact=lambda p: -p.h,
        method="tangent",
        early_stop=True,
    )
    assert wp.periodic.all() and np.all(wp.seconds > 0)
    assert wp.error[0] > wp.error[1] > wp.error[2] and wp.error[2] < 1e-9
    assert wp.seconds[2] > wp.seconds[0]  # tighter costs more
    # the harness's error is what an independent computation of the same exponents gives
    from gearsun import ModelParams, lyapunov

    p = ModelParams.paper().replace(omega=float(wp.points[0, 0]), f_e=float(wp.points[0, 1]))
    direct = lyapunov(
        p,
        Backlash.linear(),
        rtol=1e-8,
        atol=1e-10,
        method="tangent",
        early_stop=True,
        transient=200,
        average=300,
    ).value
    assert abs(direct + p.h) <= wp.error_max[1] + 1e-15
    # the paper's algorithm on the dead zone: a reference at a tighter tolerance
    dz = work_precision(Backlash.deadzone(), n_points=4, rtols=(1e-6, 1e-9), seed=1)
    assert dz.settings["reference"] == "rtol 1e-13" and dz.label == "deadzone (basis)"
    table = work_precision_table([wp])
    assert "rtol 1e-10" in table and "4 of 4" in table
    work_precision_figure([wp, dz], tmp_path / "wp.png")
    assert (tmp_path / "wp.png").stat().st_size > 10000


def test_sliced_wasserstein_distance_of_sections():
    from gearsun import InputError
    from gearsun.analysis.poincare import sliced_wasserstein

    rng = np.random.default_rng(2)
    p = rng.normal(size=(3000, 2))
    assert sliced_wasserstein(p, p) == 0.0
    # a shift by d along x: the mean of |d cos(theta)| over the half circle, 2 d / pi
    assert sliced_wasserstein(p, p + np.array([0.5, 0.0])) == pytest.approx(1.0 / np.pi, rel=1e-3)
    q = rng.normal(size=(1000, 2)) * 2.0
    assert sliced_wasserstein(p, q) == pytest.approx(sliced_wasserstein(q, p), rel=1e-9)
    # two samples of one distribution are closer than a sample and its scaled copy
    assert sliced_wasserstein(p, rng.normal(size=(3000, 2))) < 0.1 * sliced_wasserstein(p, q)
    with pytest.raises(InputError):
        sliced_wasserstein(p, [[np.nan, 0.0], [0.0, 0.0]])


@settings(max_examples=200, deadline=None)
@given(
    n=st.integers(2, 400),
    m=st.integers(2, 400),
    seed=st.integers(0, 2**32 - 1),
    scale=st.sampled_from([1e-300, 1e-3, 1.0, 1e6, 1e300]),
    ties=st.booleans(),
)
def test_the_sliced_distances_quantiles_are_numpys_to_the_bit(n, m, seed, scale, ties):
    from gearsun.analysis.poincare import _LinearQuantiles

    rng = np.random.default_rng(seed)
    x = rng.normal(size=n) * scale
    if ties:  # repeated values, as a periodic orbit's section has
        x = np.round(x / scale, 1) * scale
    q = np.linspace(0.0, 1.0, m)
    np.testing.assert_array_equal(_LinearQuantiles(n, q)(x), np.quantile(x, q))


def test_the_band_of_the_harmonics_over_several_windows():
    from gearsun import Backlash, InputError, ModelParams
    from gearsun.analysis.spectra import harmonic_band_scatter, spectrogram, spectrogram_windows

    p = ModelParams.paper()
    grams = spectrogram_windows(p, Backlash.deadzone(), 3, window=100, transient=200, n=512)
    sc = harmonic_band_scatter(grams)
    assert len(sc["bands"]) == 3 and sc["lower_std"] >= 0 and sc["upper_std"] >= 0
    # the first window of the one continuous run is the spectrogram of that window
    alone = spectrogram(p, Backlash.deadzone(), window=100, transient=200, n=512).harmonic_band()
    assert sc["bands"][0] == pytest.approx(list(alone), rel=1e-9)
    assert sc["lower"] == pytest.approx(np.mean([b[0] for b in sc["bands"]]))
    # each later window starts where the one before ends
    assert grams[1].t[0] == pytest.approx(grams[0].t[0] + 100 * p.period)
    with pytest.raises(InputError):
        harmonic_band_scatter(grams[:1])


# -- omega1: an honest uncertainty, the upper edge's cause ------------------------------


def test_the_bootstrap_of_the_fit_against_curve_fit():
    rng = np.random.default_rng(4)
    a = np.geomspace(30, 400, 14)
    # independent noise about the right curve: both uncertainties agree
    fit = fit_omega1(a, paper_eq12(a) + rng.normal(0, 0.003, a.size))
    b = fit.bootstrap(n=400)
    assert 0.5 < b["asymptote_std"] / fit.asymptote_err < 2.0
    # points exactly on the curve: every resample gives the same fit
    exact = fit_omega1(a, paper_eq12(a)).bootstrap(n=50)
    assert exact["asymptote_std"] < 1e-7 and exact["a1_1pct_median"] == pytest.approx(684.42, abs=0.01)


def test_the_superharmonic_resonance_of_the_linearised_contact():
    from gearsun import Backlash, ModelParams
    from gearsun.study.optimize_a1 import superharmonic_resonance

    f_av = ModelParams.paper().f_av
    for a1 in (30.0, 80.0, 685.0):
        log = Backlash.log(a1)
        # the static deflection: f(x_s) = F_av, and the stiffness there
        xs = np.linspace(0.9, 1.2, 300001)
        x_s = xs[np.argmin(np.abs(log(xs) - f_av))]
        stiffness = float(np.asarray(log.derivative(np.array([x_s])))[0])
        assert float(superharmonic_resonance(a1, f_av)) == pytest.approx(0.5 * np.sqrt(stiffness), rel=1e-3)


# -- model error apart from basin shifts ---------------------------------------------


def test_attractors_by_initial_state_in_the_bistable_band():
    from gearsun import Backlash
    from gearsun.study.attractor_compare import attractor_comparison, attractor_table

    rows = attractor_comparison([Backlash.log(685.0), Backlash.log(60.0)], omegas=(0.50,), grid=6)
    (entry,) = rows
    dz, log685, log60 = (m["attractors"] for m in entry["models"])
    assert len(dz) == 2 and all(a["period"] == 1 and a["distance"] == 0.0 for a in dz)  # bistable
    # a1 = 685: the same two attractors, the same basins
    assert len(log685) == 2 and {a["match"] for a in log685} == {0, 1}
    for a in log685:
        assert a["distance"] < 2e-3 and a["basin_fraction"] == pytest.approx(
            a["reference_basin_fraction"], abs=0.06
        )
    # a1 = 60: its attractors moved, and the sum of the basins is still one
    assert sum(a["basin_fraction"] for a in log60) == pytest.approx(1.0)
    assert max(a["distance"] for a in log60) > max(a["distance"] for a in log685)
    table = attractor_table(rows)
    assert len(table) == 2 + len(dz) + len(log685) + len(log60)


def test_attractor_comparison_on_the_pool_keeps_each_omegas_own_attractors():
    from gearsun import Backlash, ModelParams
    from gearsun.coexistence.attractors import attractors
    from gearsun.study.attractor_compare import attractor_comparison

    # two frequencies of the bistable band: each row holds the attractors reached at its own omega
    model = Backlash.log(6980.0)
    rows = attractor_comparison([model], omegas=(0.48, 0.52), grid=3, workers=2)
    assert rows == attractor_comparison([model], omegas=(0.48, 0.52), grid=3, workers=1)
    xs, vs = np.meshgrid(np.linspace(-2.0, 2.0, 3), np.linspace(-0.6, 0.6, 3))
    for row in rows:
        direct = attractors(
            ModelParams.paper().replace(omega=row["omega"]), model, np.c_[xs.ravel(), vs.ravel()]
        )
        got = row["models"][1]["attractors"]
        assert [(a["period"], a["basin_fraction"], a["exponent"]) for a in got] == [
            (a.period, a.basin_fraction, a.exponent) for a in direct.attractors
        ]
    assert rows[0]["models"][1] != rows[1]["models"][1]


def test_the_paper_like_cost_ratio_integrates_both_models():
    from gearsun import Backlash
    from gearsun.study.work_precision import CASES, one_integrator_ratio, work_precision

    # like for like: the dead zone integrated throughout against log a1 = 685
    # integrated throughout, as the paper had (the log model's default takes the
    # dead zone's closed forms outside its bands)
    assert (Backlash.log(685.0), "integrate") in CASES
    opts = {"n_points": 3, "rtols": (1e-8,), "transient": 30, "average": 30}
    runs = {
        (m.model, path): work_precision(m, dead_zone=path, **opts)
        for m in (Backlash.deadzone(), Backlash.log(685.0))
        for path in ("basis", "integrate")
    }
    assert runs[("log", "integrate")].label == "log(a1=685) (integrate)"
    r = one_integrator_ratio(list(runs.values()))
    sec = {k: float(w.seconds[0]) for k, w in runs.items()}
    assert r["integrate_over_log685"] == pytest.approx(
        sec[("deadzone", "integrate")] / sec[("log", "integrate")]
    )
    assert r["basis_over_log685"] == pytest.approx(sec[("deadzone", "basis")] / sec[("log", "basis")])


def test_the_study_work_precision_on_the_pool_is_each_cases_own():
    from gearsun.study.work_precision import CASES, _label, study_work_precision, work_precision

    opts = {"n_points": 2, "rtols": (1e-6, 1e-9), "transient": 20, "average": 30, "seed": 3}
    pooled = study_work_precision(workers=2, **opts)
    assert [w.label for w in pooled] == [_label(m, p) for m, p in CASES]
    # the same exponents, errors and points as each case computed here, one after another
    for (m, path), w in zip(CASES, pooled, strict=True):
        here = work_precision(m, dead_zone=path, **opts)
        np.testing.assert_array_equal(w.reference, here.reference)
        np.testing.assert_array_equal(w.error, here.error)
        np.testing.assert_array_equal(w.points, here.points)
        assert w.settings == here.settings and (w.seconds > 0).all()


def test_the_margin_is_a_quantile_that_one_wandering_point_does_not_move():
    from gearsun.errors import InputError
    from gearsun.study.compare import contour_margin

    rng = np.random.default_rng(3)
    stds = rng.lognormal(np.log(1e-3), 1.0, 1000)
    lams = rng.normal(0.0, 0.02, 1000)
    m = contour_margin(stds, lams)
    assert m["margin"] == pytest.approx(2 * np.quantile(stds, 0.9))
    lo, hi = m["margin_interval"]
    assert lo < m["margin"] < hi and hi - lo < 0.3 * m["margin"]
    # one point on the edge of chaos, where six starts wander by 0.08
    moved = contour_margin(np.append(stds, 0.08), np.append(lams, 0.03))
    assert moved["largest"] == 0.08
    assert abs(moved["margin"] - m["margin"]) < 0.03 * m["margin"]
    assert 0.08 > 2 * m["largest"]  # where a margin from the largest scatter would have doubled
    chaotic = stds[lams > 0]
    assert m["chaotic_points"] == chaotic.size
    assert m["chaotic_rms"] == pytest.approx(np.sqrt(np.mean(chaotic**2)))
    with pytest.raises(InputError):
        contour_margin([], [])
    with pytest.raises(InputError):
        contour_margin([1e-3, np.nan], [0.1, 0.2])
