"""Measurements that test each candidate cause of a disagreement with the
paper: the dead zone's chaotic-zone ends against transient length, initial
state, h and F_av; separation times against the integration tolerance; the
block of raised exponents near omega = 2 against the damped Mathieu
equation of the linearised contact."""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable
from concurrent.futures import Executor
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from gearsun.analysis.poincare import separation_time
from gearsun.errors import SolverError
from gearsun.lyapunov import lyapunov
from gearsun.params import Backlash, ModelParams
from gearsun.simulate import simulate
from gearsun.sweep import run_all

DEADZONE = Backlash.deadzone()


#: lyapunov's own transient, the one the initial-state grid and the parameter scans use
_DEFAULT_TRANSIENT = int(inspect.signature(lyapunov).parameters["transient"].default)


def _lam(params: ModelParams, backlash: Backlash = DEADZONE, **options: Any) -> float:
    try:
        return float(lyapunov(params, backlash, **options).value)
    except SolverError:
        return math.nan


def chaotic_run(omega: Any, lam: Any, margin: float, first: bool) -> float | None:
    """The first (``first``) or last omega of the longest run of points with
    lambda > ``margin``: a zone's start or end on a scan, None if none is chaotic."""
    from gearsun.study.optimize_a1 import zone_runs

    w = np.asarray(omega, dtype=float)
    runs = zone_runs(np.asarray(lam, dtype=float) > margin)
    if not runs:
        return None
    first_i, last_i = runs[0]  # the widest run (the earliest of equals)
    return float(w[first_i] if first else w[last_i])


def _lams_task(
    points: list[tuple[ModelParams, int, float, float]], options: dict[str, Any]
) -> dict[str, Any]:
    """The dead zone's exponent at each (params, transient, x0, v0). Runs in a worker."""
    return {"lambda": np.array([_lam(p, transient=n, x0=x0, v0=v0, **options) for p, n, x0, v0 in points])}


def zone_end_tests(
    base: ModelParams,
    windows: dict[str, tuple[float, float, bool]],
    margin: float,
    step: float = 0.01,
    transients: tuple[int, ...] = (200, 2000),
    grid: int = 5,
    factors: tuple[float, ...] = (0.9, 1.1),
    workers: int | str | None = None,
    executor: Executor | None = None,
    **options: Any,
) -> dict[str, Any]:
    """Each chaotic zone's edge at F_e = ``base.f_e`` under every candidate cause.

    ``windows``: name -> (omega_from, omega_to, first): the scan in which the
    edge lies, ``first`` for a zone's start (else its end). For each: the edge
    from zero initial conditions at every transient length; the share of a
    ``grid`` x ``grid`` set of initial states (x0 in [-2, 2], x0' in [-0.6,
    0.6]) that is chaotic at every omega, and the edge of the zone where any of
    them is; the edge with h and F_av scaled by ``factors``. ``options``: the
    exponent's settings (as the map computes a point). The exponents are
    computed on the worker pool (``workers``, or the caller's ``executor``)."""
    # Two passes over the same reading of the scans: the first only lists the
    # exponents it asks for (each once: the zero start at the default transient
    # is a point of both the transient scan and the initial-state grid), they
    # are computed side by side on the pool, and the second reads them.
    wanted: dict[tuple[Any, ...], int] = {}
    _zone_rows(base, windows, margin, step, transients, grid, factors, lambda key: wanted.setdefault(key, 0))
    keys = list(wanted)
    size = 16  # exponents per task: about 0.3 s each at the study's settings, 89 tasks for its windows
    tasks = [(keys[i : i + size], options) for i in range(0, len(keys), size)]
    results = run_all(
        _lams_task,
        tasks,
        lambda i: "the zone-end exponents failed",
        executor=executor,
        workers=workers,
        desc="zone ends",
    )
    values = [v for r in results for v in r["lambda"].tolist()]
    memo = dict(zip(keys, values, strict=True))
    return _zone_rows(base, windows, margin, step, transients, grid, factors, memo.__getitem__)


