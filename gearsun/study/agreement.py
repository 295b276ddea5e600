"""Chance-corrected agreement of two chaos maps, with intervals that respect
their spatial correlation.

A map that calls every point periodic scores the share of periodic points
as its accuracy (about 69 % on the paper's Fig. 3), so accuracy alone says
little.  Cohen's kappa and the Matthews correlation coefficient measure the
agreement beyond chance.  Neighbouring pixels of a map are not independent
(the chaotic zones are contiguous regions), so their confidence intervals
come from a moving-block bootstrap in two dimensions: square blocks of the
grid, drawn with replacement until they cover as many points as the map,
side chosen from the maps' own correlation length.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from gearsun import _validate
from gearsun.errors import InputError


def _counts(ref: np.ndarray, val: np.ndarray) -> tuple[float, float, float, float]:
    """(TP, TN, FP, FN) along the last axis, as floats (arrays for stacked resamples)."""
    tp = np.sum(ref & val, axis=-1, dtype=float)
    tn = np.sum(~ref & ~val, axis=-1, dtype=float)
    fp = np.sum(~ref & val, axis=-1, dtype=float)
    fn = np.sum(ref & ~val, axis=-1, dtype=float)
    return tp, tn, fp, fn


def _kappa(tp: Any, tn: Any, fp: Any, fn: Any) -> Any:
    n = tp + tn + fp + fn
    p_o = (tp + tn) / n
    p_e = ((tp + fn) * (tp + fp) + (tn + fp) * (tn + fn)) / n**2
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(p_e < 1.0, (p_o - p_e) / (1.0 - p_e), np.nan)


def _mcc(tp: Any, tn: Any, fp: Any, fn: Any) -> Any:
    den = np.sqrt((tp + fp) * (tp + fn) * (tn + fp) * (tn + fn))
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0, (tp * tn - fp * fn) / den, np.nan)


def kappa(reference: Any, values: Any) -> float:
    """Cohen's kappa of two boolean classifications (1: perfect, 0: chance).

    Examples
    --------
    >>> kappa([True, True, False, False], [True, False, False, False])
    0.5
    """
    ref, val = _pair(reference, values)
    return float(_kappa(*_counts(ref.ravel(), val.ravel())))


def mcc(reference: Any, values: Any) -> float:
    """The Matthews correlation coefficient of two boolean classifications.

    Examples
    --------
    >>> round(mcc([True, True, False, False], [True, False, False, False]), 4)
    0.5774
    """
    ref, val = _pair(reference, values)
    return float(_mcc(*_counts(ref.ravel(), val.ravel())))


def _pair(reference: Any, values: Any) -> tuple[np.ndarray, np.ndarray]:
    ref, val = np.asarray(reference, dtype=bool), np.asarray(values, dtype=bool)
    if ref.shape != val.shape or ref.size == 0:
        raise InputError(f"two non-empty maps of one shape are needed, got {ref.shape} and {val.shape}")
    return ref, val


def correlation_length(field: np.ndarray) -> float:
    """The lag (in pixels) at which the autocorrelation of ``field`` (a 2-D
    map of 0/1 or values) along its rows and columns, averaged, first falls
    below 1/e; 1 for an uncorrelated field, the map's side when it never does."""
    f = np.asarray(field, dtype=float)
    f = f - f.mean()
    var = float(np.mean(f**2))
    if var == 0.0:
        return 1.0
    lengths = []
    for axis in range(f.ndim):
        n = f.shape[axis]
        length = float(n)
        for lag in range(1, n):
            a = np.take(f, range(lag, n), axis=axis)
            b = np.take(f, range(0, n - lag), axis=axis)
            if float(np.mean(a * b)) / var < math.exp(-1.0):
                length = float(lag)
                break
        lengths.append(length)
    return float(np.mean(lengths))


def _block_indices(shape: tuple[int, int], block: int, rng: np.random.Generator, n_boot: int) -> np.ndarray:
    """Flat indices of ``n_boot`` resampled maps, each made of block x block
    squares at uniformly drawn corners (moving blocks), as many as cover the map."""
    rows, cols = shape
    br, bc = min(block, rows), min(block, cols)
    per_map = math.ceil(rows / br) * math.ceil(cols / bc)
    r0 = rng.integers(0, rows - br + 1, size=(n_boot, per_map))
    c0 = rng.integers(0, cols - bc + 1, size=(n_boot, per_map))
    dr, dc = np.meshgrid(np.arange(br), np.arange(bc), indexing="ij")
    idx = (r0[..., None, None] + dr) * cols + (c0[..., None, None] + dc)
    return idx.reshape(n_boot, -1)[:, : rows * cols]


def agreement(
    reference: Any,
    values: Any,
    *,
    block: int | None = None,
    n_boot: int = 400,
    level: float = 0.9,
    seed: int = 0,
) -> dict[str, Any]:
    """Chance-corrected agreement of two boolean maps (True: chaotic) on one grid.

    Returns the accuracy, the accuracy of the majority-class rule (every
    point called what most of the reference is: the chance baseline),
    Cohen's kappa and the Matthews correlation, each of the last two with a
    ``level`` percentile interval from a moving-block bootstrap of
    ``n_boot`` resamples (``block``: the blocks' side in pixels; default
    three times the maps' correlation length, at least 1, at most a quarter of the
    smaller side).  Deterministic for a given ``seed``.

    Examples
    --------
    >>> ref = np.zeros((20, 20), bool); ref[:, :6] = True
    >>> out = agreement(ref, ref, n_boot=50)
    >>> out["kappa"], out["mcc"], round(out["chance_accuracy"], 2)
    (1.0, 1.0, 0.7)
    """
    ref, val = _pair(reference, values)
    if ref.ndim != 2:
        raise InputError(f"the maps must be 2-D grids, got {ref.ndim} dimensions")
    n_boot = _validate.count("n_boot", n_boot, minimum=10, maximum=100000)
    level = _validate.real("level", level, minimum=0.0, strict=True)
    if not level < 1.0:
        raise InputError(f"level must be in (0, 1), got {level}")
    if block is None:
        length = max(correlation_length(ref), correlation_length(ref != val))
        block = round(3 * length)
    block = max(1, min(int(block), min(ref.shape) // 4 or 1))
    counts = _counts(ref.ravel(), val.ravel())
    rng = np.random.default_rng(seed)
    kappas, mccs = [], []
    flat_r, flat_v = ref.ravel(), val.ravel()
    # in batches, so that a 500 x 500 map's resamples stay a few hundred MB
    batch = max(1, int(2e7 // ref.size))
    for start in range(0, n_boot, batch):
        idx = _block_indices(ref.shape, block, rng, min(batch, n_boot - start))
        c = _counts(flat_r[idx], flat_v[idx])
        kappas.append(_kappa(*c))
        mccs.append(_mcc(*c))
    k, m = np.concatenate(kappas), np.concatenate(mccs)
    lo, hi = 100 * (1 - level) / 2, 100 * (1 + level) / 2

    def interval(x: np.ndarray) -> list[float]:
        x = x[np.isfinite(x)]
        return [float(np.percentile(x, lo)), float(np.percentile(x, hi))] if x.size else [math.nan] * 2

    chaotic = float(np.mean(ref))
    return {
        "accuracy": float(np.mean(ref == val)),
        "chance_accuracy": max(chaotic, 1.0 - chaotic),
        "reference_chaotic_fraction": chaotic,
        "kappa": float(_kappa(*counts)),
        "kappa_ci": interval(k),
        "mcc": float(_mcc(*counts)),
        "mcc_ci": interval(m),
        "block": block,
        "n_boot": n_boot,
        "level": level,
    }
