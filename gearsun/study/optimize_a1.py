"""Optimisation of the log model's coefficient a1 (paper section 3.3, Figs. 4, 7 and 9).

What the paper calls "2T-periodic" below omega = 0.5 is read from its NPSI
diagrams (Fig. 4b): the number of phase-stream intersections, the crossings of
x' = 0 from negative to positive per forcing period, is 2.  The motion there
is T-periodic (its stroboscopic map has period 1): the orbit has two distinct
minima per forcing period, a loop in the phase portrait, not a period
doubling.  The dead zone has no such zone; the log model has one that narrows
as a1 grows and closes near a1 = 450 (the paper's "around 450").

Two readings of omega1(a1), both computed from one scan per a1:

* **zone** (the paper's): the edges of the 2T zone, where NPSI = 2 with
  stroboscopic period 1, on a scan over ``omega_range``; the widest run of such
  points is the zone, and both of its edges are refined by bisection to
  ``resolution``.  The edge that follows the paper's eq. (12) is its omega1.
* **jump**: the largest rise of the periodic amplitude (max x) between
  neighbouring frequencies, refined by bisection on the amplitude half-way
  between the two sides; it exists for every a1 and for the dead zone.

eq. (12), omega1 = p a1 / (q a1 + r), has two free parameters (the asymptote
A = p / q and c = r / q); it is fitted by least squares to each reading.
"""

from __future__ import annotations

import math
from concurrent.futures import Executor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import curve_fit

from gearsun import _validate, paper
from gearsun.analysis.bifurcation import bifurcation, npsi, steady_state, stroboscopic_period
from gearsun.errors import InputError, SolverError
from gearsun.params import Backlash, ModelParams
from gearsun.results import short_repr
from gearsun.store import open_store
from gearsun.sweep import run_all

#: eq. (12) of the paper
PAPER_EQ12 = paper.EQ12

#: The rule that decides whether a frequency is in the paper's 2T zone.
ZONE_RULE = "NPSI = 2 (two distinct minima per forcing period) with stroboscopic period 1"
JUMP_RULE = "largest rise of the periodic amplitude max x between neighbouring frequencies"

#: The scan of every a1: it holds the zone from its opening (a1 between 25
#: and 30) to its closing, and the dead zone's amplitude jump (0.470).
OMEGA_RANGE = (0.25, 0.50)
N_SCAN = 101

_SETTINGS = {"transient": 300, "record": 100, "rtol": 1e-9, "atol": 1e-11, "npsi_tol": 1e-5}


def _state(omega: float, a1: float | None, base: ModelParams, s: dict[str, Any]) -> tuple[int, int, float]:
    """(stroboscopic period, NPSI, max x) of the steady state from zero initial
    conditions; the settings are the bifurcation diagrams' (Fig. 4)."""
    model = Backlash.deadzone() if a1 is None else Backlash.log(a1)
    maxima, minima, points = steady_state(base.replace(omega=omega), model, s)
    amp = float(maxima.max()) if maxima.size else math.nan
    return stroboscopic_period(points), npsi(minima, s["npsi_tol"]), amp


def in_zone(period: Any, count: Any) -> np.ndarray:
    """True where a state belongs to the 2T zone: NPSI = 2 and stroboscopic period 1."""
    return (np.asarray(count) == 2) & (np.asarray(period) == 1)


def zone_runs(flags: Any) -> list[tuple[int, int]]:
    """First and last index of every run of True in ``flags``, widest first.

    Examples
    --------
    >>> zone_runs([0, 1, 1, 0, 1, 1, 1, 0])
    [(4, 6), (1, 2)]
    """
    f = np.asarray(flags, dtype=bool)
    runs, i = [], 0
    while i < f.size:
        if f[i]:
            j = i
            while j + 1 < f.size and f[j + 1]:
                j += 1
            runs.append((i, j))
            i = j + 1
        else:
            i += 1
    return sorted(runs, key=lambda r: (r[0] - r[1], r[0]))


