"""Operating maps of a gear pair in physical units: over motor speed (1/min)
and transmitted torque (N m), each point's steady motion from rest classified
as no impact (the teeth never separate), single-sided impact (they separate
and strike the drive flank again), double-sided impact (the back flank is
struck as well) or chaotic (largest Lyapunov exponent > 0), with the dynamic
factor (largest mesh force over the static force) beside it."""

from __future__ import annotations

import time
from concurrent.futures import Executor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gearsun import _validate
from gearsun._core import SolverOptions
from gearsun.errors import SolverError
from gearsun.lyapunov import lyapunov
from gearsun.params import Backlash, GearPair
from gearsun.physical import physical_response
from gearsun.plots import CHAOTIC, DOUBLE_SIDED, FAILED, NO_IMPACT, REGIMES, SINGLE_SIDED
from gearsun.results import load_npz, save_npz, short_repr
from gearsun.store import open_store
from gearsun.sweep import failure_lines, resolve_workers, run_chunks

# The regime codes and names are defined beside the figure that draws them.
__all__ = [
    "CHAOTIC",
    "DOUBLE_SIDED",
    "FAILED",
    "NO_IMPACT",
    "REGIMES",
    "SINGLE_SIDED",
    "RegimeMap",
    "classify",
    "regimes",
]


def classify(min_x: float, exponent: float) -> int:
    """The regime of a steady motion from the smallest mesh deflection it
    reaches (x = u / L_Z: contact on the drive flank for x > 1, on the back
    flank for x < -1) and its largest Lyapunov exponent.

    >>> [REGIMES[classify(m, -0.09)] for m in (1.2, 0.4, -1.3)]
    ['no impact', 'single-sided impact', 'double-sided impact']
    """
    if not (np.isfinite(min_x) and np.isfinite(exponent)):
        return FAILED
    if exponent > 0.0:
        return CHAOTIC
    if min_x > 1.0:
        return NO_IMPACT
    return SINGLE_SIDED if min_x > -1.0 else DOUBLE_SIDED


#: What each point of the map holds, besides its speed and torque.
_FIELDS = ("regime", "dynamic_factor", "exponent", "min_x", "max_x", "contact_loss")


def _regime_chunk(
    points: np.ndarray, gear: dict[str, Any], backlash: dict[str, Any], settings: dict[str, Any]
) -> dict[str, np.ndarray]:
    """Regime, dynamic factor, exponent and deflection range at each (rpm,
    torque). Runs in a worker."""
    g0, model = GearPair(**gear), Backlash.from_dict(backlash)
    n = points.shape[0]
    out = {k: np.full(n, np.nan) for k in _FIELDS[1:]}
    out["regime"] = np.full(n, FAILED, dtype=np.int32)
    for i, (rpm, torque) in enumerate(points):
        g = g0.at(float(rpm), float(torque))
        try:
            resp = physical_response(
                g,
                model,
                g.omega_operating,
                periods=settings["record"],
                transient=settings["transient"],
                rtol=settings["rtol"],
                atol=settings["atol"],
            )
            lam = lyapunov(
                resp.params,
                model,
                transient=settings["transient"],
                average=settings["average"],
                method="tangent",
                early_stop=True,
                rtol=settings["rtol"],
                atol=settings["atol"],
            ).value
        except SolverError:
            continue
        out["dynamic_factor"][i] = resp.dynamic_factor
        out["exponent"][i] = lam
        out["min_x"][i], out["max_x"][i] = resp.min_x, resp.max_x
        out["contact_loss"][i] = resp.contact_loss
        out["regime"][i] = classify(resp.min_x, lam)
    return out


_ARRAYS = ("rpm", "torque", *_FIELDS)


