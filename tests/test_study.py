import itertools
import json
import re

import numpy as np
import pytest

from gearsun import Backlash, InputError, ModelParams
from gearsun.cli import main
from gearsun.params import GearPair
from gearsun.study.compare import extrema_distance, map_metrics, zones
from gearsun.study.optimize_a1 import (
    PAPER_EQ12,
    _state,
    bisect,
    detect_jump,
    fit_omega1,
    in_zone,
    omega1,
    optimize_a1,
    paper_eq12_error,
    zone_runs,
)
from gearsun.study.reproduce import MAP_MODELS, Resolution, integrators_text, reproduce
from gearsun.study.uncertainty import compare_values, dimension_convergence, exponent_scatter


def test_map_metrics_known_answers():
    ref = np.full((10, 10), -0.1)
    ref[:, 5:] = 0.05  # right half chaotic
    other = np.full((10, 10), -0.1)
    other[:, 6:] = 0.05  # one column fewer
    m = map_metrics(ref, other)
    assert m["accuracy"] == pytest.approx(0.9)
    assert m["iou"] == pytest.approx(40 / 50)
    assert m["rms"] == pytest.approx(np.sqrt(0.1 * 0.15**2))
    same = map_metrics(ref, ref)
    assert same["accuracy"] == 1.0 and same["iou"] == 1.0 and same["correlation"] == pytest.approx(1.0)
    other[0, 0] = np.nan
    assert map_metrics(ref, other)["excluded"] == 1
    with pytest.raises(ValueError):
        map_metrics(ref, other[:5])


def test_zones_and_extrema_distance():
    w = np.linspace(0.8, 1.8, 11)
    chaotic = (w > 0.85) & (w < 1.15) | (w > 1.25) & (w < 1.65)
    assert zones(w, chaotic) == [(0.85, 1.15), (1.25, 1.65)]
    assert zones(w, np.zeros(11, bool)) == []
    assert extrema_distance(np.array([1.0, 2.0]), np.array([1.0, 2.5])) == pytest.approx(0.5)
    assert extrema_distance(np.array([1.0]), np.array([1.0, 1.0])) == 0.0


def test_fit_recovers_known_parameters_from_noisy_data():
    rng = np.random.default_rng(3)
    p, q, r = 0.17, 0.364, 5.451
    a1 = np.geomspace(5, 10000, 25)
    w = p * a1 / (q * a1 + r) + rng.normal(0, 2e-4, a1.size)
    fit = fit_omega1(a1, w)
    assert fit.p == pytest.approx(p, rel=5e-3)
    assert fit.r == pytest.approx(r, rel=0.05)
    assert fit.asymptote == pytest.approx(p / q, abs=3 * fit.asymptote_err + 1e-4)
    assert fit.asymptote_err < 1e-3
    assert fit.a1_for_error(0.01) == pytest.approx(99 * r / q, rel=0.05)
    d = fit.to_dict()
    assert {"p", "q", "r", "asymptote", "a1_1pct", "a1_01pct", "points"} <= set(d)
    with pytest.raises(InputError):
        fit_omega1([1.0, 2.0], [0.1, 0.2])


def test_paper_eq12_own_arithmetic():
    # the paper's eq. (12) is 2.1 % (not 1 %) below its asymptote at a1 = 685
    assert paper_eq12_error(685.0) == pytest.approx(0.0214, abs=5e-4)
    assert paper_eq12_error(6980.0) == pytest.approx(0.0021, abs=5e-4)
    assert PAPER_EQ12["asymptote"] == pytest.approx(0.17 / 0.364, abs=5e-4)