def detect_jump(amplitude: Any) -> int:
    """Index i of the largest rise amplitude[i+1] - amplitude[i] (the jump reading).

    Examples
    --------
    >>> detect_jump([1.0, 1.01, 1.02, 1.3, 1.31])
    2
    """
    rise = np.diff(np.asarray(amplitude, dtype=float))
    if rise.size == 0 or not np.any(np.isfinite(rise)):
        raise InputError("no amplitude jump: the sweep is too short or every point failed")
    return int(np.nanargmax(rise))


def bisect(inside: Any, a: float, b: float, resolution: float) -> tuple[float, float]:
    """Shrink [a, b] with ``inside(a) != inside(b)`` to ``resolution``; a point
    whose integration fails ends the refinement where it stands.

    Examples
    --------
    >>> lo, hi = bisect(lambda w: w < 0.4321, 0.4, 0.5, 1e-6)
    >>> round(0.5 * (lo + hi), 5)
    0.4321
    """
    left = inside(a)
    while b - a > resolution:
        mid = 0.5 * (a + b)
        try:
            side = inside(mid)
        except SolverError:
            break
        a, b = (mid, b) if side == left else (a, mid)
    return a, b


def _readings_task(
    a1: float, base: dict[str, float], grid: np.ndarray, resolution: float, settings: dict[str, Any]
) -> dict[str, np.ndarray]:
    """Both readings for one a1 (NaN a1: the dead zone). Runs in a worker."""
    p = ModelParams(**base)
    model_a1 = None if math.isnan(a1) else float(a1)
    states = []
    for w in grid:
        try:
            states.append(_state(float(w), model_a1, p, settings))
        except SolverError:
            states.append((0, 0, math.nan))
    period = np.array([s[0] for s in states])
    count = np.array([s[1] for s in states])
    amp = np.array([s[2] for s in states])
    flags = in_zone(period, count)
    runs = zone_runs(flags)
    edges = np.full(4, np.nan)  # lower edge bracket, upper edge bracket
    if runs:
        i, j = runs[0]

        def zone(w: float) -> bool:
            per, n, _ = _state(w, model_a1, p, settings)
            return bool(in_zone(per, n))

        if i > 0:
            edges[0:2] = bisect(zone, float(grid[i - 1]), float(grid[i]), resolution)
        if j + 1 < grid.size:
            edges[2:4] = bisect(zone, float(grid[j]), float(grid[j + 1]), resolution)
    k = detect_jump(amp)
    threshold = 0.5 * (amp[k] + amp[k + 1])

    def below(w: float) -> bool:
        return bool(_state(w, model_a1, p, settings)[2] < threshold)

    jump = np.array(bisect(below, float(grid[k]), float(grid[k + 1]), resolution))
    pieces = np.array([[grid[a], grid[b]] for a, b in runs], dtype=float).reshape(-1, 2)
    return {"period": period, "npsi": count, "amplitude": amp, "edges": edges, "jump": jump, "pieces": pieces}


def _eq12(a1: np.ndarray, asymptote: float, half: float) -> np.ndarray:
    return asymptote * a1 / (a1 + half)


#: The paper's eq. (12) (in :mod:`gearsun.paper`, beside its coefficients).
paper_eq12 = paper.eq12


