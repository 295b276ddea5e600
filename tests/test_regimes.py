"""Operating maps in physical units: each regime checked against the
trajectory and exponent computed on their own."""

import dataclasses
import json

import numpy as np
import pytest

from gearsun import Backlash, GearPair, InputError, lyapunov, simulate
from gearsun.cli import main
from gearsun.regimes import (
    CHAOTIC,
    DOUBLE_SIDED,
    NO_IMPACT,
    REGIMES,
    SINGLE_SIDED,
    RegimeMap,
    classify,
    regimes,
)

# a transmission error as large as the backlash, so that all four regimes occur
GEAR = dataclasses.replace(GearPair.paper(), e1=1e-4)
RPM = np.array([1000.0, 4000.0, 7000.0, 16000.0, 34000.0])
TORQUE = np.array([5.0, 100.0])


@pytest.fixture(scope="module")
def rmap():
    return regimes(GEAR, rpm=RPM, torque=TORQUE, workers=1, progress=False)


def test_operating_point_sets_speed_and_torque():
    g = GearPair.paper()
    same = g.at(g.speed_rpm, g.M_N)
    assert same.dimensionless().f_av == pytest.approx(g.dimensionless().f_av, rel=1e-12)
    assert g.at(2 * g.speed_rpm, g.M_N).omega_operating == pytest.approx(2 * g.omega_operating, rel=1e-12)
    assert g.at(g.speed_rpm, 2 * g.M_N).dimensionless().f_av == pytest.approx(2 * g.dimensionless().f_av)
    with pytest.raises(InputError, match="torque"):
        g.at(1000.0, -1.0)


def test_classify():
    assert classify(1.2, -0.09) == NO_IMPACT
    assert classify(0.3, -0.09) == SINGLE_SIDED
    assert classify(-1.5, -0.09) == DOUBLE_SIDED
    assert classify(-1.5, 0.05) == CHAOTIC
    assert classify(np.nan, -0.09) == -1


def test_each_regime_is_what_the_motion_does(rmap):
    assert set(np.unique(rmap.regime)) == set(REGIMES)  # all four on this gear
    for i, t in enumerate(TORQUE):
        for j, r in enumerate(RPM):
            g = GEAR.at(r, t)
            p = g.dimensionless(g.omega_operating)
            tr = simulate(p, Backlash.deadzone(), periods=50, transient=200)
            lam = lyapunov(p, Backlash.deadzone(), method="tangent", early_stop=True).value
            low = min(tr.x.min(), tr.extrema_x.min())
            assert rmap.min_x[i, j] == pytest.approx(low, abs=1e-12)
            assert rmap.exponent[i, j] == pytest.approx(lam, abs=1e-12)
            code = rmap.regime[i, j]
            if code == CHAOTIC:
                assert lam > 0
            else:
                assert lam <= 0
                assert (low > 1) == (code == NO_IMPACT)
                assert (low <= -1) == (code == DOUBLE_SIDED)
    assert np.all(rmap.dynamic_factor >= 1.0)


def test_regime_map_saves_plots_and_runs_from_the_cli(rmap, tmp_path, capsys):
    back = RegimeMap.load(rmap.save(tmp_path / "r.npz"))
    np.testing.assert_array_equal(back.regime, rmap.regime)
    assert back.gear == GEAR
    rmap.plot(tmp_path / "r.png")
    assert (tmp_path / "r.png").stat().st_size > 20000
    assert main(["regimes", "--rpm", "1000:20000:3", "--torque", "20:60:2", "--workers", "1", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert sum(data["fractions"].values()) == pytest.approx(1.0)
    assert main(["regimes", "--rpm", "0:1000:3"]) == 2
    assert "rpm" in capsys.readouterr().err
