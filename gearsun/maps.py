"""Maps of the largest Lyapunov exponent over (omega, F_e) (paper Fig. 3), or
over any two of the parameters in :data:`gearsun.params.PARAMETERS`."""

from __future__ import annotations

import dataclasses
import time
from concurrent.futures import Executor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gearsun import _core, _validate
from gearsun._core import SolverOptions
from gearsun.lyapunov import _check_eps0, lyapunov_settings
from gearsun.params import PROFILE_PARAMETERS, Backlash, ModelParams, map_axes, model_at
from gearsun.results import load_npz, save_npz, short_repr
from gearsun.store import open_store, swept_base
from gearsun.sweep import failure_lines, resolve_workers, run_chunks

#: Status of points whose chunk failed twice (its worker died, or it raised).
WORKER_FAILED = -100
_ARRAYS = ("omega", "f_e", "values", "second", "status", "periods_done", "seconds")


_FIELDS = ("lambda1", "lambda2", "status", "periods_done", "seconds")
#: The axes of Fig. 3: columns omega, rows F_e.
DEFAULT_AXES = ("omega", "f_e")


def _lyap_chunk(
    points: np.ndarray,
    backlash: dict[str, Any],
    options: dict[str, Any],
    settings: dict[str, Any],
    a1: np.ndarray | None = None,
    profiles: dict[str, Any] | None = None,
    shaped: dict[str, np.ndarray] | None = None,
) -> dict[str, np.ndarray]:
    """Exponents at ``points`` (n, 5), one C batch call per value of the
    backlash's a1 when ``a1`` gives it point by point, with the stiffness and
    transmission-error profiles of the parameters ``profiles`` (None: the
    paper's harmonics), reshaped point by point by the values of ``shaped``
    (parameters of :data:`gearsun.params.PROFILE_PARAMETERS`). Runs in a
    worker."""
    model, opts = Backlash.from_dict(backlash), SolverOptions(**options)
    carrier: Any = None if profiles is None else ModelParams(**profiles)
    if shaped:
        names = sorted(shaped)
        keys = list(zip(*(shaped[n].tolist() for n in names), strict=True))
        each = {}
        for key in set(keys):
            p = carrier
            for name, value in zip(names, key, strict=True):
                p = model_at(p, model, name, value)[0]
            each[key] = p
        carrier = [each[k] for k in keys]
    if a1 is None:
        out = _core.lyapunov_batch(points, model, opts, settings, carrier)
        return {k: out[k] for k in _FIELDS}
    res: dict[str, np.ndarray] = {}
    for value in np.unique(a1):
        sel = a1 == value
        sub = [c for c, s in zip(carrier, sel, strict=True) if s] if isinstance(carrier, list) else carrier
        out = _core.lyapunov_batch(
            points[sel], dataclasses.replace(model, a1=float(value)), opts, settings, sub
        )
        for k in _FIELDS:
            if k not in res:
                res[k] = np.empty(points.shape[0], dtype=out[k].dtype)
            res[k][sel] = out[k]
    return res


