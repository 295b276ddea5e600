"""Optimisation of the log model's coefficient a1 (paper section 3.3, Figs. 7 and 9).

omega1(a1) is the frequency in the range 0.35-0.5 that ends the log model's
low-frequency regime as a1 varies; the paper takes the end of its 2T-periodic
solution and fits eq. (12), omega1 = p a1 / (q a1 + r), whose asymptote
p / q (0.467) is where the dead zone's periodic amplitude jumps.

Detection rule (stated, and recorded in every result): in a bifurcation
sweep over the range, omega1 is the end of the 2T-periodic zone (the
stroboscopic period changes from 2 to 1) when the sweep has one; otherwise it
is the jump of the periodic amplitude (the largest rise of max x between
neighbouring frequencies). Either boundary is then refined by bisection in
omega to ``resolution``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.optimize import curve_fit

from gearsun import _validate, paper
from gearsun.analysis.bifurcation import stroboscopic_period
from gearsun.errors import InputError, SolverError
from gearsun.params import Backlash, ModelParams
from gearsun.simulate import simulate

#: eq. (12) of the paper
PAPER_EQ12 = paper.EQ12


def _state(params: ModelParams, backlash: Backlash, settings: dict[str, Any]) -> tuple[int, float]:
    """Stroboscopic period and max x of the steady state at ``params``."""
    traj = simulate(
        params,
        backlash,
        periods=settings["record"],
        samples_per_period=0,
        transient=settings["transient"],
        rtol=settings["rtol"],
        atol=settings["atol"],
        kinks=False,
    )
    maxima = traj.extrema_x[traj.extrema_is_max]
    return stroboscopic_period(traj.poincare), float(maxima.max()) if maxima.size else float("nan")


def detect_boundary(omega: np.ndarray, periods: np.ndarray, amplitude: np.ndarray) -> tuple[int, str]:
    """Index i such that the boundary lies in (omega[i], omega[i+1]), and the rule used.

    ``periods`` are stroboscopic periods (0: not periodic) and ``amplitude``
    the steady maxima of x on the increasing grid ``omega``.

    Examples
    --------
    >>> detect_boundary(np.arange(6.0), np.array([1, 2, 2, 2, 1, 1]), np.zeros(6))
    (3, 'end of the 2T-periodic zone')
    """
    two = np.nonzero(periods == 2)[0]
    if two.size:
        last = int(two[-1])
        if last + 1 < omega.size and periods[last + 1] == 1:
            return last, "end of the 2T-periodic zone"
    rise = np.diff(amplitude)
    if rise.size == 0 or not np.any(np.isfinite(rise)):
        raise InputError("no boundary: the sweep is too short or every point failed")
    return int(np.nanargmax(rise)), "jump of the periodic amplitude"


def omega1(
    backlash: Backlash,
    base: ModelParams | None = None,
    omega_range: tuple[float, float] = (0.35, 0.5),
    n_scan: int = 31,
    resolution: float = 2e-5,
    transient: int = 400,
    record: int = 40,
    rtol: float = 1e-9,
    atol: float = 1e-11,
) -> dict[str, Any]:
    """omega1 for one backlash model: a scan over ``omega_range``, then bisection.

    Returns ``omega1``, the ``rule`` used, the bracket and the scan.
    """
    base = base if base is not None else ModelParams.paper()
    lo, hi = (_validate.real("omega_range", v, minimum=0.0, strict=True) for v in omega_range)
    if not lo < hi:
        raise InputError(f"omega_range must be increasing, got {omega_range}")
    n_scan = _validate.count("n_scan", n_scan, minimum=3, maximum=10**4)
    settings = {"transient": transient, "record": record, "rtol": rtol, "atol": atol}
    grid = np.linspace(lo, hi, n_scan)
    states = [_state(base.replace(omega=w), backlash, settings) for w in grid]
    periods = np.array([s[0] for s in states])
    amp = np.array([s[1] for s in states])
    i, rule = detect_boundary(grid, periods, amp)
    a, b = grid[i], grid[i + 1]
    if rule.startswith("end"):

        def left_side(w: float) -> bool:
            return _state(base.replace(omega=w), backlash, settings)[0] == 2
    else:
        threshold = 0.5 * (amp[i] + amp[i + 1])

        def left_side(w: float) -> bool:
            return _state(base.replace(omega=w), backlash, settings)[1] < threshold

    while b - a > resolution:
        mid = 0.5 * (a + b)
        try:
            on_left = left_side(mid)
        except SolverError:
            break
        a, b = (mid, b) if on_left else (a, mid)
    return {
        "model": backlash.name,
        "a1": backlash.a1,
        "omega1": 0.5 * (a + b),
        "bracket": [a, b],
        "rule": rule,
        "scan_omega": grid.tolist(),
        "scan_period": periods.tolist(),
        "scan_max_x": amp.tolist(),
    }


def _eq12(a1: np.ndarray, asymptote: float, half: float) -> np.ndarray:
    return asymptote * a1 / (a1 + half)


@dataclass(frozen=True)
class A1Fit:
    """omega1(a1) = p a1 / (q a1 + r) fitted to measured points.

    The form has two free parameters, the asymptote A = p / q and the
    half-way coefficient c = r / q; p, q, r are reported with q fixed at the
    paper's 0.364 so that they compare with eq. (12) directly.
    """

    a1: np.ndarray
    omega1: np.ndarray
    asymptote: float
    asymptote_err: float
    half: float
    half_err: float
    rules: list[str] = field(default_factory=list)

    @property
    def p(self) -> float:
        """p of eq. (12) with q = 0.364."""
        return self.asymptote * PAPER_EQ12["q"]

    @property
    def q(self) -> float:
        """q of eq. (12), fixed at the paper's value (the form does not determine it)."""
        return PAPER_EQ12["q"]

    @property
    def r(self) -> float:
        """r of eq. (12) with q = 0.364."""
        return self.half * PAPER_EQ12["q"]

    def a1_for_error(self, error: float) -> float:
        """The a1 at which omega1 is ``error`` (relative) below the asymptote: c (1 - e) / e."""
        return self.half * (1.0 - error) / error

    def predict(self, a1: Any) -> np.ndarray:
        """omega1 at ``a1`` from the fit."""
        return _eq12(np.asarray(a1, dtype=float), self.asymptote, self.half)

    def to_dict(self) -> dict[str, Any]:
        """The JSON of ``gearsun optimize-a1``."""
        return {
            "p": self.p,
            "q": self.q,
            "r": self.r,
            "asymptote": self.asymptote,
            "asymptote_err": self.asymptote_err,
            "half": self.half,
            "half_err": self.half_err,
            "p_err": self.asymptote_err * self.q,
            "r_err": self.half_err * self.q,
            "a1_1pct": self.a1_for_error(0.01),
            "a1_01pct": self.a1_for_error(0.001),
            "points": [
                {"a1": float(a), "omega1": float(w)} for a, w in zip(self.a1, self.omega1, strict=True)
            ],
            "rules": self.rules,
            "paper": PAPER_EQ12,
            "paper_eq12_error_at_685": paper_eq12_error(685.0),
            "paper_eq12_error_at_6980": paper_eq12_error(6980.0),
        }


