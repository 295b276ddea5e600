"""Quantitative comparison of backlash models against the exact dead zone."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gearsun import _validate, paper, plots
from gearsun.analysis.bifurcation import BifurcationDiagram, bifurcation
from gearsun.analysis.poincare import poincare_section, separation_time, time_histories
from gearsun.errors import InputError
from gearsun.maps import LyapunovMap, lyapunov_map
from gearsun.params import Backlash, ModelParams
from gearsun.results import short_repr
from gearsun.study.agreement import agreement
from gearsun.study.uncertainty import SIGNIFICANCE, compare_values, dimension_convergence, exponent_scatter

#: The paper's map compute times (section 3.1), seconds.
PAPER_SECONDS = paper.SECONDS
#: The paper's chaotic zones of the dead zone at F_e = 0.1.
PAPER_ZONES = paper.ZONES


def map_metrics(
    reference: np.ndarray, values: np.ndarray, threshold: float = 0.0, margin: float = 0.0
) -> dict[str, float]:
    """Agreement of two exponent maps on the same grid.

    ``accuracy``: fraction of points classified alike (chaotic: lambda >
    threshold); ``iou``: intersection over union of the chaotic sets;
    ``correlation`` (Pearson) and ``rms`` of lambda; points where either map
    is NaN are left out and counted in ``excluded``.  ``margin`` is the
    uncertainty of one finite-time exponent: points where either map is
    within it of the threshold cannot be classified, and are counted in
    ``marginal`` (a fraction); ``decided_accuracy`` is the accuracy over the
    others.

    Examples
    --------
    >>> ref = np.array([[-0.1, 0.1], [0.1, 0.1]])
    >>> map_metrics(ref, np.array([[-0.1, 0.1], [-0.1, 0.1]]))["iou"]
    0.6666666666666666
    """
    ref = np.asarray(reference, dtype=float)
    val = np.asarray(values, dtype=float)
    if ref.shape != val.shape:
        raise ValueError(f"maps of different shapes: {ref.shape} and {val.shape}")
    ok = np.isfinite(ref) & np.isfinite(val)
    r, v = ref[ok], val[ok]
    cr, cv = r > threshold, v > threshold
    union = np.count_nonzero(cr | cv)
    unsure = (np.abs(r - threshold) <= margin) | (np.abs(v - threshold) <= margin)
    corr = float(np.corrcoef(r, v)[0, 1]) if r.size > 1 and r.std() > 0 and v.std() > 0 else math.nan
    return {
        "accuracy": float(np.mean(cr == cv)) if r.size else math.nan,
        "iou": float(np.count_nonzero(cr & cv) / union) if union else 1.0,
        "correlation": corr,
        "rms": float(np.sqrt(np.mean((r - v) ** 2))) if r.size else math.nan,
        "excluded": int(np.count_nonzero(~ok)),
        "margin": float(margin),
        "marginal": float(np.mean(unsure)) if r.size else math.nan,
        "decided_accuracy": float(np.mean(cr[~unsure] == cv[~unsure])) if np.any(~unsure) else math.nan,
    }


def contour_points(values: np.ndarray, n: int, threshold: float = 0.0) -> list[tuple[int, int]]:
    """Up to ``n`` grid points (row, column) of a map next to its lambda =
    ``threshold`` contour (a neighbour to the right or above has the other
    sign), spread evenly along the list of such points: where the sign test
    is decided, so where its uncertainty matters.

    Examples
    --------
    >>> contour_points(np.array([[-1.0, 1.0], [-1.0, -1.0]]), 5)
    [(0, 0), (0, 1), (1, 1)]
    """
    v = np.asarray(values, dtype=float)
    side = np.where(np.isfinite(v), v > threshold, False)
    near = np.zeros(v.shape, dtype=bool)
    right = side[:, 1:] != side[:, :-1]
    up = side[1:, :] != side[:-1, :]
    near[:, :-1] |= right
    near[:, 1:] |= right
    near[:-1, :] |= up
    near[1:, :] |= up
    near &= np.isfinite(v)
    idx = np.argwhere(near)
    if idx.shape[0] <= n:
        return [(int(r), int(c)) for r, c in idx]
    pick = np.linspace(0, idx.shape[0] - 1, n).round().astype(int)
    return [(int(idx[i, 0]), int(idx[i, 1])) for i in pick]


def zones(omega: np.ndarray, chaotic: np.ndarray) -> list[tuple[float, float]]:
    """The omega intervals of the runs of ``chaotic`` (True) values, with their
    ends half-way to the neighbouring samples.

    Examples
    --------
    >>> zones(np.array([0.8, 0.9, 1.0, 1.1, 1.2]), np.array([False, True, True, False, True]))
    [(0.85, 1.05), (1.15, 1.2)]
    """
    w = np.asarray(omega, dtype=float)
    c = np.asarray(chaotic, dtype=bool)
    out = []
    i = 0
    while i < c.size:
        if not c[i]:
            i += 1
            continue
        j = i
        while j + 1 < c.size and c[j + 1]:
            j += 1
        lo = w[i] if i == 0 else 0.5 * (w[i - 1] + w[i])
        hi = w[j] if j == c.size - 1 else 0.5 * (w[j] + w[j + 1])
        out.append((round(float(lo), 12), round(float(hi), 12)))
        i = j + 1
    return out


def extrema_distance(a: np.ndarray, b: np.ndarray) -> float:
    """Symmetric Hausdorff distance between two sets of extrema values."""
    a, b = np.sort(np.asarray(a, dtype=float)), np.sort(np.asarray(b, dtype=float))
    if a.size == 0 or b.size == 0:
        return math.nan if a.size != b.size else 0.0

    def one_way(x: np.ndarray, y: np.ndarray) -> float:
        idx = np.clip(np.searchsorted(y, x), 1, y.size - 1) if y.size > 1 else np.zeros(x.size, int)
        near = np.minimum(np.abs(x - y[idx]), np.abs(x - y[np.maximum(idx - 1, 0)]))
        return float(near.max())

    return max(one_way(a, b), one_way(b, a))


def _chaotic_pair(a: np.ndarray, b: np.ndarray, threshold: float) -> tuple[np.ndarray, np.ndarray]:
    """The chaotic points of two maps; a point where either failed (NaN) counts
    as periodic in both, so that it neither agrees nor disagrees by chance."""
    failed = ~(np.isfinite(a) & np.isfinite(b))
    return (np.where(failed, False, a > threshold), np.where(failed, False, b > threshold))


#: The quantile of the exponent scatters next to the contour that sets the
#: sign test's margin.  Their distribution has a long tail (at points on the
#: edge of a chaotic zone a finite-time exponent wanders by 0.03-0.08, where
#: most scatter by 1e-3), so its largest value grows with the number of
#: points sampled and moves with any rounding of the map; a high quantile
#: of many points does not.
MARGIN_QUANTILE = 0.9


def contour_margin(
    stds: Any, lambdas: Any, threshold: float = 0.0, quantile: float = MARGIN_QUANTILE, resamples: int = 400
) -> dict[str, Any]:
    """The sign test's margin from the exponent scatters ``stds`` (with their
    mean exponents ``lambdas``) at points next to the reference's contour:
    ``SIGNIFICANCE`` times their ``quantile``, with a 90 % bootstrap interval
    of that quantile (fixed seed: the same scatters give the same interval).
    Also the median and largest scatter, and the root mean square over the
    chaotic ones (mean exponent above ``threshold``), the scatter a pooled
    difference of two samples of chaotic exponents is to be read against.

    Examples
    --------
    >>> m = contour_margin([0.0, 0.001, 0.002, 0.003, 0.1], [-1, 1, 1, 1, 1], quantile=0.5)
    >>> m["scatter"], m["margin"], m["largest"]
    (0.002, 0.004, 0.1)
    """
    s = np.asarray(stds, dtype=float)
    lam = np.asarray(lambdas, dtype=float)
    if s.size == 0 or s.shape != lam.shape or not np.all(np.isfinite(s)):
        raise InputError(
            f"contour_margin needs finite scatters, one per exponent, got {s.size} and {lam.size}"
        )
    rng = np.random.default_rng(0)
    boot = np.quantile(rng.choice(s, size=(resamples, s.size)), quantile, axis=1)
    chaotic = s[lam > threshold]
    q = float(np.quantile(s, quantile))
    return {
        "points": int(s.size),
        "quantile": quantile,
        "scatter": q,
        "margin": SIGNIFICANCE * q,
        "margin_interval": [SIGNIFICANCE * float(v) for v in np.quantile(boot, [0.05, 0.95])],
        "median": float(np.median(s)),
        "largest": float(s.max()),
        "chaotic_points": int(chaotic.size),
        "chaotic_rms": float(np.sqrt(np.mean(chaotic**2))) if chaotic.size else math.nan,
    }


def _noise_floor(
    first: np.ndarray, again: np.ndarray, threshold: float, margin: float, scatter: float
) -> dict[str, Any]:
    """The reference against itself recomputed by eq. (11): the map metrics
    and agreement (the floor any model is read against), and on the points
    both call chaotic the differences of the exponents, tangent method minus
    eq. (11), beside ``scatter``, the finite-time scatter of one chaotic
    exponent."""
    chaotic = np.isfinite(first) & np.isfinite(again) & (first > threshold) & (again > threshold)
    diff = (first - again)[chaotic]
    return {
        "map": map_metrics(first, again, threshold, margin),
        "agreement": agreement(*_chaotic_pair(first, again, threshold)),
        "tangent_minus_eq11": {
            "points": int(diff.size),
            "mean": float(diff.mean()) if diff.size else math.nan,
            "std": float(diff.std(ddof=1)) if diff.size > 1 else math.nan,
            "median_abs": float(np.median(np.abs(diff))) if diff.size else math.nan,
            "p90_abs": float(np.percentile(np.abs(diff), 90)) if diff.size else math.nan,
            # two independent finite-time samples differ by sqrt(2) times one's scatter
            "expected_std": float(math.sqrt(2.0) * scatter),
        },
    }


def _npsi_class(n: int, chaos: int) -> int:
    return -1 if n > chaos else n


#: What the comparison table's marks mean, printed under it.
TABLE_MARKS = (
    "Marks: `*` after a correlation-dimension error: significant, more than twice its combined "
    "uncertainty (the model's and the dead zone's); `-`: not computed, or no value (no chaotic "
    "point, no separation); marginal points: exponents within the margin of zero (twice the 90th "
    "percentile of one finite-time exponent's scatter next to the dead zone's lambda = 0 contour), "
    "left out of the decided accuracy; `none`: no chaotic zone along F_e = 0.1; "
    "kappa and MCC: agreement of the chaotic/periodic classes beyond chance, intervals from a "
    "moving-block bootstrap of the map (blocks three correlation lengths wide)."
)


@dataclass(frozen=True)
class Comparison:
    """Every model against the reference on the same grids; see :func:`compare`."""

    __repr__ = short_repr

    reference: str
    rows: list[dict[str, Any]]
    maps: dict[str, LyapunovMap] = field(default_factory=dict, repr=False)
    diagrams: dict[str, BifurcationDiagram] = field(default_factory=dict, repr=False)
    settings: dict[str, Any] = field(default_factory=dict)

    def table(self) -> str:
        """A markdown table of the metrics, with the paper's compute times beside ours.

        The map accuracy is given over all points and over the points whose
        exponents are farther than the margin (twice the 90th percentile of
        one finite-time exponent's scatter next to the contour) from zero; a dimension error is marked * where
        it is significant (more than twice its combined uncertainty)."""
        head = (
            "| model | map accuracy: all / decided (marginal points) | kappa (90 % CI) | MCC (90 % CI) | "
            "chaotic IoU | corr. of lambda | "
            "RMS of lambda | zones at F_e=0.1 (map) | extrema distance | NPSI agreement | corr. dim. "
            "error 1.05 / 1.4 (± uncertainty) | separation time, chaotic / periodic (forcing periods) | "
            "map CPU s, this grid (paper, 500 x 500) |"
        )
        lines = [head, "|" + "---|" * (head.count("|") - 1)]
        floor = self.settings.get("noise_floor")
        if floor:
            m, ag = floor["map"], floor["agreement"]
            acc = f"{pct(m.get('accuracy'))} / {pct(m.get('decided_accuracy'))} ({pct(m.get('marginal'))})"
            cells = ["-"] * (head.count("|") - 8)
            lines.append(
                f"| {self.reference}, recomputed by eq. (11): the noise floor | {acc} | {_ci(ag, 'kappa')} | "
                f"{_ci(ag, 'mcc')} | {num(m.get('iou'))} | {num(m.get('correlation'))} | "
                f"{num(m.get('rms'))} | " + " | ".join(cells) + " |"
            )
        for r in self.rows:
            z = zones_text(r["zones_map"])
            ce_s = " / ".join(_dim_error(r, k) for k in ("1.05", "1.4"))
            st = r.get("separation_periods", {})
            st_s = " / ".join(_fmt_time(st.get(k)) for k in ("chaotic", "periodic"))
            paper = PAPER_SECONDS.get(r["family"])
            m = r["map"]
            acc = f"{pct(m.get('accuracy'))} / {pct(m.get('decided_accuracy'))} ({pct(m.get('marginal'))})"
            ag = r.get("agreement", {})
            lines.append(
                f"| {r['model']} | {acc} | {_ci(ag, 'kappa')} | {_ci(ag, 'mcc')} | {num(m.get('iou'))} | "
                f"{num(m.get('correlation'))} | {num(m.get('rms'))} | {z} | "
                f"{num(r.get('extrema_distance'))} | {pct(r.get('npsi_agreement'))} | {ce_s} | {st_s} | "
                f"{r['cpu_seconds']:.1f} ({'-' if paper is None else f'{paper:,.0f}'}) |"
            )
        chance = next((r["agreement"]["chance_accuracy"] for r in self.rows if "agreement" in r), None)
        if chance is not None:
            lines += [
                "",
                f"Chance: a map that calls every point what most of the reference is scores {pct(chance)} "
                "accuracy; kappa and MCC are 0 for it and 1 for a perfect map.",
            ]
        lines += ["", TABLE_MARKS]
        return "\n".join(lines)

    def plot(self, path: str | Path | None = None) -> Any:
        """The maps side by side with their zero contours."""
        return plots.comparison_figure(self, path)

    def to_dict(self) -> dict[str, Any]:
        """Plain data (for JSON)."""
        return {"reference": self.reference, "rows": self.rows, "settings": self.settings}


def num(v: Any, spec: str = ".3f") -> str:
    """A number of a report's table formatted by ``spec``, "-" when unknown (None or NaN)."""
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:{spec}}"