def _zone_rows(
    base: ModelParams,
    windows: dict[str, tuple[float, float, bool]],
    margin: float,
    step: float,
    transients: tuple[int, ...],
    grid: int,
    factors: tuple[float, ...],
    exponent: Callable[[tuple[ModelParams, int, float, float]], float],
) -> dict[str, Any]:
    """:func:`zone_end_tests`' reading, ``exponent`` giving lambda at (params, transient, x0, v0)."""
    out: dict[str, Any] = {"margin": margin, "transients": list(transients), "grid": grid}

    def lam(p: ModelParams, transient: int = _DEFAULT_TRANSIENT, x0: float = 0.0, v0: float = 0.0) -> float:
        return exponent((p, transient, x0, v0))

    x0s, v0s = np.linspace(-2.0, 2.0, grid), np.linspace(-0.6, 0.6, grid)
    for name, (lo, hi, first) in windows.items():
        omega = np.round(np.arange(lo, hi + step / 2, step), 10)
        row: dict[str, Any] = {"omega": omega.tolist(), "first": first}
        by_transient = {}
        for n in transients:
            lams = [lam(base.replace(omega=float(w)), transient=n) for w in omega]
            by_transient[str(n)] = {"lambda": lams, "edge": chaotic_run(omega, lams, margin, first)}
        row["transient"] = by_transient
        shares = []
        for w in omega:
            p = base.replace(omega=float(w))
            lams = [lam(p, x0=float(x), v0=float(v)) for x in x0s for v in v0s]
            shares.append(float(np.mean(np.asarray(lams) > margin)))
        row["initial_states"] = {
            "chaotic_share": shares,
            "edge_any": chaotic_run(omega, np.asarray(shares) - 1e-9, 0.0, first),
        }
        sens = {}
        for key in ("h", "f_av"):
            for f in factors:
                p = base.replace(**{key: getattr(base, key) * f})
                lams = [lam(p.replace(omega=float(w))) for w in omega]
                sens[f"{key} x {f:g}"] = chaotic_run(omega, lams, margin, first)
        row["parameters"] = sens
        out[name] = row
    return out


def npsi_windows(diagram: Any, value: int, lo: float, hi: float) -> list[tuple[float, float]]:
    """The runs of frequencies in [lo, hi] at which a bifurcation diagram's NPSI
    equals ``value``, as (first, last) omega."""
    from gearsun.study.optimize_a1 import zone_runs

    w = np.asarray(diagram.values, dtype=float)
    npsi = np.asarray(diagram.npsi)
    inside = (w >= lo) & (w <= hi) & (npsi == value)
    return sorted((float(w[a]), float(w[b])) for a, b in zone_runs(inside))


def separation_vs_tolerance(
    base: ModelParams,
    a1_values: tuple[float, ...],
    omegas: tuple[float, ...],
    rtols: tuple[float, ...] = (1e-8, 1e-10, 1e-12),
    periods: int = 120,
    tol: float = 0.05,
) -> dict[str, Any]:
    """Separation times (forcing periods, |x_a - x_b| > ``tol`` from zero initial
    conditions) of the dead zone and each log model at every rtol, beside the
    horizon the tolerance itself sets (the dead zone against itself at rtol
    1e-13), and the a1^-2 scaling's prediction of the gap between two a1:
    a model error delta ~ a1^-2 grown at the dead zone's exponent lambda
    separates after ln(tol / delta) / lambda, so two a1 differ by
    2 ln(a1_b / a1_a) / (lambda T) periods."""
    out: dict[str, Any] = {"rtols": list(rtols), "periods": periods, "tol": tol, "points": []}
    for w in omegas:
        p = base.replace(omega=float(w))
        ref = simulate(p, DEADZONE, periods=periods, rtol=1e-13, atol=1e-15, max_steps=10**7)
        row: dict[str, Any] = {"omega": float(w), "lambda": _lam(p, method="tangent", rtol=1e-10, atol=1e-12)}
        for rtol in rtols:
            opts = {"rtol": rtol, "atol": rtol * 1e-2, "max_steps": 10**7}
            dz = simulate(p, DEADZONE, periods=periods, **opts)
            cell = {"horizon": separation_time(dz, ref, tol) / p.period}
            for a1 in a1_values:
                log = simulate(p, Backlash.log(a1), periods=periods, **opts)
                cell[f"{a1:g}"] = separation_time(dz, log, tol) / p.period
            row[f"{rtol:g}"] = cell
        lam = row["lambda"]
        if len(a1_values) >= 2 and lam > 0:
            a, b = a1_values[0], a1_values[-1]
            row["predicted_gap"] = 2.0 * math.log(b / a) / (lam * p.period)
        out["points"].append(row)
    return out


