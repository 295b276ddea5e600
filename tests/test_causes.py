"""The measured causes of the study: the block-bootstrap correlation dimension,
the 2T zone's edges, the chaotic zones' edge tests and the Mathieu tongue."""

import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

from gearsun import Backlash, ModelParams
from gearsun.analysis.corrdim import compare_dimensions, pair_counts
from gearsun.errors import InputError
from gearsun.maps import lyapunov_map
from gearsun.study.causes import chaotic_run, mathieu_block
from gearsun.study.compare import MAP_OPTIONS
from gearsun.study.zone_edges import eq12_misfit, newborn_extrema


def _circle(n, seed):
    t = np.random.default_rng(seed).uniform(0, 2 * np.pi, n)
    return np.c_[np.cos(t), np.sin(t)]


def test_block_pair_counts_reweighted_equal_a_direct_count_of_the_resample():
    pts = np.random.default_rng(0).normal(size=(1200, 2))
    radii = np.geomspace(0.05, 3.0, 7)
    pc = pair_counts(pts, radii, blocks=6)
    tree = cKDTree(pts)
    direct = (tree.count_neighbors(tree, radii) - len(pts)) / (len(pts) * (len(pts) - 1.0))
    np.testing.assert_allclose(pc.correlation_sum(), direct, rtol=1e-12)
    # a resample with block 0 twice, block 3 three times, the rest once or not at all
    w = np.array([2, 0, 1, 3, 0, 0])
    blocks = np.array_split(pts, 6)
    sample = np.concatenate([b for b, k in zip(blocks, w, strict=True) for _ in range(k)])
    t = cKDTree(sample)
    n = len(sample)
    # a point and its own copy are no pair: take out every zero-distance pair of copies
    copies = sum(k * (k - 1) * len(b) for b, k in zip(blocks, w, strict=True))
    pairs = t.count_neighbors(t, radii) - n - copies
    total = n * (n - 1.0) - copies
    np.testing.assert_allclose(pc.correlation_sum(w), pairs / total, rtol=1e-12)


def test_common_range_dimensions_tell_a_curve_from_a_plane_and_not_from_itself():
    circle_a, circle_b = _circle(5000, 1), _circle(5000, 2)
    plane = np.random.default_rng(3).uniform(-1, 1, (5000, 2))
    same = compare_dimensions({"a": circle_a, "b": circle_b}, "a", resamples=100)
    for v in same["sets"].values():
        assert abs(v["value"] - 1.0) < 0.03
        assert v["ci90"][0] < v["value"] < v["ci90"][1]
    assert not same["differences"]["b"]["significant"]
    other = compare_dimensions({"a": circle_a, "plane": plane}, "a", resamples=100)
    assert other["sets"]["plane"]["value"] > 1.8
    assert other["differences"]["plane"]["significant"]
    with pytest.raises(InputError):
        compare_dimensions({"a": circle_a}, "missing")
    with pytest.raises(InputError):
        compare_dimensions({"a": circle_a[:100]}, "a")
    for bad in (0, 1, -3, 2.5):
        with pytest.raises(InputError, match="blocks"):
            compare_dimensions({"a": circle_a}, "a", blocks=bad)
    with pytest.raises(InputError, match="blocks"):
        pair_counts(circle_a, [0.1, 0.2], blocks=0)
    with pytest.raises(InputError, match="NaN"):
        pair_counts(np.full((10, 2), np.nan), [0.1], blocks=2)


def test_the_difference_interval_covers_zero_for_two_samples_of_one_set():
    # coverage: over independent pairs of samples of the same circle, the 90 %
    # interval of the difference contains 0 about 90 % of the time (binomial:
    # at least 14 of 20 unless the interval is far too narrow)
    covered = 0
    for k in range(20):
        out = compare_dimensions({"a": _circle(2000, 10 + k), "b": _circle(2000, 50 + k)}, "a", resamples=200)
        lo, hi = out["differences"]["b"]["ci90"]
        covered += lo <= 0.0 <= hi
    assert covered >= 14


def test_eq12_misfit_gives_the_runs_of_one_sign_in_a1_order():
    runs = eq12_misfit([60, 30, 200, 300, 80], [-0.016, 0.026, 0.004, 0.002, -0.001])
    assert [r["sign"] for r in runs] == [1, -1, 1]
    assert runs[0]["a1"] == [30.0, 30.0] and runs[1]["a1"] == [60.0, 80.0] and runs[1]["points"] == 2
    assert runs[2]["largest"] == pytest.approx(0.004)