def _ci(agreement: dict[str, Any], key: str) -> str:
    if key not in agreement or agreement[key] is None or math.isnan(agreement[key]):
        return "-"
    lo, hi = agreement[f"{key}_ci"]
    return f"{agreement[key]:.3f} ({lo:.3f}, {hi:.3f})"


def zones_text(z: list[Any]) -> str:
    """Chaotic omega intervals as "(a, b), (c, d)", or "none"."""
    return ", ".join(f"({a:.3g}, {b:.3g})" for a, b in z) or "none"


def pct(v: Any) -> str:
    """A fraction of a report's table as a percentage, "-" when unknown (None or NaN)."""
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{100 * v:.1f} %"


def _dim_error(row: dict[str, Any], key: str) -> str:
    c = row.get("corrdim", {}).get(key)
    if c is None:
        return pct(row.get("corrdim_error", {}).get(key))
    star = "*" if c["significant"] else ""
    return f"{100 * abs(c['relative']):.2f} ± {100 * c['relative_sigma']:.2f} %{star}"


def _fmt_time(v: Any) -> str:
    if v is None:
        return "-"
    return "never" if math.isinf(v) else f"{v:.1f}"


#: How the study computes a map point: the fastest measured configuration at
#: rtol 1e-8 (benchmarks/RESULTS.md; "auto": each model's fastest integrator
#: of the exponents, :func:`gearsun._core.resolved_method`).
MAP_OPTIONS = {"method": "tangent", "early_stop": True, "solver": "auto", "rtol": 1e-8, "atol": 1e-10}


