"""Every bifurcation curve of a window, seeded automatically: one-parameter
continuations along a few rows of the second parameter find the folds,
period doublings and grazings, and each becomes a curve in the plane.
Both stages run on the sweeps' executors and store (one chunk per row, then
one per seed), so a long run is parallel and resumable; and the curves can be
laid over a Lyapunov map and the share of its lambda = 0 contour that lies
along them measured."""

from __future__ import annotations

import dataclasses
import itertools
import json
import math
from concurrent.futures import Executor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gearsun.errors import GearsunError, InputError
from gearsun.orbits.curves import (
    FOLD,
    GRAZING,
    KINDS,
    PERIOD_DOUBLING,
    Curve,
    bifurcation_curve,
    resample_polyline,
)
from gearsun.params import Backlash, ModelParams, model_at, parameter_value
from gearsun.results import load_json, save_json, short_repr
from gearsun.store import StoreSubset, open_store
from gearsun.sweep import ChunkFailure, progress_bar, run_chunks

#: Two curves closer than this (Hausdorff, in window-scaled units) are one.
SAME_CURVE = 2e-3
#: Two codimension-two points closer than this (window-scaled) are one.
SAME_POINT = 1e-4


def _encode(data: Any) -> dict[str, np.ndarray]:
    return {"json": np.array(json.dumps(data))}


def _decode(chunk: dict[str, np.ndarray]) -> Any:
    return json.loads(str(chunk["json"]))


def _seeds_task(
    backlash: dict[str, Any],
    base: dict[str, Any],
    axes: list[str],
    window: list[list[float]],
    row: float,
    end: int,
) -> dict[str, np.ndarray]:
    """The special points of the one-parameter branches along one row, from
    its lower (``end`` 0) or upper end (1): the branch reached from rest at
    one end may not be the one the other end's attractor lies on, and the two
    are separate chunks, so that the rows' continuations share the workers."""
    from gearsun.orbits.branch import continuation

    model = Backlash.from_dict(backlash)
    params, model = model_at(ModelParams(**base), model, axes[1], row)
    (lo, hi) = window[0]
    try:
        b = continuation(
            model, parameter=axes[0], bounds=(lo, hi), start=(lo, hi)[end], base=params, direction=1 - 2 * end
        )
    except GearsunError:
        return _encode([])  # no orbit to start from at this end: the other end's seeds stand
    seeds = []
    for br in b.walk():
        for s in br.special:
            if (
                s.kind == PERIOD_DOUBLING
                and br.period > 1
                and _lower_period(params, model, axes[0], s, br.period)
            ):
                # the period doubling a 2k branch starts from, reported again on it:
                # the k-periodic orbit's, already a seed on the parent branch
                continue
            seeds.append(
                {"kind": s.kind, "period": br.period, "x": s.value, "y": row, "state": s.state.tolist()}
            )
    return _encode(seeds)


def _lower_period(params: ModelParams, model: Backlash, parameter: str, point: Any, period: int) -> bool:
    """Whether a special point of a kT branch is a fixed point of P^(k/2)."""
    from gearsun.orbits.shooting import StroboscopicMap, solver_options

    if period % 2:
        return False
    with StroboscopicMap(
        params, model, parameter, period // 2, solver_options(1e-10, 1e-12, continued=model)
    ) as fmap:
        end, _ = fmap(point.state, point.value)
    return bool(np.linalg.norm(end - point.state) < 1e-6 * max(1.0, float(np.abs(point.state).max())))


def _curve_task(
    backlash: dict[str, Any],
    base: dict[str, Any],
    axes: list[str],
    window: list[list[float]],
    seed: dict[str, Any],
) -> dict[str, np.ndarray]:
    c = bifurcation_curve(
        Backlash.from_dict(backlash),
        seed["kind"],
        (seed["x"], seed["y"]),
        seed["state"],
        axes=(axes[0], axes[1]),
        window=((window[0][0], window[0][1]), (window[1][0], window[1][1])),
        base=ModelParams(**base),
        period=seed["period"],
    )
    return _encode(c.to_dict())


