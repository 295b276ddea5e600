"""What the bifurcation curves explain of a Lyapunov map, and how far each
smooth approximation moves them.

``explain_map``: the share of the map's lambda = 0 contour that lies along a
computed curve, by kind and by kind and period, and, along one row of the
map (the paper's F_e = 0.1), each edge of a chaotic zone with the curve that
crosses the row nearest to it. ``curve_shift``: each reference curve's
distance to the nearest curve of the same kind and period of every other
model (Hausdorff over the stretch both cover), summarised by kind, and for a
family with a parameter (the log model's a1) the distance's power law in it,
fitted per curve and over the median."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from gearsun.errors import InputError
from gearsun.orbits.curveset import CurveSet, displacement


def _row(lyap_map: Any, row: float) -> int:
    """The index of the map row nearest F_e = ``row``."""
    return int(np.argmin(np.abs(np.asarray(lyap_map.f_e, dtype=float) - row)))


def row_edges(lyap_map: Any, row: float, margin: float = 0.0) -> list[dict[str, Any]]:
    """The edges of the chaotic zones (lambda > ``margin``) along the map row
    nearest F_e = ``row``: omega midway between the two points that differ,
    and whether a zone starts (going up in omega) or ends there."""
    w = np.asarray(lyap_map.omega, dtype=float)
    i = _row(lyap_map, row)
    lam = np.asarray(lyap_map.values, dtype=float)[i]
    chaotic = lam > margin
    edges = []
    for j in np.nonzero(chaotic[1:] != chaotic[:-1])[0]:
        if np.isfinite(lam[j]) and np.isfinite(lam[j + 1]):
            edges.append({"omega": float(0.5 * (w[j] + w[j + 1])), "starts": bool(chaotic[j + 1])})
    return edges


def row_crossings(curves: CurveSet, row: float) -> list[dict[str, Any]]:
    """Where each curve crosses axes[1] = ``row`` (linear between its points)."""
    out = []
    for c in curves.curves:
        p = c.points
        y = p[:, 1] - row
        for k in np.nonzero(np.sign(y[1:]) * np.sign(y[:-1]) <= 0)[0]:
            if y[k] == y[k + 1]:
                continue
            s = y[k] / (y[k] - y[k + 1])
            x = float(p[k, 0] + s * (p[k + 1, 0] - p[k, 0]))
            out.append({"kind": c.kind, "period": c.period, "x": x})
    return out


def explain_map(
    curves: CurveSet, lyap_map: Any, row: float = 0.1, margin: float = 0.0, distance: float = 0.01
) -> dict[str, Any]:
    """The curves against the map: the contour share within ``distance``
    (window-scaled) by kind and by kind and period, and along the row nearest
    F_e = ``row`` every zone edge with the nearest curve crossing of that row
    (its kind, period and distance in omega; the share of edges with a
    crossing within ``distance`` of the window's width)."""
    share = curves.contour_share(lyap_map, distance)
    by_period = curves.contour_share(lyap_map, distance, by_period=True)
    edges = row_edges(lyap_map, row, margin)
    on_row = float(lyap_map.f_e[_row(lyap_map, row)])
    crossings = row_crossings(curves, on_row)
    width = curves.window[0][1] - curves.window[0][0]
    step = float(np.median(np.diff(lyap_map.omega))) if len(lyap_map.omega) > 1 else 0.0
    for e in edges:
        if crossings:
            near = min(crossings, key=lambda c: abs(c["x"] - e["omega"]))
            e.update(
                curve=f"{near['kind']} (period {near['period']})",
                at=near["x"],
                gap=abs(near["x"] - e["omega"]),
            )
        else:
            e.update(curve=None, at=None, gap=math.inf)
    # an edge is known to half a map step; a curve within that and the
    # contour's distance of it explains it
    explained = [e for e in edges if e["gap"] <= 0.5 * step + distance * width]
    return {
        "contour_share": share,
        "contour_share_by_period": by_period,
        "row": on_row,
        "edges": edges,
        "edges_explained": len(explained),
        "distance": distance,
        "map_step": step,
    }


def _fit_power(a1: list[float], d: list[float]) -> float | None:
    ok = [(a, x) for a, x in zip(a1, d, strict=True) if np.isfinite(x) and x > 0]
    if len(ok) < 2:
        return None
    la, ld = np.log([a for a, _ in ok]), np.log([x for _, x in ok])
    return float(np.polyfit(la, ld, 1)[0])


def curve_shift(
    reference: CurveSet, others: dict[str, CurveSet], family: dict[str, float] | None = None
) -> dict[str, Any]:
    """How far every model of ``others`` moves ``reference``'s curves.

    Per model: each reference curve's nearest curve of the same kind and
    period and their distance (:func:`gearsun.orbits.curveset.displacement`),
    and by kind the number matched (within 0.05 in the plane: farther is
    another curve, not a displaced one) and the median and largest distance.
    ``family`` names the models of one family by their parameter (e.g. the
    log model's a1): per kind, over the reference curves every one of them
    matched, the exponent of distance ~ a1^p fitted to their median
    distance, and the median and range of the exponents fitted per curve."""
    if not others:
        raise InputError("no models to compare the curves with")
    models: dict[str, Any] = {}
    for name, cs in others.items():
        rows = displacement(reference, cs)
        by_kind = {}
        for kind in sorted({r["kind"] for r in rows}):
            d = np.array([r["distance"] for r in rows if r["kind"] == kind])
            fin = d[np.isfinite(d)]
            by_kind[kind] = {
                "curves": int(d.size),
                "matched": int(fin.size),
                "median": float(np.median(fin)) if fin.size else math.inf,
                "max": float(fin.max()) if fin.size else math.inf,
            }
        models[name] = {"curves": len(cs.curves), "rows": rows, "by_kind": by_kind}
    out: dict[str, Any] = {"models": models}
    if family:
        names = [n for n in family if n in models]
        a1 = [family[n] for n in names]
        scaling = {}
        for kind in sorted({k for n in names for k in models[n]["by_kind"]}):
            # the reference curves every model of the family matched: one set for every a1
            common = [
                i
                for i, r in enumerate(models[names[0]]["rows"])
                if r["kind"] == kind and all(math.isfinite(models[n]["rows"][i]["distance"]) for n in names)
            ]
            dist = {n: [models[n]["rows"][i]["distance"] for i in common] for n in names}
            med = [float(np.median(dist[n])) if common else math.inf for n in names]
            per_curve = [_fit_power(a1, [dist[n][k] for n in names]) for k in range(len(common))]
            per_curve = [p for p in per_curve if p is not None]
            scaling[kind] = {
                "a1": a1,
                "curves": len(common),
                "median_distance": med,
                "exponent_of_median": _fit_power(a1, med),
                "exponent_per_curve": float(np.median(per_curve)) if per_curve else None,
                "exponent_range": [float(min(per_curve)), float(max(per_curve))] if per_curve else None,
            }
        out["scaling"] = scaling
    return out