def compare(
    models: list[Backlash],
    reference: Backlash | None = None,
    omega: Any = None,
    f_e: Any = None,
    base: ModelParams | None = None,
    *,
    threshold: float = 0.0,
    zone_fe: float = 0.1,
    bifurcation_omega: Any = None,
    corrdim_omegas: tuple[float, ...] = (1.05, 1.4),
    corrdim_points: int = 3000,
    separation_omegas: tuple[float, float] = (1.05, 0.5),
    separation_tol: float = 0.05,
    npsi_chaos: int = plots.NPSI_CHAOS,
    contour_sample: int = 1000,
    noise_floor: bool = True,
    executor: Any = None,
    store: str | Path | None = None,
    progress: bool = True,
    workers: int | str | None = None,
    lyapunov_options: dict[str, Any] | None = None,
    bifurcation_options: dict[str, Any] | None = None,
) -> Comparison:
    """Each model against ``reference`` (the dead zone) on the same grids.

    Lyapunov maps over ``omega`` x ``f_e`` (classification accuracy and IoU
    of the chaotic zones, correlation and RMS of lambda, the chaotic omega
    intervals along the row nearest ``zone_fe``); bifurcation diagrams over
    ``bifurcation_omega`` (Hausdorff distance of the extrema per omega,
    averaged, and NPSI agreement, NPSI > ``npsi_chaos`` counting as
    chaotic); correlation-dimension errors of the Poincaré sections at
    ``corrdim_omegas``; the time after which the time histories separate by
    ``separation_tol`` at a chaotic and a periodic omega; compute times.

    The margin of the sign test is twice the 90th percentile of the scatter
    of a finite-time exponent (six perturbed starts) over ``contour_sample``
    points of the reference map next to its lambda = 0 contour, where the
    test is decided (see :func:`contour_margin`).  With ``noise_floor`` the
    reference is computed a second time by the paper's two-trajectory algorithm (eq. 11, no early stop): its
    agreement with the first computation is what any model's agreement is
    to be read against, and its exponents at the chaotic points measure the
    tangent method against eq. (11).
    """
    reference = reference or Backlash.deadzone()
    base = base if base is not None else ModelParams.paper()
    omega = _validate.grid("omega", np.linspace(0.2, 2.0, 60) if omega is None else omega, positive=True)
    f_e = _validate.grid("f_e", np.linspace(0.0, 0.4, 40) if f_e is None else f_e)
    bif_omega = _validate.grid(
        "bifurcation_omega",
        np.linspace(0.3, 2.0, 120) if bifurcation_omega is None else bifurcation_omega,
        positive=True,
    )
    lopts = {**MAP_OPTIONS, **(lyapunov_options or {})}
    bopts = {"transient": 300, "record": 100, **(bifurcation_options or {})}
    everything = [reference, *models]
    maps, diagrams = {}, {}

    def study_map(m: Backlash, suffix: str = "", **changes: Any) -> LyapunovMap:
        sub = None if store is None else Path(store) / f"map-{m.slug}{suffix}"
        return lyapunov_map(
            m,
            omega,
            f_e,
            base=base,
            executor=executor,
            store=sub,
            progress=progress,
            workers=workers,
            **{**lopts, **changes},
        )

    for m in everything:
        maps[m.name] = study_map(m)
        sub = None if store is None else Path(store) / f"bifurcation-{m.slug}"
        diagrams[m.name] = bifurcation(
            m,
            omega=bif_omega,
            base=base.replace(f_e=zone_fe),
            executor=executor,
            store=sub,
            progress=progress,
            workers=workers,
            **bopts,
        )
    row_i = int(np.argmin(np.abs(f_e - zone_fe)))

    def dimension(model: Backlash, w: float) -> Any:
        # a periodic section is a handful of points: it has no scaling region (None)
        section = poincare_section(base.replace(omega=w), model, n_points=corrdim_points)
        try:
            return dimension_convergence(section.points)
        except InputError:
            return None

    # the scatter of a map point's exponent at the chaotic frequencies, from
    # perturbed starts computed as the map computes a point
    scatter = {
        m.name: {f"{w:g}": exponent_scatter(base.replace(omega=w), m, **lopts) for w in corrdim_omegas}
        for m in everything
    }
    # ... and where the sign test is decided: next to the reference's contour
    ref_values = maps[reference.name].values
    at_contour = []
    for r, c in contour_points(ref_values, contour_sample, threshold):
        p = base.replace(omega=float(omega[c]), f_e=float(f_e[r]))
        sc = exponent_scatter(p, reference, **lopts)
        at_contour.append(
            {"omega": float(omega[c]), "f_e": float(f_e[r]), "lambda": sc["mean"], "std": sc["std"]}
        )
    fallback = max(s["std"] for s in scatter[reference.name].values())
    if at_contour:
        spread = contour_margin([a["std"] for a in at_contour], [a["lambda"] for a in at_contour], threshold)
        margin, chaotic_scatter = spread["margin"], spread["chaotic_rms"]
        if not math.isfinite(chaotic_scatter):
            chaotic_scatter = fallback
    else:
        # no contour on the map: the scatter at the chaotic frequencies
        spread, margin, chaotic_scatter = None, SIGNIFICANCE * fallback, fallback
    floor = None
    if noise_floor:
        again = study_map(reference, "-eq11", method="benettin", early_stop=False)
        floor = _noise_floor(ref_values, again.values, threshold, margin, chaotic_scatter)

    def history(model: Backlash, w: float) -> Any:
        return time_histories(base.replace(omega=w), [model], periods=200, transient=0)[0]

    # the reference's sections and time histories serve every model
    ref_dims = {w: dimension(reference, w) for w in corrdim_omegas}
    ref_histories = dict(
        zip(("chaotic", "periodic"), (history(reference, w) for w in separation_omegas), strict=True)
    )
    rows = []
    ref_map, ref_bif = maps[reference.name], diagrams[reference.name]
    for m in everything:
        mp, bd = maps[m.name], diagrams[m.name]
        row: dict[str, Any] = {
            "model": m.name,
            "family": m.model,
            "backlash": m.to_dict(),
            "map": map_metrics(ref_map.values, mp.values, threshold, margin),
            # beyond chance, with intervals from a spatial block bootstrap
            "agreement": agreement(*_chaotic_pair(ref_map.values, mp.values, threshold)),
            "lambda": scatter[m.name],
            "zones_map": zones(omega, mp.values[row_i] > threshold),
            "zones_bifurcation": zones(bif_omega, bd.npsi > npsi_chaos),
            "extrema_distance": float(
                np.nanmean([extrema_distance(a, b) for a, b in zip(ref_bif.maxima, bd.maxima, strict=True)])
            ),
            "npsi_agreement": float(
                np.mean(
                    [
                        _npsi_class(a, npsi_chaos) == _npsi_class(b, npsi_chaos)
                        for a, b in zip(ref_bif.npsi, bd.npsi, strict=True)
                    ]
                )
            ),
            "cpu_seconds": float(mp.seconds.sum()),
            "wall_seconds": mp.wall_seconds,
        }
        if m != reference:
            row["corrdim_error"], row["corrdim"] = {}, {}
            for w in corrdim_omegas:
                dim, ref_dim = dimension(m, w), ref_dims[w]
                key = f"{w:g}"
                if dim is None or ref_dim is None:
                    row["corrdim_error"][key] = math.nan
                    continue
                c = compare_values(dim["value"], dim["uncertainty"], ref_dim["value"], ref_dim["uncertainty"])
                row["corrdim_error"][key] = abs(c["relative"])
                row["corrdim"][key] = {"model": dim, "reference": ref_dim, **c}
            row["separation_time"], row["separation_periods"] = {}, {}
            for label, w in zip(("chaotic", "periodic"), separation_omegas, strict=True):
                t = separation_time(ref_histories[label], history(m, w), separation_tol)
                row["separation_time"][label] = t
                row["separation_periods"][label] = t / base.replace(omega=w).period
        rows.append(row)
    settings = {
        "omega": omega.tolist(),
        "f_e": f_e.tolist(),
        "bifurcation_omega": bif_omega.tolist(),
        "threshold": threshold,
        "margin": margin,
        "significance": SIGNIFICANCE,
        "zone_fe": float(f_e[row_i]),
        "npsi_chaos": npsi_chaos,
        "lyapunov": lopts,
        "bifurcation": bopts,
        "corrdim_points": corrdim_points,
        "separation_tol": separation_tol,
        "base": base.to_dict(),
        "margin_from": "contour" if at_contour else "chaotic points",
        "contour_margin": spread,
        "contour_scatter": at_contour,
        "noise_floor": floor,
    }
    return Comparison(reference=reference.name, rows=rows, maps=maps, diagrams=diagrams, settings=settings)
