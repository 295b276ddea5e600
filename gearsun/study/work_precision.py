"""Work-precision: the error of the largest Lyapunov exponent against the CPU
time it costs, over a range of tolerances, for every model and every path
of the dead zone (closed forms and contact basis, closed-form flight with
integrated contact, integration throughout).

The error is measured where it is defined: on periodic points, whose
exponent is a Floquet exponent the finite-time average converges to.  On a
chaotic point two correct computations differ by the finite-time scatter
whatever the tolerance, so chaotic points count for the cost only.  The
reference is a closed form where one exists (the linear model: -h), else
the same computation at a much tighter tolerance.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gearsun import _validate
from gearsun._core import DEAD_ZONE_MODES
from gearsun.errors import InputError
from gearsun.lyapunov import lyapunov
from gearsun.params import Backlash, ModelParams
from gearsun.results import short_repr
from gearsun.sweep import run_all

#: The tolerances of the diagram (atol = rtol / 100 throughout).
RTOLS = (1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12)
#: The paper's algorithm: two trajectories, eq. (11), 200 + 300 periods.
PAPER_ALGORITHM = {"method": "benettin", "early_stop": False, "transient": 200, "average": 300}
#: Every model and every path of the dead zone: (model, dead-zone path).
CASES = (
    (Backlash.deadzone(), "basis"),
    (Backlash.deadzone(), "flight"),
    (Backlash.deadzone(), "integrate"),
    (Backlash.cubic(), "basis"),
    (Backlash.modcubic(), "basis"),
    (Backlash.log(60.0), "basis"),
    (Backlash.log(685.0), "basis"),
    # integrated throughout, as the paper integrated it (at a1 >= 500 the
    # default takes the dead zone's closed forms outside the bands)
    (Backlash.log(685.0), "integrate"),
    (Backlash.log(6980.0), "basis"),
)
#: A point is periodic (its error is measured) when its reference exponent is below this.
PERIODIC_BELOW = -1e-3


def _label(backlash: Backlash, path: str) -> str:
    """The dead zone by its path; another model by its name, with the path
    where it is not the default."""
    if backlash.model == "deadzone":
        return f"deadzone ({path})"
    return backlash.name if path == "basis" else f"{backlash.name} ({path})"


def random_points(
    n: int, seed: int = 0, omega: tuple[float, float] = (0.2, 2.0), f_e: tuple[float, float] = (0.0, 0.4)
) -> np.ndarray:
    """``n`` points (omega, F_e) drawn uniformly over the map's window (Fig. 3's by default)."""
    n = _validate.count("n", n, minimum=1, maximum=10**6)
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(*omega, n), rng.uniform(*f_e, n)])


@dataclass(frozen=True)
class WorkPrecision:
    """One model's (or dead-zone path's) cost and error at each tolerance.

    ``seconds``: mean CPU seconds per point at each rtol (all points);
    ``error`` / ``error_max``: median and largest |lambda - reference| over
    the periodic points; ``periodic``: which points those are."""

    __repr__ = short_repr

    label: str
    backlash: Backlash
    rtols: np.ndarray
    seconds: np.ndarray
    error: np.ndarray
    error_max: np.ndarray
    points: np.ndarray
    periodic: np.ndarray
    reference: np.ndarray
    settings: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """Plain data (for JSON)."""
        return {
            "label": self.label,
            "backlash": self.backlash.to_dict(),
            "rtols": self.rtols.tolist(),
            "seconds_per_point": self.seconds.tolist(),
            "median_error": self.error.tolist(),
            "max_error": self.error_max.tolist(),
            "points": int(self.points.shape[0]),
            "periodic_points": int(self.periodic.sum()),
            "settings": self.settings,
        }


def work_precision(
    backlash: Backlash,
    points: Any = None,
    *,
    n_points: int = 100,
    rtols: Sequence[float] = RTOLS,
    reference_rtol: float = 1e-13,
    exact: Callable[[ModelParams], float] | None = None,
    base: ModelParams | None = None,
    label: str | None = None,
    dead_zone: str = "basis",
    seed: int = 0,
    **lyapunov_options: Any,
) -> WorkPrecision:
    """Cost and error of the largest exponent of ``backlash`` at each of
    ``rtols`` (atol = rtol / 100) over ``points`` ((n, 2): omega, F_e;
    default ``n_points`` random ones of Fig. 3's window, ``seed``).

    ``exact(params)`` gives the true exponent where it is known; otherwise
    the reference is the same computation at ``reference_rtol``.  The
    exponents come from :func:`gearsun.lyapunov` with ``lyapunov_options``
    (default: the paper's algorithm); ``dead_zone`` picks the dead zone's
    path (``basis``, ``flight`` or ``integrate``).  Points run one after
    another in this process, each timed by its CPU time.

    Examples
    --------
    >>> wp = work_precision(Backlash.linear(), n_points=2, rtols=(1e-6, 1e-9),
    ...                     exact=lambda p: -p.h, transient=20, average=30)
    >>> bool(wp.error[1] <= wp.error[0] < 1e-3)
    True
    """
    base = base if base is not None else ModelParams.paper()
    if dead_zone not in DEAD_ZONE_MODES:
        raise InputError(f"dead_zone must be one of {', '.join(DEAD_ZONE_MODES)}, got {dead_zone!r}")
    pts = random_points(n_points, seed) if points is None else np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 2 or pts.shape[0] == 0 or not np.isfinite(pts).all():
        raise InputError("points must be a non-empty (n, 2) array of finite (omega, F_e)")
    tols = np.array([_validate.real("rtol", r, minimum=0.0, strict=True) for r in rtols])
    options = {**PAPER_ALGORITHM, **lyapunov_options, **DEAD_ZONE_MODES[dead_zone]}
    params = [base.replace(omega=float(w), f_e=float(f)) for w, f in pts]

    def run(p: ModelParams, rtol: float) -> tuple[float, float]:
        t0 = time.process_time()
        value = lyapunov(p, backlash, rtol=rtol, atol=rtol / 100, **options).value
        return value, time.process_time() - t0

    reference = np.array([exact(p) if exact else run(p, reference_rtol)[0] for p in params])
    periodic = reference < PERIODIC_BELOW
    seconds, error, error_max = [], [], []
    for rtol in tols:
        values, cpu = zip(*(run(p, float(rtol)) for p in params), strict=True)
        diff = np.abs(np.array(values) - reference)[periodic]
        seconds.append(float(np.mean(cpu)))
        error.append(float(np.median(diff)) if diff.size else float("nan"))
        error_max.append(float(diff.max()) if diff.size else float("nan"))
    return WorkPrecision(
        label=label or _label(backlash, dead_zone),
        backlash=backlash,
        rtols=tols,
        seconds=np.array(seconds),
        error=np.array(error),
        error_max=np.array(error_max),
        points=pts,
        periodic=periodic,
        reference=reference,
        settings={
            **{k: v for k, v in options.items()},
            "reference": "closed form" if exact else f"rtol {reference_rtol:g}",
            "seed": seed,
            "base": base.to_dict(),
        },
    )


def work_precision_table(results: Sequence[WorkPrecision]) -> str:
    """A markdown table: CPU ms per point and median error on periodic points, per rtol."""
    rtols = results[0].rtols
    head = "| model / path | periodic points | " + " | ".join(f"rtol {r:g}" for r in rtols) + " |"
    lines = [head, "|" + "---|" * (len(rtols) + 2)]
    for wp in results:
        cells = [f"{1e3 * s:.2f} ms, {e:.1e}" for s, e in zip(wp.seconds, wp.error, strict=True)]
        lines.append(
            f"| {wp.label} | {int(wp.periodic.sum())} of {wp.points.shape[0]} | " + " | ".join(cells) + " |"
        )
    return "\n".join(lines)


def work_precision_figure(results: Sequence[WorkPrecision], path: str | Path | None = None) -> Any:
    """Median error on periodic points against CPU time per point, log-log, one line each."""
    from gearsun import plots

    plt = plots._pyplot()
    fig, ax = plt.subplots(figsize=(8.4, 4.6))
    for wp in results:
        ok = np.isfinite(wp.error) & (wp.error > 0)
        ax.loglog(1e3 * wp.seconds[ok], wp.error[ok], "o-", ms=3, lw=1, label=wp.label)
    ax.set_xlabel("CPU time per point (ms)")
    ax.set_ylabel(r"median $|\lambda - \lambda_{ref}|$, periodic points")
    ax.legend(fontsize=7, frameon=False, loc="center left", bbox_to_anchor=(1.01, 0.5))
    ax.set_title("work-precision: rtol 1e-6 ... 1e-12 (left to right)", fontsize=9)
    return plots.finish(fig, path)


def _case_task(
    backlash: Backlash, path: str, n_points: int, rtols: tuple[float, ...], seed: int, options: dict[str, Any]
) -> dict[str, WorkPrecision]:
    """One case of :data:`CASES`. Runs in a worker."""
    return {
        "result": work_precision(
            backlash, n_points=n_points, rtols=rtols, seed=seed, dead_zone=path, **options
        )
    }


def study_work_precision(
    n_points: int = 100,
    rtols: Sequence[float] = RTOLS,
    seed: int = 0,
    workers: int | str | None = None,
    executor: Executor | None = None,
    **lyapunov_options: Any,
) -> list[WorkPrecision]:
    """:func:`work_precision` of every case of :data:`CASES` on the same random
    points, each case a task on the worker pool (``workers``, or the caller's
    ``executor``); each point's cost is still its CPU time in the process
    that computed it."""
    tasks = [(m, path, n_points, tuple(rtols), seed, lyapunov_options) for m, path in CASES]
    results = run_all(
        _case_task,
        tasks,
        lambda i: f"the work-precision of {_label(*CASES[i])} failed",
        executor=executor,
        workers=workers,
        desc="work-precision",
    )
    return [r["result"] for r in results]


def one_integrator_ratio(results: Sequence[WorkPrecision], rtol: float = 1e-8) -> dict[str, float]:
    """Cost per point at ``rtol`` of the dead zone integrated throughout
    against log a1 = 685 integrated throughout (one general-purpose
    integrator for both, as the paper had: its 41,000 s / 10,000 s is 4.1),
    and of each by its default path (the dead zone's closed forms and basis,
    the log model's outside its bands)."""
    by = {wp.label: wp for wp in results}

    def cost(label: str) -> float:
        wp = by[label]
        return float(wp.seconds[int(np.argmin(np.abs(np.log(wp.rtols / rtol))))])

    log = cost("log(a1=685)")
    log_integrated = cost("log(a1=685) (integrate)") if "log(a1=685) (integrate)" in by else log
    return {
        "rtol": rtol,
        "integrate_over_log685": cost("deadzone (integrate)") / log_integrated,
        "basis_over_log685": cost("deadzone (basis)") / log,
        "paper": 41000.0 / 10000.0,
    }