@dataclass(frozen=True)
class RegimeMap:
    """An operating map; 2-D arrays are indexed ``[torque, rpm]``.

    ``regime`` holds the codes of :data:`REGIMES` (-1 where the integration
    failed); ``exponent`` the largest Lyapunov exponent; ``min_x``/``max_x``
    the range of x = u / L_Z; ``contact_loss`` the time fraction with the
    teeth apart."""

    __repr__ = short_repr

    gear: GearPair
    backlash: Backlash
    rpm: np.ndarray
    torque: np.ndarray
    regime: np.ndarray
    dynamic_factor: np.ndarray
    exponent: np.ndarray
    min_x: np.ndarray
    max_x: np.ndarray
    contact_loss: np.ndarray
    wall_seconds: float
    settings: dict[str, Any] = field(default_factory=dict)

    def fractions(self) -> dict[str, float]:
        """The share of the map's points in each regime."""
        return {name: float(np.mean(self.regime == code)) for code, name in REGIMES.items()}

    def to_dict(self) -> dict[str, Any]:
        """A summary (for JSON): grids, shares, the rated point's regime."""
        i = int(np.argmin(np.abs(self.torque - self.gear.M_N)))
        j = int(np.argmin(np.abs(self.rpm - self.gear.speed_rpm)))
        return {
            "backlash": self.backlash.to_dict(),
            "rpm": [float(self.rpm[0]), float(self.rpm[-1]), int(self.rpm.size)],
            "torque_Nm": [float(self.torque[0]), float(self.torque[-1]), int(self.torque.size)],
            "fractions": self.fractions(),
            "failed": int(np.sum(self.regime == FAILED)),
            "dynamic_factor_max": float(np.nanmax(self.dynamic_factor))
            if np.isfinite(self.dynamic_factor).any()
            else None,
            "nearest_to_rated": {
                "rpm": float(self.rpm[j]),
                "torque_Nm": float(self.torque[i]),
                "regime": REGIMES.get(int(self.regime[i, j]), "failed"),
                "dynamic_factor": float(self.dynamic_factor[i, j]),
            },
            "wall_seconds": self.wall_seconds,
            "settings": self.settings,
        }

    def save(self, path: str | Path) -> Path:
        """Write to an ``.npz`` file with the gear and settings that made it."""
        meta = {
            "gear": self.gear.to_dict(),
            "backlash": self.backlash.to_dict(),
            "wall_seconds": self.wall_seconds,
            "settings": self.settings,
        }
        return save_npz(path, "regimes", meta, {k: getattr(self, k) for k in _ARRAYS})

    @classmethod
    def load(cls, path: str | Path) -> RegimeMap:
        """Read a file written by :meth:`save`."""
        meta, arrays = load_npz(path, "regimes")
        return cls(
            GearPair(**meta["gear"]),
            Backlash.from_dict(meta["backlash"]),
            wall_seconds=meta["wall_seconds"],
            settings=meta["settings"],
            **arrays,
        )

    def plot(self, path: str | Path | None = None) -> Any:
        """The regimes and the dynamic factor side by side, the rated point starred."""
        from gearsun import plots

        return plots.regime_figure(self, path)


def regimes(
    gear: GearPair | None = None,
    backlash: Backlash | None = None,
    rpm: Any = None,
    torque: Any = None,
    transient: int = 200,
    record: int = 50,
    average: int = 300,
    rtol: float = 1e-9,
    atol: float = 1e-11,
    executor: Executor | None = None,
    store: str | Path | None = None,
    progress: bool = True,
    workers: int | str | None = None,
) -> RegimeMap:
    """The operating map of ``gear`` over motor speed ``rpm`` (1/min) and drive
    torque ``torque`` (N m), from rest at every point (as the paper starts).

    The mesh frequency follows the speed (omega = z1 omega_S / omega0) and the
    mean load the torque; the transmission error, damping and stiffness are
    the gear's.  Each point: ``transient`` periods, then ``record`` periods
    for the deflection range and the dynamic factor, and the largest
    exponent (tangent method, early stop on periodic orbits, averaged over
    ``average`` periods).  Sweeps run on the executor/store/progress machinery
    of :func:`gearsun.lyapunov_map`.
    """
    gear = gear if gear is not None else GearPair.paper()
    backlash = backlash if backlash is not None else Backlash.deadzone()
    rpm_arr = _validate.grid("rpm", np.linspace(1000, 30000, 30) if rpm is None else rpm, positive=True)
    tq_arr = _validate.grid("torque", np.linspace(5, 100, 20) if torque is None else torque, positive=True)
    _validate.memory(f"the {tq_arr.size} x {rpm_arr.size} operating map", 8 * 12 * rpm_arr.size * tq_arr.size)
    for r in (rpm_arr[0], rpm_arr[-1]):  # the grid's corners make valid models (else: a clear error here)
        for t in (tq_arr[0], tq_arr[-1]):
            g = gear.at(float(r), float(t))
            g.dimensionless(g.omega_operating)
    SolverOptions(rtol=rtol, atol=atol)  # their ranges, before any worker starts
    settings = {
        "transient": _validate.count("transient", transient, minimum=0),
        "record": _validate.count("record", record, minimum=1, maximum=100000),
        "average": _validate.count("average", average, minimum=1),
        "rtol": _validate.real("rtol", rtol, minimum=0.0, strict=True),
        "atol": _validate.real("atol", atol, minimum=0.0, strict=True),
    }
    resolve_workers(workers)
    tasks = [
        (np.c_[rpm_arr, np.full(rpm_arr.size, t)], gear.to_dict(), backlash.to_dict(), settings)
        for t in tq_arr
    ]
    chunk_store = open_store(
        store,
        {
            "kind": "regimes",
            "gear": gear.to_dict(),
            "backlash": backlash.to_dict(),
            "rpm": rpm_arr.tolist(),
            "torque": tq_arr.tolist(),
            "settings": settings,
        },
    )
    t0 = time.perf_counter()
    results, failures = run_chunks(
        _regime_chunk,
        tasks,
        weights=[rpm_arr.size] * tq_arr.size,
        executor=executor,
        workers=workers,
        store=chunk_store,
        progress=progress,
        desc=f"regimes {backlash.name}",
    )
    # a chunk that failed twice is a row of failed points
    arrays = {}
    for k in _FIELDS:
        fill = FAILED if k == "regime" else np.nan
        arrays[k] = np.stack([np.full(rpm_arr.size, fill) if r is None else r[k] for r in results])
    settings["failures"] = failure_lines(failures, lambda i: f"the row torque = {tq_arr[i]:g} N m")
    return RegimeMap(
        gear, backlash, rpm_arr, tq_arr, wall_seconds=time.perf_counter() - t0, settings=settings, **arrays
    )
