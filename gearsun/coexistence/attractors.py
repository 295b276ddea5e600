"""Coexisting attractors: attractor classification from many initial states,
basins of attraction, hysteresis sweeps (a parameter stepped up and down
with the state carried) and multistability maps.

The paper computes everything from zero initial conditions; gear pairs with
backlash often have several attractors at one parameter point, and this
module finds them.  An end state is described by its stroboscopic orbit:
kT-periodic (the points repeat after k periods) or not (chaotic or
quasi-periodic, called "chaotic" here); periodic orbits are the same
attractor when their points coincide, non-periodic ones when their Poincaré
point clouds overlap.
"""

from __future__ import annotations

import time
from concurrent.futures import Executor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from gearsun import _validate
from gearsun._core import SolverOptions
from gearsun.analysis.bifurcation import stroboscopic_period
from gearsun.errors import InputError, SolverError
from gearsun.params import Backlash, ModelParams, check_values, map_axes, model_at, parameter_value
from gearsun.results import load_npz, save_npz, short_repr
from gearsun.simulate import simulate
from gearsun.store import open_store, swept_base
from gearsun.sweep import failure_lines, resolve_workers, run_chunks

#: Label of an initial state whose integration failed or escaped.
ESCAPED = -1
#: Label of a state that sat on an unstable periodic orbit (reached only by an
#: exactly symmetric start, e.g. the saddle of a double well): not an attractor.
UNSTABLE = -2


@dataclass(frozen=True)
class Attractor:
    """One attractor: ``period`` k (0: not periodic), representative Poincaré
    points, its largest Lyapunov exponent (NaN if not computed) and basin fraction."""

    __repr__ = short_repr

    period: int
    points: np.ndarray
    exponent: float
    basin_fraction: float

    @property
    def label(self) -> str:
        """ "2T periodic", "chaotic", ..."""
        return f"{self.period}T periodic" if self.period else "chaotic"


def _same(a: tuple[int, np.ndarray], b: tuple[int, np.ndarray], tol: float, overlap: float) -> bool:
    (ka, pa), (kb, pb) = a, b
    if ka != kb:
        return False
    if ka:  # the k points of one orbit each lie on the other
        d, _ = cKDTree(pb[:kb]).query(pa[:ka])
        return bool(np.max(d) <= 10 * tol)
    # the same set when a's points lie among b's, at b's own point spacing
    tree = cKDTree(pb)
    spacing = float(np.median(tree.query(pb, k=2)[0][:, 1]))
    d, _ = tree.query(pa)
    return bool(np.mean(d <= 3.0 * spacing + tol) >= overlap)


def classify(
    records: list[np.ndarray | None], tol: float = 1e-6, overlap: float = 0.5, max_period: int = 16
) -> tuple[np.ndarray, list[tuple[int, np.ndarray]]]:
    """Group stroboscopic records into attractors: returns a label per record
    (ESCAPED for None) and each attractor's (period, points), in order of discovery."""
    labels = np.full(len(records), ESCAPED, dtype=np.int32)
    found: list[tuple[int, np.ndarray]] = []
    for i, rec in enumerate(records):
        if rec is None:
            continue
        sig = (stroboscopic_period(rec, tol, max_period), rec)
        for j, known in enumerate(found):
            if _same(sig, known, tol, overlap):
                labels[i] = j
                break
        else:
            labels[i] = len(found)
            found.append(sig)
    return labels, found


def _end_records(
    params: dict[str, float], backlash: dict[str, Any], states: np.ndarray, settings: dict[str, Any]
) -> dict[str, np.ndarray]:
    """Stroboscopic records (n, record, 2) after the transient from each state. Runs in a worker."""
    p, b = ModelParams(**params), Backlash.from_dict(backlash)
    out = np.full((states.shape[0], settings["record"], 2), np.nan)
    for i, (x0, v0) in enumerate(states):
        try:
            traj = simulate(
                p,
                b,
                periods=settings["record"],
                samples_per_period=0,
                transient=settings["transient"],
                x0=float(x0),
                v0=float(v0),
                rtol=settings["rtol"],
                atol=settings["atol"],
                extrema=False,
                kinks=False,
            )
        except SolverError:
            continue
        out[i] = traj.poincare
    return {"records": out}


def _settings(transient: int, record: int, rtol: float, atol: float) -> dict[str, Any]:
    SolverOptions(rtol=rtol, atol=atol)  # their ranges, before any worker starts
    return {
        "transient": _validate.count("transient", transient, minimum=0),
        "record": _validate.count("record", record, minimum=4, maximum=100000),
        "rtol": _validate.real("rtol", rtol, minimum=0.0, strict=True),
        "atol": _validate.real("atol", atol, minimum=0.0, strict=True),
    }