@dataclass(frozen=True)
class LyapunovMap:
    """Largest exponent on a grid; 2-D arrays are indexed ``[f_e, omega]``.

    ``axes`` names the parameters of the columns and the rows (omega and F_e
    unless the map was made over others: then ``omega`` holds the column
    grid and ``f_e`` the row grid, also reachable as ``x`` and ``y``).
    ``values`` is lambda1 (NaN where the solver failed, see ``status``),
    ``second`` lambda2 where known (spectrum or early stop), ``seconds`` the
    compute time of each point, ``wall_seconds`` the sweep's wall time.
    """

    __repr__ = short_repr

    backlash: Backlash
    base: ModelParams
    omega: np.ndarray
    f_e: np.ndarray
    values: np.ndarray
    second: np.ndarray
    status: np.ndarray
    periods_done: np.ndarray
    seconds: np.ndarray
    wall_seconds: float
    settings: dict[str, Any] = field(default_factory=dict)
    failures: tuple[str, ...] = ()
    axes: tuple[str, str] = DEFAULT_AXES

    @property
    def x(self) -> np.ndarray:
        """The grid of the columns' parameter, ``axes[0]``."""
        return self.omega

    @property
    def y(self) -> np.ndarray:
        """The grid of the rows' parameter, ``axes[1]``."""
        return self.f_e

    def summary(self, threshold: float = 0.0) -> dict[str, Any]:
        """Counts, failures, the chaotic fraction (lambda > threshold) and times."""
        ok = self.status == _core.OK
        return {
            "model": self.backlash.name,
            "axes": list(self.axes),
            "shape": list(self.values.shape),
            "points": int(self.values.size),
            "failed": int((~ok).sum()),
            "failed_by_status": {int(s): int((self.status == s).sum()) for s in np.unique(self.status[~ok])},
            "chaotic_fraction": float(np.mean(self.values[ok] > threshold)) if ok.any() else float("nan"),
            "early_stopped": int(
                (
                    self.periods_done < self.settings.get("transient", 0) + self.settings.get("average", 0)
                ).sum()
            ),
            "cpu_seconds": float(self.seconds.sum()),
            "wall_seconds": self.wall_seconds,
            "seconds_per_point": float(self.seconds.mean()),
            "failures": list(self.failures),
        }

    def save(self, path: str | Path) -> Path:
        """Write to an ``.npz`` file with every parameter that made it."""
        meta = {
            "backlash": self.backlash.to_dict(),
            "base": self.base.to_dict(),
            "wall_seconds": self.wall_seconds,
            "settings": self.settings,
            "failures": list(self.failures),
            "axes": list(self.axes),
        }
        return save_npz(path, "lyapunov_map", meta, {k: getattr(self, k) for k in _ARRAYS})

    @classmethod
    def load(cls, path: str | Path) -> LyapunovMap:
        """Read a file written by :meth:`save`."""
        meta, arrays = load_npz(path, "lyapunov_map")
        return cls(
            backlash=Backlash.from_dict(meta["backlash"]),
            base=ModelParams(**meta["base"]),
            wall_seconds=meta["wall_seconds"],
            settings=meta["settings"],
            failures=tuple(meta["failures"]),
            axes=tuple(meta.get("axes", DEFAULT_AXES)),
            **arrays,
        )

    def plot(self, ax: Any = None, path: str | Path | None = None) -> Any:
        """The map of Fig. 3 (diverging colours centred on lambda = 0) with its zero contour."""
        from gearsun import plots

        return plots.lyapunov_map_figure(self, ax=ax, path=path)


