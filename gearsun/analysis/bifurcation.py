"""Bifurcation and NPSI diagrams (paper Fig. 4, and Fig. 7's material)."""

from __future__ import annotations

import time
from concurrent.futures import Executor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gearsun import _validate
from gearsun._core import SolverOptions
from gearsun.errors import InputError, SolverError
from gearsun.params import Backlash, ModelParams, check_values, model_at, parameter_value
from gearsun.results import load_npz, save_npz, short_repr
from gearsun.simulate import simulate
from gearsun.store import open_store
from gearsun.sweep import failure_lines, resolve_workers, run_chunks

#: Status of a value whose integration failed (its extrema are empty).
FAILED = -1


def npsi(minima: np.ndarray, tol: float = 1e-5) -> int:
    """Number of phase stream intersections: distinct x at the crossings of x' = 0
    from negative to positive (the local minima), distinct within ``tol``.

    Examples
    --------
    >>> npsi(np.array([0.5, 0.5 + 1e-9, 0.8, 0.5]))
    2
    """
    x = np.sort(np.asarray(minima, dtype=float))
    if x.size == 0:
        return 0
    return int(1 + np.count_nonzero(np.diff(x) > tol))


def stroboscopic_period(points: np.ndarray, tol: float = 1e-6, max_period: int = 16) -> int:
    """Smallest k <= max_period with P[n+k] = P[n] (within ``tol``) over the
    stroboscopic points, or 0 when they do not repeat.

    Examples
    --------
    >>> stroboscopic_period(np.array([[0.1, 0.0], [0.2, 0.1]] * 4))
    2
    """
    for k in range(1, min(max_period, points.shape[0] - 1) + 1):
        if np.max(np.abs(points[k:] - points[:-k])) <= tol:
            return k
    return 0


