"""Uncertainties of the numbers the study compares.

A largest exponent over a few hundred periods is a finite-time sample: on a
chaotic attractor two equally correct computations (another solver, another
tolerance, a start 1e-4 away) give values that scatter by about 0.01.  A
correlation dimension moves with the number of Poincaré points it is
computed from.  These functions measure both, so a difference between
models can be called significant or not.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from gearsun.analysis.corrdim import CorrelationDimension, correlation_dimension
from gearsun.errors import InputError
from gearsun.lyapunov import lyapunov
from gearsun.params import Backlash, ModelParams

#: Two values differ significantly when they are more than this many
#: combined standard uncertainties apart.
SIGNIFICANCE = 2.0


def _over_starts(
    params: ModelParams,
    backlash: Backlash,
    starts: int,
    offset: float,
    options: dict[str, Any],
    measure: Callable[[Any], float],
) -> np.ndarray:
    """``measure`` of :func:`gearsun.lyapunov`'s result from each of ``starts``
    initial states x0 = k * ``offset``, v0 = 0, k = 0..starts-1."""
    if starts < 2:
        raise InputError(f"starts must be at least 2 to measure a scatter, got {starts}")
    return np.array(
        [measure(lyapunov(params, backlash, x0=k * offset, v0=0.0, **options)) for k in range(starts)]
    )


def exponent_scatter(
    params: ModelParams, backlash: Backlash, starts: int = 6, offset: float = 1e-4, **options: Any
) -> dict[str, Any]:
    """Mean and standard deviation of the largest exponent over ``starts``
    initial states (x0 = k * ``offset``, v0 = 0, k = 0..starts-1), each computed
    exactly as a map point is (``options`` go to :func:`gearsun.lyapunov`).

    On a periodic attractor every start gives the same Floquet exponent (the
    scatter is the solver's); on a chaotic one the starts follow different
    finite-time samples of the same attractor, and the scatter is the
    uncertainty of any one of them.
    """
    values = _over_starts(params, backlash, starts, offset, options, lambda r: r.value)
    return {
        "mean": float(np.mean(values)),
        "std": float(np.std(values, ddof=1)),
        "values": values.tolist(),
        "starts": starts,
        "offset": offset,
    }


def kaplan_yorke(spectrum: Any) -> float:
    """The Kaplan-Yorke (Lyapunov) dimension of a stroboscopic map's attractor
    from its exponents: 1 + lambda1 / |lambda2| when lambda1 >= 0 > lambda1 +
    lambda2 (a strange attractor of a dissipative map in the plane), 0 when
    both are negative (a periodic orbit), 2 when their sum is not negative.

    Examples
    --------
    >>> kaplan_yorke([0.1, -0.4])
    1.25
    >>> kaplan_yorke([-0.1, -0.2])
    0.0
    """
    l1, l2 = sorted((float(v) for v in spectrum), reverse=True)[:2]
    if l1 < 0:
        return 0.0
    if l1 + l2 >= 0:
        return 2.0
    return 1.0 + l1 / abs(l2)


def kaplan_yorke_scatter(
    params: ModelParams, backlash: Backlash, starts: int = 6, offset: float = 1e-4, **options: Any
) -> dict[str, Any]:
    """The Kaplan-Yorke dimension from the exponent spectrum (tangent method),
    its mean and standard deviation over the starts of :func:`exponent_scatter`
    (``options`` go to :func:`gearsun.lyapunov`; the method is the tangent one)."""
    opts = {**options, "method": "tangent", "spectrum": True}
    values = _over_starts(params, backlash, starts, offset, opts, lambda r: kaplan_yorke(r.spectrum))
    return {"value": float(values.mean()), "std": float(values.std(ddof=1)), "values": values.tolist()}


def dimension_convergence(
    points: np.ndarray,
    fractions: tuple[float, ...] = (0.25, 0.5, 1.0),
    full: CorrelationDimension | None = None,
) -> dict[str, Any]:
    """The correlation dimension of the first ``fraction`` of ``points`` for each
    fraction, and the uncertainty of the full set's value: its fit's own
    uncertainty and the change from half the points, combined in quadrature.
    ``full``: the full set's dimension when the caller has it already.

    Examples
    --------
    >>> t = np.random.default_rng(2).uniform(0, 2 * np.pi, 2000)
    >>> c = dimension_convergence(np.c_[np.cos(t), np.sin(t)])
    >>> abs(c["value"] - 1.0) < 3 * c["uncertainty"] + 0.02
    True
    """
    pts = np.asarray(points, dtype=float)
    steps: list[tuple[int, CorrelationDimension | None]] = []
    for f in fractions:
        n = round(f * pts.shape[0])
        if full is not None and n == pts.shape[0]:
            steps.append((n, full))
            continue
        try:
            steps.append((n, correlation_dimension(pts[:n])))
        except InputError:
            steps.append((n, None))
    full = steps[-1][1]
    if full is None:
        raise InputError("no correlation dimension for the full set of points")
    half = next((d for n, d in steps if d is not None and n >= pts.shape[0] // 2 and d is not full), None)
    drift = abs(full.value - half.value) if half is not None else math.nan
    combined = math.hypot(full.uncertainty, drift) if math.isfinite(drift) else full.uncertainty
    return {
        "value": full.value,
        "fit_uncertainty": full.uncertainty,
        "drift_from_half": drift,
        "uncertainty": combined,
        "by_points": [
            {
                "n": n,
                "value": None if d is None else d.value,
                "uncertainty": None if d is None else d.uncertainty,
            }
            for n, d in steps
        ],
    }


def compare_values(a: float, sa: float, b: float, sb: float) -> dict[str, Any]:
    """The difference a - b, its combined uncertainty, and whether it is
    significant (more than ``SIGNIFICANCE`` combined uncertainties).

    Examples
    --------
    >>> compare_values(1.30, 0.01, 1.25, 0.01)["significant"]
    True
    >>> compare_values(1.30, 0.03, 1.25, 0.03)["significant"]
    False
    """
    sigma = math.hypot(sa, sb)
    diff = a - b
    return {
        "difference": diff,
        "relative": diff / b if b else math.nan,
        "sigma": sigma,
        "relative_sigma": sigma / abs(b) if b else math.nan,
        "significant": bool(abs(diff) > SIGNIFICANCE * sigma),
    }