def lyapunov_map(
    backlash: Backlash,
    omega: Any,
    f_e: Any,
    base: ModelParams | None = None,
    executor: Executor | None = None,
    store: str | Path | None = None,
    progress: bool = True,
    *,
    workers: int | str | None = None,
    chunk_rows: int = 1,
    rtol: float = 1e-9,
    atol: float = 1e-11,
    solver: str = "auto",
    free_flight: bool = True,
    contact_basis: bool = True,
    axes: tuple[str, str] = DEFAULT_AXES,
    **lyapunov_options: Any,
) -> LyapunovMap:
    """Largest Lyapunov exponent over the grid ``f_e`` x ``omega``, or over two
    other parameters named by ``axes``.

    Parameters
    ----------
    backlash:
        The backlash model.
    omega, f_e:
        1-D grids (omega > 0): of the columns' and the rows' parameter.
    axes:
        The (columns, rows) parameters, two of omega, f_e, f_av, h, alpha, a1
        (default omega, F_e, the paper's Fig. 3).
    base:
        The other parameters (default: the paper's gear).
    executor:
        Where the chunks run: None for a process pool over ``workers`` (default
        all) cores; any ``concurrent.futures.Executor`` otherwise, e.g. a
        ``ThreadPoolExecutor`` or ``distributed.Client(address).get_executor()``.
    store:
        Directory for finished chunks: an interrupted sweep started again with
        the same store carries on; a store made with other settings is refused.
    progress:
        A progress bar with ETA on a terminal.
    chunk_rows:
        Grid rows (f_e values) per chunk, each one C batch call.
    rtol, atol, solver, free_flight, contact_basis, **lyapunov_options:
        As :func:`gearsun.lyapunov` (transient, average, eps0, renorm_periods,
        method, x0, v0, spectrum, early_stop, max_orbit_period, periodic_tol).

    The result does not depend on the executor, the number of workers or the
    chunking: every point is computed from scratch by the same C code.

    Examples
    --------
    >>> from concurrent.futures import ThreadPoolExecutor
    >>> with ThreadPoolExecutor(2) as pool:
    ...     m = lyapunov_map(Backlash.deadzone(), omega=[0.5, 1.4], f_e=[0.1], executor=pool,
    ...                      progress=False, transient=50, average=50)
    >>> bool(m.values[0, 0] < 0 < m.values[0, 1])
    True
    """
    base = base if base is not None else ModelParams.paper()
    x_name, y_name = map_axes(axes, backlash)
    omega_arr = _validate.grid(x_name, omega, positive=x_name == "omega")
    fe_arr = _validate.grid(y_name, f_e, positive=y_name == "omega")
    settings = lyapunov_settings(**lyapunov_options)
    _check_eps0(settings["eps0"])
    options = SolverOptions(
        rtol=rtol, atol=atol, method=solver, free_flight=free_flight, contact_basis=contact_basis
    )
    chunk_rows = _validate.count("chunk_rows", chunk_rows, minimum=1)
    resolve_workers(workers)  # checked before anything runs
    opts = dataclasses.asdict(options)
    n_rows, n_cols = fe_arr.size, omega_arr.size
    # The point table (5 doubles), the results (4 arrays) and their copies in flight.
    _validate.memory(f"the {n_rows} x {n_cols} map", 2 * 8 * 9 * n_rows * n_cols)
    rows = [list(range(r, min(r + chunk_rows, n_rows))) for r in range(0, n_rows, chunk_rows)]
    tasks = []
    profiles = base.to_dict() if base.stiffness is not None or base.error is not None else None
    for chunk in rows:
        pts, a1, shaped = _points(base, backlash, (x_name, y_name), omega_arr, fe_arr[chunk])
        tasks.append((pts, backlash.to_dict(), opts, settings, a1, profiles, shaped))
    identity = {
        "kind": "lyapunov_map",
        "backlash": backlash.to_dict(),
        "base": swept_base(base, (x_name, y_name)),
        "omega": omega_arr.tolist(),
        "f_e": fe_arr.tolist(),
        "settings": settings,
        "options": opts,
        "chunk_rows": chunk_rows,
    }
    if (x_name, y_name) != DEFAULT_AXES:  # stores of Fig. 3 maps keep their identity
        identity["axes"] = [x_name, y_name]
    chunk_store = open_store(store, identity)
    t0 = time.perf_counter()
    results, failures = run_chunks(
        _lyap_chunk,
        tasks,
        weights=[len(c) * n_cols for c in rows],
        executor=executor,
        workers=workers,
        store=chunk_store,
        progress=progress,
        desc=f"lyapunov {backlash.name}",
    )
    wall = time.perf_counter() - t0
    out = {k: np.full((n_rows, n_cols), np.nan) for k in ("values", "second", "seconds")}
    status = np.full((n_rows, n_cols), WORKER_FAILED, dtype=np.int32)
    periods = np.zeros((n_rows, n_cols), dtype=np.int64)
    for chunk, res in zip(rows, results, strict=True):
        if res is None:
            continue
        shape = (len(chunk), n_cols)
        out["values"][chunk] = res["lambda1"].reshape(shape)
        out["second"][chunk] = res["lambda2"].reshape(shape)
        out["seconds"][chunk] = res["seconds"].reshape(shape)
        status[chunk] = res["status"].reshape(shape)
        periods[chunk] = res["periods_done"].reshape(shape)
    messages = tuple(failure_lines(failures, lambda i: f"{y_name} rows {rows[i][0]}-{rows[i][-1]}"))
    return LyapunovMap(
        backlash=backlash,
        base=base,
        omega=omega_arr,
        f_e=fe_arr,
        status=status,
        periods_done=periods,
        wall_seconds=wall,
        settings={**settings, **opts, "chunk_rows": chunk_rows},
        failures=messages,
        axes=(x_name, y_name),
        **out,
    )


def _points(
    base: ModelParams, backlash: Backlash, axes: tuple[str, str], xs: np.ndarray, ys: np.ndarray
) -> tuple[np.ndarray, np.ndarray | None, dict[str, np.ndarray] | None]:
    """The C point table (h, alpha, f_av, f_e, omega) of rows ``ys`` x columns
    ``xs``, a1 point by point when a1 is an axis (else None), and the values
    point by point of the axes that reshape the stiffness profile (else None),
    which the worker applies to ``base``'s profile."""
    pts, a1 = [], []
    for yv in ys:
        for xv in xs:
            p, b = model_at(*model_at(base, backlash, axes[1], float(yv)), axes[0], float(xv))
            pts.append([p.h, p.alpha, p.f_av, p.f_e, p.omega])
            a1.append(b.a1)
    table = np.array(pts, dtype=float).reshape(-1, 5)
    grid = {
        axes[0]: np.tile(np.asarray(xs, dtype=float), len(ys)),
        axes[1]: np.repeat(np.asarray(ys, dtype=float), len(xs)),
    }
    shaped = {n: grid[n] for n in axes if n in PROFILE_PARAMETERS}
    return table, (np.array(a1) if "a1" in axes else None), (shaped or None)