def steady_state(
    params: ModelParams, backlash: Backlash, settings: dict[str, Any]
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(maxima, minima, stroboscopic points) over ``settings["record"]`` periods
    after ``settings["transient"]``, from ``settings``' x0, v0 (default 0), at
    its rtol and atol: the extrema are roots of x' = 0 located by the solver."""
    traj = simulate(
        params,
        backlash,
        periods=settings["record"],
        samples_per_period=0,
        transient=settings["transient"],
        x0=settings.get("x0", 0.0),
        v0=settings.get("v0", 0.0),
        rtol=settings["rtol"],
        atol=settings["atol"],
        kinks=False,
    )
    is_max = traj.extrema_is_max
    return traj.extrema_x[is_max], traj.extrema_x[~is_max], traj.poincare


def _bifurcation_chunk(
    values: np.ndarray,
    parameter: str,
    base: dict[str, float],
    backlash: dict[str, Any],
    settings: dict[str, Any],
) -> dict[str, np.ndarray]:
    """Extrema and stroboscopic points at each value. Runs in a worker."""
    base_p, model = ModelParams(**base), Backlash.from_dict(backlash)
    maxima, minima, strobe, status = [], [], [], []
    for value in values:
        params, b = model_at(base_p, model, parameter, float(value))
        try:
            mx, mn, points = steady_state(params, b, settings)
        except SolverError:
            maxima.append(np.empty(0))
            minima.append(np.empty(0))
            strobe.append(np.empty((0, 2)))
            status.append(FAILED)
            continue
        maxima.append(mx)
        minima.append(mn)
        strobe.append(points)
        status.append(0)
    return {
        "maxima": np.concatenate(maxima),
        "n_maxima": np.array([m.size for m in maxima]),
        "minima": np.concatenate(minima),
        "n_minima": np.array([m.size for m in minima]),
        "poincare": np.concatenate(strobe),
        "n_poincare": np.array([s.shape[0] for s in strobe]),
        "status": np.array(status, dtype=np.int32),
    }


def _split(flat: np.ndarray, counts: np.ndarray) -> list[np.ndarray]:
    return list(np.split(flat, np.cumsum(counts)[:-1])) if counts.size else []


@dataclass(frozen=True)
class BifurcationDiagram:
    """Steady-state extrema of x over a swept parameter.

    ``values`` are the swept parameter's values; ``maxima[i]``, ``minima[i]``
    the local maxima and minima of x (roots of x' = 0) over the record window
    at value i; ``poincare[i]`` the stroboscopic points (n x 2); ``npsi`` the
    number of phase stream intersections; ``status`` 0, or -1 where the
    integration failed.
    """

    __repr__ = short_repr

    parameter: str
    values: np.ndarray
    backlash: Backlash
    base: ModelParams
    maxima: list[np.ndarray]
    minima: list[np.ndarray]
    poincare: list[np.ndarray]
    npsi: np.ndarray
    status: np.ndarray
    wall_seconds: float
    settings: dict[str, Any] = field(default_factory=dict)

    def save(self, path: str | Path) -> Path:
        """Write to an ``.npz`` file with the parameters that made it."""
        arrays = {
            "values": self.values,
            "npsi": self.npsi,
            "status": self.status,
            "maxima": np.concatenate(self.maxima),
            "n_maxima": np.array([m.size for m in self.maxima]),
            "minima": np.concatenate(self.minima),
            "n_minima": np.array([m.size for m in self.minima]),
            "poincare": np.concatenate(self.poincare),
            "n_poincare": np.array([p.shape[0] for p in self.poincare]),
        }
        meta = {
            "parameter": self.parameter,
            "backlash": self.backlash.to_dict(),
            "base": self.base.to_dict(),
            "wall_seconds": self.wall_seconds,
            "settings": self.settings,
        }
        return save_npz(path, "bifurcation", meta, arrays)

    @classmethod
    def load(cls, path: str | Path) -> BifurcationDiagram:
        """Read a file written by :meth:`save`."""
        meta, a = load_npz(path, "bifurcation")
        return cls(
            parameter=meta["parameter"],
            values=a["values"],
            backlash=Backlash.from_dict(meta["backlash"]),
            base=ModelParams(**meta["base"]),
            maxima=_split(a["maxima"], a["n_maxima"]),
            minima=_split(a["minima"], a["n_minima"]),
            poincare=_split(a["poincare"], a["n_poincare"]),
            npsi=a["npsi"],
            status=a["status"],
            wall_seconds=meta["wall_seconds"],
            settings=meta["settings"],
        )

    def stroboscopic_period(self, i: int, tol: float = 1e-6, max_period: int = 16) -> int:
        """Smallest k <= max_period with P[n+k] = P[n] over the window at value i, or 0."""
        return stroboscopic_period(self.poincare[i], tol, max_period)

    def to_dict(self) -> dict[str, Any]:
        """A JSON-friendly summary (counts per value, not the points)."""
        return {
            "parameter": self.parameter,
            "backlash": self.backlash.to_dict(),
            "base": self.base.to_dict(),
            "values": self.values,
            "npsi": self.npsi,
            "distinct_maxima": [npsi(m, self.settings["npsi_tol"]) for m in self.maxima],
            "failed": int((self.status != 0).sum()),
            "wall_seconds": self.wall_seconds,
            "settings": self.settings,
        }

    def plot(self, path: str | Path | None = None) -> Any:
        """Maxima (navy) and minima (red) over the parameter, NPSI panel below (Fig. 4)."""
        from gearsun import plots

        return plots.bifurcation_figure(self, path)


def bifurcation(
    backlash: Backlash,
    omega: Any = None,
    base: ModelParams | None = None,
    transient: int = 300,
    record: int = 100,
    executor: Executor | None = None,
    store: str | Path | None = None,
    progress: bool = True,
    *,
    parameter: str = "omega",
    values: Any = None,
    x0: float = 0.0,
    v0: float = 0.0,
    rtol: float = 1e-9,
    atol: float = 1e-11,
    npsi_tol: float = 1e-5,
    chunk_size: int = 4,
    workers: int | str | None = None,
) -> BifurcationDiagram:
    """Bifurcation diagram of x over ``omega`` (or another of
    :data:`gearsun.params.PARAMETERS` as ``parameter`` with ``values``).

    At every value the model is integrated from (x0, v0) for ``transient``
    periods, then over ``record`` periods the local maxima and minima of x
    are located as roots of x' = 0 by the solver (not picked from samples)
    and the stroboscopic points are kept. NPSI counts the distinct x (within
    ``npsi_tol``) of the minima. Runs on the same executor/store/progress
    machinery as :func:`gearsun.lyapunov_map`, with identical results
    whatever the executor.

    Examples
    --------
    >>> d = bifurcation(Backlash.deadzone(), omega=[0.5, 0.7], progress=False, workers=1)
    >>> d.npsi.tolist()
    [1, 2]
    """
    base = base if base is not None else ModelParams.paper()
    parameter_value(base, backlash, parameter)  # a known parameter the model has
    grid_in = omega if parameter == "omega" else values
    if grid_in is None:
        raise InputError(f"give the values of {parameter} to sweep")
    grid = _validate.grid(parameter, grid_in, positive=parameter == "omega")
    check_values(base, backlash, parameter, grid)
    SolverOptions(rtol=rtol, atol=atol)  # their ranges, before any worker starts
    settings = {
        "transient": _validate.count("transient", transient, minimum=0),
        "record": _validate.count("record", record, minimum=1, maximum=100000),
        "x0": _validate.real("x0", x0),
        "v0": _validate.real("v0", v0),
        "rtol": _validate.real("rtol", rtol, minimum=0.0, strict=True),
        "atol": _validate.real("atol", atol, minimum=0.0, strict=True),
        "npsi_tol": _validate.real("npsi_tol", npsi_tol, minimum=0.0, strict=True),
    }
    chunk_size = _validate.count("chunk_size", chunk_size, minimum=1)
    resolve_workers(workers)
    chunks = [grid[i : i + chunk_size] for i in range(0, grid.size, chunk_size)]
    tasks = [(c, parameter, base.to_dict(), backlash.to_dict(), settings) for c in chunks]
    chunk_store = open_store(
        store,
        {
            "kind": "bifurcation",
            "parameter": parameter,
            "values": grid.tolist(),
            "base": base.to_dict(),
            "backlash": backlash.to_dict(),
            "settings": settings,
            "chunk_size": chunk_size,
        },
    )
    t0 = time.perf_counter()
    results, failures = run_chunks(
        _bifurcation_chunk,
        tasks,
        weights=[c.size for c in chunks],
        executor=executor,
        workers=workers,
        store=chunk_store,
        progress=progress,
        desc=f"bifurcation {backlash.name}",
    )
    wall = time.perf_counter() - t0
    maxima, minima, strobe, status = [], [], [], []
    for c, res in zip(chunks, results, strict=True):
        if res is None:  # the chunk failed twice
            maxima += [np.empty(0)] * c.size
            minima += [np.empty(0)] * c.size
            strobe += [np.empty((0, 2))] * c.size
            status += [FAILED] * c.size
            continue
        maxima += _split(res["maxima"], res["n_maxima"])
        minima += _split(res["minima"], res["n_minima"])
        strobe += _split(res["poincare"].reshape(-1, 2), res["n_poincare"])
        status += res["status"].tolist()
    counts = np.array([npsi(m, settings["npsi_tol"]) for m in minima])
    return BifurcationDiagram(
        parameter=parameter,
        values=grid,
        backlash=backlash,
        base=base,
        maxima=maxima,
        minima=minima,
        poincare=strobe,
        npsi=counts,
        status=np.array(status, dtype=np.int32),
        wall_seconds=wall,
        settings={
            **settings,
            "chunk_size": chunk_size,
            "failures": failure_lines(
                failures, lambda i: f"{parameter} {chunks[i][0]:g} ... {chunks[i][-1]:g}"
            ),
        },
    )
