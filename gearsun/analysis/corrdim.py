"""Grassberger-Procaccia correlation dimension of a point set (paper Fig. 8)."""

from __future__ import annotations

import math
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
    pts = _points("points", points, 50)
    n_radii, window = _radii_and_window(n_radii, window)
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
    log_r = np.log(radii)
    windows = _scaling_windows(log_r, [counts], c_range, window)
    if not windows:
        raise InputError("no scaling region: too few points, or c_range excludes every radius")
    spread, sl = windows[0]
    coef, cov = np.polyfit(log_r[sl], np.log(counts[sl]), 1, cov=True)
    uncertainty = max(float(np.sqrt(cov[0, 0])), spread)
    return CorrelationDimension(
        value=float(coef[0]),
        uncertainty=uncertainty,
        radii=radii,
        counts=counts,
        fit_range=(float(radii[sl][0]), float(radii[sl][-1])),
        n_points=n,
    )


def _points(name: str, points: Any, minimum: int) -> np.ndarray:
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[0] < minimum:
        raise InputError(f"{name} must be an (n, d) array with n >= {minimum}, got shape {pts.shape}")
    if not np.all(np.isfinite(pts)):
        raise InputError(f"{name} contain NaN or infinite values")
    return pts


def _radii_and_window(n_radii: int, window: int) -> tuple[int, int]:
    n_radii = _validate.count("n_radii", n_radii, minimum=8, maximum=1000)
    return n_radii, _validate.count("window", window, minimum=3, maximum=n_radii)


def _scaling_windows(
    log_r: np.ndarray, sums: list[np.ndarray], c_range: tuple[float, float], window: int
) -> list[tuple[float, slice]]:
    """Every run of ``window`` consecutive radii where each C(r) in ``sums`` is
    inside ``c_range``, with the largest spread (standard deviation) of the
    local slopes over the sums, most constant first (ties in radius order)."""
    out = []
    for start in range(log_r.size - window + 1):
        sl = slice(start, start + window)
        if all(np.all((c[sl] >= c_range[0]) & (c[sl] <= c_range[1])) for c in sums):
            worst = max(float(np.std(np.diff(np.log(c[sl])) / np.diff(log_r[sl]))) for c in sums)
            out.append((worst, sl))
    out.sort(key=lambda a: a[0])
    return out


def relative_error(a: CorrelationDimension, reference: CorrelationDimension) -> float:
    """|D_a - D_ref| / D_ref, as the paper reports it (Fig. 8)."""
    return abs(a.value - reference.value) / reference.value


@dataclass(frozen=True)
class PairCounts:
    """Ordered pair counts of a time-ordered point set at fixed radii, by blocks
    of consecutive points: ``counts[i, j, k]`` pairs (a in block i, b in block
    j) closer than ``radii[k]``, self-pairs included on the diagonal. The
    blocks make a moving-block bootstrap of the correlation sum exact and
    cheap: a resample reweights block pairs instead of recounting."""

    radii: np.ndarray
    counts: np.ndarray
    sizes: np.ndarray

    def correlation_sum(self, weights: np.ndarray | None = None) -> np.ndarray:
        """C(r) with block i counted ``weights[i]`` times (all ones: the data).

        A block drawn twice meets its copy as it meets itself, without the
        zero-distance pairs of a point with its own copy."""
        w = np.ones(self.sizes.size) if weights is None else np.asarray(weights, dtype=float)
        n = self.sizes.astype(float)
        # between the copies of a block: its own pairs without the self-pairs,
        # which leaves w_i^2 n_i zero-distance pairs to take out of the sum
        self_pairs = (w * w) @ n
        pairs = np.einsum("i,j,ijk->k", w, w, self.counts) - self_pairs
        total = (w @ n) ** 2 - self_pairs
        return pairs / total


def pair_counts(points: Any, radii: Any, blocks: int = 20) -> PairCounts:
    """:class:`PairCounts` of ``points`` (n x d, in time order) split into
    ``blocks`` runs of consecutive points (scipy cKDTree, one block pair at a
    time, so memory stays at one block's tree)."""
    pts = _points("points", points, 1)
    blocks = _validate.count("blocks", blocks, minimum=1, maximum=pts.shape[0])
    r = np.asarray(radii, dtype=float)
    parts = np.array_split(pts, blocks)
    trees = [cKDTree(p) for p in parts]
    counts = np.zeros((blocks, blocks, r.size))
    for i in range(blocks):
        for j in range(i, blocks):
            counts[i, j] = counts[j, i] = trees[i].count_neighbors(trees[j], r)
    return PairCounts(r, counts, np.array([p.shape[0] for p in parts]))


def _slope(log_r: np.ndarray, c: np.ndarray, sl: slice) -> float:
    return float(np.polyfit(log_r[sl], np.log(c[sl]), 1)[0])