def _records_to_list(records: np.ndarray) -> list[np.ndarray | None]:
    return [None if np.isnan(r).any() else r for r in records]


def _exponents(params: ModelParams, backlash: Backlash, found: list[tuple[int, np.ndarray]]) -> list[float]:
    from gearsun.lyapunov import lyapunov

    out = []
    for _, pts in found:
        try:
            r = lyapunov(
                params,
                backlash,
                transient=0,
                average=200,
                method="tangent",
                early_stop=True,
                x0=float(pts[-1, 0]),
                v0=float(pts[-1, 1]),
            )
            out.append(r.value)
        except SolverError:
            out.append(float("nan"))
    return out


@dataclass(frozen=True)
class AttractorSet:
    """The attractors reached from ``initial_conditions`` (n x 2) and the label of each state."""

    __repr__ = short_repr

    params: ModelParams
    backlash: Backlash
    initial_conditions: np.ndarray
    labels: np.ndarray
    attractors: list[Attractor]
    settings: dict[str, Any] = field(default_factory=dict)

    def summary(self) -> list[dict[str, Any]]:
        """Each attractor's label, period, exponent and basin fraction."""
        return [
            {
                "label": a.label,
                "period": a.period,
                "exponent": a.exponent,
                "basin_fraction": a.basin_fraction,
                "point": a.points[-1].tolist(),
            }
            for a in self.attractors
        ]


def _build(
    params: ModelParams,
    backlash: Backlash,
    records: list[np.ndarray | None],
    tol: float,
    with_exponents: bool,
) -> tuple[np.ndarray, list[Attractor]]:
    labels, found = classify(records, tol=tol)
    exps = _exponents(params, backlash, found) if with_exponents else [float("nan")] * len(found)
    keep = [j for j, ((k, _), e) in enumerate(zip(found, exps, strict=True)) if not (k and e > 1e-6)]
    new = np.full(labels.shape, UNSTABLE, dtype=np.int32)
    new[labels == ESCAPED] = ESCAPED
    for i, j in enumerate(keep):
        new[labels == j] = i
    n = max(len(records), 1)
    atts = [
        Attractor(found[j][0], found[j][1], exps[j], float(np.count_nonzero(new == i)) / n)
        for i, j in enumerate(keep)
    ]
    return new, atts


def attractors(
    params: ModelParams,
    backlash: Backlash,
    initial_conditions: Any = None,
    transient: int = 300,
    record: int = 64,
    tol: float = 1e-6,
    exponents: bool = True,
    rtol: float = 1e-9,
    atol: float = 1e-11,
) -> AttractorSet:
    """The distinct attractors reached from ``initial_conditions`` ((n, 2): x0, v0;
    default a 5 x 5 grid over x0, v0 in [-2, 2] x [-0.5, 0.5]).

    Examples
    --------
    >>> s = attractors(ModelParams.paper().replace(omega=0.5), Backlash.linear(), exponents=False)
    >>> [a.label for a in s.attractors]
    ['1T periodic']
    """
    if initial_conditions is None:
        xs, vs = np.meshgrid(np.linspace(-2, 2, 5), np.linspace(-0.5, 0.5, 5))
        initial_conditions = np.c_[xs.ravel(), vs.ravel()]
    ics = np.asarray(initial_conditions, dtype=float)
    if ics.ndim != 2 or ics.shape[1] != 2 or ics.shape[0] == 0 or not np.all(np.isfinite(ics)):
        raise InputError("initial_conditions must be a non-empty (n, 2) array of finite (x0, v0)")
    settings = _settings(transient, record, rtol, atol)
    tol = _validate.real("tol", tol, minimum=0.0, strict=True)
    rec = _end_records(params.to_dict(), backlash.to_dict(), ics, settings)["records"]
    labels, atts = _build(params, backlash, _records_to_list(rec), tol, exponents)
    return AttractorSet(params, backlash, ics, labels, atts, {**settings, "tol": tol})