@dataclass
class CurveSet:
    """The bifurcation curves of a window (``curves``), the codimension-two
    points on them (``codim2``, each once), the seeds they came from and the
    chunks that failed."""

    __repr__ = short_repr

    curves: list[Curve]
    codim2: list[dict[str, Any]]
    seeds: list[dict[str, Any]]
    axes: tuple[str, str]
    window: tuple[tuple[float, float], tuple[float, float]]
    backlash: Backlash
    base: ModelParams
    failures: list[str] = field(default_factory=list)

    def of_kind(self, kind: str) -> list[Curve]:
        """The curves of one kind."""
        return [c for c in self.curves if c.kind == kind]

    def to_dict(self) -> dict[str, Any]:
        """``{"curves": [...], "codim2": [...], ...}`` (the CLI's JSON)."""
        return {
            "axes": list(self.axes),
            "window": [list(w) for w in self.window],
            "backlash": self.backlash.to_dict(),
            "base": self.base.to_dict(),
            "curves": [c.to_dict() for c in self.curves],
            "codim2": self.codim2,
            "seeds": self.seeds,
            "failures": self.failures,
        }

    def summary(self) -> dict[str, Any]:
        """What a reader wants first: each curve's kind, period, extent and stops."""
        return {
            "axes": list(self.axes),
            "backlash": self.backlash.to_dict(),
            "curves": [
                {
                    "kind": c.kind,
                    "period": c.period,
                    "points": c.points.tolist(),
                    "stop": c.stop,
                }
                for c in self.curves
            ],
            "codim2": self.codim2,
            "failures": self.failures,
        }

    def save(self, path: str | Path) -> Path:
        """Write as JSON (atomically), with the parameters that made it."""
        return save_json(path, "bifurcation-curves", self.to_dict())

    @classmethod
    def load(cls, path: str | Path) -> CurveSet:
        """Read a file written by :meth:`save`."""
        d = load_json(path, "bifurcation-curves")
        try:
            (a, b), (c, e) = d["window"]
            return cls(
                curves=[Curve.from_dict(x) for x in d["curves"]],
                codim2=list(d["codim2"]),
                seeds=list(d["seeds"]),
                axes=(str(d["axes"][0]), str(d["axes"][1])),
                window=((float(a), float(b)), (float(c), float(e))),
                backlash=Backlash.from_dict(d["backlash"]),
                base=ModelParams(**d["base"]),
                failures=[str(f) for f in d.get("failures", [])],
            )
        except (ValueError, KeyError, TypeError, InputError) as exc:
            raise InputError(f"cannot read bifurcation curves from {path}: {exc}") from exc

    def _scaled(self, pts: np.ndarray) -> np.ndarray:
        lo, w = _unit(self.window)
        return (np.asarray(pts, dtype=float) - lo) / w

    def contour_share(
        self, lyap_map: Any, distance: float = 0.01, by_period: bool = False
    ) -> dict[str, float]:
        """The share of the map's lambda = 0 contour within ``distance``
        (window-scaled) of a curve of each kind (with ``by_period``, of each
        kind and period: keys such as "period-doubling 2"), and of any curve.
        The contour is sampled at the midpoints of neighbouring map points of
        opposite sign."""
        from scipy.spatial import cKDTree

        pts = contour_midpoints(lyap_map)
        inside = (
            (pts[:, 0] >= self.window[0][0])
            & (pts[:, 0] <= self.window[0][1])
            & (pts[:, 1] >= self.window[1][0])
            & (pts[:, 1] <= self.window[1][1])
        )
        pts = self._scaled(pts[inside])
        out: dict[str, float] = {"contour_points": float(len(pts))}
        near_any = np.zeros(len(pts), dtype=bool)
        groups: dict[str, list[Curve]] = {}
        for c in self.curves:
            if len(c) > 1:
                groups.setdefault(f"{c.kind} {c.period}" if by_period else c.kind, []).append(c)
        keys = sorted(groups) if by_period else list(KINDS)
        for key in keys:
            if key not in groups or not len(pts):
                out[key] = 0.0
                continue
            line = np.concatenate([_line(c, self.window) for c in groups[key]])
            d = cKDTree(line).query(pts)[0]
            out[key] = float(np.mean(d <= distance))
            near_any |= d <= distance
        out["any"] = float(np.mean(near_any)) if len(pts) else math.nan
        return out

    def plot(self, path: str | Path | None = None, lyap_map: Any = None, ax: Any = None) -> Any:
        """The curves in their plane, over ``lyap_map`` when given (its lambda
        in a diverging scale centred on zero and its zero contour)."""
        from gearsun import plots

        return plots.curves_figure(self, lyap_map=lyap_map, path=path, ax=ax)


