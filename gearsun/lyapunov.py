"""Lyapunov exponents of the gear model at one parameter point."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from gearsun import _core, _validate
from gearsun._core import SolverOptions
from gearsun.errors import InputError
from gearsun.params import Backlash, ModelParams
from gearsun.results import short_repr

METHODS = ("benettin", "tangent")


def lyapunov_settings(
    transient: int = 200,
    average: int = 300,
    eps0: float = 1e-5,
    renorm_periods: int = 1,
    method: str = "benettin",
    x0: float = 0.0,
    v0: float = 0.0,
    spectrum: bool = False,
    early_stop: bool = False,
    max_orbit_period: int = 16,
    periodic_tol: float = 1e-8,
) -> dict[str, Any]:
    """Validated Lyapunov settings (the keyword arguments of :func:`lyapunov`)."""
    if method not in METHODS:
        raise InputError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    return {
        "transient": _validate.count("transient", transient, minimum=0),
        "average": _validate.count("average", average, minimum=1),
        "eps0": _validate.real("eps0", eps0, minimum=0.0, strict=True),
        "renorm_periods": _validate.count("renorm_periods", renorm_periods, minimum=1),
        # both exponents come from the tangent space with re-orthonormalisation
        "method": "tangent" if spectrum else method,
        "x0": _validate.real("x0", x0),
        "v0": _validate.real("v0", v0),
        "spectrum": bool(spectrum),
        "early_stop": bool(early_stop),
        "max_orbit_period": _validate.count("max_orbit_period", max_orbit_period, minimum=1, maximum=64),
        "periodic_tol": _validate.real("periodic_tol", periodic_tol, minimum=0.0, strict=True),
    }


def _check_eps0(eps0: float) -> None:
    if eps0 > 1.0:
        raise InputError(f"eps0 must be <= 1 (a small separation), got {eps0}")


@dataclass(frozen=True)
class LyapunovResult:
    """Exponents at one point and how they were obtained.

    ``value`` is the largest exponent; ``spectrum`` both exponents when asked
    (or when the run stopped early on a periodic orbit: its Floquet exponents);
    ``running`` the estimate after each renormalisation in the averaging
    window; ``orbit_period`` k when an early stop found a kT-periodic orbit.
    """

    __repr__ = short_repr

    params: ModelParams
    backlash: Backlash
    value: float
    spectrum: tuple[float, float] | None
    running: np.ndarray
    periods_done: int
    orbit_period: int
    seconds: float
    stats: dict[str, int]
    settings: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """Plain data (for JSON)."""
        return {
            "params": self.params.to_dict(),
            "backlash": self.backlash.to_dict(),
            "value": self.value,
            "spectrum": list(self.spectrum) if self.spectrum else None,
            "periods_done": self.periods_done,
            "orbit_period": self.orbit_period,
            "seconds": self.seconds,
            "stats": self.stats,
            "settings": self.settings,
        }


def lyapunov(
    params: ModelParams,
    backlash: Backlash,
    transient: int = 200,
    average: int = 300,
    eps0: float = 1e-5,
    renorm_periods: int = 1,
    method: str = "benettin",
    x0: float = 0.0,
    v0: float = 0.0,
    rtol: float = 1e-9,
    atol: float = 1e-11,
    spectrum: bool = False,
    *,
    early_stop: bool = False,
    max_orbit_period: int = 16,
    periodic_tol: float = 1e-8,
    solver: str = "auto",
    free_flight: bool = True,
    contact_basis: bool = True,
) -> LyapunovResult:
    """Lyapunov exponents of eq. (5) at one parameter point.

    Parameters
    ----------
    params, backlash:
        The model.
    transient, average:
        Forcing periods discarded, then averaged over.
    eps0:
        Initial separation of the two trajectories (``benettin``).
    renorm_periods:
        Renormalise every so many forcing periods (``benettin``); for
        ``tangent`` the spacing of the running estimates (its tangent vectors
        are renormalised only when their norms leave [0.01, 100]).
    method:
        ``"benettin"``: the paper's two-trajectory method (eq. 11). A
        smooth model's two trajectories are one system with one step
        sequence (the modified cubic's kinks root-located for each of the
        two); the dead zone's have an integrator each, for their own
        closed-form segments and kinks.
        ``"tangent"``: the variational equations along the reference
        trajectory. The backlash f is continuous, so the tangent vector is
        continuous across |x| = 1 (the saltation matrix is the identity);
        only f'(x) switches at the reference trajectory's kinks.
    x0, v0:
        Initial state.
    rtol, atol, solver, free_flight, contact_basis:
        Integrator settings (``solver``: ``"auto"``, the default, for Adams
        on the dead zone and explicit Runge-Kutta on the smooth models, see
        :class:`gearsun.SolverOptions`; or ``"adams"``, ``"bdf"``, ``"erk"``, ``"verner"``;
        ``free_flight``: the dead zone's motion inside the backlash in closed
        form; ``contact_basis``: its contact phases from a Floquet basis, see
        :class:`gearsun.SolverOptions`).
    spectrum:
        Both exponents, from the tangent method with Gram-Schmidt
        re-orthonormalisation (implies ``method="tangent"``); they sum to -2h.
    early_stop:
        Stop as soon as the stroboscopic point repeats with a period k <=
        ``max_orbit_period`` (two consecutive returns within
        ``periodic_tol``) and take the exponents from the Floquet multipliers
        of the k-period monodromy matrix.

    Examples
    --------
    >>> r = lyapunov(ModelParams.paper().replace(omega=0.5), Backlash.deadzone(), early_stop=True)
    >>> round(r.value, 4)  # -h on a periodic orbit with complex multipliers
    -0.0898
    """
    settings = lyapunov_settings(
        transient,
        average,
        eps0,
        renorm_periods,
        method,
        x0,
        v0,
        spectrum,
        early_stop,
        max_orbit_period,
        periodic_tol,
    )
    _check_eps0(settings["eps0"])
    options = SolverOptions(
        rtol=rtol, atol=atol, method=solver, free_flight=free_flight, contact_basis=contact_basis
    )
    n_running = settings["average"] // settings["renorm_periods"] + 2
    t0 = time.perf_counter()
    with _core.Solver(params, backlash, options) as handle:
        out = handle.lyapunov(settings, n_running)
    seconds = time.perf_counter() - t0
    lam2 = out["lambda2"]
    return LyapunovResult(
        params=params,
        backlash=backlash,
        value=float(out["lambda1"]),
        spectrum=None if np.isnan(lam2) else (float(out["lambda1"]), float(lam2)),
        running=out["running"],
        periods_done=int(out["periods_done"]),
        orbit_period=int(out["orbit_period"]),
        seconds=seconds,
        stats=out["stats"],
        settings={
            **settings,
            "rtol": rtol,
            "atol": atol,
            "solver": solver,
            "free_flight": free_flight,
            "contact_basis": contact_basis,
        },
    )