@dataclass(frozen=True)
class BasinMap:
    """Attractor index for every initial state on the grid ``v0`` x ``x0`` (indexed [v0, x0])."""

    __repr__ = short_repr

    params: ModelParams
    backlash: Backlash
    x0: np.ndarray
    v0: np.ndarray
    labels: np.ndarray
    attractors: list[Attractor]
    wall_seconds: float
    settings: dict[str, Any] = field(default_factory=dict)

    def save(self, path: str | Path) -> Path:
        """Write to an ``.npz`` file with the parameters that made it."""
        arrays = {
            "x0": self.x0,
            "v0": self.v0,
            "labels": self.labels,
            "periods": np.array([a.period for a in self.attractors], dtype=np.int32),
            "exponents": np.array([a.exponent for a in self.attractors]),
            "fractions": np.array([a.basin_fraction for a in self.attractors]),
            "points": np.concatenate([a.points for a in self.attractors])
            if self.attractors
            else np.empty((0, 2)),
            "n_points": np.array([a.points.shape[0] for a in self.attractors]),
        }
        meta = {
            "params": self.params.to_dict(),
            "backlash": self.backlash.to_dict(),
            "wall_seconds": self.wall_seconds,
            "settings": self.settings,
        }
        return save_npz(path, "basins", meta, arrays)

    @classmethod
    def load(cls, path: str | Path) -> BasinMap:
        """Read a file written by :meth:`save`."""
        meta, a = load_npz(path, "basins")
        pts = np.split(a["points"], np.cumsum(a["n_points"])[:-1]) if a["n_points"].size else []
        atts = [
            Attractor(int(k), p, float(e), float(f))
            for k, p, e, f in zip(a["periods"], pts, a["exponents"], a["fractions"], strict=True)
        ]
        return cls(
            ModelParams(**meta["params"]),
            Backlash.from_dict(meta["backlash"]),
            a["x0"],
            a["v0"],
            a["labels"],
            atts,
            meta["wall_seconds"],
            meta["settings"],
        )

    def plot(self, path: str | Path | None = None) -> Any:
        """One colour per attractor, with a legend naming each."""
        from gearsun import plots

        return plots.basin_figure(self, path)


def basins(
    params: ModelParams,
    backlash: Backlash,
    x0: Any,
    v0: Any,
    transient: int = 300,
    record: int = 64,
    tol: float = 1e-6,
    executor: Executor | None = None,
    store: str | Path | None = None,
    progress: bool = True,
    workers: int | str | None = None,
    exponents: bool = True,
    rtol: float = 1e-9,
    atol: float = 1e-11,
) -> BasinMap:
    """Basins of attraction on the grid of initial states ``v0`` x ``x0``, rows
    of v0 in parallel on the same executor/store/progress machinery as the maps."""
    xs = _validate.grid("x0", x0)
    vs = _validate.grid("v0", v0)
    settings = _settings(transient, record, rtol, atol)
    tol = _validate.real("tol", tol, minimum=0.0, strict=True)
    resolve_workers(workers)
    tasks = [(params.to_dict(), backlash.to_dict(), np.c_[xs, np.full(xs.size, v)], settings) for v in vs]
    chunk_store = open_store(
        store,
        {
            "kind": "basins",
            "params": params.to_dict(),
            "backlash": backlash.to_dict(),
            "x0": xs.tolist(),
            "v0": vs.tolist(),
            "settings": settings,
        },
    )
    t0 = time.perf_counter()
    results, failures = run_chunks(
        _end_records,
        tasks,
        weights=[xs.size] * vs.size,
        executor=executor,
        workers=workers,
        store=chunk_store,
        progress=progress,
        desc=f"basins {backlash.name}",
    )
    records: list[np.ndarray | None] = []
    for res in results:
        records += [None] * xs.size if res is None else _records_to_list(res["records"])
    labels, atts = _build(params, backlash, records, tol, exponents)
    return BasinMap(
        params,
        backlash,
        xs,
        vs,
        labels.reshape(vs.size, xs.size),
        atts,
        time.perf_counter() - t0,
        {
            **settings,
            "tol": tol,
            "failures": failure_lines(failures, lambda i: f"the row v0 = {vs[i]:g}"),
        },
    )