def _mathieu_exponent(omega: float, h: float, alpha: float) -> tuple[float, bool]:
    """Largest Floquet exponent of x'' + 2h x' + (1 + alpha cos omega t) x = 0
    (scipy, the fundamental matrix over one period) and whether the two
    multipliers are real (inside a parametric resonance tongue)."""
    period = 2 * math.pi / omega

    def rhs(t: float, y: np.ndarray) -> list[float]:
        k = 1.0 + alpha * math.cos(omega * t)
        return [y[1], -2 * h * y[1] - k * y[0], y[3], -2 * h * y[3] - k * y[2]]

    y = solve_ivp(rhs, (0.0, period), [1.0, 0.0, 0.0, 1.0], rtol=1e-11, atol=1e-13).y[:, -1]
    mu = np.linalg.eigvals(np.array([[y[0], y[2]], [y[1], y[3]]]))
    real = bool(np.all(np.abs(np.imag(mu)) < 1e-9))
    return float(np.max(np.log(np.abs(mu))) / period), real


def mathieu_block(base: ModelParams, lyap_map: Any | None = None, rise: float = 1e-3) -> dict[str, Any]:
    """The principal parametric resonance of the linearised contact near omega = 2.

    With the teeth in contact (small F_e) the dead zone is linear: the damped
    Mathieu equation x'' + 2h x' + (1 + alpha cos omega t) x = 0 about the
    static deflection. Outside its tongue the multipliers are a complex pair
    and lambda = -h exactly; inside they are real and lambda rises above -h
    (still negative: alpha is below the 4h needed for instability). The
    tongue's edges by bisection on whether the multipliers are real (scipy);
    the F_e at which the contact orbit first touches |x| = 1, ending the
    linear regime, by bisection on the dead zone's orbit (gearsun); and,
    given the Lyapunov map, its points at omega 1.8-2.2 with F_e below 0.8 x
    the grazing F_e against the Mathieu exponent at their omega, and the
    omega over which they rise above -h by more than ``rise``."""
    h, alpha = base.h, base.alpha

    def inside(w: float) -> float:
        return 1.0 if _mathieu_exponent(w, h, alpha)[1] else -1.0

    lower = brentq(inside, 1.8, 2.0, xtol=1e-6)
    upper = brentq(inside, 2.0, 2.3, xtol=1e-6)
    lam_centre = _mathieu_exponent(2.0, h, alpha)[0]

    def grazes(f_e: float, w: float) -> float:
        tr = simulate(
            base.replace(omega=w, f_e=f_e), DEADZONE, periods=4, transient=300, samples_per_period=256
        )
        return float(np.min(np.abs(tr.x))) - 1.0

    omega_g = 0.5 * (lower + min(upper, 2.0))
    f_graze = brentq(grazes, 1e-4, 0.05, args=(omega_g,), xtol=1e-5)
    out: dict[str, Any] = {
        "h": h,
        "alpha": alpha,
        "tongue": [lower, upper],
        "lambda_at_2": lam_centre,
        "instability_alpha": 4 * h,
        "grazing_f_e": f_graze,
        "grazing_omega": omega_g,
    }
    if lyap_map is not None:
        # the map's points with the teeth in contact (F_e well below grazing)
        # near omega = 2: their exponent should be the Mathieu exponent there
        w = np.asarray(lyap_map.omega, dtype=float)
        f = np.asarray(lyap_map.f_e, dtype=float)
        lam = np.asarray(lyap_map.values, dtype=float)
        cols = np.nonzero((w >= 1.8) & (w <= 2.2))[0]
        rows = np.nonzero(f <= 0.8 * f_graze)[0]
        linear = {int(c): _mathieu_exponent(float(w[c]), h, alpha)[0] for c in cols}
        diffs = [abs(lam[r, c] - linear[int(c)]) for r in rows for c in cols if np.isfinite(lam[r, c])]
        raised = [int(c) for c in cols if np.any(lam[rows, c] > -h + rise)]
        out["map"] = {
            "points": len(diffs),
            "largest_difference": float(max(diffs)) if diffs else None,
            "f_e_max": float(f[rows].max()) if rows.size else None,
            "omega_raised": [float(w[raised[0]]), float(w[raised[-1]])] if raised else None,
            "omega_step": float(w[1] - w[0]) if w.size > 1 else None,
        }
    return out