@dataclass(frozen=True)
class A1Fit:
    """omega1(a1) = p a1 / (q a1 + r) fitted to measured points.

    The form has two free parameters, the asymptote A = p / q and the
    half-way coefficient c = r / q; p, q, r are reported with q fixed at the
    paper's 0.364 so that they compare with eq. (12) directly.
    """

    __repr__ = short_repr

    a1: np.ndarray
    omega1: np.ndarray
    asymptote: float
    asymptote_err: float
    half: float
    half_err: float
    rules: list[str] = field(default_factory=list)
    reading: str = ""
    #: the fit's 2 x 2 covariance of (asymptote, half); None: the diagonal of the errors above
    covariance: tuple[tuple[float, float], tuple[float, float]] | None = None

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

    @property
    def residuals(self) -> np.ndarray:
        """Measured minus fitted omega1 at every point."""
        return self.omega1 - self.predict(self.a1)

    def a1_for_error(self, error: float) -> float:
        """The a1 at which omega1 is ``error`` (relative) below the asymptote: c (1 - e) / e."""
        return self.a1_below(error, absolute=False)[0]

    def a1_below(self, distance: float, absolute: bool = True) -> tuple[float, float]:
        """The a1 at which omega1 lies ``distance`` below the asymptote, and its
        standard error from the fit's full covariance (first-order propagation).

        ``absolute`` (the paper's reading of its "1 %" and "0.1 %"): omega1 =
        A - d, so a1 = c (A - d) / d; else relative: omega1 = A (1 - d), a1 =
        c (1 - d) / d, which does not depend on A.

        Examples
        --------
        >>> f = A1Fit(np.ones(3), np.ones(3), 0.17 / 0.364, 0.0, 5.451 / 0.364, 0.0)
        >>> round(f.a1_below(0.01)[0], 1), round(f.a1_below(0.001)[0])
        (684.4, 6979)
        """
        d = _validate.real("distance", distance, minimum=0.0, strict=True)
        a, c = self.asymptote, self.half
        if absolute:
            value, grad = c * (a - d) / d, np.array([c / d, (a - d) / d])
        else:
            value, grad = c * (1.0 - d) / d, np.array([0.0, (1.0 - d) / d])
        cov = (
            np.asarray(self.covariance, dtype=float)
            if self.covariance is not None
            else np.diag([self.asymptote_err**2, self.half_err**2])
        )
        return float(value), float(np.sqrt(max(float(grad @ cov @ grad), 0.0)))

    def bootstrap(self, n: int = 1000, seed: int = 0) -> dict[str, Any]:
        """The fit's uncertainty by resampling its (a1, omega1) points with
        replacement and fitting again, ``n`` times: where eq. (12)'s form does
        not fit exactly (systematic residuals), curve_fit's errors, which
        assume independent noise about the right curve, understate it.
        Standard deviations of the asymptote, r/q and the criterion's a1."""
        n = _validate.count("n", n, minimum=20, maximum=100000)
        rng = np.random.default_rng(seed)
        rows = []
        for _ in range(n):
            idx = rng.integers(0, self.a1.size, self.a1.size)
            if np.unique(self.a1[idx]).size < 3:
                continue
            try:
                f = fit_omega1(self.a1[idx], self.omega1[idx])
            except InputError:
                continue
            rows.append(
                [f.asymptote, f.half, f.a1_below(0.01)[0], f.a1_below(0.001)[0], f.a1_below(0.01, False)[0]]
            )
        arr = np.array(rows)
        keys = ("asymptote", "half", "a1_1pct", "a1_01pct", "a1_1pct_relative")
        return {
            "resamples": int(arr.shape[0]),
            **{f"{k}_std": float(np.std(arr[:, i], ddof=1)) for i, k in enumerate(keys)},
            **{f"{k}_median": float(np.median(arr[:, i])) for i, k in enumerate(keys)},
        }

    def predict(self, a1: Any) -> np.ndarray:
        """omega1 at ``a1`` from the fit."""
        return _eq12(np.asarray(a1, dtype=float), self.asymptote, self.half)

    def to_dict(self) -> dict[str, Any]:
        """The fit's JSON (one reading of ``gearsun optimize-a1 --json``)."""
        res = self.residuals
        return {
            "reading": self.reading,
            "p": self.p,
            "q": self.q,
            "r": self.r,
            "asymptote": self.asymptote,
            "asymptote_err": self.asymptote_err,
            "half": self.half,
            "half_err": self.half_err,
            "p_err": self.asymptote_err * self.q,
            "r_err": self.half_err * self.q,
            # the paper's criterion: 0.01 and 0.001 in omega below the asymptote
            # (its eq. (12) gives its 685 and 6980 so); the relative reading beside it
            **{
                f"a1_{name}{suffix}": value
                for name, d in (("1pct", 0.01), ("01pct", 0.001))
                for suffix, value in zip(("", "_err"), self.a1_below(d, absolute=True), strict=True)
            },
            **{
                f"a1_{name}_relative{suffix}": value
                for name, d in (("1pct", 0.01), ("01pct", 0.001))
                for suffix, value in zip(("", "_err"), self.a1_below(d, absolute=False), strict=True)
            },
            "covariance": None if self.covariance is None else [list(r) for r in self.covariance],
            "rms_residual": float(np.sqrt(np.mean(res**2))),
            "max_residual": float(np.max(np.abs(res))),
            "points": [
                {"a1": float(a), "omega1": float(w), "residual": float(e)}
                for a, w, e in zip(self.a1, self.omega1, res, strict=True)
            ],
            "rules": self.rules,
        }


