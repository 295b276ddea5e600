"""Maps of the largest Lyapunov exponent over (omega, F_e) (paper Fig. 3)."""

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
from gearsun.params import Backlash, ModelParams
from gearsun.results import load_npz, save_npz
from gearsun.store import open_store, swept_base
from gearsun.sweep import run_chunks

#: Status of points whose chunk failed twice (its worker died, or it raised).
WORKER_FAILED = -100
_ARRAYS = ("omega", "f_e", "values", "second", "status", "periods_done", "seconds")


def _lyap_chunk(
    points: np.ndarray, backlash: dict[str, Any], options: dict[str, Any], settings: dict[str, Any]
) -> dict[str, np.ndarray]:
    """One C batch call: exponents at ``points`` (n, 5). Runs in a worker."""
    out = _core.lyapunov_batch(points, Backlash.from_dict(backlash), SolverOptions(**options), settings)
    return {k: out[k] for k in ("lambda1", "lambda2", "status", "periods_done", "seconds")}


@dataclass(frozen=True)
class LyapunovMap:
    """Largest exponent on a grid; 2-D arrays are indexed ``[f_e, omega]``.

    ``values`` is lambda1 (NaN where the solver failed, see ``status``),
    ``second`` lambda2 where known (spectrum or early stop), ``seconds`` the
    compute time of each point, ``wall_seconds`` the sweep's wall time.
    """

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

    def summary(self, threshold: float = 0.0) -> dict[str, Any]:
        """Counts, failures, the chaotic fraction (lambda > threshold) and times."""
        ok = self.status == _core.OK
        return {
            "model": self.backlash.name,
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
            **arrays,
        )

    def plot(self, ax: Any = None, path: str | Path | None = None) -> Any:
        """The rainbow map of Fig. 3 with the lambda = 0 contour."""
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
    workers: int | None = None,
    chunk_rows: int = 1,
    rtol: float = 1e-9,
    atol: float = 1e-11,
    solver: str = "auto",
    free_flight: bool = True,
    contact_basis: bool = True,
    **lyapunov_options: Any,
) -> LyapunovMap:
    """Largest Lyapunov exponent over the grid ``f_e`` x ``omega``.

    Parameters
    ----------
    backlash:
        The backlash model.
    omega, f_e:
        1-D grids (omega > 0).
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
    omega_arr = _validate.grid("omega", omega, positive=True)
    fe_arr = _validate.grid("f_e", f_e)
    settings = lyapunov_settings(**lyapunov_options)
    _check_eps0(settings["eps0"])
    options = SolverOptions(
        rtol=rtol, atol=atol, method=solver, free_flight=free_flight, contact_basis=contact_basis
    )
    chunk_rows = _validate.count("chunk_rows", chunk_rows, minimum=1)
    if workers is not None:
        workers = _validate.count("workers", workers, minimum=1, maximum=4096)
    opts = dataclasses.asdict(options)
    n_rows, n_cols = fe_arr.size, omega_arr.size
    # The point table (5 doubles), the results (4 arrays) and their copies in flight.
    _validate.memory(f"the {n_rows} x {n_cols} map", 2 * 8 * 9 * n_rows * n_cols)
    rows = [list(range(r, min(r + chunk_rows, n_rows))) for r in range(0, n_rows, chunk_rows)]
    tasks = []
    for chunk in rows:
        pts = np.array([[base.h, base.alpha, base.f_av, fe_arr[r], w] for r in chunk for w in omega_arr])
        tasks.append((pts, backlash.to_dict(), opts, settings))
    chunk_store = open_store(
        store,
        {
            "kind": "lyapunov_map",
            "backlash": backlash.to_dict(),
            "base": swept_base(base),
            "omega": omega_arr.tolist(),
            "f_e": fe_arr.tolist(),
            "settings": settings,
            "options": opts,
            "chunk_rows": chunk_rows,
        },
    )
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
    messages = tuple(
        f"chunk {f.index} (f_e rows {rows[f.index][0]}-{rows[f.index][-1]}): {f.message}" for f in failures
    )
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
        **out,
    )