def test_zone_and_jump_detection_on_a_synthetic_sweep_with_known_edges():
    omega = np.linspace(0.30, 0.50, 41)
    edge_lo, edge_hi = 0.3712, 0.4433  # the synthetic zone
    counts = np.where((omega > edge_lo) & (omega < edge_hi), 2, 1)
    counts[3] = 2  # a one-point run elsewhere: not the zone
    flags = in_zone(np.ones(41, int), counts)
    runs = zone_runs(flags)
    i, j = runs[0]
    assert omega[i - 1] < edge_lo < omega[i] and omega[j] < edge_hi < omega[j + 1]
    assert runs[1] == (3, 3)
    assert not in_zone(2, 2) and not in_zone(1, 1) and in_zone(1, 2)
    lo = bisect(lambda w: w > edge_lo, omega[i - 1], omega[i], 1e-6)
    hi = bisect(lambda w: w < edge_hi, omega[j], omega[j + 1], 1e-6)
    assert lo[0] <= edge_lo <= lo[1] and lo[1] - lo[0] <= 1e-6
    assert hi[0] <= edge_hi <= hi[1]
    amp = np.where(omega < 0.4671, 1.05, 1.14)
    k = detect_jump(amp)
    assert omega[k] < 0.4671 < omega[k + 1]
    with pytest.raises(InputError):
        detect_jump([1.0])


def test_the_paper_2t_zone_is_npsi_two_with_stroboscopic_period_one():
    base = GearPair.paper().dimensionless()
    settings = {"transient": 300, "record": 100, "rtol": 1e-9, "atol": 1e-11, "npsi_tol": 1e-5}
    period, count, _ = _state(0.40, 60.0, base, settings)
    assert (period, count) == (1, 2)  # T-periodic, two minima per period: the paper's "2T"
    period, count, _ = _state(0.40, None, base, settings)
    assert (period, count) == (1, 1)  # the dead zone has no such zone
    period, count, _ = _state(0.40, 6980.0, base, settings)
    assert (period, count) == (1, 1)  # nor the log model once a1 is large


def test_omega1_readings_of_the_log_model_and_the_dead_zone():
    r = omega1(Backlash.deadzone(), n_scan=21)
    assert 0.455 < r["jump"] < 0.48 and not r["has_zone"]
    assert r["jump_bracket"][1] - r["jump_bracket"][0] <= 2e-5
    z = omega1(Backlash.log(60.0), n_scan=41)
    assert z["has_zone"] and 0.34 < z["zone_lower"] < 0.37 and 0.43 < z["zone_upper"] < 0.46
    lo, hi = z["zone_lower_bracket"]
    assert hi - lo <= 2e-5
    base = ModelParams.paper()
    assert (
        _state(
            hi + 1e-4,
            60.0,
            base,
            {"transient": 300, "record": 100, "rtol": 1e-9, "atol": 1e-11, "npsi_tol": 1e-5},
        )[1]
        == 2
    )
    with pytest.raises(InputError):
        omega1(Backlash.cubic())


def test_optimize_a1_finds_the_zone_edge_of_eq12_and_where_the_zone_closes(tmp_path, monkeypatch):
    a1 = (60, 150, 300, 450, 685)
    study = optimize_a1(a1, n_scan=41, progress=False, workers=2, store=tmp_path / "a1")
    assert study.zone_edge == "lower"  # the lower edge rises with a1 like eq. (12)
    assert study.zone_fit is not None and study.zone_fit.a1.size == 3
    assert 380 < study.closes["a1"] < 450  # the paper: "around 450"
    assert study.closes["bracket"][1] / study.closes["bracket"][0] <= 1.0021
    d = study.to_dict()
    assert {"zone", "jump", "zone_closes", "omega1_points", "other_edge"} <= set(d)
    assert d["jump"]["asymptote"] == pytest.approx(0.47, abs=0.01)
    # the closing's bisection, interrupted before its last two probes, carries on from there
    import gearsun.study.optimize_a1 as oa

    probes = sorted((tmp_path / "a1" / "closing").glob("chunk_*.npz"))
    assert len(probes) >= 5
    for p in probes[-2:]:
        p.unlink()
    calls, real = [], oa.bifurcation
    monkeypatch.setattr(oa, "bifurcation", lambda *a, **k: calls.append(1) or real(*a, **k))
    again = optimize_a1(a1, n_scan=41, progress=False, workers=2, store=tmp_path / "a1")
    assert len(calls) == 2 and again.closes == study.closes