def paper_eq12_error(a1: float) -> float:
    """Relative distance of the paper's own eq. (12) from its asymptote at ``a1``."""
    return 1.0 - float(paper_eq12(a1)) / (PAPER_EQ12["p"] / PAPER_EQ12["q"])


def superharmonic_resonance(a1: Any, f_av: float) -> np.ndarray:
    """The 2:1 superharmonic resonance of the log model's contact linearised
    about its static deflection: f(x_s) = F_av gives the stiffness
    f'(x_s) = 1 - exp(-a1 F_av), its natural frequency sqrt of that, and
    the resonance at half of it, 0.5 sqrt(1 - exp(-a1 F_av)), where the
    response's second harmonic is resonant and a second minimum appears."""
    a = np.asarray(a1, dtype=float)
    return 0.5 * np.sqrt(1.0 - np.exp(-a * float(f_av)))


def paper_eq12_distance(a1: float) -> float:
    """Absolute distance in omega of the paper's own eq. (12) below its asymptote at
    ``a1``: 0.0100 at 685 and 0.0010 at 6980, the paper's criterion."""
    return PAPER_EQ12["p"] / PAPER_EQ12["q"] - float(paper_eq12(a1))


def paper_eq12_a1_below(distance: float) -> float:
    """The a1 at which the paper's own eq. (12) lies ``distance`` in omega below
    its asymptote: r (p/q - d) / (q d), 684.4 for 0.01 and 6979 for 0.001."""
    p, q, r = PAPER_EQ12["p"], PAPER_EQ12["q"], PAPER_EQ12["r"]
    return r * (p / q - distance) / (q * distance)


def fit_omega1(a1: Any, omega1_values: Any, rules: list[str] | None = None, reading: str = "") -> A1Fit:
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
    finite = bool(np.all(np.isfinite(pcov)))
    err = np.sqrt(np.diag(pcov)) if finite else np.full(2, math.nan)
    return A1Fit(
        a1=a,
        omega1=w,
        asymptote=float(popt[0]),
        asymptote_err=float(err[0]),
        half=float(popt[1]),
        half_err=float(err[1]),
        rules=list(rules or []),
        reading=reading,
        covariance=((float(pcov[0, 0]), float(pcov[0, 1])), (float(pcov[1, 0]), float(pcov[1, 1])))
        if finite
        else None,
    )