def test_the_2T_zone_opens_by_a_pair_of_extrema_born_under_balanced_forces():
    # log a1 = 60: the zone's lower edge is at omega = 0.3528 (reproduce's full run)
    base = ModelParams.paper()
    model = Backlash.log(60.0)
    below = newborn_extrema(model, base.replace(omega=0.349))
    inside = newborn_extrema(model, base.replace(omega=0.354))
    assert below["extrema"] == 2 and inside["extrema"] == 4
    # where the new pair sits the orbit is at rest with x'' ~ 0: load and contact force balance
    assert inside["x"] > 1.0  # in contact
    assert abs(inside["load"] - inside["contact_force"]) < 0.02 * inside["load"]
    assert abs(inside["pair"][0] - inside["pair"][1]) < 1e-3


def test_chaotic_run_takes_the_longest_run_and_its_start_or_end():
    w = np.arange(10) * 0.1
    lam = [0.1, -1, 0.2, 0.3, 0.1, -1, 0.1, 0.1, -1, -1]
    assert chaotic_run(w, lam, 0.0, first=True) == pytest.approx(0.2)
    assert chaotic_run(w, lam, 0.0, first=False) == pytest.approx(0.4)
    assert chaotic_run(w, [-1] * 10, 0.0, first=True) is None


def test_the_block_near_omega_2_is_the_damped_mathieu_tongue():
    base = ModelParams.paper()
    grid = lyapunov_map(
        Backlash.deadzone(),
        omega=np.linspace(1.9, 2.0, 11),
        f_e=[0.0, 0.005, 0.01],
        base=base,
        progress=False,
        **MAP_OPTIONS,
    )
    m = mathieu_block(base, grid)
    h, alpha = base.h, base.alpha
    # first-order averaging: multipliers real where |omega / (2 omega_d) - 1| < alpha / 4,
    # omega_d = sqrt(1 - h^2) the damped natural frequency
    wd = math.sqrt(1 - h * h)
    assert m["tongue"][0] == pytest.approx(2 * wd * (1 - alpha / 4), abs=1e-3)
    assert m["tongue"][1] == pytest.approx(2 * wd * (1 + alpha / 4), abs=1e-3)
    sigma = 2.0 / (2 * wd) - 1
    assert m["lambda_at_2"] == pytest.approx(-h + math.sqrt((alpha / 4) ** 2 - sigma**2), abs=1.5e-3)
    assert -h < m["lambda_at_2"] < 0 and alpha < m["instability_alpha"]
    # the contact orbit touches |x| = 1 where the linear response's amplitude reaches F_av
    w = m["grazing_omega"]
    linear = base.f_av * abs(1 - w * w + 2j * h * w) / (w * w)
    assert m["grazing_f_e"] == pytest.approx(linear, rel=0.1)
    # the map's in-contact points have the Mathieu exponent (gearsun's exact path against scipy)
    assert m["map"]["points"] == 33 and m["map"]["largest_difference"] < 1e-8
    assert m["map"]["omega_raised"] == pytest.approx([1.96, 2.0])


def test_zone_end_tests_on_the_pool_read_the_exponents_of_lyapunov_itself():
    from gearsun.lyapunov import lyapunov
    from gearsun.study.causes import zone_end_tests

    base = ModelParams.paper()
    windows = {"end": (1.60, 1.62, False)}
    opts = {"average": 60}
    args = {"margin": 0.0, "transients": (40, 80), "grid": 2, "factors": (1.1,), **opts}
    pooled = zone_end_tests(base, windows, workers=2, **args)
    alone = zone_end_tests(base, windows, workers=1, **args)
    assert pooled == alone
    row = pooled["end"]
    assert row["omega"] == [1.6, 1.61, 1.62]
    dz = Backlash.deadzone()
    # every reading is the exponent of its own parameters and start
    for n in (40, 80):
        want = [lyapunov(base.replace(omega=w), dz, **{**opts, "transient": n}).value for w in row["omega"]]
        assert row["transient"][str(n)]["lambda"] == want
    w = row["omega"][1]
    lams = [
        lyapunov(base.replace(omega=w), dz, x0=x, v0=v, **opts).value
        for x in (-2.0, 2.0)
        for v in (-0.6, 0.6)
    ]
    assert row["initial_states"]["chaotic_share"][1] == pytest.approx(np.mean(np.asarray(lams) > 0.0), abs=0)
    h = base.replace(h=base.h * 1.1)
    lams = [lyapunov(h.replace(omega=w), dz, **opts).value for w in row["omega"]]
    assert row["parameters"]["h x 1.1"] == chaotic_run(row["omega"], lams, 0.0, False)