def test_uncertainties_of_exponents_and_dimensions():
    base = GearPair.paper().dimensionless()
    periodic = exponent_scatter(
        base.replace(omega=0.5), Backlash.deadzone(), starts=3, method="tangent", early_stop=True
    )
    assert periodic["std"] < 1e-6 and periodic["mean"] < 0  # one attractor: one Floquet exponent
    chaotic = exponent_scatter(base.replace(omega=1.05), Backlash.deadzone(), starts=4)
    assert 1e-4 < chaotic["std"] < 0.02 and chaotic["mean"] > 0.03
    t = np.random.default_rng(5).uniform(0, 2 * np.pi, 3000)
    c = dimension_convergence(np.c_[np.cos(t), np.sin(t)])
    assert [b["n"] for b in c["by_points"]] == [750, 1500, 3000]
    assert abs(c["value"] - 1.0) < 3 * c["uncertainty"] + 0.01
    assert c["uncertainty"] >= c["fit_uncertainty"]
    assert compare_values(1.3, 0.01, 1.25, 0.01)["significant"]
    assert not compare_values(1.3, 0.03, 1.25, 0.03)["significant"]


def test_map_metrics_margin_sets_aside_undecidable_points():
    ref = np.array([[-0.1, 0.002], [0.1, 0.1]])
    other = np.array([[-0.1, -0.003], [0.1, 0.1]])
    m = map_metrics(ref, other, margin=0.005)
    assert m["accuracy"] == pytest.approx(0.75)
    assert m["marginal"] == pytest.approx(0.25) and m["decided_accuracy"] == 1.0


def test_harmonic_band_leaves_out_the_forcing_line():
    from gearsun.analysis.spectra import Spectrogram, cwt_spectrogram

    base = GearPair.paper().dimensionless()
    w = base.omega
    t = np.linspace(0, 400 * base.period, 2048, endpoint=False)
    # a strong forcing line at omega with a harmonic, and a band of weaker
    # components from 0.25 to 0.7 omega (above the old fixed exclusion's 0.63)
    rng = np.random.default_rng(1)
    band = np.linspace(0.25, 0.7, 40)
    x = 0.5 * np.cos(w * t) + 0.05 * np.cos(2 * w * t)
    x += sum(0.03 * np.cos(b * w * t + rng.uniform(0, 2 * np.pi)) for b in band)
    f = np.geomspace(0.01, 2.56, 160)
    power = cwt_spectrogram(x, t[1] - t[0], w, f, "cmor1.5-1.0")
    sg = Spectrogram(
        base,
        Backlash.deadzone(),
        t=t,
        x=x,
        frequency=f,
        power=power,
        stft_t=t,
        stft_frequency=f,
        stft_magnitude=power,
        settings={"wavelet": "cmor1.5-1.0"},
    )
    lo, hi = sg.harmonic_band()
    assert 0.2 < lo < 0.3 and 0.65 < hi < 0.8  # reaches past 0.63: the line is left out by its leakage
    assert sg.active_band()[1] > 1.0  # the 10 %-of-peak band reaches the line
    # the lines' own leakage is what a pure line would show
    leak = sg.line_leakage()
    assert np.nanargmax(leak) == np.argmin(np.abs(f - 1.0))


def test_the_reports_integrators_are_those_the_c_library_resolves():
    auto = integrators_text("auto", MAP_MODELS)
    assert auto == (
        "ARKODE's Verner 7(6) pair for cubic(a1=-0.1667, a2=0.1667) and "
        "modcubic(a1=0.0283, a2=1.1569, a3=0.146) and log(a1=60), "
        "ARKODE's Dormand-Prince 5(4) for log(a1=685), "
        "CVODE's Adams for the dead zone's contact basis"
    )
    # a named integrator serves every model, the dead zone's contact basis too
    erk = integrators_text("erk", MAP_MODELS)
    assert erk.startswith("ARKODE's Dormand-Prince 5(4) for cubic") and erk.count("ARKODE") == 1
    assert erk.endswith("and the dead zone's contact basis")