def contour_midpoints(lyap_map: Any) -> np.ndarray:
    """(omega, F_e) midpoints of neighbouring map points whose exponents have
    opposite signs: samples of the lambda = 0 contour."""
    lam = np.asarray(lyap_map.values, dtype=float)
    w = np.asarray(lyap_map.omega, dtype=float)
    f = np.asarray(lyap_map.f_e, dtype=float)
    sign = np.sign(lam)
    pts = []
    across = (sign[:, 1:] * sign[:, :-1] < 0) & np.isfinite(lam[:, 1:]) & np.isfinite(lam[:, :-1])
    r, c = np.nonzero(across)
    pts.append(np.c_[0.5 * (w[c] + w[c + 1]), f[r]])
    down = (sign[1:, :] * sign[:-1, :] < 0) & np.isfinite(lam[1:, :]) & np.isfinite(lam[:-1, :])
    r, c = np.nonzero(down)
    pts.append(np.c_[w[c], 0.5 * (f[r] + f[r + 1])])
    return np.concatenate(pts) if pts else np.empty((0, 2))


def _unit(window: Any) -> tuple[np.ndarray, np.ndarray]:
    """The window's lower corner and widths: (p - lo) / w scales it to the unit square."""
    return (
        np.array([window[0][0], window[1][0]]),
        np.array([window[0][1] - window[0][0], window[1][1] - window[1][0]]),
    )


def _line(c: Curve, window: Any) -> np.ndarray:
    """A curve's polyline in window-scaled units, a point every 1e-3 (for distances to it)."""
    lo, w = _unit(window)
    return resample_polyline((c.points - lo) / w, 1e-3)


def _first_of_each(items: list[dict[str, Any]], key: Any, window: Any) -> list[dict[str, Any]]:
    """``items`` (dicts with "x", "y") in order, without those within
    ``SAME_POINT`` (window-scaled) of an earlier one with the same ``key(item)``."""
    _, w = _unit(window)
    found: list[dict[str, Any]] = []
    for p in items:
        xy = np.array([p["x"], p["y"]])
        if not any(
            key(q) == key(p) and np.linalg.norm((xy - [q["x"], q["y"]]) / w) < SAME_POINT for q in found
        ):
            found.append(p)
    return found


def _unique_curves(curves: list[Curve], window: Any) -> list[Curve]:
    """Drop a curve that lies on a longer one of the same kind and period (two
    seeds of one curve, e.g. both period doublings of one period-2 window)."""
    from scipy.spatial import cKDTree

    lo, w = _unit(window)
    kept: list[Curve] = []
    for c in sorted(curves, key=len, reverse=True):
        pc = (c.points - lo) / w
        same = False
        for k in kept:
            if k.kind != c.kind or k.period != c.period:
                continue
            if np.quantile(cKDTree(_line(k, window)).query(pc)[0], 0.9) < SAME_CURVE:
                same = True
                break
        if not same:
            kept.append(c)
    return kept


def _unique_points(curves: list[Curve], window: Any) -> list[dict[str, Any]]:
    points = [
        {"kind": s["kind"], "x": s["x"], "y": s["y"], "period": c.period, "note": s["note"]}
        for c in curves
        for s in c.special
    ]
    return _first_of_each(points, lambda p: p["kind"], window)


def _distinct_seeds(seeds: list[dict[str, Any]], window: Any) -> list[dict[str, Any]]:
    """The seeds in the order they run (period, row, kind, first axis), each
    special point once: the continuations from both ends of a row find most
    of them twice, to ~1e-10 (with the state at another point of the same
    kT-cycle, so the parameters alone tell)."""
    order = {FOLD: 0, PERIOD_DOUBLING: 1, GRAZING: 2}
    ordered = sorted(seeds, key=lambda s: (s["period"], s["y"], order[s["kind"]], s["x"]))
    return _first_of_each(ordered, lambda s: (s["kind"], s["period"]), window)