@dataclass(frozen=True)
class HysteresisSweep:
    """A parameter sweep up and down in ``parameter``, each value starting
    from the previous one's final state: the steady maxima of x at each
    value; ``jumps_up`` / ``jumps_down`` are the values after which the
    largest maximum jumps."""

    __repr__ = short_repr

    parameter: str
    values: np.ndarray
    up: list[np.ndarray]
    down: list[np.ndarray]
    jumps_up: list[float]
    jumps_down: list[float]
    backlash: Backlash
    base: ModelParams
    settings: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """Plain data (for JSON)."""
        return {
            "parameter": self.parameter,
            "values": self.values.tolist(),
            "max_up": [float(m.max()) if m.size else None for m in self.up],
            "max_down": [float(m.max()) if m.size else None for m in self.down],
            "jumps_up": self.jumps_up,
            "jumps_down": self.jumps_down,
            "settings": self.settings,
        }

    def save(self, path: str | Path) -> Path:
        """Write to an ``.npz`` file with the parameters that made it."""
        arrays = {
            "values": self.values,
            "up": np.concatenate(self.up),
            "n_up": [m.size for m in self.up],
            "down": np.concatenate(self.down),
            "n_down": [m.size for m in self.down],
        }
        meta = {
            "parameter": self.parameter,
            "jumps_up": self.jumps_up,
            "jumps_down": self.jumps_down,
            "backlash": self.backlash.to_dict(),
            "base": self.base.to_dict(),
            "settings": self.settings,
        }
        return save_npz(path, "hysteresis", meta, {k: np.asarray(v) for k, v in arrays.items()})

    def plot(self, path: str | Path | None = None) -> Any:
        """Up (navy) and down (red) diagrams overlaid with the jumps marked."""
        from gearsun import plots

        return plots.hysteresis_figure(self, path)


def _jumps(values: np.ndarray, maxima: list[np.ndarray], jump: float) -> list[float]:
    top = np.array([m.max() if m.size else np.nan for m in maxima])
    d = np.abs(np.diff(top))
    return [float(0.5 * (values[i] + values[i + 1])) for i in np.nonzero(d > jump)[0]]


def hysteresis(
    backlash: Backlash,
    values: Any,
    parameter: str = "omega",
    base: ModelParams | None = None,
    transient: int = 200,
    record: int = 40,
    x0: float = 0.0,
    v0: float = 0.0,
    jump: float = 0.03,
    rtol: float = 1e-9,
    atol: float = 1e-11,
) -> HysteresisSweep:
    """Step ``parameter`` up through ``values`` and back down, each run starting
    from the previous run's final state (taken at a whole number of periods, so
    the forcing phase is continuous)."""
    base = base if base is not None else ModelParams.paper()
    parameter_value(base, backlash, parameter)  # a known parameter the model has
    grid = np.sort(_validate.grid(parameter, values, positive=parameter == "omega"))
    check_values(base, backlash, parameter, grid)  # the model's own rule (a1 of the cubic may be < 0)
    settings = _settings(transient, record, rtol, atol)
    jump = _validate.real("jump", jump, minimum=0.0, strict=True)

    def sweep(order: np.ndarray, state: tuple[float, float]) -> list[np.ndarray]:
        out = []
        for v in order:
            traj = simulate(
                *model_at(base, backlash, parameter, float(v)),
                periods=settings["record"],
                samples_per_period=0,
                transient=settings["transient"],
                x0=state[0],
                v0=state[1],
                rtol=rtol,
                atol=atol,
                kinks=False,
            )
            out.append(traj.extrema_x[traj.extrema_is_max])
            state = traj.final_state
        return out

    up = sweep(grid, (x0, v0))
    down = sweep(grid[::-1], (x0, v0))[::-1]
    return HysteresisSweep(
        parameter,
        grid,
        up,
        down,
        _jumps(grid, up, jump),
        _jumps(grid, down, jump),
        backlash,
        base,
        {**settings, "x0": x0, "v0": v0, "jump": jump},
    )


def _count_chunk(
    points: np.ndarray,
    base: dict[str, float],
    backlash: dict[str, Any],
    ics: np.ndarray,
    settings: dict[str, Any],
    axes: tuple[str, str] = ("f_e", "omega"),
) -> dict[str, np.ndarray]:
    """Number of distinct attractors at each point, (value of axes[0], value
    of axes[1]) per row of ``points``. Runs in a worker."""
    counts = np.zeros(points.shape[0], dtype=np.int32)
    for i, (a, b) in enumerate(points):
        p, model = model_at(
            *model_at(ModelParams(**base), Backlash.from_dict(backlash), axes[0], float(a)), axes[1], float(b)
        )
        rec = _end_records(p.to_dict(), model.to_dict(), ics, settings)["records"]
        _, found = classify(_records_to_list(rec), tol=settings["tol"])
        counts[i] = len(found)
    return {"counts": counts}


