"""Poincaré sections (stroboscopic maps) and time histories of several models."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gearsun import _validate
from gearsun.analysis.corrdim import CorrelationDimension, correlation_dimension, relative_error
from gearsun.errors import InputError
from gearsun.params import Backlash, ModelParams
from gearsun.results import load_npz, save_npz, short_repr
from gearsun.simulate import Trajectory, simulate


@dataclass(frozen=True)
class PoincareSection:
    """Stroboscopic points (x, x') at t = (transient + n + phase) T, n = 0..N-1."""

    __repr__ = short_repr

    params: ModelParams
    backlash: Backlash
    points: np.ndarray
    settings: dict[str, Any] = field(default_factory=dict)

    def correlation_dimension(self, **kwargs: Any) -> CorrelationDimension:
        """Grassberger-Procaccia dimension of the section (see :func:`correlation_dimension`)."""
        return correlation_dimension(self.points, **kwargs)

    def save(self, path: str | Path) -> Path:
        """Write to an ``.npz`` file with the parameters that made it."""
        return save_npz(
            path,
            "poincare",
            {"params": self.params.to_dict(), "backlash": self.backlash.to_dict(), "settings": self.settings},
            {"points": self.points},
        )

    @classmethod
    def load(cls, path: str | Path) -> PoincareSection:
        """Read a file written by :meth:`save`."""
        meta, a = load_npz(path, "poincare")
        return cls(
            ModelParams(**meta["params"]), Backlash.from_dict(meta["backlash"]), a["points"], meta["settings"]
        )


def poincare_section(
    params: ModelParams,
    backlash: Backlash,
    n_points: int = 5000,
    transient: int = 200,
    phase: float = 0.0,
    x0: float = 0.0,
    v0: float = 0.0,
    rtol: float = 1e-9,
    atol: float = 1e-11,
) -> PoincareSection:
    """The stroboscopic map's orbit: ``n_points`` points after ``transient`` periods.

    Examples
    --------
    >>> s = poincare_section(ModelParams.paper(), Backlash.deadzone(), n_points=100)
    >>> s.points.shape
    (100, 2)
    """
    n_points = _validate.count("n_points", n_points, minimum=1, maximum=10**8)
    traj = simulate(
        params,
        backlash,
        periods=n_points,
        samples_per_period=0,
        transient=transient,
        x0=x0,
        v0=v0,
        rtol=rtol,
        atol=atol,
        poincare_phase=phase,
        extrema=False,
        kinks=False,
    )
    settings = {
        "n_points": n_points,
        "transient": transient,
        "phase": phase,
        "x0": x0,
        "v0": v0,
        "rtol": rtol,
        "atol": atol,
    }
    return PoincareSection(params, backlash, traj.poincare, settings)


def compare_sections(
    params: ModelParams, models: list[Backlash], reference: Backlash | None = None, **kwargs: Any
) -> dict[str, Any]:
    """Sections and correlation dimensions of ``models`` against ``reference``
    (default the dead zone) at the same parameters, with the relative errors."""
    reference = reference or Backlash.deadzone()
    ref = poincare_section(params, reference, **kwargs)
    ref_dim = ref.correlation_dimension()
    rows = []
    for m in models:
        sec = poincare_section(params, m, **kwargs)
        dim = sec.correlation_dimension()
        rows.append(
            {
                "model": m.name,
                "section": sec,
                "dimension": dim,
                "relative_error": relative_error(dim, ref_dim),
            }
        )
    return {"reference": {"model": reference.name, "section": ref, "dimension": ref_dim}, "models": rows}


def sliced_wasserstein(a: Any, b: Any, projections: int = 200, seed: int = 0) -> float:
    """The sliced Wasserstein-1 distance between two point clouds in the plane
    (e.g. two Poincaré sections): the mean, over ``projections`` directions
    spread evenly over the half circle (offset by ``seed``), of the 1-D
    Wasserstein distance between the projected points, compared by their
    quantiles.  In the units of the points; 0 for the same distribution.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> p = rng.normal(size=(4000, 2))
    >>> round(sliced_wasserstein(p, p + [0.3, 0.0]), 2)  # a shift d along x: mean |d cos| = 2d/pi
    0.19
    """
    pa, pb = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    for name, pts in (("a", pa), ("b", pb)):
        if pts.ndim != 2 or pts.shape[1] != 2 or pts.shape[0] < 2 or not np.isfinite(pts).all():
            raise InputError(f"{name} must be an (n, 2) array of finite points, n >= 2")
    projections = _validate.count("projections", projections, minimum=1, maximum=100000)
    offset = np.random.default_rng(seed).uniform(0, np.pi / projections)
    angles = offset + np.pi * np.arange(projections) / projections
    dirs = np.column_stack([np.cos(angles), np.sin(angles)])
    q = np.linspace(0.0, 1.0, max(pa.shape[0], pb.shape[0]))
    at_a, at_b = _LinearQuantiles(pa.shape[0], q), _LinearQuantiles(pb.shape[0], q)
    total = 0.0
    for d in dirs:
        total += float(np.mean(np.abs(at_a(pa @ d) - at_b(pb @ d))))
    return total / projections


class _LinearQuantiles:
    """``np.quantile(x, q)`` (its default, linear method) for any x of n
    values, to the bit, from one sort of x.

    np.quantile partitions x at every index the quantiles need; with as
    many quantiles as points (the sliced distance's) that costs about 800
    sorts. The rule is numpy's: the virtual index (n - 1) q, its floor and
    the next index (the last value at or past the end), and the
    interpolation a + (b - a) t, or b - (b - a)(1 - t) where t >= 0.5.
    """

    def __init__(self, n: int, q: np.ndarray) -> None:
        virtual = (n - 1) * q
        below = np.floor(virtual)
        above = below + 1
        last = virtual >= n - 1
        below[last] = above[last] = -1
        self.below, self.above = below.astype(np.intp), above.astype(np.intp)
        self.t = virtual - self.below
        self.upper = self.t >= 0.5

    def __call__(self, x: np.ndarray) -> np.ndarray:
        s = np.sort(x)
        a, b = s[self.below], s[self.above]
        diff = b - a
        out = a + diff * self.t
        out[self.upper] = (b - diff * (1 - self.t))[self.upper]
        return out


def time_histories(
    params: ModelParams,
    models: list[Backlash],
    periods: int = 20,
    transient: int = 200,
    samples_per_period: int = 64,
    **kwargs: Any,
) -> list[Trajectory]:
    """The same window of x(t) for several backlash models (paper Figs. 5a, 9)."""
    return [
        simulate(
            params, m, periods=periods, transient=transient, samples_per_period=samples_per_period, **kwargs
        )
        for m in models
    ]


def separation_time(a: Trajectory, b: Trajectory, tol: float = 0.01) -> float:
    """First sample time at which |x_a - x_b| exceeds ``tol`` (inf if never)."""
    if a.t.shape != b.t.shape or not np.array_equal(a.t, b.t):
        raise ValueError("the trajectories must share their sample times")
    over = np.nonzero(np.abs(a.x - b.x) > tol)[0]
    return float(a.t[over[0]]) if over.size else float("inf")