def _on_curve(seed: dict[str, Any], curves: list[Curve], window: Any) -> bool:
    """Whether a seed's point lies on a made curve of its kind and period."""
    from scipy.spatial import cKDTree

    lo, w = _unit(window)
    p = (np.array([seed["x"], seed["y"]]) - lo) / w
    for c in curves:
        if (
            (c.kind, c.period) == (seed["kind"], seed["period"])
            and len(c) > 1
            and cKDTree(_line(c, window)).query(p)[0] < SAME_CURVE
        ):
            return True
    return False


def _run_waves(
    tasks: list[tuple[Any, ...]],
    window: Any,
    executor: Executor | None,
    workers: int | str | None,
    store: Any,
    progress: bool,
) -> tuple[list[Curve], list[ChunkFailure], set[int]]:
    """The seeds' curves in waves, one for each period and row (period 1
    first, whose curves are the longest), each wave in parallel and without
    the seeds that lie on a curve of an earlier one: most seeds of a row are
    points of curves an earlier row's seeds have already made. (The curves
    in seed order, the failures with the seeds' indices, the indices
    skipped.) The waves depend on the seeds alone, so the result does not
    depend on the executor or the number of workers."""
    failures: list[ChunkFailure] = []
    skipped: set[int] = set()
    curves: list[Curve] = []
    bar = progress_bar(len(tasks), "curves: continuation", progress, unit="seed")
    try:
        seeds = [t[-1] for t in tasks]
        waves = itertools.groupby(range(len(tasks)), key=lambda i: (seeds[i]["period"], seeds[i]["y"]))
        for _, members in waves:
            batch: list[int] = []
            for i in members:
                if _on_curve(seeds[i], curves, window):
                    skipped.add(i)
                    bar.update(1)
                else:
                    batch.append(i)
            if not batch:
                continue
            sub = None if store is None else StoreSubset(store, batch)
            out, fail = run_chunks(
                _curve_task,
                [tasks[j] for j in batch],
                executor=executor,
                workers=workers,
                store=sub,
                progress=False,
            )
            curves += [Curve.from_dict(_decode(r)) for r in out if r is not None]
            failures += [dataclasses.replace(f, index=batch[f.index]) for f in fail]
            bar.update(len(batch))
    finally:
        bar.close()
    return curves, failures, skipped


