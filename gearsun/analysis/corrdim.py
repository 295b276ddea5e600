"""Grassberger-Procaccia correlation dimension of a point set (paper Fig. 8)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from gearsun import _validate
from gearsun.errors import InputError
from gearsun.results import short_repr


@dataclass(frozen=True)
class CorrelationDimension:
    """Slope of log C(r) against log r over the automatically chosen scaling region.

    ``radii`` and ``counts`` (the correlation sums C(r)) are the whole curve;
    ``fit_range`` the (r_min, r_max) of the fitted region; ``uncertainty`` the
    larger of the fit's standard error and the spread of the local slopes in it.
    """

    __repr__ = short_repr

    value: float
    uncertainty: float
    radii: np.ndarray
    counts: np.ndarray
    fit_range: tuple[float, float]
    n_points: int

    def to_dict(self) -> dict[str, Any]:
        """Plain data (for JSON)."""
        return {
            "value": self.value,
            "uncertainty": self.uncertainty,
            "fit_range": list(self.fit_range),
            "n_points": self.n_points,
        }

    def plot(self, ax: Any = None, path: str | Path | None = None) -> Any:
        """log-log correlation sum with the fitted region marked."""
        from gearsun import plots

        return plots.corrdim_figure(self, ax=ax, path=path)


def correlation_dimension(
    points: Any,
    n_radii: int = 40,
    window: int = 10,
    c_range: tuple[float, float] = (1e-4, 0.1),
    max_points: int = 20000,
    seed: int = 0,
) -> CorrelationDimension:
    """Correlation dimension of ``points`` (n x d) by the Grassberger-Procaccia sum.

    C(r) is counted with ``scipy.spatial.cKDTree.count_neighbors`` at
    ``n_radii`` log-spaced radii. The scaling region is the run of ``window``
    consecutive radii, with C(r) inside ``c_range`` (away from the sparse
    small-r end and the saturating large-r end), whose local slopes are the
    most constant; the dimension is the least-squares slope there.

    Examples
    --------
    >>> t = np.random.default_rng(1).uniform(0, 2 * np.pi, 4000)
    >>> d = correlation_dimension(np.c_[np.cos(t), np.sin(t)])
    >>> abs(d.value - 1.0) < 0.05
    True
    """
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[0] < 50:
        raise InputError(f"points must be an (n, d) array with n >= 50, got shape {pts.shape}")
    if not np.all(np.isfinite(pts)):
        raise InputError("points contain NaN or infinite values")
    n_radii = _validate.count("n_radii", n_radii, minimum=8, maximum=1000)
    window = _validate.count("window", window, minimum=3, maximum=n_radii)
    if pts.shape[0] > max_points:
        pts = pts[np.random.default_rng(seed).choice(pts.shape[0], max_points, replace=False)]
    n = pts.shape[0]
    tree = cKDTree(pts)
    d_max = float(np.max(np.ptp(pts, axis=0))) * np.sqrt(pts.shape[1])
    nn, _ = tree.query(pts, k=2)
    d_min = float(np.median(nn[:, 1]))
    if not d_max > 0 or not d_min > 0:
        raise InputError("points are all (or nearly all) identical: no dimension to measure")
    radii = np.geomspace(d_min, d_max, n_radii)
    pairs = tree.count_neighbors(tree, radii).astype(float) - n  # without the self-pairs
    counts = pairs / (n * (n - 1.0))
    ok = (counts >= c_range[0]) & (counts <= c_range[1])
    log_r, log_c = np.log(radii), np.log(np.where(counts > 0, counts, np.nan))
    best: tuple[float, int] | None = None
    for start in range(n_radii - window + 1):
        sl = slice(start, start + window)
        if not ok[sl].all():
            continue
        local = np.diff(log_c[sl]) / np.diff(log_r[sl])
        spread = float(np.std(local))
        if best is None or spread < best[0]:
            best = (spread, start)
    if best is None:
        raise InputError("no scaling region: too few points, or c_range excludes every radius")
    spread, start = best
    sl = slice(start, start + window)
    coef, cov = np.polyfit(log_r[sl], log_c[sl], 1, cov=True)
    uncertainty = max(float(np.sqrt(cov[0, 0])), spread)
    return CorrelationDimension(
        value=float(coef[0]),
        uncertainty=uncertainty,
        radii=radii,
        counts=counts,
        fit_range=(float(radii[sl][0]), float(radii[sl][-1])),
        n_points=n,
    )


def relative_error(a: CorrelationDimension, reference: CorrelationDimension) -> float:
    """|D_a - D_ref| / D_ref, as the paper reports it (Fig. 8)."""
    return abs(a.value - reference.value) / reference.value