@dataclass(frozen=True)
class A1Study:
    """omega1(a1) by both readings, their eq. (12) fits and where the 2T zone closes.

    ``points``: one dict per a1 (its zone's edges and pieces, the jump, the
    scan); ``zone_fit``: eq. (12) fitted to the zone edge that is the
    paper's omega1 (``zone_edge``: "lower", see :func:`optimize_a1`; None
    with fewer than three a1 that have a zone); ``other_edge_fit``: the same for the other
    edge; ``jump_fit``: the amplitude-jump reading; ``closes``: the a1
    bracket in which the zone disappears (None if every a1 had one or none).
    """

    __repr__ = short_repr

    points: list[dict[str, Any]]
    zone_fit: A1Fit | None
    zone_edge: str
    other_edge_fit: A1Fit | None
    jump_fit: A1Fit
    closes: dict[str, Any] | None
    settings: dict[str, Any]

    @property
    def fit(self) -> A1Fit:
        """The paper's reading when it can be fitted, else the jump reading."""
        return self.zone_fit if self.zone_fit is not None else self.jump_fit

    def to_dict(self) -> dict[str, Any]:
        """The JSON of ``gearsun optimize-a1``: both readings, the zone's closing, the points."""
        return {
            "zone": None if self.zone_fit is None else self.zone_fit.to_dict(),
            "zone_edge": self.zone_edge,
            "zone_rule": ZONE_RULE,
            "other_edge": None if self.other_edge_fit is None else self.other_edge_fit.to_dict(),
            "jump": self.jump_fit.to_dict(),
            "jump_rule": JUMP_RULE,
            "zone_closes": self.closes,
            "paper": PAPER_EQ12,
            "paper_eq12_error_at_685": paper_eq12_error(685.0),
            "paper_eq12_error_at_6980": paper_eq12_error(6980.0),
            "paper_eq12_distance_at_685": paper_eq12_distance(685.0),
            "paper_eq12_distance_at_6980": paper_eq12_distance(6980.0),
            "paper_eq12_a1_1pct": paper_eq12_a1_below(0.01),
            "paper_eq12_a1_01pct": paper_eq12_a1_below(0.001),
            "omega1_points": [{k: v for k, v in p.items() if not k.startswith("scan")} for p in self.points],
            "settings": self.settings,
        }


def _point(a1: float, res: dict[str, np.ndarray], grid: np.ndarray) -> dict[str, Any]:
    e = res["edges"]
    mid = [0.5 * (e[0] + e[1]), 0.5 * (e[2] + e[3])]
    has_zone = bool(res["pieces"].size)
    return {
        "a1": float(a1),
        "has_zone": has_zone,
        "zone_lower": float(mid[0]) if has_zone else None,
        "zone_upper": float(mid[1]) if has_zone else None,
        "zone_lower_bracket": e[0:2].tolist() if has_zone else None,
        "zone_upper_bracket": e[2:4].tolist() if has_zone else None,
        "zone_pieces": res["pieces"].tolist(),
        "jump": float(0.5 * (res["jump"][0] + res["jump"][1])),
        "jump_bracket": res["jump"].tolist(),
        "scan_omega": grid.tolist(),
        "scan_npsi": res["npsi"].tolist(),
        "scan_period": res["period"].tolist(),
        "scan_max_x": res["amplitude"].tolist(),
    }


