"""The gear pair in physical units: the two-degree-of-freedom model of paper
eq. (1) and the quantities a gear engineer reads (mesh force, dynamic factor,
contact loss, tooth impacts).

``two_dof`` integrates eq. (1) for the wheel angles phi1, phi2 with scipy
(DOP853, contact changes located as events), independently of the C core: it
is the check that the reduced model is right, q = R1 phi1 - R2 phi2 mapped
through u = q - e(t), x = u / L_Z, tau = omega0 t obeys eq. (5).
``physical_response`` uses the fast exact core and maps back to SI units.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

from gearsun import _validate
from gearsun.errors import InputError
from gearsun.params import Backlash, GearPair, ModelParams
from gearsun.reference import backlash_value, kink_events, next_region, region_of
from gearsun.results import save_npz, short_repr
from gearsun.simulate import simulate


@dataclass(frozen=True)
class TwoDofSolution:
    """Eq. (1) in SI units, sampled: ``t`` (s), ``phi1``, ``phi2`` (rad), and the
    reduced coordinates ``q``, ``u`` (m), ``x`` and ``tau`` (dimensionless)."""

    __repr__ = short_repr

    t: np.ndarray
    phi1: np.ndarray
    phi2: np.ndarray
    q: np.ndarray
    u: np.ndarray
    x: np.ndarray
    tau: np.ndarray


def two_dof(
    gear: GearPair,
    backlash: Backlash,
    omega: float,
    periods: int,
    samples_per_period: int = 32,
    x0: float = 0.0,
    v0: float = 0.0,
    rtol: float = 1e-11,
    atol: float = 1e-16,
) -> TwoDofSolution:
    """Integrate eq. (1) from the state whose reduced coordinates are (x0, v0)
    (wheel 2 at rest at phi2 = 0), with the mesh frequency omega_z = omega omega0."""
    periods = _validate.count("periods", periods, minimum=1, maximum=10**5)
    spp = _validate.count("samples_per_period", samples_per_period, minimum=1, maximum=10**4)
    omega = _validate.real("omega", omega, minimum=0.0, strict=True)
    R1, R2, J1, J2, L = gear.R1, gear.R2, gear.J1, gear.J2, gear.L_Z
    w0 = gear.omega0
    wz = omega * w0
    M_N, M_O = gear.M_N, gear.mu * gear.M_N

    def e(t: float) -> float:
        return gear.e1 * math.cos(wz * t)

    def e_dot(t: float) -> float:
        return -gear.e1 * wz * math.sin(wz * t)

    def make_rhs(region: int):
        def rhs(t: float, y: np.ndarray) -> list[float]:
            q = R1 * y[0] - R2 * y[2]
            q_dot = R1 * y[1] - R2 * y[3]
            u = q - e(t)
            if backlash.model == "deadzone":  # the stored region, as in the core
                f = 0.0 if region == 0 else u - region * L
            else:
                f = L * backlash_value(backlash, u / L)
            force = gear.b * (q_dot - e_dot(t)) + (gear.c0 + gear.c1 * math.cos(wz * t)) * f
            return [y[1], (M_N - R1 * force) / J1, y[3], (-M_O + R2 * force) / J2]

        return rhs

    def x_of(t: float, y: np.ndarray) -> float:
        return (R1 * y[0] - R2 * y[2] - e(t)) / L

    u0, u0_dot = L * x0, L * w0 * v0
    y = np.array([(u0 + e(0.0)) / R1, (u0_dot + e_dot(0.0)) / R1, 0.0, 0.0])
    T = 2 * math.pi / wz
    t_eval = np.arange(periods * spp + 1) * (T / spp)
    samples = np.full((4, t_eval.size), np.nan)
    p = gear.dimensionless(omega=omega)
    region = region_of(x0, v0, p.f_av + p.f_e * omega**2 - 2 * p.h * v0)
    t, t_end = 0.0, t_eval[-1]
    while t < t_end:
        events = kink_events(region, x_of) if backlash.model == "deadzone" else None
        sol = solve_ivp(
            make_rhs(region),
            (t, t_end),
            y,
            method="DOP853",
            rtol=rtol,
            atol=atol,
            events=events,
            dense_output=True,
        )
        stop = sol.t[-1]
        inside = (t_eval >= t) & (t_eval <= stop)
        samples[:, inside] = sol.sol(t_eval[inside])
        y = sol.y[:, -1].copy()
        if sol.status == 1:
            fired = next(i for i, te in enumerate(sol.t_events) if te.size)
            stop, y = sol.t_events[fired][-1], sol.y_events[fired][-1].copy()
            region = next_region(region, fired)
        t = stop
    q = R1 * samples[0] - R2 * samples[2]
    u = q - gear.e1 * np.cos(wz * t_eval)
    return TwoDofSolution(t_eval, samples[0], samples[2], q, u, u / L, w0 * t_eval)


@dataclass(frozen=True)
class PhysicalResponse:
    """Engineering quantities of the steady state at one operating point.

    ``mesh_force`` (N) is b (q' - e') + c(t) f(u) at the sample times ``t``
    (s); ``static_force`` = m_red delta (N), the mean transmitted force;
    ``dynamic_factor`` = max mesh force / static force; ``contact_loss`` the
    fraction of time inside the backlash (|u| <= L_Z); ``impacts_per_period``
    the entries into contact per mesh period (drive flank and back flank);
    ``min_x``, ``max_x`` the range of the dimensionless mesh deflection x =
    u / L_Z (its extrema located as roots of x' = 0).
    """

    __repr__ = short_repr

    gear: GearPair
    backlash: Backlash
    params: ModelParams
    t: np.ndarray
    mesh_force: np.ndarray
    static_force: float
    dynamic_factor: float
    contact_loss: float
    impacts_per_period: float
    back_impacts_per_period: float
    settings: dict[str, Any] = field(default_factory=dict)
    min_x: float = math.nan
    max_x: float = math.nan

    def to_dict(self) -> dict[str, Any]:
        """The scalar results and the operating point (for JSON)."""
        return {
            "omega": self.params.omega,
            "f_e": self.params.f_e,
            "mesh_frequency_hz": self.params.omega * self.gear.omega0 / (2 * math.pi),
            "static_force_N": self.static_force,
            "max_mesh_force_N": float(self.mesh_force.max()),
            "min_mesh_force_N": float(self.mesh_force.min()),
            "dynamic_factor": self.dynamic_factor,
            "contact_loss": self.contact_loss,
            "impacts_per_period": self.impacts_per_period,
            "back_impacts_per_period": self.back_impacts_per_period,
            "min_x": self.min_x,
            "max_x": self.max_x,
            "backlash": self.backlash.to_dict(),
        }

    def save(self, path: str | Path) -> Path:
        """Write to an ``.npz`` file with the parameters that made it."""
        meta = {
            **self.to_dict(),
            "gear": self.gear.to_dict(),
            "params": self.params.to_dict(),
            "settings": self.settings,
        }
        return save_npz(path, "physical", meta, {"t": self.t, "mesh_force": self.mesh_force})

    def plot(self, path: str | Path | None = None) -> Any:
        """The dynamic mesh force over time against the static force."""
        from gearsun import plots

        return plots.mesh_force_figure(self, path)


def _contact_fractions(traj: Any) -> tuple[float, float, float]:
    """Time fraction in the backlash and contact entries (drive, back) per period,
    from the exact kink times of the window."""
    T = traj.period
    start = traj.settings["transient"] * T
    end = start + traj.settings["periods"] * T
    times = np.concatenate([[start], traj.kink_times, [end]])
    mids = 0.5 * (times[:-1] + times[1:])
    # the region between consecutive kinks, read off the sample nearest each midpoint
    x_mid = np.interp(mids, traj.t, traj.x)
    inside = np.abs(x_mid) <= 1.0
    loss = float(np.sum(np.diff(times)[inside]) / (end - start))
    entering = np.nonzero(inside[:-1] & ~inside[1:])[0] + 1
    drive = int(np.count_nonzero(x_mid[entering] > 1.0))
    back = int(np.count_nonzero(x_mid[entering] < -1.0))
    n = traj.settings["periods"]
    return loss, drive / n, back / n


def physical_response(
    gear: GearPair,
    backlash: Backlash,
    omega: float,
    f_e: float | None = None,
    periods: int = 100,
    transient: int = 200,
    samples_per_period: int = 64,
    rtol: float = 1e-9,
    atol: float = 1e-11,
) -> PhysicalResponse:
    """The steady state at dimensionless mesh frequency ``omega`` in physical units."""
    params = gear.dimensionless(omega=omega)
    if f_e is not None:
        params = params.replace(f_e=f_e)
    traj = simulate(
        params,
        backlash,
        periods=periods,
        transient=transient,
        samples_per_period=samples_per_period,
        rtol=rtol,
        atol=atol,
    )
    scale = gear.c0 * gear.L_Z  # force unit of the dimensionless model
    force = scale * (params.mesh_stiffness(traj.t) * backlash(traj.x) + 2 * params.h * traj.v)
    static = gear.m_red * gear.delta
    if backlash.model == "deadzone":
        loss, drive, back = _contact_fractions(traj)
    else:  # a smooth model has no exact contact boundary: the samples inside |x| <= 1
        loss, drive, back = float(np.mean(np.abs(traj.x) <= 1.0)), math.nan, math.nan
    return PhysicalResponse(
        gear,
        backlash,
        params,
        traj.t / gear.omega0,
        force,
        static,
        float(force.max() / static),
        loss,
        drive,
        back,
        {"periods": periods, "transient": transient, "rtol": rtol, "atol": atol},
        float(min(traj.x.min(), traj.extrema_x.min(initial=np.inf))),
        float(max(traj.x.max(), traj.extrema_x.max(initial=-np.inf))),
    )


def physical_sweep(gear: GearPair, backlash: Backlash, omega: Any, **kwargs: Any) -> list[dict[str, Any]]:
    """:func:`physical_response` along ``omega``: one summary dict per value."""
    grid = _validate.grid("omega", omega, positive=True)
    if grid.size > 10000:
        raise InputError("at most 10000 operating points per sweep")
    return [physical_response(gear, backlash, float(w), **kwargs).to_dict() for w in grid]