def bifurcation_curves(
    backlash: Backlash,
    axes: tuple[str, str] = ("omega", "f_e"),
    window: tuple[tuple[float, float], tuple[float, float]] = ((0.3, 0.8), (0.02, 0.3)),
    rows: Any = None,
    base: ModelParams | None = None,
    kinds: tuple[str, ...] = KINDS,
    executor: Executor | None = None,
    workers: int | str | None = None,
    store: str | Path | None = None,
    progress: bool = True,
) -> CurveSet:
    """The fold, period-doubling and grazing curves of ``backlash`` over ``window``.

    Parameters
    ----------
    axes:
        The two parameters (any of omega, f_e, f_av, h, alpha, a1).
    window:
        ((lo, hi), (lo, hi)) of the two axes.
    rows:
        The values of axes[1] at which one-parameter continuations in
        axes[0] look for seeds (default: three rows across the window).
    kinds:
        Which curves to follow.
    executor, workers, store, progress:
        As for the sweeps: the rows, then the seeds' curves, are chunks.

    Examples
    --------
    >>> cs = bifurcation_curves(Backlash.deadzone(), window=((0.45, 0.55), (0.09, 0.15)), rows=[0.1],
    ...                         kinds=("fold",), progress=False, workers=1)
    >>> [c.kind for c in cs.curves], [p["kind"] for p in cs.codim2]
    (['fold', 'fold'], ['fold-grazing'])
    """
    base = base if base is not None else ModelParams.paper()
    if len(axes) != 2 or axes[0] == axes[1]:
        raise InputError(f"axes must be two different parameters, got {axes}")
    for a in axes:
        parameter_value(base, backlash, a)
    try:
        (lo1, hi1), (lo2, hi2) = ((float(a), float(b)) for a, b in window)
    except (TypeError, ValueError) as exc:
        raise InputError(f"window must be ((lo, hi), (lo, hi)), got {window}") from exc
    if not (lo1 < hi1 and lo2 < hi2) or not all(math.isfinite(v) for v in (lo1, hi1, lo2, hi2)):
        raise InputError(f"window must be ((lo, hi), (lo, hi)) with lo < hi, got {window}")
    unknown = set(kinds) - set(KINDS)
    if unknown or not kinds:
        raise InputError(f"kinds must be among {', '.join(KINDS)}, got {kinds}")
    rows_arr = np.linspace(lo2, hi2, 5)[1:-1] if rows is None else np.asarray(rows, dtype=float).ravel()
    if rows_arr.size == 0 or np.any((rows_arr < lo2) | (rows_arr > hi2)) or not np.all(np.isfinite(rows_arr)):
        raise InputError(f"rows must be values of {axes[1]} inside the window")
    win = [[lo1, hi1], [lo2, hi2]]
    common = (backlash.to_dict(), base.to_dict(), list(axes), win)
    meta = {"kind": "curves", "backlash": common[0], "base": common[1], "axes": common[2], "window": win}
    stage1 = open_store(None if store is None else Path(store) / "seeds", {**meta, "rows": rows_arr.tolist()})
    found, fail1 = run_chunks(
        _seeds_task,
        [(*common, float(r), end) for r in rows_arr for end in (0, 1)],
        executor=executor,
        workers=workers,
        store=stage1,
        progress=progress,
        desc="curves: seeds",
    )
    seeds = [s for chunk in found if chunk is not None for s in _decode(chunk) if s["kind"] in kinds]
    if GRAZING in kinds and backlash.model not in ("deadzone", "modcubic"):
        seeds = [s for s in seeds if s["kind"] != GRAZING]
    window_t = ((lo1, hi1), (lo2, hi2))
    seeds = _distinct_seeds(seeds, window_t)
    stage2 = open_store(None if store is None else Path(store) / "curves", {**meta, "seeds": seeds})
    curves, fail2, skipped = _run_waves(
        [(*common, s) for s in seeds], window_t, executor, workers, stage2, progress
    )
    curves = _unique_curves(curves, window_t)
    order = {FOLD: 0, PERIOD_DOUBLING: 1, GRAZING: 2}
    curves.sort(key=lambda c: (order[c.kind], c.period, float(c.points[:, 0].min())))

    def where(s: dict[str, Any]) -> str:
        return f"seed {s['kind']} at ({s['x']:.6g}, {s['y']:.6g})"

    ends = ("lower", "upper")
    failures = [f"row {rows_arr[f.index // 2]:g}, {ends[f.index % 2]} end: {f.message}" for f in fail1]
    failures += [f"{where(seeds[f.index])}: {f.message}" for f in fail2]
    return CurveSet(
        curves=curves,
        codim2=_unique_points(curves, window_t),
        seeds=[{**sd, "on_curve": i in skipped} for i, sd in enumerate(seeds)],
        axes=(axes[0], axes[1]),
        window=window_t,
        backlash=backlash,
        base=base,
        failures=failures,
    )


def displacement(reference: CurveSet, other: CurveSet, largest: float = 0.05) -> list[dict[str, Any]]:
    """How far each of ``reference``'s curves moved in ``other`` (e.g. the dead
    zone's against a smooth approximation's): every reference curve matched
    to a curve of ``other`` of the same kind and period, one to one, nearest
    pairs first, and their distance (:func:`gearsun.orbits.curves.curve_distance`,
    over the range both cover); inf where ``other`` has none left to match
    within ``largest`` (in the plane's units): a curve the approximation
    lacks is not matched to a neighbour's, which would read as a
    displacement."""
    from gearsun.orbits.curves import curve_distance

    if reference.axes != other.axes:
        raise InputError("the curve sets lie in different parameter planes")
    pairs = sorted(
        (curve_distance(c, d), i, j)
        for i, c in enumerate(reference.curves)
        for j, d in enumerate(other.curves)
        if (d.kind, d.period) == (c.kind, c.period)
    )
    match: dict[int, tuple[int, float]] = {}
    taken: set[int] = set()
    for dist, i, j in pairs:
        if i not in match and j not in taken and dist <= largest:
            match[i] = (j, dist)
            taken.add(j)
    out = []
    for i, c in enumerate(reference.curves):
        j, dist = match.get(i, (None, math.inf))
        out.append({"kind": c.kind, "period": c.period, "curve": i, "matched": j, "distance": dist})
    return out
