import json
import re

import numpy as np
import pytest

from gearsun import Backlash, InputError
from gearsun.analysis.bifurcation import stroboscopic_period
from gearsun.cli import main
from gearsun.study.compare import extrema_distance, map_metrics, zones
from gearsun.study.optimize_a1 import (
    PAPER_EQ12,
    detect_boundary,
    fit_omega1,
    omega1,
    paper_eq12_error,
)
from gearsun.study.reproduce import Resolution, reproduce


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


def test_boundary_detection_on_a_synthetic_period_doubling_sequence():
    omega = np.linspace(0.35, 0.5, 16)
    periods = np.array([1, 1, 1, 2, 2, 2, 2, 2, 2, 2, 1, 1, 1, 1, 1, 1])
    i, rule = detect_boundary(omega, periods, np.zeros(16))
    assert (i, rule) == (9, "end of the 2T-periodic zone")
    amp = np.where(omega < 0.46, 1.05, 1.14)
    i, rule = detect_boundary(omega, np.ones(16, int), amp)
    assert rule == "jump of the periodic amplitude" and omega[i] < 0.46 < omega[i + 1]
    pts = np.array([[0.1, 0.0], [0.2, 0.1]] * 5)
    assert stroboscopic_period(pts) == 2
    assert stroboscopic_period(np.array([[0.1, 0.0]] * 5)) == 1


def test_omega1_of_the_dead_zone_near_the_asymptote():
    r = omega1(Backlash.deadzone(), n_scan=11)
    assert 0.455 < r["omega1"] < 0.48
    assert r["bracket"][1] - r["bracket"][0] <= 2e-5
    low = omega1(Backlash.log(20.0), n_scan=11)
    assert low["omega1"] < r["omega1"]  # a smoother backlash moves the boundary down


def test_reproduce_tiny_writes_every_linked_file(tmp_path):
    res = Resolution(8, 4, 10, (20.0, 60.0, 685.0), 7, 600, 6, 512)
    report = reproduce(tmp_path, resolution=res, progress=False, workers=2)
    text = report.read_text()
    links = re.findall(r"\]\(([^)]+)\)", text)
    assert len(links) >= 25
    missing = [link for link in links if not (tmp_path / link).exists()]
    assert not missing
    assert "| a1 for 1 % below the asymptote |" in text and "685" in text
    numbers = json.loads((tmp_path / "numbers.json").read_text())
    assert numbers["a1_fit"]["asymptote"] > 0.4
    # a second run resumes every sweep from the store
    again = reproduce(tmp_path, resolution=res, progress=False, workers=2)
    assert again.exists()


def test_optimize_a1_cli(capsys, tmp_path):
    plot = tmp_path / "fit.png"
    assert main(["optimize-a1", "--a1", "20,60,685", "--scan", "7", "--json", "--plot", str(plot)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert {"p", "q", "r", "asymptote", "a1_1pct", "a1_01pct", "omega1_points"} <= set(data)
    assert len(data["omega1_points"]) == 3 and plot.exists()
    assert main(["optimize-a1", "--a1", "x,y"]) == 2
    assert main(["optimize-a1", "--a1", "0:10:3"]) == 2


def test_reproduce_announces_its_steps_with_an_estimate(capsys):
    from gearsun.study.reproduce import _Steps

    steps = _Steps([("first", 0.0), ("second", 1.0), ("third", 3.0)], enabled=True)
    for _ in range(3):
        steps.next()
    lines = capsys.readouterr().err.splitlines()
    assert lines[0].startswith("step 1 of 3: first (0:00 so far")
    assert lines[1].startswith("step 2 of 3: second") and "left" not in lines[1]  # nothing done yet to scale
    assert lines[2].startswith("step 3 of 3: third") and "left)" in lines[2]
    quiet = _Steps([("only", 1.0)], enabled=False)
    quiet.next()
    assert capsys.readouterr().err == ""