def test_reproduce_tiny_writes_every_linked_file(tmp_path, monkeypatch):
    res = Resolution.tiny()
    report = reproduce(tmp_path, resolution=res, progress=False, workers=2)
    text = report.read_text()
    links = re.findall(r"\]\(([^)]+)\)", text)
    # one file per paper figure, the 2T zone, the fit, the continuation, the work-precision
    # diagram, the bifurcation curves and the real gear's maps
    assert len(links) == 14
    missing = [link for link in links if not (tmp_path / link).exists()]
    assert not missing
    assert text.index("## Methods") < text.index("## Fig. 2")
    assert "| a1 for omega1 0.01 below the asymptote (the paper's 1 %) |" in text
    assert "consistent with its eq. (12)" in text and "## Where we differ from the paper" in text
    assert "log(a1=60) (navy)" in text and "deadzone (red)" in text  # captions name the colours drawn
    assert f"`solver=auto` ({integrators_text('auto', MAP_MODELS)})" in text  # Methods: the C library's rule
    numbers = json.loads((tmp_path / "numbers.json").read_text())
    assert numbers["a1_study"]["jump"]["asymptote"] > 0.4
    assert numbers["a1_study"]["zone_edge"] == "lower"
    # the sign test's margin: a quantile of the scatters next to the contour, said in Methods
    cs = numbers["comparison"]["settings"]
    assert cs["margin"] == cs["contour_margin"]["margin"] > 0
    assert f"within {cs['margin']:.3g} of zero (= 2 x the 90th percentile" in text
    # the log model's folds close in on the dead zone's as a1 grows
    dist = [r["distance"] for r in numbers["folds"]["log"]]
    assert all(a > b for a, b in itertools.pairwise(dist)) and dist[-1] < 1e-4
    assert "## Beyond the paper: periodic orbits by continuation" in text
    # every disagreement with its measured test, and the zone's edges with their causes
    for phrase in (
        "**The second zone's start**",
        "**Separation times**",
        "**The block at omega > 1.955",
        "What opens and closes the zone",
        "one common set of radii",
    ):
        assert phrase in text, phrase
    causes = numbers["a1_study"]["edge_causes"]
    assert causes and all(c["extrema_inside"] > c["extrema_below"] for c in causes)
    assert numbers["probes"]["paper_algorithm"]["deadzone"]["points"] == 3
    # the curves over the map and each model's displacement of them
    assert "## Beyond the paper: bifurcation curves in two parameters" in text
    curves = numbers["curves"]
    assert len(curves["over_map"]["curves"]) >= 2 and curves["explained"]["edges"] is not None
    fold = curves["shift"]["models"]["log(a1=685)"]["by_kind"]["fold"]
    assert fold["matched"] >= 1 and 0 < fold["median"] < 1e-3
    assert curves["shift"]["scaling"]["fold"]["exponent_of_median"] < -1
    # the rectangular stiffness beside the harmonic one, every model under both
    assert "## Beyond the paper: a real gear's rectangular mesh stiffness" in text
    gear = numbers["real_gear"]
    assert 1.6 < gear["stiffness"]["contact_ratio"] < 1.7
    for case in ("harmonic", "rectangular"):
        c = gear["cases"][case]
        assert set(c["models"]) == {"log(a1=60)", "log(a1=685)"}
        # the folds of each model's period-1 branch, and its 2T zone
        assert len(c["folds"]["deadzone"]) >= 2 and {r["a1"] for r in c["folds"]["log"]} == {60.0, 685.0}
        near = next(r for r in c["folds"]["log"] if r["a1"] == 685.0)
        assert near["distance"] < 5e-3  # a1 = 685 folds where the dead zone does, under either stiffness
        assert set(c["zone_2T"]) == {"deadzone", "log(a1=60)", "log(a1=685)"}
        assert c["zone_2T"]["log(a1=60)"]["has_zone"]
    assert "The period-1 branch's folds" in text and "The 2T zone (the a1 study's reading" in text
    # a second run resumes every sweep from its store and takes every in-process step's
    # results from the store too: none of those steps' computations runs again
    import gearsun.study.reproduce as rp

    def computed_again(*args, **kwargs):
        raise AssertionError("a finished step was computed again")

    for name in (
        "section_dimension",
        "fig8_dimensions",
        "spectrogram_windows",
        "omega1",
        "time_histories",
        "zone_probe",
        "study_work_precision",
        "fold_convergence",
        "attractor_comparison",
        "bifurcation_curves",
        "real_gear_study",
    ):
        monkeypatch.setattr(rp, name, computed_again)
    first = (text, numbers)
    again = reproduce(tmp_path, resolution=res, progress=False, workers=2)
    numbers = json.loads((tmp_path / "numbers.json").read_text())
    # the same report and numbers, but for the run's own time (a map's wall time is
    # its call's, here the store's reading) and what it says it took from the store
    assert numbers["steps_kept"]["steps"] == [3, 4, 6, 7, 8, 9, 10, 11, 12]
    assert (
        not first[1]["steps_kept"]["steps"]
        and first[1]["steps_kept"]["sweep_chunks"]["in_store_at_start"] == 0
    )
    assert "resumed" not in first[0].splitlines()[2]
    chunks = numbers["steps_kept"]["sweep_chunks"]
    # every sweep chunk came from the first run's store, and the report says so
    assert (
        chunks["in_store_at_start"]
        == chunks["in_store_at_end"]
        == first[1]["steps_kept"]["sweep_chunks"]["in_store_at_end"]
        > 0
    )
    assert (
        f"resumed: {chunks['in_store_at_start']:,} of the sweeps' {chunks['in_store_at_end']:,} chunks "
        "computed by earlier runs; the results of steps 3, 4, 6" in again.read_text()
    )
    for run in (numbers, first[1]):
        for key in ("seconds", "steps_kept"):
            run.pop(key)
        for row in run["comparison"]["rows"]:
            row.pop("wall_seconds")
    assert json.dumps(numbers, sort_keys=True) == json.dumps(first[1], sort_keys=True)  # NaN != NaN
    made = re.compile(r"^Made by .*$", re.MULTILINE)  # the run's time, host and date
    assert made.sub("", again.read_text()) == made.sub("", first[0])
    # a figure removed is drawn again by its step, from its results computed again
    (tmp_path / "figures" / "fig9.png").unlink()
    with pytest.raises(AssertionError, match="computed again"):
        reproduce(tmp_path, resolution=res, progress=False, workers=2)