def paper_eq12_error(a1: float) -> float:
    """Relative distance of the paper's own eq. (12) from its asymptote at ``a1``."""
    p, q, r = PAPER_EQ12["p"], PAPER_EQ12["q"], PAPER_EQ12["r"]
    return 1.0 - (p * a1 / (q * a1 + r)) / (p / q)


def fit_omega1(a1: Any, omega1_values: Any, rules: list[str] | None = None) -> A1Fit:
    """Least-squares fit of eq. (12) (scipy.optimize.curve_fit), with standard errors.

    Examples
    --------
    >>> a = np.array([10.0, 30, 100, 300, 1000])
    >>> f = fit_omega1(a, 0.467 * a / (a + 15.0))
    >>> round(f.asymptote, 4), round(f.half, 3)
    (0.467, 15.0)
    """
    a = _validate.grid("a1", a1, positive=True)
    w = _validate.grid("omega1", omega1_values, positive=True)
    if a.size != w.size or a.size < 3:
        raise InputError("need at least three (a1, omega1) pairs of equal length")
    guess = (float(w.max()) * 1.01, float(np.median(a)) * 0.1)
    try:
        popt, pcov = curve_fit(_eq12, a, w, p0=guess, bounds=([0, 0], [np.inf, np.inf]), maxfev=20000)
    except RuntimeError as exc:
        raise InputError(f"eq. (12) could not be fitted: {exc}") from None
    err = np.sqrt(np.diag(pcov)) if np.all(np.isfinite(pcov)) else np.full(2, math.nan)
    return A1Fit(
        a1=a,
        omega1=w,
        asymptote=float(popt[0]),
        asymptote_err=float(err[0]),
        half=float(popt[1]),
        half_err=float(err[1]),
        rules=list(rules or []),
    )


def optimize_a1(
    a1_values: Any = (20, 40, 60, 100, 150, 250, 420, 685, 1200, 2500, 6980),
    base: ModelParams | None = None,
    **omega1_options: Any,
) -> tuple[A1Fit, list[dict[str, Any]]]:
    """omega1 for each a1 of the log model, and the fit of eq. (12)."""
    values = _validate.grid("a1_values", a1_values, positive=True)
    points = [omega1(Backlash.log(float(a)), base=base, **omega1_options) for a in values]
    fit = fit_omega1(values, [p["omega1"] for p in points], rules=[p["rule"] for p in points])
    return fit, points


#: The British spelling, kept as an alias: the CLI command is ``optimize-a1``.
optimise_a1 = optimize_a1