def _closing(
    points: list[dict[str, Any]],
    base: ModelParams,
    settings: dict[str, Any],
    executor: Executor | None,
    workers: int | str | None,
    store: str | Path | None = None,
    n_local: int = 41,
    ratio: float = 1.002,
) -> dict[str, Any] | None:
    """The a1 bracket (to a factor ``ratio``) in which the zone disappears:
    bisection in log a1 between the last a1 with a zone and the next without,
    each probe a scan of ``n_local`` frequencies around the zone's last place
    (a zone narrower than that scan's step is not seen). With a ``store``,
    each probe's answer is kept as it is found, so an interrupted bisection
    started again carries on from its last probe."""
    with_zone = [p for p in points if p["has_zone"]]
    if not with_zone:
        return None
    last = max(with_zone, key=lambda p: p["a1"])
    later = [p for p in points if p["a1"] > last["a1"] and not p["has_zone"]]
    if not later:
        return None
    lo_a, hi_a = last["a1"], min(p["a1"] for p in later)
    centre = [v for v in (last["zone_lower"], last["zone_upper"]) if v is not None and math.isfinite(v)]
    w_lo, w_hi = (min(centre) - 0.01, max(centre) + 0.01) if centre else (0.3, 0.5)
    local = np.linspace(w_lo, w_hi, n_local)

    def has_zone(a1: float) -> bool:
        d = bifurcation(
            Backlash.log(a1),
            omega=local,
            base=base,
            transient=settings["transient"],
            record=settings["record"],
            rtol=settings["rtol"],
            atol=settings["atol"],
            npsi_tol=settings["npsi_tol"],
            executor=executor,
            workers=workers,
            progress=False,
        )
        per = np.array([stroboscopic_period(q) for q in d.poincare])
        return bool(np.any(in_zone(per, d.npsi)))

    probes = open_store(
        store,
        {
            "kind": "zone-closing",
            "bracket": [lo_a, hi_a],
            "omega": local.tolist(),
            "ratio": ratio,
            "base": base.to_dict(),
            "settings": settings,
        },
    )
    k = 0
    while hi_a / lo_a > ratio:
        mid = math.sqrt(lo_a * hi_a)
        # the bisection is determined by its start, so probe k is always at the same a1
        kept = probes.load(k) if probes is not None else None
        if kept is not None and float(kept["a1"]) == mid:
            found = bool(kept["has_zone"])
        else:
            found = has_zone(mid)
            if probes is not None:
                probes.save(k, {"a1": np.array(mid), "has_zone": np.array(found)})
        lo_a, hi_a = (mid, hi_a) if found else (lo_a, mid)
        k += 1
    return {
        "a1": math.sqrt(lo_a * hi_a),
        "bracket": [lo_a, hi_a],
        "omega_scan": [float(w_lo), float(w_hi), n_local],
        "omega_step": float(local[1] - local[0]),
    }


def omega1_readings(
    a1_values: Any,
    base: ModelParams | None = None,
    omega_range: tuple[float, float] = OMEGA_RANGE,
    n_scan: int = N_SCAN,
    resolution: float = 2e-5,
    executor: Executor | None = None,
    workers: int | str | None = None,
    store: str | Path | None = None,
    progress: bool = True,
    **settings: Any,
) -> list[dict[str, Any]]:
    """Both readings of omega1 for each a1 (``math.nan`` in ``a1_values``: the dead zone).

    One task per a1 on the sweep machinery (executor, store, progress): a
    scan of ``n_scan`` frequencies, then bisection of the zone's two edges and
    of the amplitude jump to ``resolution``. ``settings`` override the
    bifurcation diagrams' transient, record, rtol, atol and npsi_tol.
    """
    base = base if base is not None else ModelParams.paper()
    values = np.asarray(a1_values, dtype=float).ravel()
    if values.size == 0 or np.any(values[np.isfinite(values)] <= 0) or np.any(np.isinf(values)):
        raise InputError("a1 values must be positive (NaN for the dead zone)")
    lo, hi = (_validate.real("omega_range", v, minimum=0.0, strict=True) for v in omega_range)
    if not lo < hi:
        raise InputError(f"omega_range must be increasing, got {omega_range}")
    n_scan = _validate.count("n_scan", n_scan, minimum=3, maximum=10**4)
    resolution = _validate.real("resolution", resolution, minimum=0.0, strict=True)
    unknown = set(settings) - set(_SETTINGS)
    if unknown:
        raise InputError(f"unknown settings: {', '.join(sorted(unknown))}")
    s = {**_SETTINGS, **settings}
    grid = np.linspace(lo, hi, n_scan)
    tasks = [(float(a), base.to_dict(), grid, resolution, s) for a in values]
    chunk_store = open_store(
        store,
        {
            "kind": "omega1",
            "a1": [None if math.isnan(a) else float(a) for a in values],
            "base": base.to_dict(),
            "grid": grid.tolist(),
            "resolution": resolution,
            "settings": s,
        },
    )
    results = run_all(
        _readings_task,
        tasks,
        lambda i: f"omega1 failed for a1 = {values[i]:g}",
        executor=executor,
        workers=workers,
        store=chunk_store,
        progress=progress,
        desc="omega1(a1)",
    )
    return [_point(a, r, grid) for a, r in zip(values, results, strict=True)]