@dataclass(frozen=True)
class MultistabilityMap:
    """Number of coexisting attractors found per point, indexed [f_e, omega]
    (``axes``: the columns' and rows' parameters, when not omega and F_e:
    ``omega`` holds the column grid, ``f_e`` the row grid)."""

    __repr__ = short_repr

    backlash: Backlash
    base: ModelParams
    omega: np.ndarray
    f_e: np.ndarray
    counts: np.ndarray
    wall_seconds: float
    settings: dict[str, Any] = field(default_factory=dict)
    axes: tuple[str, str] = ("omega", "f_e")

    def save(self, path: str | Path) -> Path:
        """Write to an ``.npz`` file with the parameters that made it."""
        meta = {
            "backlash": self.backlash.to_dict(),
            "base": self.base.to_dict(),
            "wall_seconds": self.wall_seconds,
            "settings": self.settings,
            "axes": list(self.axes),
        }
        return save_npz(
            path, "multistability", meta, {"omega": self.omega, "f_e": self.f_e, "counts": self.counts}
        )

    def plot(self, path: str | Path | None = None) -> Any:
        """The count of attractors over (omega, F_e)."""
        from gearsun import plots

        return plots.multistability_figure(self, path)


def multistability(
    backlash: Backlash,
    omega: Any,
    f_e: Any,
    base: ModelParams | None = None,
    initial_conditions: Any = None,
    transient: int = 300,
    record: int = 48,
    tol: float = 1e-6,
    executor: Executor | None = None,
    store: str | Path | None = None,
    progress: bool = True,
    workers: int | str | None = None,
    rtol: float = 1e-9,
    atol: float = 1e-11,
    axes: tuple[str, str] = ("omega", "f_e"),
) -> MultistabilityMap:
    """How many attractors a set of initial states (default 3 x 3 over
    [-2, 2] x [-0.5, 0.5]) reaches at each point of the (omega, F_e) grid,
    or of the grid of the two parameters ``axes`` names (columns ``omega``,
    rows ``f_e``)."""
    base = base if base is not None else ModelParams.paper()
    x_name, y_name = map_axes(axes, backlash)
    w = _validate.grid(x_name, omega, positive=x_name == "omega")
    fe = _validate.grid(y_name, f_e, positive=y_name == "omega")
    if initial_conditions is None:
        xs, vs = np.meshgrid(np.linspace(-2, 2, 3), np.linspace(-0.5, 0.5, 3))
        initial_conditions = np.c_[xs.ravel(), vs.ravel()]
    try:
        ics = np.asarray(initial_conditions, dtype=float)
    except (TypeError, ValueError):
        raise InputError("initial_conditions must be a non-empty (n, 2) array of numbers") from None
    if ics.ndim != 2 or ics.shape[1] != 2 or ics.shape[0] == 0:
        raise InputError("initial_conditions must be a non-empty (n, 2) array")
    if not np.isfinite(ics).all():
        raise InputError("initial_conditions contain NaN or infinite values")
    check_values(base, backlash, x_name, w)
    check_values(base, backlash, y_name, fe)
    resolve_workers(workers)
    settings = {
        **_settings(transient, record, rtol, atol),
        "tol": _validate.real("tol", tol, minimum=0.0, strict=True),
    }
    tasks = [
        (np.c_[np.full(w.size, f), w], base.to_dict(), backlash.to_dict(), ics, settings, (y_name, x_name))
        for f in fe
    ]
    identity = {
        "kind": "multistability",
        "base": swept_base(base, (x_name, y_name)),
        "backlash": backlash.to_dict(),
        "omega": w.tolist(),
        "f_e": fe.tolist(),
        "ics": ics.tolist(),
        "settings": settings,
    }
    if (x_name, y_name) != ("omega", "f_e"):  # stores of (omega, F_e) maps keep their identity
        identity["axes"] = [x_name, y_name]
    chunk_store = open_store(store, identity)
    t0 = time.perf_counter()
    results, failures = run_chunks(
        _count_chunk,
        tasks,
        weights=[w.size] * fe.size,
        executor=executor,
        workers=workers,
        store=chunk_store,
        progress=progress,
        desc=f"multistability {backlash.name}",
    )
    # a failed chunk's row counts -1: no attractor was looked for there
    counts = np.stack([np.full(w.size, -1, np.int32) if r is None else r["counts"] for r in results])
    return MultistabilityMap(
        backlash,
        base,
        w,
        fe,
        counts,
        time.perf_counter() - t0,
        {
            **settings,
            "initial_conditions": ics.tolist(),
            "failures": failure_lines(failures, lambda i: f"the row {y_name} = {fe[i]:g}"),
        },
        (x_name, y_name),
    )