def test_optimize_a1_cli(capsys, tmp_path):
    plot = tmp_path / "fit.png"
    args = ["optimize-a1", "--a1", "20,60,685", "--scan", "11", "--no-closing", "--json", "--plot", str(plot)]
    args += ["--store", str(tmp_path / "store")]
    assert main(args) == 0
    data = json.loads(capsys.readouterr().out)
    # each a1's readings kept; a rerun takes them and says the same
    assert len(list((tmp_path / "store").glob("chunk_*.npz"))) == 3
    assert main(args) == 0 and json.loads(capsys.readouterr().out) == data
    assert {"p", "q", "r", "asymptote", "a1_1pct", "a1_01pct", "rms_residual"} <= set(data["jump"])
    assert "zone" in data and "zone_rule" in data and data["zone_closes"] is None
    assert len(data["omega1_points"]) == 3 and plot.exists()
    assert main(["optimize-a1", "--a1", "x,y"]) == 2
    assert main(["optimize-a1", "--a1", "0:10:3"]) == 2


def test_reproduce_announces_its_steps_with_an_estimate(capsys):
    from gearsun.study.reproduce import _Steps

    steps = _Steps([("first", 0.0, False), ("second", 1.0, True), ("third", 3.0, False)], enabled=True)
    for _ in range(3):
        steps.next()
    lines = capsys.readouterr().err.splitlines()
    assert lines[0].startswith("step 1 of 3: first (0:00 so far")
    assert lines[1].startswith("step 2 of 3: second") and "left" not in lines[1]  # nothing done yet to scale
    assert lines[2].startswith("step 3 of 3: third") and "left)" in lines[2]
    quiet = _Steps([("only", 1.0, False)], enabled=False)
    quiet.next()
    assert capsys.readouterr().err == ""
    # a step taken from the store is left out of the speed: 10 s for one weight, not 5
    now = iter([0.0, 0.0, 10.0, 10.0, 10.0])
    resumed = _Steps([("a", 1.0, False), ("b", 1.0, False), ("c", 1.0, False)], True, clock=lambda: next(now))
    resumed.next()
    resumed.next()
    resumed.kept()
    resumed.next()
    assert capsys.readouterr().err.splitlines()[2].endswith("(0:10 so far, about 0:10 left)")