def omega1(backlash: Backlash, base: ModelParams | None = None, **options: Any) -> dict[str, Any]:
    """Both readings of omega1 for one model (the log model or the dead zone); see
    :func:`omega1_readings` for the options."""
    if backlash.model not in ("log", "deadzone"):
        raise InputError(f"omega1 is defined for the log model and the dead zone, not {backlash.model}")
    a1 = math.nan if backlash.model == "deadzone" else float(backlash.a1)
    point = omega1_readings([a1], base=base, progress=False, **options)[0]
    point["model"] = backlash.name
    return point


def optimize_a1(
    a1_values: Any = (
        20,
        25,
        30,
        40,
        50,
        60,
        80,
        100,
        125,
        150,
        200,
        250,
        300,
        350,
        400,
        420,
        450,
        685,
        1200,
        6980,
    ),
    base: ModelParams | None = None,
    executor: Executor | None = None,
    workers: int | str | None = None,
    store: str | Path | None = None,
    progress: bool = True,
    closing: bool = True,
    **options: Any,
) -> A1Study:
    """omega1 for each a1 of the log model by both readings, the fits of eq. (12)
    and (``closing``) the a1 at which the 2T zone disappears.

    The paper's omega1 is the zone's lower edge, by what happens there: it is
    where the 2T motion begins along the diagram as omega rises (the paper's
    definition, the last frequency "in which a 2T-periodic solution does not
    appear"), and the only edge that moves with a1 over the whole range:
    above a1 of about 100 the upper edge is the primary resonance's fold,
    within 0.002 of the same amplitude jump for every a1
    (:mod:`gearsun.study.zone_edges` measures both). Each edge's RMS
    distance from the paper's eq. (12) is kept as a check, not as the rule.
    """
    values = _validate.grid("a1_values", a1_values, positive=True)
    base = base if base is not None else ModelParams.paper()
    points = omega1_readings(
        values, base=base, executor=executor, workers=workers, store=store, progress=progress, **options
    )
    jump = fit_omega1(
        values, [p["jump"] for p in points], rules=[JUMP_RULE] * len(points), reading="amplitude jump"
    )
    zoned = [p for p in points if p["has_zone"]]
    fits: dict[str, A1Fit | None] = {}
    distance: dict[str, float] = {}
    for edge in ("lower", "upper"):
        pts = [p for p in zoned if p[f"zone_{edge}"] is not None and math.isfinite(p[f"zone_{edge}"])]
        a = np.array([p["a1"] for p in pts])
        w = np.array([p[f"zone_{edge}"] for p in pts])
        distance[edge] = float(np.sqrt(np.mean((w - paper_eq12(a)) ** 2))) if pts else math.inf
        fits[edge] = (
            fit_omega1(a, w, rules=[ZONE_RULE] * len(pts), reading=f"2T zone, {edge} edge")
            if len(pts) >= 3
            else None
        )
    edge, other = "lower", "upper"
    s = {**_SETTINGS, **{k: v for k, v in options.items() if k in _SETTINGS}}
    settings = {
        **s,
        "omega_range": list(options.get("omega_range", OMEGA_RANGE)),
        "n_scan": options.get("n_scan", N_SCAN),
        "resolution": options.get("resolution", 2e-5),
        "edge_rms_to_paper_eq12": distance,
    }
    closes = (
        _closing(points, base, s, executor, workers, store=None if store is None else Path(store) / "closing")
        if closing
        else None
    )
    return A1Study(points, fits[edge], edge, fits[other], jump, closes, settings)


#: The British spelling, kept as an alias: the CLI command is ``optimize-a1``.
optimise_a1 = optimize_a1
