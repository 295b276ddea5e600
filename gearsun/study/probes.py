"""Small measurements the report uses to explain a difference from the paper:
how the chaotic zones depend on the initial state, and what one map point
costs with the paper's own algorithm."""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from gearsun.errors import SolverError
from gearsun.lyapunov import lyapunov
from gearsun.params import Backlash, ModelParams

#: Initial displacements tried by :func:`zone_probe` (v0 = 0).
PROBE_STARTS = (0.0, 0.5, -0.5, 1.0, -1.0, 1.5)


def zone_probe(
    backlash: Backlash,
    base: ModelParams,
    omega: Any,
    starts: tuple[float, ...] = PROBE_STARTS,
    margin: float = 0.0,
    **options: Any,
) -> list[dict[str, Any]]:
    """The largest exponent at each ``omega`` from every start (x0, 0):
    whether zero initial conditions and the other starts agree on chaos
    (lambda > ``margin``). A frequency where some starts are chaotic and
    others not has coexisting attractors: the zone's edge there depends on
    the initial state."""
    out = []
    for w in np.asarray(omega, dtype=float):
        lams = []
        for x0 in starts:
            try:
                lams.append(lyapunov(base.replace(omega=float(w)), backlash, x0=x0, **options).value)
            except SolverError:
                lams.append(float("nan"))
        chaotic = [bool(v > margin) for v in lams]
        out.append({"omega": float(w), "lambda": lams, "chaotic": chaotic, "zero_start_chaotic": chaotic[0]})
    return out


def paper_algorithm_cost(
    backlash: Backlash, base: ModelParams, omega: Any, f_e: Any, n: int = 12, seed: int = 0, **options: Any
) -> dict[str, Any]:
    """Seconds per point of the paper's algorithm (two trajectories renormalised
    every period, 200 + 300 periods, rtol 1e-8) at ``n`` random points of the
    map's grid, and that cost scaled to a 500 x 500 map on one core."""
    rng = np.random.default_rng(seed)
    w = rng.choice(np.asarray(omega, dtype=float), n)
    f = rng.choice(np.asarray(f_e, dtype=float), n)
    opts = {"method": "benettin", "rtol": 1e-8, "atol": 1e-10, **options}
    seconds = []
    for wi, fi in zip(w, f, strict=True):
        t0 = time.perf_counter()
        try:
            lyapunov(base.replace(omega=float(wi), f_e=float(fi)), backlash, **opts)
        except SolverError:
            continue
        seconds.append(time.perf_counter() - t0)
    per_point = float(np.mean(seconds)) if seconds else float("nan")
    return {
        "per_point": per_point,
        "points": len(seconds),
        "map_500x500": per_point * 250000,
        "options": opts,
    }
