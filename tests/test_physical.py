import math

import numpy as np
import pytest

from gearsun import Backlash, GearPair, simulate
from gearsun.cli import main
from gearsun.physical import physical_response, physical_sweep, two_dof

GEAR = GearPair.paper()


@pytest.mark.parametrize(("omega", "periods"), [(0.5, 20), (1.05, 5), (1.4, 5)])
def test_two_dof_model_reduces_to_the_dimensionless_model(omega, periods):
    # eq. (1) in SI units for phi1, phi2; q = R1 phi1 - R2 phi2, u = q - e(t), x = u / L_Z,
    # tau = omega0 t must follow eq. (5) (short windows at the chaotic points)
    sol = two_dof(GEAR, Backlash.deadzone(), omega, periods=periods, samples_per_period=16)
    traj = simulate(
        GEAR.dimensionless(omega=omega),
        Backlash.deadzone(),
        periods=periods,
        samples_per_period=16,
        rtol=1e-11,
        atol=1e-13,
    )
    np.testing.assert_allclose(sol.tau, traj.t, rtol=1e-12, atol=1e-12)
    assert np.max(np.abs(sol.x - traj.x)) < 1e-6
    assert np.max(np.abs(sol.x)) > 1  # contact was made


@pytest.mark.parametrize(("x0", "v0"), [(1.0, 0.0), (-1.0, 0.0)])
def test_two_dof_start_exactly_on_a_kink(x0, v0):
    # at rest on the flank, the acceleration decides the side, as in the core
    sol = two_dof(GEAR, Backlash.deadzone(), 1.05, periods=3, samples_per_period=8, x0=x0, v0=v0)
    traj = simulate(
        GEAR.dimensionless(omega=1.05),
        Backlash.deadzone(),
        periods=3,
        samples_per_period=8,
        x0=x0,
        v0=v0,
        rtol=1e-11,
        atol=1e-13,
    )
    assert np.max(np.abs(sol.x - traj.x)) < 1e-6


def test_two_dof_smooth_model():
    sol = two_dof(GEAR, Backlash.log(60.0), 0.8, periods=5, samples_per_period=8)
    traj = simulate(
        GEAR.dimensionless(omega=0.8),
        Backlash.log(60.0),
        periods=5,
        samples_per_period=8,
        rtol=1e-11,
        atol=1e-13,
    )
    assert np.max(np.abs(sol.x - traj.x)) < 1e-6


def test_physical_outputs():
    static = GEAR.m_red * GEAR.delta
    assert static == pytest.approx(GEAR.c0 * GEAR.L_Z * GEAR.dimensionless().f_av)
    rated = physical_response(GEAR, Backlash.deadzone(), GEAR.omega_operating)
    assert rated.contact_loss == 0.0 and rated.impacts_per_period == 0.0
    assert rated.dynamic_factor == pytest.approx(1.0, abs=0.1)
    assert rated.static_force == pytest.approx(static)
    chaotic = physical_response(GEAR, Backlash.deadzone(), 1.05)
    assert 0 < chaotic.contact_loss < 1 and 0 < chaotic.impacts_per_period <= 2
    assert chaotic.dynamic_factor > 2
    periodic = physical_response(GEAR, Backlash.deadzone(), 0.5)
    assert periodic.impacts_per_period == pytest.approx(1.0)  # one impact per period on the 1T orbit
    assert math.isnan(physical_response(GEAR, Backlash.log(60.0), 0.5).impacts_per_period)
    rows = physical_sweep(GEAR, Backlash.deadzone(), [0.5, 1.8], periods=20, transient=100)
    assert [r["omega"] for r in rows] == [0.5, 1.8]


def test_physical_cli(tmp_path, capsys):
    out, plot = tmp_path / "p.npz", tmp_path / "p.png"
    assert (
        main(
            [
                "physical",
                "--omega",
                "1.05",
                "--periods",
                "20",
                "--json",
                "--out",
                str(out),
                "--plot",
                str(plot),
            ]
        )
        == 0
    )
    assert out.exists() and plot.exists()
    assert main(["physical", "--rated", "--periods", "10"]) == 0
    assert main(["physical", "--omega", "0:1:2"]) == 2
