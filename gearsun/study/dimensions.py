"""The Poincaré sections and attractor dimensions of Figs. 5 and 8.

Fig. 8 compares the dead zone's attractor with two log models' at two
frequencies by correlation dimension (from a section and again from many
more points on one radius range), Kaplan-Yorke dimension and the sliced
Wasserstein distance of the sections. Each of those computations depends on
no other, so :func:`fig8_dimensions` puts all of them on the worker pool at
once; their values are those of the same calls in one process.
"""

from __future__ import annotations

from typing import Any

from gearsun.analysis.corrdim import compare_dimensions
from gearsun.analysis.poincare import PoincareSection, poincare_section, sliced_wasserstein
from gearsun.params import Backlash, ModelParams
from gearsun.study.uncertainty import compare_values, dimension_convergence, kaplan_yorke_scatter
from gearsun.sweep import run_all

#: A section, its correlation dimension and that dimension's convergence in the number of points.
Section = tuple[PoincareSection, Any, dict[str, Any]]


def section_dimension(params: ModelParams, backlash: Backlash, n_points: int) -> Section:
    """A section of ``n_points`` from zero initial conditions, its correlation
    dimension, and :func:`dimension_convergence`'s uncertainty of it."""
    sec = poincare_section(params, backlash, n_points=n_points)
    dim = sec.correlation_dimension()
    return sec, dim, dimension_convergence(sec.points, full=dim)


def _task(
    kind: str, params: ModelParams, models: tuple[Backlash, ...], n_points: int, tolerances: dict[str, float]
) -> dict[str, Any]:
    """One of Fig. 8's independent computations at one frequency. Runs in a worker.

    ``section``: :func:`section_dimension` of ``models[0]``; ``again``: the
    points of ``models[0]``'s section from x0 = 1e-4 (another sample of the same
    attractor); ``kaplan_yorke``: its Kaplan-Yorke dimension's scatter at
    ``tolerances``; ``common_range``: every model's section of ``n_points`` and
    their dimensions on one radius range, against ``models[0]``.
    """
    if kind == "section":
        return {"section": section_dimension(params, models[0], n_points)}
    if kind == "again":
        return {"points": poincare_section(params, models[0], n_points=n_points, x0=1e-4).points}
    if kind == "kaplan_yorke":
        return kaplan_yorke_scatter(params, models[0], **tolerances)
    many = {m.name: poincare_section(params, m, n_points=n_points).points for m in models}
    return compare_dimensions(many, models[0].name)


def fig8_dimensions(
    base: ModelParams,
    omegas: tuple[float, ...],
    reference: Backlash,
    models: tuple[Backlash, ...],
    sections: dict[tuple[float, Backlash], Section],
    n_points: int,
    many_points: int,
    tolerances: dict[str, float],
    workers: int | str | None = None,
) -> dict[float, dict[str, Any]]:
    """At each omega: the correlation dimension of ``reference``'s and each
    model's section (value and combined uncertainty, each model's difference
    from the reference tested), the sliced Wasserstein distance of each model's
    section from the reference's and of the reference's from its own section
    from another start, the Kaplan-Yorke scatter of each, and the dimensions
    again from ``many_points`` points on one radius range (``common_range``).

    ``sections``: the sections already computed, by (omega, model); those
    missing are computed and added, so that the caller draws the figure from
    it. Every computation is one task on the worker pool, the many-point
    comparisons (the longest) first.
    """
    trio = (reference, *models)
    jobs = [("common_range", w, trio, many_points) for w in omegas]
    jobs += [("section", w, (m,), n_points) for w in omegas for m in trio if (w, m) not in sections]
    jobs += [("again", w, (reference,), n_points) for w in omegas]
    jobs += [("kaplan_yorke", w, (m,), 0) for w in omegas for m in trio]
    results = run_all(
        _task,
        [(kind, base.replace(omega=w), ms, n, tolerances) for kind, w, ms, n in jobs],
        lambda i: f"Fig. 8's {jobs[i][0]} of {jobs[i][2][0].name} at omega = {jobs[i][1]:g} failed",
        workers=workers,
        desc="Fig. 8",
    )
    got: dict[tuple[str, float, Backlash], dict[str, Any]] = {}
    for (kind, w, ms, _), r in zip(jobs, results, strict=True):
        if kind == "section":
            sections[w, ms[0]] = r["section"]
        else:
            got[kind, w, ms[0]] = r
    out: dict[float, dict[str, Any]] = {}
    for w in omegas:
        conv = [sections[w, m][2] for m in trio]
        entry: dict[str, Any] = {m.name: c for m, c in zip(trio, conv, strict=True)}
        for m, c in zip(models, conv[1:], strict=True):
            entry[f"vs_{m.a1:g}"] = compare_values(
                c["value"], c["uncertainty"], conv[0]["value"], conv[0]["uncertainty"]
            )
        # the distance between the sections' point distributions, beside the
        # dimensions, and its floor: the reference against its own section from
        # another start
        ref_points = sections[w, reference][0].points
        entry["sliced_wasserstein"] = {
            **{f"{m.a1:g}": sliced_wasserstein(ref_points, sections[w, m][0].points) for m in models},
            "deadzone_again": sliced_wasserstein(ref_points, got["again", w, reference]["points"]),
        }
        entry["kaplan_yorke"] = {m.name: got["kaplan_yorke", w, m] for m in trio}
        entry["common_range"] = got["common_range", w, reference]
        out[w] = entry
    return out
