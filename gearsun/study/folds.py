"""One more measure of the approximation: where the branches of periodic
orbits fold.  The dead zone's period-1 branch folds twice over the
hysteresis region (the amplitude jumps of a sweep up and down); the log
model's folds move onto the dead zone's as a1 grows, and the distance
between them says, in frequency, how far each a1 is from the exact model."""

from __future__ import annotations

import math
from concurrent.futures import Executor
from typing import Any

import numpy as np

from gearsun.orbits import Branch, continuation
from gearsun.params import Backlash, ModelParams
from gearsun.sweep import run_all

#: The omega range of the dead zone's hysteresis loop at the paper's F_e = 0.1.
HYSTERESIS_BOUNDS = (0.40, 0.56)
#: The a1 of the log model whose folds are compared.
FOLD_A1 = (60.0, 150.0, 420.0, 685.0, 6980.0)


def folds(branch: Branch) -> list[float]:
    """The fold values of a period-1 branch, increasing."""
    return sorted(p.value for p in branch.points("fold"))


def _fold_task(
    a1: float, base: dict[str, Any], bounds: tuple[float, float], doublings: int
) -> dict[str, Any]:
    """One model's period-1 branch and its folds (NaN a1: the dead zone). Runs in a worker."""
    model = Backlash.deadzone() if math.isnan(a1) else Backlash.log(a1)
    branch = continuation(
        model, bounds=bounds, start=bounds[0], base=ModelParams(**base), switch_doublings=doublings
    )
    return {"folds": folds(branch), "branch": branch if doublings else None}


def fold_convergence(
    base: ModelParams,
    a1_values: tuple[float, ...] = FOLD_A1,
    bounds: tuple[float, float] = HYSTERESIS_BOUNDS,
    doublings: bool = True,
    workers: int | str | None = None,
    executor: Executor | None = None,
) -> dict[str, Any]:
    """The folds of the dead zone and of the log model at each a1, from the
    period-1 branch continued over ``bounds`` from its lower end, and each
    log model's largest distance to the dead zone's folds (NaN when the
    branch folds a different number of times), and the order of the
    convergence (the slope of log distance against log a1).

    Each model's continuation is one task on the worker pool (``workers``,
    or the caller's ``executor``). With ``doublings`` the dead zone's branch
    also carries the branches born at its period doublings (for the figure;
    its period-1 folds are the same to the bit either way) and is returned
    as ``branch``, else ``branch`` is None."""
    # the dead zone first: its continuation is the longest, so the pool starts on it
    values = (math.nan, *(float(a) for a in a1_values))
    tasks = [(a, base.to_dict(), tuple(bounds), int(doublings and math.isnan(a))) for a in values]
    results = run_all(
        _fold_task,
        tasks,
        lambda i: f"the continuation of {'the dead zone' if i == 0 else f'log a1 = {values[i]:g}'} failed",
        executor=executor,
        workers=workers,
        desc="folds",
    )
    ref, ref_branch = results[0]["folds"], results[0]["branch"]
    rows = []
    for a1, r in zip(values[1:], results[1:], strict=True):
        f = r["folds"]
        err = max(abs(a - b) for a, b in zip(f, ref, strict=True)) if len(f) == len(ref) else float("nan")
        rows.append({"a1": a1, "folds": f, "distance": err})
    ok = [r for r in rows if np.isfinite(r["distance"]) and r["distance"] > 0]
    # distance ~ C a1^-order: the order of the approximation in the fold positions
    order = (
        float(-np.polyfit(np.log([r["a1"] for r in ok]), np.log([r["distance"] for r in ok]), 1)[0])
        if len(ok) > 1
        else float("nan")
    )
    return {"bounds": list(bounds), "deadzone": ref, "log": rows, "order": order, "branch": ref_branch}