def compare_dimensions(
    sets: dict[str, Any],
    reference: str,
    n_radii: int = 40,
    window: int = 10,
    c_range: tuple[float, float] = (1e-4, 0.1),
    blocks: int = 20,
    resamples: int = 400,
    seed: int = 0,
) -> dict[str, Any]:
    """Correlation dimensions of several point sets on one common radius range,
    with moving-block bootstrap intervals, and each set's difference from
    ``reference`` tested with the dependence between the two fits kept.

    Every set is counted at the same radii, and one scaling window (``window``
    consecutive radii with every set's C(r) in ``c_range``, the one whose
    local slopes vary least in the worst set) is fitted for all, so that a
    difference is not a difference of fit ranges. Uncertainty of a value: the
    bootstrap's standard deviation over ``resamples`` resamples of its blocks
    of consecutive points (the points of a section are correlated in time),
    combined with the spread of the value over the admissible windows. The
    difference from the reference is tested on its own: its bootstrap draws
    are the differences of independent draws (independent trajectories), and
    its window spread is the spread of the *difference* over the windows,
    since a window that raises both values cancels in it.

    Examples
    --------
    >>> rng = np.random.default_rng(3)
    >>> t = rng.uniform(0, 2 * np.pi, (2, 4000))
    >>> out = compare_dimensions({"a": np.c_[np.cos(t[0]), np.sin(t[0])],
    ...                           "b": np.c_[np.cos(t[1]), np.sin(t[1])]}, "a", resamples=100)
    >>> abs(out["sets"]["b"]["value"] - 1) < 0.05, out["differences"]["b"]["significant"]
    (True, False)
    """
    if reference not in sets:
        raise InputError(f"reference {reference!r} is not one of the sets")
    blocks = _validate.count("blocks", blocks, minimum=2, maximum=1000)
    resamples = _validate.count("resamples", resamples, minimum=2, maximum=10**6)
    # 50 points a block at least: a block's pair counts are a sample, not noise
    arrays = {k: _points(f"set {k!r}", v, 50 * blocks) for k, v in sets.items()}
    n_radii, window = _radii_and_window(n_radii, window)
    rng = np.random.default_rng(seed)
    d_min = min(float(np.median(cKDTree(v).query(v[:2000], k=2)[0][:, 1])) for v in arrays.values())
    d_max = max(float(np.max(np.ptp(v, axis=0))) * np.sqrt(v.shape[1]) for v in arrays.values())
    if not 0 < d_min < d_max:
        raise InputError("the points are all (or nearly all) identical: no dimension to measure")
    radii = np.geomspace(d_min, d_max, n_radii)
    log_r = np.log(radii)
    counts = {k: pair_counts(v, radii, blocks) for k, v in arrays.items()}
    sums = {k: c.correlation_sum() for k, c in counts.items()}
    admissible = _scaling_windows(log_r, list(sums.values()), c_range, window)
    if not admissible:
        raise InputError("no common scaling region: c_range excludes every window for some set")
    best = admissible[0][1]
    # the windows nearly as good as the best (local-slope spread within 2x): the fit-range choices
    near = [sl for spread, sl in admissible if spread <= 2.0 * admissible[0][0] + 1e-12]
    values = {k: _slope(log_r, s, best) for k, s in sums.items()}
    by_window = {k: np.array([_slope(log_r, s, sl) for sl in near]) for k, s in sums.items()}
    draws = {}
    for k, c in counts.items():
        w = rng.multinomial(blocks, np.full(blocks, 1.0 / blocks), size=resamples)
        draws[k] = np.array([_slope(log_r, c.correlation_sum(wi), best) for wi in w])
    out_sets = {}
    for k in arrays:
        boot = float(np.std(draws[k], ddof=1))
        spread = float(np.ptp(by_window[k]) / 2) if len(near) > 1 else 0.0
        lo, hi = np.quantile(draws[k], [0.05, 0.95])
        out_sets[k] = {
            "value": values[k],
            "bootstrap_std": boot,
            "ci90": [float(lo), float(hi)],
            "window_spread": spread,
            "uncertainty": math.hypot(boot, spread),
            "n_points": int(arrays[k].shape[0]),
        }
    diffs = {}
    for k in arrays:
        if k == reference:
            continue
        d = draws[k] - draws[reference]
        d_win = by_window[k] - by_window[reference]
        boot = float(np.std(d, ddof=1))
        spread = float(np.ptp(d_win) / 2) if len(near) > 1 else 0.0
        sigma = math.hypot(boot, spread)
        diff = values[k] - values[reference]
        lo, hi = np.quantile(d, [0.05, 0.95])
        diffs[k] = {
            "difference": diff,
            "relative": diff / values[reference],
            "sigma": sigma,
            "relative_sigma": sigma / abs(values[reference]),
            "ci90": [float(lo), float(hi)],
            "significant": bool(abs(diff) > 2.0 * sigma),
        }
    return {
        "sets": out_sets,
        "differences": diffs,
        "reference": reference,
        "fit_range": [float(radii[best][0]), float(radii[best][-1])],
        "windows": len(near),
        "blocks": blocks,
        "resamples": resamples,
    }
