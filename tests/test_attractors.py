from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from gearsun import Backlash, InputError, ModelParams
from gearsun.analysis.bifurcation import stroboscopic_period
from gearsun.cli import main
from gearsun.coexistence.attractors import (
    UNSTABLE,
    BasinMap,
    attractors,
    basins,
    classify,
    hysteresis,
    multistability,
)

PAPER = ModelParams.paper()
# an unforced double well f = -x + x^3: two stable equilibria x = +-1, a saddle at 0
WELL = PAPER.replace(f_av=0.0, f_e=0.0, alpha=0.0, omega=1.0)
DOUBLE_WELL = Backlash.cubic(a1=-1.0, a2=1.0)


def test_linear_model_has_one_attractor():
    s = attractors(PAPER.replace(omega=0.5), Backlash.linear())
    assert len(s.attractors) == 1 and s.attractors[0].period == 1
    assert s.attractors[0].basin_fraction == 1.0
    assert s.attractors[0].exponent == pytest.approx(-PAPER.h, abs=1e-3)


def test_bistable_double_well():
    s = attractors(WELL, DOUBLE_WELL)
    assert len(s.attractors) == 2
    ends = sorted(float(a.points[-1, 0]) for a in s.attractors)
    assert ends == pytest.approx([-1.0, 1.0], abs=1e-6)
    # the start exactly on the saddle stays there: an unstable orbit, not an attractor
    assert s.labels[12] == UNSTABLE and np.all(s.labels[np.arange(25) != 12] >= 0)
    assert sum(a.basin_fraction for a in s.attractors) == pytest.approx(24 / 25)


def test_classify_groups_periodic_and_chaotic_records():
    a = np.array([[0.1, 0.2], [0.3, 0.4]] * 10)
    b = a[::-1].copy()  # the same 2-cycle, other phase
    rng = np.random.default_rng(0)
    cloud = rng.uniform(0, 1, (200, 2))
    cloud2 = rng.uniform(0, 1, (200, 2))
    labels, found = classify([a, b, cloud, None, cloud2])
    assert labels.tolist() == [0, 0, 1, -1, 1]
    assert [k for k, _ in found] == [2, 0]
    assert stroboscopic_period(a, 1e-9) == 2


def test_basins_coexisting_orbits_and_executor_equivalence(tmp_path):
    x0, v0 = np.linspace(-2, 2, 8), np.linspace(-0.6, 0.6, 6)
    p = PAPER.replace(omega=0.5)
    b = basins(p, Backlash.deadzone(), x0, v0, progress=False, workers=2, store=tmp_path / "s")
    assert b.labels.shape == (6, 8)
    assert len(b.attractors) == 2  # two coexisting 1T orbits at omega = 0.5, F_e = 0.1
    assert all(a.period == 1 and a.exponent < 0 for a in b.attractors)
    with ThreadPoolExecutor(2) as pool:
        other = basins(p, Backlash.deadzone(), x0, v0, executor=pool, progress=False)
    np.testing.assert_array_equal(b.labels, other.labels)
    back = BasinMap.load(b.save(tmp_path / "b.npz"))
    np.testing.assert_array_equal(back.labels, b.labels)
    assert [a.label for a in back.attractors] == [a.label for a in b.attractors]
    b.plot(tmp_path / "b.png")
    assert (tmp_path / "b.png").stat().st_size > 10000


def test_hysteresis_up_and_down_agree_away_from_the_jumps(tmp_path):
    h = hysteresis(Backlash.deadzone(), np.linspace(0.40, 0.56, 17))
    assert h.jumps_up and h.jumps_down
    assert h.jumps_down[0] < h.jumps_up[0]  # a hysteresis loop: the branches coexist in between
    lo, hi = h.jumps_down[0], h.jumps_up[0]
    for v, u, d in zip(h.values, h.up, h.down, strict=True):
        if v < lo - 0.01 or v > hi + 0.01:
            assert u.max() == pytest.approx(d.max(), abs=1e-6)
    h.plot(tmp_path / "h.png")
    h.save(tmp_path / "h.npz")
    with pytest.raises(InputError, match="parameter"):
        hysteresis(Backlash.deadzone(), [0.5], parameter="mu")


def test_multistability_map_counts_attractors(tmp_path):
    m = multistability(Backlash.deadzone(), [0.5, 1.8], [0.1], progress=False, workers=1)
    assert m.counts.shape == (1, 2)
    assert m.counts[0, 0] == 2 and m.counts[0, 1] >= 1
    m.plot(tmp_path / "m.png")
    with pytest.raises(InputError, match="initial_conditions"):
        multistability(Backlash.deadzone(), [0.5], [0.1], initial_conditions=np.zeros((3, 3)), progress=False)


def test_bad_input():
    with pytest.raises(InputError, match="initial_conditions"):
        attractors(PAPER, Backlash.deadzone(), initial_conditions=[[np.nan, 0.0]])
    with pytest.raises(InputError, match="x0"):
        basins(PAPER, Backlash.deadzone(), [], [0.0], progress=False)
    with pytest.raises(InputError, match="record"):
        attractors(PAPER, Backlash.deadzone(), record=1)


@pytest.mark.parametrize(
    "args",
    [
        ["basins", "--x0=-2:2:4", "--v0=-0.5:0.5:3", "--quiet", "--workers", "1"],
        ["hysteresis", "--values", "0.4:0.55:6", "--transient", "100", "--record", "20"],
        [
            "multistability",
            "--omega",
            "0.5:0.6:2",
            "--fe",
            "0.1",
            "--quiet",
            "--workers",
            "1",
            "--transient",
            "100",
        ],
    ],
)
def test_cli(tmp_path, capsys, args):
    out, plot = tmp_path / "r.npz", tmp_path / "r.png"
    assert main([*args, "--json", "--out", str(out), "--plot", str(plot)]) == 0
    assert out.exists() and plot.exists()
    assert main([args[0], "--transient", "-1"]) == 2
