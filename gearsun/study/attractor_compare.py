"""Model error separated from basin shifts: the backlash models compared
attractor by attractor over a grid of initial states, not from zero initial
conditions alone.

Where the dead zone has coexisting attractors (the bistable band between
its folds at omega = 0.4636 and 0.5317), a model can reach another
attractor from rest because its basins moved, while its attractors are the
dead zone's; or it can have different attractors.  Each model's attractors
are matched to the dead zone's of the same period by the distance between
their stroboscopic points, and their basin fractions and exponents set side
by side.
"""

from __future__ import annotations

from collections.abc import Sequence
from concurrent.futures import Executor
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from gearsun import _validate
from gearsun.coexistence.attractors import Attractor, attractors
from gearsun.params import Backlash, ModelParams
from gearsun.sweep import run_all

#: The dead zone's bistable band at F_e = 0.1 (its folds), and frequencies in it.
BISTABLE_OMEGAS = (0.48, 0.50, 0.52)


def _distance(a: Attractor, b: Attractor) -> float:
    """How far apart two attractors' stroboscopic points lie: the largest
    distance from one's points to the other's nearest (symmetric)."""
    pa, pb = np.asarray(a.points, dtype=float), np.asarray(b.points, dtype=float)
    da, _ = cKDTree(pb).query(pa)
    db, _ = cKDTree(pa).query(pb)
    return float(max(da.max(), db.max()))


def _attractors_task(
    params: ModelParams, backlash: Backlash, ics: np.ndarray, transient: int, record: int
) -> dict[str, list[Attractor]]:
    """One model's attractors at one omega. Runs in a worker."""
    return {"attractors": attractors(params, backlash, ics, transient=transient, record=record).attractors}


def attractor_comparison(
    models: Sequence[Backlash],
    omegas: Sequence[float] = BISTABLE_OMEGAS,
    base: ModelParams | None = None,
    reference: Backlash | None = None,
    grid: int = 9,
    x_range: tuple[float, float] = (-2.0, 2.0),
    v_range: tuple[float, float] = (-0.6, 0.6),
    transient: int = 300,
    record: int = 64,
    workers: int | str | None = None,
    executor: Executor | None = None,
) -> list[dict[str, Any]]:
    """At each omega, the attractors of ``reference`` (the dead zone) and of
    each model reached from a ``grid`` x ``grid`` set of initial states over
    ``x_range`` x ``v_range``: each attractor's period, basin fraction and
    exponent, and for a model's attractor the reference attractor of the same
    period nearest to it (``match``, its index, and ``distance``, None when
    the reference has none of that period). Each (omega, model) is one task
    on the worker pool (``workers``, or the caller's ``executor``)."""
    base = base if base is not None else ModelParams.paper()
    reference = reference or Backlash.deadzone()
    grid = _validate.count("grid", grid, minimum=2, maximum=200)
    xs, vs = np.meshgrid(np.linspace(*x_range, grid), np.linspace(*v_range, grid))
    ics = np.c_[xs.ravel(), vs.ravel()]
    # every model's attractors at every omega, side by side on the pool, then matched here
    keys = [(k, m) for k in range(len(omegas)) for m in [reference, *(m for m in models if m != reference)]]
    tasks = [(base.replace(omega=float(omegas[k])), m, ics, transient, record) for k, m in keys]
    results = run_all(
        _attractors_task,
        tasks,
        lambda i: f"the attractors of {keys[i][1].name} at omega = {omegas[keys[i][0]]:g} failed",
        executor=executor,
        workers=workers,
        desc="attractors",
    )
    found_at = {k: r["attractors"] for k, r in zip(keys, results, strict=True)}
    rows = []
    for k, w in enumerate(omegas):
        ref = found_at[k, reference]
        entry: dict[str, Any] = {"omega": float(w), "models": []}
        for m in [reference, *models]:
            found = found_at[k, m]
            described = []
            for a in found:
                same = [(i, _distance(a, r)) for i, r in enumerate(ref) if r.period == a.period]
                i, d = min(same, key=lambda x: x[1]) if same else (None, None)
                described.append(
                    {
                        "label": a.label,
                        "period": a.period,
                        "basin_fraction": a.basin_fraction,
                        "exponent": a.exponent,
                        "match": i,
                        "distance": d,
                        "reference_basin_fraction": ref[i].basin_fraction if i is not None else None,
                    }
                )
            entry["models"].append({"model": m.name, "attractors": described})
        rows.append(entry)
    return rows


def attractor_table(rows: list[dict[str, Any]]) -> list[str]:
    """Markdown lines: per omega and model, each attractor with its basin
    fraction, exponent and distance to the dead zone's of the same period."""
    lines = [
        "| omega | model | attractor | basin fraction | exponent | nearest dead-zone attractor: distance, "
        "its basin fraction |",
        "|---|---|---|---|---|---|",
    ]
    for entry in rows:
        for m in entry["models"]:
            for a in m["attractors"]:
                near = (
                    "-"
                    if a["distance"] is None
                    else f"{a['distance']:.2g}, {100 * a['reference_basin_fraction']:.0f} %"
                )
                lines.append(
                    f"| {entry['omega']:g} | {m['model']} | {a['label']} | "
                    f"{100 * a['basin_fraction']:.0f} % | "
                    f"{a['exponent']:.4f} | {near} |"
                )
    return lines
