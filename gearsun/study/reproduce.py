"""Reproduce the paper: Figs. 2-9, the model comparison and the a1 optimisation,
written to a directory with a ``report.md`` that puts each number beside the
paper's.  Every sweep goes through a store under ``DIR/store``, and every
step that computes in-process keeps its results there when it ends
(:mod:`gearsun.study.step_store`), so an interrupted run started again
carries on where it stopped, and a finished one started again only redraws
the figures whose sweeps it reads back and writes the report."""

from __future__ import annotations

import json
import math
import platform
import sys
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np

from gearsun import paper, plots
from gearsun._core import resolved_method
from gearsun.analysis.bifurcation import bifurcation
from gearsun.analysis.poincare import separation_time, time_histories
from gearsun.analysis.spectra import harmonic_band_scatter, spectrogram_windows, spectrum, wavelet_bandwidth
from gearsun.coexistence.attractors import hysteresis
from gearsun.orbits.curves import KINDS
from gearsun.orbits.curveset import CurveSet, bifurcation_curves
from gearsun.params import Backlash, GearPair, ModelParams
from gearsun.store import count_chunks
from gearsun.study import figures as paper_figures
from gearsun.study.attractor_compare import attractor_comparison, attractor_table
from gearsun.study.causes import mathieu_block, npsi_windows, separation_vs_tolerance, zone_end_tests
from gearsun.study.compare import MAP_OPTIONS, PAPER_ZONES, compare, zones_text
from gearsun.study.curve_study import curve_shift, explain_map
from gearsun.study.dimensions import Section, fig8_dimensions, section_dimension
from gearsun.study.folds import fold_convergence
from gearsun.study.optimize_a1 import (
    JUMP_RULE,
    PAPER_EQ12,
    ZONE_RULE,
    omega1,
    optimize_a1,
    superharmonic_resonance,
)
from gearsun.study.probes import PROBE_STARTS, paper_algorithm_cost, zone_probe
from gearsun.study.real_gear import real_gear_section, real_gear_study
from gearsun.study.step_store import StepStore, to_json
from gearsun.study.uncertainty import (
    SIGNIFICANCE,
    compare_values,
)
from gearsun.study.work_precision import (
    one_integrator_ratio,
    study_work_precision,
    work_precision_figure,
    work_precision_table,
)
from gearsun.study.zone_edges import eq12_misfit, zone_edge_causes
from gearsun.sweep import run_concurrently

#: The a1 of the paper's Fig. 7 panels.
FIG7_A1 = (60.0, 420.0, 685.0, 6980.0)
#: A frequency inside log a1 = 60's 2T zone, for the figure of its motion.
ZONE_OMEGA = 0.40
#: The tolerances of the study's work-precision diagram (atol = rtol / 100).
WP_RTOLS = (1e-6, 1e-8, 1e-10, 1e-12)
#: Fig. 9's window from zero initial conditions, forcing periods.
FIG9_PERIODS = 120
#: Fig. 8's frequencies.
FIG8_OMEGAS = (1.05, 1.4)


@dataclass(frozen=True)
class Resolution:
    """How finely the reproduction samples everything."""

    map_omega: int
    map_fe: int
    bif_omega: int
    a1_values: tuple[float, ...]
    a1_scan: int
    corrdim_points: int
    fig7_omega: int
    wavelet_n: int = 2**11
    #: initial states per side of the grid the attractors are compared on
    attractor_grid: int = 9
    #: random map points per model of the work-precision diagram and the paper's algorithm's cost
    work_precision_points: int = 10
    #: Poincare points per section of the correlation dimensions compared on one radius range
    d2_points: int = 20000
    #: the dead zone's bifurcation curves over the map: their window (Fig. 3's, F_e from 0.005:
    #: without forcing there is no orbit to follow) and the rows of F_e they are seeded from
    curves_window: tuple[tuple[float, float], tuple[float, float]] = ((0.2, 2.0), (0.005, 0.4))
    curve_rows: tuple[float, ...] = (0.1, 0.2, 0.3)
    #: the window every model's curves are compared in, and its rows of seeds
    shift_window: tuple[tuple[float, float], tuple[float, float]] = ((0.3, 0.8), (0.02, 0.3))
    shift_rows: tuple[float, ...] = (0.1, 0.2)
    curve_kinds: tuple[str, ...] = KINDS
    #: the maps (omega x F_e) and bifurcation diagrams (omega) of the real gear's section
    gear_map: tuple[int, int] = (200, 100)
    gear_bif: int = 200

    @classmethod
    def full(cls) -> Resolution:
        """The paper's resolution: 500 x 500 maps."""
        a1 = (20, 25, 30, 40, 50, 60, 80, 100, 125, 150, 200, 250, 300, 350, 400, 420, 450, 685, 1200, 6980)
        return cls(
            500, 500, 500, a1, 101, 10000, 300, attractor_grid=15, work_precision_points=100, d2_points=100000
        )

    @classmethod
    def quick(cls) -> Resolution:
        """Minutes on two cores."""
        return cls(
            46,
            21,
            90,
            (20, 30, 60, 100, 150, 250, 350, 420, 450, 685, 6980),
            51,
            3000,
            60,
            curve_rows=(0.1,),
            shift_window=((0.4, 0.6), (0.05, 0.2)),
            shift_rows=(0.1,),
            gear_map=(46, 21),
            gear_bif=60,
        )

    @classmethod
    def tiny(cls) -> Resolution:
        """The coarsest at which every step runs and the report has every
        section (minutes on two cores; the tests' and the resume benchmark's)."""
        return cls(
            8,
            4,
            10,
            (20.0, 60.0, 150.0, 300.0, 685.0),
            21,
            600,
            6,
            512,
            attractor_grid=4,
            work_precision_points=3,
            d2_points=2000,
            curves_window=((0.4, 0.6), (0.05, 0.2)),
            curve_rows=(0.1,),
            shift_window=((0.45, 0.55), (0.09, 0.15)),
            shift_rows=(0.1,),
            curve_kinds=("fold",),
            gear_map=(8, 4),
            gear_bif=10,
        )


DEADZONE = Backlash.deadzone()
LOG60 = Backlash.log(60.0)
LOG685 = Backlash.log(685.0)
LOG6980 = Backlash.log(6980.0)
#: The models of Fig. 3's maps and the comparison, the reference last.
MAP_MODELS = (Backlash.cubic(), Backlash.modcubic(), LOG60, LOG685, DEADZONE)


def _fmt(v: Any, digits: int = 4) -> str:
    if isinstance(v, float) and math.isinf(v):
        return "never"
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    if isinstance(v, float):
        return f"{v:.{digits}g}"
    return str(v)


class _Steps:
    """Announces "step k of N: what" on stderr with the time so far and an
    overall estimate of the time left.

    Each step has a weight (its seconds on a quiet machine) and a kind:
    parallel (a sweep on the worker pool) or serial.  The steps to come are
    costed at the speed measured on the finished steps of the same kind
    (seconds taken per weight), since a shared machine slows the two kinds
    differently; a kind with no finished step yet takes the other kind's
    speed.  A step whose results a resumed run took from the store
    (:meth:`kept`) is left out of the speed; a resumed sweep's loaded
    chunks still make the first estimates short."""

    def __init__(
        self, steps: list[tuple[str, float, bool]], enabled: bool, clock: Any = time.perf_counter
    ) -> None:
        self.steps, self.enabled, self.clock = steps, enabled, clock
        self.k, self.t0 = 0, clock()
        self.started = self.t0
        # per kind (parallel, serial): the weight finished and the seconds it took
        self.weight = {True: 0.0, False: 0.0}
        self.seconds = {True: 0.0, False: 0.0}
        self.current_kept = False

    def remaining(self) -> float | None:
        """Seconds left for the steps from the current one on, or None before any data."""
        speed = {
            kind: self.seconds[kind] / self.weight[kind] for kind in (True, False) if self.weight[kind] > 0
        }
        if not speed:
            return None
        left = 0.0
        for _, w, parallel in self.steps[self.k - 1 :]:
            left += w * speed.get(parallel, speed.get(not parallel, 0.0))
        return left

    def kept(self) -> None:
        """The current step's results came from the store: its time says nothing of the speed."""
        self.current_kept = True

    def next(self) -> None:
        now = self.clock()
        if self.k > 0 and not self.current_kept:
            _, w, parallel = self.steps[self.k - 1]
            self.weight[parallel] += w
            self.seconds[parallel] += now - self.started
        self.started, self.current_kept = now, False
        what = self.steps[self.k][0]
        self.k += 1
        if not self.enabled:
            return
        elapsed = now - self.t0
        rest = self.remaining()
        left = f", about {_minutes(rest)} left" if rest is not None else ""
        print(
            f"step {self.k} of {len(self.steps)}: {what} ({_minutes(elapsed)} so far{left})", file=sys.stderr
        )


def _minutes(seconds: float) -> str:
    m, s = divmod(round(seconds), 60)
    return f"{m // 60}:{m % 60:02d}:{s:02d}" if m >= 60 else f"{m}:{s:02d}"


def reproduce(
    out: str | Path,
    quick: bool = False,
    resolution: Resolution | None = None,
    progress: bool = True,
    workers: int | str | None = None,
) -> Path:
    """Write every figure and ``report.md`` to ``out``; returns the report's path."""
    out = Path(out)
    figs = out / "figures"
    figs.mkdir(parents=True, exist_ok=True)
    store = out / "store"
    kept_dir = store / "steps"  # the in-process steps' results; the rest of the store is the sweeps'
    res = resolution or (Resolution.quick() if quick else Resolution.full())
    t_start = time.perf_counter()
    chunks_before = count_chunks(store, skip=kept_dir)
    gear = GearPair.paper()
    base = gear.dimensionless()
    numbers: dict[str, Any] = {"resolution": res.__dict__}
    n_a1 = len(res.a1_values)
    # Weights: each step's seconds on this project's 2-core machine, quiet,
    # scaled by its amount of work (map and diagram points, Poincare points,
    # a1 scan points), from the quick run of 2026-12-16 (Debian's SUNDIALS
    # 6.4); the estimate rescales them by the speed measured as it goes. The
    # third field: the step runs on the worker pool (else in this process).
    steps = _Steps(
        [
            ("Fig. 2, the backlash characteristics", 0.0, False),
            (
                "Figs. 3-4 and the comparison: maps and bifurcation diagrams of five models",
                # five models' maps and diagrams, and the dead zone's map again by eq. (11)
                5 * (0.0035 * res.map_omega * res.map_fe + 0.02 * res.bif_omega)
                + 0.0022 * res.map_omega * res.map_fe
                + 5.0,
                True,
            ),
            (
                "Fig. 5, time histories, spectra and Poincare sections at omega = 1.05",
                0.0003 * res.corrdim_points + 0.1,
                False,
            ),
            ("Fig. 6, wavelet spectrograms and the bands over five windows", 10.0, False),
            (
                "Fig. 7, bifurcation diagrams over omega for a1 = 60, 420, 685, 6980 and the dead zone",
                0.13 * res.fig7_omega,
                True,
            ),
            (
                "the a1 optimisation: the 2T zone, its edges' causes and eq. (12)",
                0.03 * n_a1 * (res.a1_scan + 36) + 0.25 * n_a1 + 2.0,
                True,
            ),
            (
                "Fig. 8, Poincare sections, correlation and Kaplan-Yorke dimensions",
                0.005 * res.corrdim_points + 0.0018 * res.d2_points + 2.0,
                False,
            ),
            ("Fig. 9, time histories", 1.0, False),
            (
                "what explains the differences: the chaotic zones' edges under each candidate cause, "
                "separation against tolerance, the Mathieu tongue, the paper's algorithm, work-precision",
                8.0 + 5.2 * res.work_precision_points,
                False,
            ),
            (
                "beyond the paper: continuation, the folds of each model, attractors by initial state",
                9.0 + 0.33 * res.attractor_grid**2,
                False,
            ),
            (
                "beyond the paper: bifurcation curves in two parameters over Fig. 3a, and each model's",
                # the Fig. 3 window's 3 rows took 6 min on 2 idle cores, the six models' 2 rows about 5
                120.0 * len(res.curve_rows) + 150.0 * len(res.shift_rows),
                True,
            ),
            (
                "beyond the paper: the log model against the dead zone under a rectangular mesh stiffness",
                # two stiffnesses: three maps and three diagrams each, as the comparison's, three
                # models' folds (as the folds step's) and 2T zones (as the a1 study's)
                2 * 3 * (0.0035 * res.gear_map[0] * res.gear_map[1] + 0.02 * res.gear_bif)
                + 2 * (5.0 + 3 * 0.03 * (res.a1_scan + 36))
                + 10.0,
                True,
            ),
            ("report.md", 0.0, False),
        ],
        progress,
    )

    # the in-process steps' results, so that a rerun skips those finished (the sweeps have their stores)
    done = StepStore(
        kept_dir,
        {"steps": [what for what, _, _ in steps.steps], "resolution": res.__dict__, "base": base.to_dict()},
        progress=progress,
    )

    def keep(compute: Any, files: list[Path]) -> dict[str, Any]:
        """The current step's results, from the store when it has them."""
        value = done.run(steps.k, compute, files)
        if done.kept and done.kept[-1] == steps.k:
            steps.kept()
        return value

    steps.next()
    paper_figures.fig2(figs / "fig2.png")

    # Fig. 3 and 4, and the comparison: maps and bifurcation diagrams of every model
    steps.next()
    cmp = compare(
        list(MAP_MODELS[:-1]),
        reference=MAP_MODELS[-1],
        base=base,
        omega=np.linspace(0.2, 2.0, res.map_omega),
        f_e=np.linspace(0.0, 0.4, res.map_fe),
        bifurcation_omega=np.linspace(0.2, 2.0, res.bif_omega),
        corrdim_points=res.corrdim_points,
        store=store,
        progress=progress,
        workers=workers,
    )
    cmp.plot(figs / "fig3.png")
    for m in cmp.maps.values():
        m.save(out / f"map-{m.backlash.slug}.npz")
    for d in cmp.diagrams.values():
        d.save(out / f"bifurcation-{d.backlash.slug}.npz")
    paper_figures.bifurcation_panels(
        [cmp.diagrams[m.name] for m in (DEADZONE, LOG60, LOG685)], figs / "fig4.png", cols=3
    )
    numbers["comparison"] = cmp.to_dict()

    sections: dict[tuple[float, Backlash], Section] = {}

    def section(w: float, model: Backlash) -> tuple[Any, Any]:
        """Poincaré section and its dimension, computed once for Figs. 5 and 8;
        the dimension as the tables give it (value and combined uncertainty),
        so that the figures' legends and the tables agree."""
        if (w, model) not in sections:
            sections[w, model] = section_dimension(base.replace(omega=w), model, res.corrdim_points)
        sec, _, conv = sections[w, model]
        return sec, SimpleNamespace(value=conv["value"], uncertainty=conv["uncertainty"])

    # Fig. 5: time histories, spectra, Poincaré sections at omega = 1.05
    steps.next()
    p105 = base.replace(omega=paper.OMEGA)

    def fig5() -> dict[str, Any]:
        secs, dims = zip(*(section(paper.OMEGA, m) for m in (DEADZONE, LOG60)), strict=True)
        paper_figures.fig5(
            time_histories(p105, [DEADZONE, LOG60], periods=20),
            [spectrum(p105, m, window=350) for m in (DEADZONE, LOG60)],
            list(secs),
            list(dims),
            figs / "fig5.png",
        )
        c60 = [sections[paper.OMEGA, m][2] for m in (DEADZONE, LOG60)]
        err60 = compare_values(c60[1]["value"], c60[1]["uncertainty"], c60[0]["value"], c60[0]["uncertainty"])
        return {"c60": c60, "err60": err60}

    kept = keep(fig5, [figs / "fig5.png"])
    c60, err60 = kept["c60"], kept["err60"]

    # Fig. 6: wavelet spectrograms
    steps.next()

    def fig6() -> dict[str, Any]:
        bands, grams = {}, []
        for model in (DEADZONE, LOG60, Backlash.log(370.0), LOG685):
            # the figure's window and the four after it, of one run
            sg, *later = spectrogram_windows(p105, model, 5, window=400, n=res.wavelet_n)
            grams.append(sg)
            bands[model.name] = {
                "harmonic": sg.harmonic_band(),
                "ten_percent": sg.active_band(),
                "scatter": harmonic_band_scatter(later),
            }
        paper_figures.fig6(grams, figs / "fig6.png")
        wavelet = grams[0].settings["wavelet"]
        return {
            "wavelet_bands": bands,
            "wavelet": {"wavelet": wavelet, "bandwidth": wavelet_bandwidth(wavelet)},
        }

    numbers.update(keep(fig6, [figs / "fig6.png"]))
    bands = numbers["wavelet_bands"]

    # Fig. 7: bifurcation diagrams over omega for a series of a1
    steps.next()
    # the log model's panels, and the exact dead zone as the reference they tend to
    fig7 = [
        bifurcation(
            model,
            omega=np.linspace(0.3, 0.6, res.fig7_omega),
            base=base,
            store=store / f"fig7-{model.slug}",
            progress=progress,
            workers=workers,
        )
        for model in [*(Backlash.log(a1) for a1 in FIG7_A1), DEADZONE]
    ]
    paper_figures.bifurcation_panels(fig7, figs / "fig7.png", cols=2)

    # a1 optimisation: the 2T zone's edges, eq. (12), the zone's closing
    steps.next()
    study = optimize_a1(
        res.a1_values,
        base=base,
        n_scan=res.a1_scan,
        store=store / "omega1",
        progress=progress,
        workers=workers,
    )
    plots.a1_fit_figure(study, figs / "omega1-fit.png")

    def a1_rest() -> dict[str, Any]:
        dz_scan = omega1(DEADZONE, base=base, n_scan=res.a1_scan, workers=workers)
        log60_scan = next(p for p in study.points if p["a1"] == 60.0)
        example = time_histories(base.replace(omega=ZONE_OMEGA), [DEADZONE, LOG60], periods=4, transient=300)
        paper_figures.zone_figure(example, [dz_scan, log60_scan], [DEADZONE, LOG60], figs / "zone-2T.png")
        zfit = study.zone_fit
        return {
            # the fit's honest uncertainty: its residuals are systematic
            "zone_bootstrap": zfit.bootstrap() if zfit else None,
            # what opens and closes the zone at each edge, and where eq. (12)'s form misfits
            "edge_causes": zone_edge_causes(study.points, base),
            **({"eq12_misfit": eq12_misfit(zfit.a1, zfit.residuals)} if zfit is not None else {}),
            "deadzone_omega1": {k: v for k, v in dz_scan.items() if not k.startswith("scan")},
        }

    rest = keep(a1_rest, [figs / "zone-2T.png"])
    numbers["a1_study"] = {**study.to_dict(), **rest}
    numbers["deadzone_omega1"] = numbers["a1_study"].pop("deadzone_omega1")

    # Fig. 8: Poincaré sections and correlation dimensions at 1.05 and 1.4
    steps.next()

    def fig8_step() -> dict[str, Any]:
        tol = {k: MAP_OPTIONS[k] for k in ("rtol", "atol")}
        models = (LOG685, LOG6980)
        fig8 = fig8_dimensions(
            base,
            FIG8_OMEGAS,
            DEADZONE,
            models,
            sections,
            n_points=res.corrdim_points,
            many_points=res.d2_points,
            tolerances=tol,
            workers=workers,
        )
        drawn = {}
        for w in FIG8_OMEGAS:
            secs, dims = zip(*(section(w, m) for m in (DEADZONE, *models)), strict=True)
            drawn[w] = (list(secs), list(dims))
        paper_figures.fig8(drawn, figs / "fig8.png")
        return {f"{k:g}": v for k, v in fig8.items()}

    numbers["corrdim"] = keep(fig8_step, [figs / "fig8.png"])
    # the report's keys are the frequencies
    fig8 = {float(k): v for k, v in numbers["corrdim"].items()}

    # Fig. 9: from zero initial conditions, until and after the curves separate
    steps.next()

    def fig9() -> dict[str, Any]:
        panels, seps = [], {}
        for a1 in (685.0, 6980.0):
            for w in (1.05, 1.4, 0.7):
                p = base.replace(omega=w)
                trajs = time_histories(p, [DEADZONE, Backlash.log(a1)], periods=FIG9_PERIODS, transient=0)
                sep = separation_time(trajs[0], trajs[1], 0.05) / p.period
                seps[f"{a1:g} at {w:g}"] = sep
                panels.append((trajs, sep))
        paper_figures.fig9(panels, figs / "fig9.png")
        return seps

    seps = numbers["fig9_separation_periods"] = keep(fig9, [figs / "fig9.png"])

    # what explains the differences
    steps.next()

    def explain() -> dict[str, Any]:
        margin = cmp.settings["margin"]
        lopts = cmp.settings["lyapunov"]
        probes = {
            "upper_zone_edge": zone_probe(
                DEADZONE, base, np.arange(1.50, 1.661, 0.02), margin=margin, **lopts
            ),
            "third_zone": zone_probe(DEADZONE, base, np.arange(0.74, 0.821, 0.02), margin=margin, **lopts),
            "paper_algorithm": {
                m.name: paper_algorithm_cost(
                    m, base, cmp.settings["omega"], cmp.settings["f_e"], n=res.work_precision_points
                )
                for m in (DEADZONE, LOG685)
            },
            # each chaotic zone's edge under every candidate cause of its disagreement
            "zone_tests": zone_end_tests(
                base,
                {"second_zone_start": (1.10, 1.30, True), "zone_end": (1.45, 1.70, False)},
                margin=margin,
                workers=workers,
                **lopts,
            ),
            "npsi2_after_zone": npsi_windows(cmp.diagrams[DEADZONE.name], 2, 1.5, 1.75),
            "separation": separation_vs_tolerance(base, (685.0, 6980.0), (1.05, 1.4)),
            "mathieu": mathieu_block(base, cmp.maps[DEADZONE.name]),
        }
        # cost against accuracy: every model and dead-zone path on the same random points
        wp = study_work_precision(n_points=res.work_precision_points, rtols=WP_RTOLS, workers=workers)
        work_precision_figure(wp, figs / "work-precision.png")
        numbers_wp = {
            "results": [w.to_dict() for w in wp],
            "table": work_precision_table(wp),
            "one_integrator": one_integrator_ratio(wp),
        }
        return {"probes": probes, "work_precision": numbers_wp}

    numbers.update(keep(explain, [figs / "work-precision.png"]))
    probes = numbers["probes"]

    # beyond the paper: the branches of periodic orbits and where they fold
    steps.next()

    def folds_step() -> dict[str, Any]:
        conv = fold_convergence(base, workers=workers)
        lo, hi = conv["bounds"]
        sweep = hysteresis(DEADZONE, np.linspace(lo, 0.55, 31), base=base)
        diagram = bifurcation(
            DEADZONE, omega=np.linspace(lo, hi, 81), base=base, progress=False, workers=workers
        )
        paper_figures.continuation_figure(conv["branch"], diagram, sweep, conv, figs / "continuation.png")
        folds = {
            "deadzone": conv["deadzone"],
            "log": conv["log"],
            "order": conv["order"],
            "sweep_jumps": {"up": sweep.jumps_up, "down": sweep.jumps_down},
            "special": [p.to_dict() for p in conv["branch"].special],
        }
        # model error apart from basin shifts: attractors by initial state in the bistable band
        attractors = attractor_comparison(
            [LOG60, LOG685, LOG6980], base=base, grid=res.attractor_grid, workers=workers
        )
        return {"folds": folds, "attractors": attractors}

    numbers.update(keep(folds_step, [figs / "continuation.png"]))

    # beyond the paper: the bifurcation curves over Fig. 3a, and how far each smoothing moves them
    steps.next()
    numbers["curves"] = keep(
        lambda: _curves_step(base, cmp, res, out, figs, store, progress, workers),
        [figs / "curves.png", out / "curves-deadzone.json"],
    )

    # beyond the paper: a real gear's stiffness, and whether smoothing errs more under it
    steps.next()
    numbers["real_gear"] = keep(
        lambda: real_gear_study(
            gear,
            base,
            omega=np.linspace(0.2, 2.0, res.gear_map[0]),
            f_e=np.linspace(0.0, 0.4, res.gear_map[1]),
            bif_omega=np.linspace(0.2, 2.0, res.gear_bif),
            figure=figs / "real-gear.png",
            store=store,
            progress=progress,
            workers=workers,
            zone_scan=res.a1_scan,
        ),
        [figs / "real-gear.png"],
    )

    steps.next()
    numbers["seconds"] = time.perf_counter() - t_start
    # a resumed run says so: its own time is not the results' cost
    numbers["steps_kept"] = {
        "steps": done.kept,
        "seconds_when_computed": done.kept_seconds,
        "sweep_chunks": {
            "in_store_at_start": chunks_before,
            "in_store_at_end": count_chunks(store, skip=kept_dir),
        },
    }
    (out / "numbers.json").write_text(json.dumps(numbers, indent=1, default=to_json))
    report = _report(gear, base, cmp, study, err60, c60, bands, fig8, seps, probes, numbers, res, quick)
    path = out / "report.md"
    path.write_text(report)
    return path


def _kept_text(numbers: dict[str, Any]) -> str:
    """What a resumed run took from the store, for the report's first line: its
    own time is then not the results' cost."""
    kept = numbers["steps_kept"]
    chunks = kept["sweep_chunks"]
    parts = []
    if chunks["in_store_at_start"]:
        parts.append(
            f"{chunks['in_store_at_start']:,} of the sweeps' {chunks['in_store_at_end']:,} chunks "
            "computed by earlier runs"
        )
    if kept["steps"]:
        parts.append(
            f"the results of steps {', '.join(map(str, kept['steps']))} taken from the store, "
            f"where earlier runs computed them in {kept['seconds_when_computed']:.0f} s"
        )
    return f" (resumed: {'; '.join(parts)})" if parts else ""


def _pm(c: dict[str, Any], digits: int = 3) -> str:
    return f"{c['value']:.{digits}f} ± {c['uncertainty']:.{digits}f}"


def _rel(c: dict[str, Any]) -> str:
    star = " (significant)" if c["significant"] else " (not significant)"
    return f"{100 * abs(c['relative']):.2f} ± {100 * c['relative_sigma']:.2f} %{star}"


def _probe_text(probe: list[dict[str, Any]]) -> tuple[str, str]:
    """(omegas where zero initial conditions are chaotic, omegas where only another start is)."""
    zero = [p["omega"] for p in probe if p["zero_start_chaotic"]]
    other = [p["omega"] for p in probe if any(p["chaotic"][1:]) and not p["zero_start_chaotic"]]
    return ", ".join(f"{w:.2f}" for w in zero) or "none", ", ".join(f"{w:.2f}" for w in other) or "none"


#: What each integrator is, for the report's Methods.
INTEGRATOR_NAMES = {
    "verner": "ARKODE's Verner 7(6) pair",
    "erk": "ARKODE's Dormand-Prince 5(4)",
    "adams": "CVODE's Adams",
    "bdf": "CVODE's BDF",
}


def integrators_text(solver: str, models: Iterable[Backlash]) -> str:
    """Which integrator ``solver`` gives each of ``models``' Lyapunov
    exponents, asked of the C library (:func:`resolved_method`), so the
    report cannot drift from the rule "auto" follows there; the dead zone's
    is that of its contact basis (its free flight is in closed form)."""
    groups: dict[str, list[str]] = {}
    for m in models:
        name = "the dead zone's contact basis" if m.model == "deadzone" else m.name
        groups.setdefault(resolved_method(solver, m), []).append(name)
    return ", ".join(f"{INTEGRATOR_NAMES[k]} for {' and '.join(v)}" for k, v in groups.items())


def _margin_source(settings: dict[str, Any]) -> str:
    """Where the sign test's margin came from, for the methods section."""
    m = settings.get("contour_margin")
    if not m:
        return f"= {SIGNIFICANCE:g} x the dead zone's largest exponent scatter at the chaotic frequencies"
    lo, hi = m["margin_interval"]
    return (
        f"= {SIGNIFICANCE:g} x the {100 * m['quantile']:g}th percentile, {m['scatter']:.3g}, of the dead "
        f"zone's scatter at {m['points']} points of its map next to the lambda = 0 contour, where the "
        f"sign test is decided; 90 % bootstrap interval of the margin {lo:.3g}-{hi:.3g}. The median "
        f"scatter there is {m['median']:.3g} and the largest {m['largest']:.3g}: at points on the edge of "
        "a chaotic zone a finite-time exponent wanders far more than elsewhere, so the largest scatter "
        "grows with the number of points sampled and is not a margin"
    )


def _methods(cmp: Any, study: Any, res: Resolution, numbers: dict[str, Any]) -> list[str]:
    lo = cmp.settings["lyapunov"]
    bo = cmp.settings["bifurcation"]
    st = study.settings
    wav = numbers["wavelet"]
    return [
        "## Methods",
        "",
        "- **Model**: eq. (5) with the parameters of Table 2 (below), zero initial conditions "
        "x0 = 0, x0' = 0 everywhere, as in the paper. The dead zone (eq. 6) is integrated exactly, region by "
        "region (every kink |x| = 1 root-located; free flight in closed form; contact phases from a Floquet "
        "basis); the approximations (eqs. 7-10) adaptively with SUNDIALS: the cubic and the log model "
        "are smooth, the modified cubic of eq. (9) has kinks at |x| = 1/a2, which are root-located as the "
        "dead zone's are.",
        f"- **Lyapunov exponents (Fig. 3, the comparison)**: the paper uses the two-trajectory method of eq. "
        f"(11), renormalised every period. The maps here use the tangent method with early stop (`method="
        f"{lo['method']}`, `early_stop={lo['early_stop']}`: once the stroboscopic point repeats with period "
        f"k <= 16 to 1e-8, the exponent is the Floquet exponent of that orbit's monodromy matrix), "
        f"`solver={lo['solver']}` ({integrators_text(lo['solver'], MAP_MODELS)}), "
        f"rtol {lo['rtol']:g}, atol {lo['atol']:g}, 200 transient + 300 averaging "
        "periods. "
        "On periodic points the two methods agree to 1e-5 (the package's tests); on chaotic points any two "
        "correct computations differ by the finite-time scatter measured below. The cost comparison with the "
        "paper's timings uses the paper's own algorithm (last section).",
        f"- **Grids**: maps {res.map_omega} x {res.map_fe} over omega 0.2-2.0, F_e 0-0.4 (the paper: "
        f"500 x 500); bifurcation diagrams {res.bif_omega} frequencies over 0.2-2.0 at F_e = 0.1; Fig. 7 "
        f"{res.fig7_omega} frequencies over 0.3-0.6.",
        f"- **Bifurcation and NPSI diagrams**: {bo['transient']} transient periods, then the extrema of x "
        "over "
        f"{bo['record']} periods as roots of x' = 0 located by the solver (rtol 1e-9). NPSI is the paper's "
        "number of phase-stream intersections: the crossings of x' = 0 from negative to positive (the "
        "minima), "
        f"counted as distinct values within 1e-5 over the record window; NPSI > {cmp.settings['npsi_chaos']} "
        "counts as irregular. **NPSI agreement**: the share of the diagram's frequencies at which a model's "
        "NPSI equals the dead zone's, every irregular NPSI counting as one class. **Extrema distance**: at "
        "each frequency the symmetric Hausdorff distance between the model's and the dead zone's sets of "
        "maxima of x (dimensionless, as plotted), averaged over the frequencies.",
        f"- **Correlation dimension**: Grassberger-Procaccia sum (scipy cKDTree) of {res.corrdim_points} "
        "stroboscopic points after 200 transient periods, 40 log-spaced radii, the fitted scaling region the "
        "10 consecutive radii with C(r) in (1e-4, 0.1) whose local slopes vary least. Uncertainty: the "
        "larger "
        "of the fit's standard error and the local slopes' spread, combined in quadrature with the change "
        "from the first half of the points.",
        f"- **Wavelet (Fig. 6)**: PyWavelets' complex Morlet `{wav['wavelet']}`, a Gaussian-windowed complex "
        "exponential. The paper says a Gaussian wavelet; the complex Morlet is that Gaussian window with a "
        "carrier, whose modulus gives the power without the real wavelet's oscillation. n = 2^11 samples "
        "over 400 forcing periods. Band of the harmonics: the time-averaged power inside the cone of "
        "influence, at the frequencies below the forcing line where it exceeds twice what the forcing lines "
        "alone leak there (the response's components at omega, ..., 4 omega, fitted to x by least squares "
        "and transformed with the same wavelet), half an octave at each end of the frequency grid left out; "
        "the band runs from the lowest to the highest such frequency with at least a quarter of the largest "
        "power left (half its amplitude). Its scatter: the same band over four later 400-period windows.",
        f"- **The 2T zone and omega1**: a frequency is in the paper's 2T zone when {ZONE_RULE}; per a1, a "
        f"scan of {st['n_scan']} frequencies over {st['omega_range'][0]:g}-{st['omega_range'][1]:g}; the "
        "widest run of such points is the zone, and both edges are refined by bisection to "
        f"{st['resolution']:g}. The second reading is the {JUMP_RULE}, refined the same way. eq. (12) "
        "is fitted by least squares (scipy curve_fit) with its two free parameters, the asymptote p/q and "
        "r/q; p and r are quoted with q fixed at the paper's 0.364.",
        "- **Detection rules and uncertainties**: a point is chaotic when lambda > 0. The scatter of one "
        "finite-time exponent is the standard deviation over 6 starts x0 = 0, 1e-4, ..., 5e-4 computed as a "
        f"map point is; the maps' decided accuracy leaves out points within {cmp.settings['margin']:.3g} "
        f"of zero ({_margin_source(cmp.settings)}). A difference is significant when it "
        f"exceeds {SIGNIFICANCE:g} combined standard uncertainties. Trajectories separate when |x_a - x_b| > "
        f"{cmp.settings['separation_tol']:g}, from zero initial conditions; times in forcing periods T.",
        "- **Agreement beyond chance**: a map that calls every point periodic scores the share of periodic "
        "points as its accuracy, so each map's chaotic/periodic classes are also compared by Cohen's kappa "
        "and the Matthews correlation (0 for chance, 1 for perfect agreement), with 90 % intervals from a "
        "moving-block bootstrap (square blocks three correlation lengths of the maps wide, 400 resamples): "
        "neighbouring points of a map are not independent.",
        "",
    ]


def _bootstrap_lines(boot: dict[str, Any] | None, fit: dict[str, Any] | None) -> list[str]:
    """The zone fit's uncertainty from resampling its points, beside curve_fit's."""
    if not boot or not fit:
        return []
    return [
        f"The zone fit's residuals are systematic, so curve_fit's errors understate its uncertainty: "
        f"resampling its {len(fit['points'])} (a1, omega1) points ({boot['resamples']} resamples) gives "
        f"the asymptote ± {boot['asymptote_std']:.4f} (curve_fit ± {fit['asymptote_err']:.4f}), r/q ± "
        f"{boot['half_std']:.2f} (± {fit['half_err']:.2f}), the a1 for 0.01 below the asymptote ± "
        f"{boot['a1_1pct_std']:.0f} (± {fit['a1_1pct_err']:.0f}) and for 0.001 ± {boot['a1_01pct_std']:.0f} "
        f"(± {fit['a1_01pct_err']:.0f}).",
        "",
    ]


def _edge_cause_lines(a1_study: dict[str, Any]) -> list[str]:
    """What opens and closes the 2T zone at each edge, measured on the orbits."""
    causes = a1_study.get("edge_causes") or []
    if not causes:
        return []
    lines = [
        "",
        "What opens and closes the zone, measured on the T-periodic orbit at each edge "
        "(`gearsun.study.zone_edges`): below the lower edge the orbit has one minimum and one maximum per "
        "period, just inside it two of each; the newborn pair (the two extrema closest in x, "
        f"{1e3 * 5e-4:.1f}e-3 in omega inside the zone) sits at x, where the load F_av + F_e omega^2 "
        "cos(omega t) and the contact force (1 + alpha cos(omega t)) f(x) balance, as they must where x' = 0 "
        "and x'' = 0 at once; the log model's force there minus the dead zone's (the smoothing), and the "
        "orbit's largest Floquet multiplier at the edge:",
        "",
        "| a1 | lower edge | extrema below / inside | newborn pair at x | load | contact force | smoothing's "
        "force there | largest multiplier | upper edge | what ends the zone | 2:1 superharmonic |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for c in causes:
        nb = c["newborn"]
        lines.append(
            f"| {c['a1']:g} | {c['lower']:.5f} | {c['extrema_below']} / {c['extrema_inside']} | "
            f"{nb['x']:.4f} | {nb['load']:.5f} | {nb['contact_force']:.5f} | {nb['smoothing']:.1e} | "
            f"{c['largest_multiplier_at_lower']:.3f} | {c['upper']:.5f} | {c['upper_cause']} | "
            f"{c['superharmonic']:.4f} |"
        )
    mus = [c["largest_multiplier_at_lower"] for c in causes]
    folds = [c["a1"] for c in causes if c["upper_cause"].startswith("fold")]
    lines += [
        "",
        "The lower edge is the birth of a pair of extrema on the orbit, in contact (x > 1), where the "
        "orbit comes to rest for an instant under balanced forces: a property of the waveform, not a "
        f"bifurcation (the largest multiplier there is {min(mus):.2f}-{max(mus):.2f}, far from the unit "
        "circle). It rises with a1 as the softened contact's 2:1 superharmonic resonance, 0.5 "
        "sqrt(1 - exp(-a1 F_av)), moves up and its second harmonic weakens at a given omega; the "
        "smoothing's own force at the newborn pair falls from a few percent of the load at small a1 to "
        "1e-8 at 400, so at large a1 the pair is made by the orbit's shape, not by the smoothed force where "
        "it sits. The upper edge, for the smaller a1, is where the pair merges again near that resonance; "
        + (
            f"for a1 = {folds[0]:g}-{folds[-1]:g} it is the fold of the primary resonance (within 0.002 of "
            "the amplitude jump, the same for every a1): the orbit that carries the zone ends there, and the "
            "edge no longer depends on a1"
            if folds
            else "no upper edge here is the primary resonance's fold"
        )
        + "; towards the closing the pair merges again below the jump.",
    ]
    return lines


def _misfit_lines(runs: list[dict[str, Any]] | None) -> list[str]:
    """Where eq. (12)'s form does not follow the measured lower edge."""
    if not runs:
        return []

    def span(r: dict[str, Any]) -> str:
        a, b = r["a1"]
        where = f"at a1 = {a:g}" if a == b else f"over a1 = {a:g}-{b:g}"
        plural = "s" if r["points"] > 1 else ""
        sign = "+" if r["sign"] > 0 else "-"
        return f"{sign} {where} ({r['points']} point{plural}, up to {r['largest']:.4f})"

    text = ", ".join(span(r) for r in runs)
    return [
        f"Where eq. (12)'s form does not fit: the residuals come in runs of one sign, {text}. A form "
        "that fitted would leave residuals changing sign at random; p a1 / (q a1 + r) rises to its "
        "asymptote like 1/a1, while the measured edge rises faster at small a1 (where the superharmonic "
        "resonance moves fastest) and meets the upper edge at the closing, short of any asymptote.",
        "",
    ]


def _d2_lines(fig8: dict[float, Any]) -> list[str]:
    """The dimensions from many points on one radius range, with the differences tested."""
    lines = []
    for w, f8 in fig8.items():
        c = f8.get("common_range")
        if not c:
            continue
        if not lines:
            n = next(iter(c["sets"].values()))["n_points"]
            lines = [
                "",
                f"The same dimensions from {n} points per section, counted at one common set of radii and "
                "fitted over one common scaling window for the three models (the window where every "
                f"model's C(r) is in (1e-4, 0.1) and the worst local-slope spread is least), with 90 % "
                f"intervals from a moving-block bootstrap ({c['blocks']} blocks of consecutive points, "
                f"{c['resamples']} resamples). A difference from the dead zone is tested on its own "
                "bootstrap draws and its own spread over the admissible windows (a window that raises both "
                "values cancels in the difference, so the two fits' dependence is kept, not added in "
                "quadrature):",
                "",
                "| omega | model | D2 | 90 % interval | ± (bootstrap, window) | "
                "difference from the dead zone |",
                "|---|---|---|---|---|---|",
            ]
        for name, v in c["sets"].items():
            d = c["differences"].get(name)
            diff = "-" if d is None else _rel(d) + f", 90 % ({d['ci90'][0]:+.4f}, {d['ci90'][1]:+.4f})"
            lines.append(
                f"| {w:g} | {name} | {v['value']:.4f} | ({v['ci90'][0]:.4f}, {v['ci90'][1]:.4f}) | "
                f"{v['bootstrap_std']:.4f}, {v['window_spread']:.4f} | {diff} |"
            )
    return lines


def _noise_floor_text(cmp: Any) -> list[str]:
    """The paragraph on the noise floor and the tangent method against eq. (11)."""
    floor = cmp.settings.get("noise_floor")
    if not floor:
        return []
    m, ag, d = floor["map"], floor["agreement"], floor["tangent_minus_eq11"]
    return [
        "**Noise floor.** The dead zone's map computed a second time on the same grid by the paper's "
        "two-trajectory algorithm (eq. 11, no early stop) agrees with the first on "
        f"{100 * m['accuracy']:.1f} % of the points (kappa {ag['kappa']:.3f}, MCC {ag['mcc']:.3f}): a "
        "model whose agreement with the dead zone reaches this is as close as the exact model is to its "
        "own recomputation, and a difference below it means nothing. On the "
        f"{d['points']} points both call chaotic, the tangent method minus eq. (11) is {d['mean']:+.4f} ± "
        f"{d['std']:.4f} (median |difference| {d['median_abs']:.4g}, 90 % below {d['p90_abs']:.4g}). Both "
        "follow the same reference trajectory from the same start, so they average the same finite-time "
        "sample: their difference is the methods' own, to be read against the "
        f"{d['expected_std']:.4f} by which two independent samples differ (sqrt 2 x the root mean square "
        "scatter of the chaotic exponents next to the contour). The tangent method is valid for the dead "
        "zone: f is continuous at |x| = 1 (only its slope jumps), so the saltation matrix at a kink is "
        "the identity and the tangent equations need no jump there.",
        "",
    ]


def _report(
    gear: GearPair,
    base: ModelParams,
    cmp: Any,
    study: Any,
    err60: dict[str, Any],
    c60: list[dict[str, Any]],
    bands: dict[str, Any],
    fig8: dict[float, Any],
    seps: dict[str, float],
    probes: dict[str, Any],
    numbers: dict[str, Any],
    res: Resolution,
    quick: bool,
) -> str:
    rows = {r["model"]: r for r in cmp.rows}
    dz = rows[DEADZONE.name]
    zone = study.to_dict()
    zf, jf = zone["zone"], zone["jump"]
    seconds = numbers["seconds"]
    lines = [
        '# gearsun: reproduction of "Modelling of the gear backlash"',
        "",
        f"Made by `gearsun reproduce{' --quick' if quick else ''}` in {seconds:.0f} s"
        f"{_kept_text(numbers)} on "
        f"{platform.node() or 'this machine'} ({platform.machine()}, Python {platform.python_version()}), "
        f"{time.strftime('%Y-%m-%d %H:%M %Z')}. Every number is ours unless the column says paper.",
        "",
        *_methods(cmp, study, res, numbers),
        "## Parameters (Table 2, section 2.1)",
        "",
        "| quantity | gearsun | paper |",
        "|---|---|---|",
        f"| h | {base.h:.6f} | (0.089843, from its formulas) |",
        f"| alpha | {base.alpha:.6f} | (0.065010) |",
        f"| F_av | {base.f_av:.6f} | (0.024985) |",
        f"| F_e | {base.f_e:g} | 0.1 |",
        f"| omega at the rated speed | {gear.omega_operating:.4f} | - |",
        "",
        "## Fig. 2: the backlash characteristics",
        "",
        "![Fig. 2](figures/fig2.png)",
        "",
        "*f(x) of the dead zone (red) against (a) the cubic, (b) the modified cubic, (c) the log model with "
        "a1 = 10 (navy).*",
        "",
        "## Fig. 3: Lyapunov maps and the comparison of the models",
        "",
        "![Fig. 3](figures/fig3.png)",
        "",
        "*Largest exponent over (omega, F_e) from zero initial conditions, one colour scale, the zero "
        "contour "
        "in black: (a) dead zone, (b) cubic, (c) modified cubic, (d) log a1 = 60, (e) log a1 = 685. "
        "Exponents by the tangent method with early stop and ERK for the approximations (Methods), not the "
        "paper's two-trajectory eq. (11); the same exponents on periodic points, within the scatter below on "
        "chaotic ones.*",
        "",
        cmp.table(),
        "",
        *_noise_floor_text(cmp),
        "The scatter of one map point's exponent (6 starts, computed as the maps compute a point):",
        "",
        "| model | lambda at omega = 1.05 | lambda at omega = 1.4 |",
        "|---|---|---|",
    ]
    for name, r in rows.items():
        lam = r["lambda"]
        cells = [f"{lam[k]['mean']:.4f} ± {lam[k]['std']:.4f}" for k in ("1.05", "1.4")]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    up_zero, up_other = _probe_text(probes["upper_zone_edge"])
    third_zero, third_other = _probe_text(probes["third_zone"])
    starts = ", ".join(f"{v:g}" for v in PROBE_STARTS[1:])
    lines += [
        "",
        "| quantity | gearsun | paper |",
        "|---|---|---|",
        f"| chaotic zones at F_e = 0.1, dead zone, from the map | {zones_text(dz['zones_map'])} | "
        f"{zones_text(PAPER_ZONES['map'])} |",
        f"| same, from the bifurcation diagram (NPSI > {cmp.settings['npsi_chaos']}) | "
        f"{zones_text(dz['zones_bifurcation'])} | {zones_text(PAPER_ZONES['bifurcation'])} |",
        "",
        "Where the zones differ, probed with the dead zone at F_e = 0.1 from zero initial conditions and "
        "from "
        f"x0 = {starts} (v0 = 0): over omega = 1.50-1.66 (step 0.02) it is chaotic from zero at {up_zero}, "
        "and "
        f"chaotic only from another start at {up_other}; over 0.74-0.82 chaotic from zero at {third_zero}, "
        f"and only from another start at {third_other}.",
        "",
        "## Fig. 4: bifurcation and NPSI diagrams (F_e = 0.1)",
        "",
        "![Fig. 4](figures/fig4.png)",
        "",
        "*Steady-state maxima (navy) and minima (red) of x, NPSI below (ticks 1, 2, 4, 8; irregular motion "
        "at "
        "the top): (a) dead zone, (b) log a1 = 60, (c) log a1 = 685.*",
        "",
        "## Fig. 5: omega = 1.05",
        "",
        "![Fig. 5](figures/fig5.png)",
        "",
        "*(a) Time histories over 20 periods after 200, (b) amplitude spectra over 350 periods, (c) Poincaré "
        f"sections with their correlation dimensions: {plots.color_caption([DEADZONE, LOG60])}.*",
        "",
        "| quantity | gearsun | paper |",
        "|---|---|---|",
        f"| correlation dimension, dead zone | {_pm(c60[0])} | - |",
        f"| correlation dimension, log a1 = 60 | {_pm(c60[1])} | - |",
        f"| relative difference of the dimension, log a1 = 60 | {_rel(err60)} | about 3.5 % |",
        "",
        "## Fig. 6: wavelet spectrograms at omega = 1.05",
        "",
        "![Fig. 6](figures/fig6.png)",
        "",
        "*Wavelet power over time and frequency (units of omega), one colour scale for all panels: (a) "
        "dead zone, (b) log a1 = 60, (c) log a1 = 370, (d) log a1 = 685. Dashed, and shaded outside: the "
        "cone of influence, within one period of a frequency from the window's ends, where the wavelet "
        "reaches past the data (left out of the band below).*",
        "",
        "| model | band of the harmonics (units of omega) | over four later windows (mean ± std) | "
        "all power >= 10 % of the peak | paper |",
        "|---|---|---|---|---|",
    ]
    paper_bands = {
        DEADZONE.name: "(0.082, 0.657)",
        LOG60.name: "(0.167, 0.669)",
        LOG685.name: "(0.084, 0.669)",
    }
    for name, b in bands.items():
        h, t, sc = b["harmonic"], b["ten_percent"], b["scatter"]
        spread = f"({sc['lower']:.3f} ± {sc['lower_std']:.3f}, {sc['upper']:.3f} ± {sc['upper_std']:.3f})"
        lines.append(
            f"| {name} | ({h[0]:.3f}, {h[1]:.3f}) | {spread} | ({t[0]:.3f}, {t[1]:.3f}) | "
            f"{paper_bands.get(name, '-')} |"
        )
    lines += [
        "",
        "The 10 %-of-peak band runs from the bottom of the frequency grid to past the forcing line for every "
        "model (the chaotic response is broadband), so it cannot tell the models apart; the band of the "
        "harmonics (Methods) can. Its ends are read from one 400-period window of a chaotic motion, itself a "
        "finite-time sample; the next column gives them over four later windows. The forcing lines are "
        "left out by their own measured leakage, so the band can reach up to the line (a fixed exclusion of "
        "twice the wavelet's bandwidth would have capped it at 0.63 omega, below the paper's 0.657).",
        "",
        "## Fig. 7: bifurcation diagrams over omega for a1 = 60, 420, 685, 6980",
        "",
        "![Fig. 7](figures/fig7.png)",
        "",
        "*Maxima (navy) and minima (red) of x with NPSI below, log model: (a) a1 = 60, (b) a1 = 420, (c) "
        "a1 = 685, (d) a1 = 6980; (e) the exact dead zone, the reference the panels tend to.*",
        "",
        "## Section 3.3: the 2T zone, omega1 and eq. (12)",
        "",
        "![the 2T zone](figures/zone-2T.png)",
        "",
        f"*What the paper calls 2T-periodic: (a) x over four forcing periods at omega = {ZONE_OMEGA:g} after "
        "300, (b) the phase portraits with the stroboscopic points (circles) and the minima on x' = 0 "
        "(crosses), (c) NPSI and (d) the stroboscopic period over omega: "
        f"{plots.color_caption([DEADZONE, LOG60])}.*",
        "",
        "In the zone the log model's motion is T-periodic (one stroboscopic point, period 1) with two "
        "distinct "
        "minima per period, a loop in the phase portrait: NPSI = 2. It is not a period doubling of the "
        "stroboscopic map, which is why a search for period 2 finds nothing; it is what the paper's NPSI "
        "diagrams show as 2 and its text calls 2T-periodic. The dead zone has NPSI = 1 over the whole scan.",
        "",
        "| a1 | 2T zone: lower edge | upper edge | 2:1 superharmonic 0.5 sqrt(1 - exp(-a1 F_av)) | "
        "all runs on the scan | amplitude jump |",
        "|---|---|---|---|---|---|",
    ]
    f_av = base.f_av
    for p in zone["omega1_points"]:
        runs = ", ".join(f"({a:.3f}, {b:.3f})" for a, b in p["zone_pieces"]) or "none"
        lo_e = _fmt(p["zone_lower"], 5) if p["has_zone"] else "-"
        hi_e = _fmt(p["zone_upper"], 5) if p["has_zone"] else "-"
        sup = float(superharmonic_resonance(p["a1"], f_av))
        lines.append(f"| {p['a1']:g} | {lo_e} | {hi_e} | {sup:.5f} | {runs} | {p['jump']:.5f} |")
    lines += [
        "",
        *_edge_cause_lines(numbers["a1_study"]),
    ]
    dist = zone["settings"]["edge_rms_to_paper_eq12"]
    edge = zone["zone_edge"]
    other = "upper" if edge == "lower" else "lower"
    closes = zone["zone_closes"]
    if closes:
        closing = (
            f"disappears at a1 = {closes['a1']:.1f} (bisection between {closes['bracket'][0]:.1f} and "
            f"{closes['bracket'][1]:.1f}; a zone narrower than {closes['omega_step']:.1e} in omega is not "
            'seen), against the paper\'s "around 450" (and 420, where it sees it vanish from 0.4-0.5).'
        )
    else:
        closing = "does not close within the scanned a1."
    lines += [
        "",
        f"The {edge} edge is the paper's omega1, chosen for what happens there: the paper defines omega1 "
        "where the 2T solution begins along its diagrams, and the lower edge is the only one that moves "
        "with a1 over the whole range (the upper edge is the primary resonance's fold, the same for every "
        "a1, where that fold comes first). Its distance from the paper's curve is a check, not the rule "
        f"(RMS {dist[edge]:.4f} from eq. (12), against {dist[other]:.4f} for the {other} edge). The zone "
        f"{closing}",
        "",
        "![omega1 fit](figures/omega1-fit.png)",
        "",
        "*omega1 against a1 (log axis) by each reading with its fit of eq. (12) (solid over the fitted "
        "a1, dashed where extrapolated), the paper's eq. (12) dotted, the a1 where the zone closes "
        "dash-dotted; residuals below.*",
        "",
        "| quantity | 2T zone (the paper's reading) | amplitude jump | paper |",
        "|---|---|---|---|",
    ]

    def both(key: str, fmt: str, err: str | None = None) -> str:
        out = []
        for f in (zf, jf):
            if f is None:
                out.append("-")
            elif err is None:
                out.append(format(f[key], fmt))
            else:
                out.append(f"{format(f[key], fmt)} ± {format(f[err], fmt)}")
        return " | ".join(out)

    lines += [
        f"| p (q fixed at 0.364) | {both('p', '.4f', 'p_err')} | {PAPER_EQ12['p']} |",
        f"| r | {both('r', '.3f', 'r_err')} | {PAPER_EQ12['r']} |",
        f"| asymptote p/q | {both('asymptote', '.4f', 'asymptote_err')} | {PAPER_EQ12['asymptote']} |",
        f"| a1 for omega1 0.01 below the asymptote (the paper's 1 %) | "
        f"{both('a1_1pct', '.0f', 'a1_1pct_err')} | {PAPER_EQ12['a1_1pct']:.0f} |",
        f"| a1 for omega1 0.001 below the asymptote (the paper's 0.1 %) | "
        f"{both('a1_01pct', '.0f', 'a1_01pct_err')} | {PAPER_EQ12['a1_01pct']:.0f} |",
        f"| a1 for omega1 1 % below the asymptote (relative, a second reading) | "
        f"{both('a1_1pct_relative', '.0f', 'a1_1pct_relative_err')} | - |",
        f"| a1 for omega1 0.1 % below the asymptote (relative) | "
        f"{both('a1_01pct_relative', '.0f', 'a1_01pct_relative_err')} | - |",
        f"| RMS residual | {both('rms_residual', '.4f')} | - |",
        f"| largest residual | {both('max_residual', '.4f')} | - |",
        f"| points fitted | {len(zf['points']) if zf else 0} | {len(jf['points'])} | - |",
        f"| dead zone's amplitude jump | - | {numbers['deadzone_omega1']['jump']:.5f} | 0.467 (asymptote) |",
        "",
        *_bootstrap_lines(numbers["a1_study"].get("zone_bootstrap"), zf),
        *_misfit_lines(numbers["a1_study"].get("eq12_misfit")),
        'The paper\'s "1 %" and "0.1 %" are distances of 0.01 and 0.001 in omega below the '
        f"asymptote 0.467: its own eq. (12) lies {zone['paper_eq12_distance_at_685']:.4f} below it at "
        f"a1 = 685 and {zone['paper_eq12_distance_at_6980']:.5f} at 6980, and reaches 0.01 and 0.001 at "
        f"a1 = {zone['paper_eq12_a1_1pct']:.1f} and {zone['paper_eq12_a1_01pct']:.0f}: the paper's 685 "
        "and 6980, consistent with its eq. (12). The rows above compute the same criterion from each of "
        "our fits (uncertainties from the fit's full covariance, first order), and the relative reading "
        "(1 % and 0.1 % of the asymptote) beside it. "
        + (
            f"Both a1 lie beyond the a1 at which the zone closes ({closes['a1']:.0f}): there is no "
            "omega1 to measure there, and the criterion extrapolates the fitted eq. (12) past its data."
            if closes
            else ""
        ),
        "",
        "## Fig. 8: Poincaré sections and correlation dimensions",
        "",
        "![Fig. 8](figures/fig8.png)",
        "",
        "*Poincaré sections side by side, each with its correlation dimension as the table gives it: "
        "(a-c) omega = 1.05 and (d-f) omega = 1.4, "
        f"{plots.color_caption([DEADZONE, LOG685, LOG6980])}.*",
        "",
        "| omega | dead zone D2 | log a1 = 685 D2 | log a1 = 6980 D2 | difference 685 | difference 6980 | "
        "paper |",
        "|---|---|---|---|---|---|---|",
    ]
    paper_dims = {1.05: "0.4 % (685), 0.08 % (6980, D2 = 1.237)", 1.4: "0.9 % (685)"}
    for w, f8 in fig8.items():
        lines.append(
            f"| {w:g} | {_pm(f8[DEADZONE.name])} | {_pm(f8[LOG685.name])} | {_pm(f8[LOG6980.name])} | "
            f"{_rel(f8['vs_685'])} | {_rel(f8['vs_6980'])} | {paper_dims[w]} |"
        )
    lines += [
        *_d2_lines(fig8),
        "",
        "The Kaplan-Yorke dimension 1 + lambda1 / |lambda2| of each section, from the exponent spectrum "
        "(tangent method, mean ± standard deviation over six starts x0 = 0, 1e-4, ..., 5e-4):",
        "",
        "| omega | dead zone D_KY | log a1 = 685 D_KY | log a1 = 6980 D_KY |",
        "|---|---|---|---|",
    ]
    for w, f8 in fig8.items():
        ky = f8["kaplan_yorke"]
        cells = [f"{ky[m.name]['value']:.4f} ± {ky[m.name]['std']:.4f}" for m in (DEADZONE, LOG685, LOG6980)]
        lines.append(f"| {w:g} | " + " | ".join(cells) + " |")
    lines += [
        "",
        "The sliced Wasserstein distance between each section's points and the dead zone's (200 "
        "directions, in units of x and x'), and its floor: the dead zone's section from another start "
        "(x0 = 1e-4), another sample of the same attractor:",
        "",
        "| omega | log a1 = 685 | log a1 = 6980 | dead zone, another start (floor) |",
        "|---|---|---|---|",
    ]
    for w, f8 in fig8.items():
        sw = f8["sliced_wasserstein"]
        lines.append(f"| {w:g} | {sw['685']:.4f} | {sw['6980']:.4f} | {sw['deadzone_again']:.4f} |")
    counts = [b["n"] for b in fig8[1.05][DEADZONE.name]["by_points"]]
    lines += [
        "",
        "Convergence of each dimension in the number of Poincaré points:",
        "",
        "| omega | model | " + " | ".join(f"N = {n}" for n in counts) + " |",
        "|---|---|" + "---|" * len(counts),
    ]
    for w, f8 in fig8.items():
        for m in (DEADZONE, LOG685, LOG6980):
            cells = [_fmt(b["value"], 4) for b in f8[m.name]["by_points"]]
            lines.append(f"| {w:g} | {m.name} | " + " | ".join(cells) + " |")
    lines += [
        "",
        "## Fig. 9: time histories from zero initial conditions",
        "",
        "![Fig. 9](figures/fig9.png)",
        "",
        f"*x over the first {FIG9_PERIODS} forcing periods from zero initial conditions (left), the dead "
        "zone (red, thin, on top) against the log model (navy), and log |x_a - x_b| (right), whose "
        "straight rise is the exponential growth of their difference, with the time at which they "
        "separate by 0.05 dotted. Rows: log a1 = 685 at omega = 1.05 (a, b), 1.4 (c, d), 0.7 (e, f); "
        "a1 = 6980 at 1.05 (g, h), 1.4 (i, j), 0.7 (k, l).*",
        "",
        "| pair, omega | separation time (forcing periods) |",
        "|---|---|",
        *[f"| log a1 = {k} | {_fmt(v, 3)} |" for k, v in seps.items()],
        "",
        *_folds_section(numbers["folds"]),
        *_attractors_section(numbers["attractors"], res),
        *_curves_section(numbers["curves"]),
        *real_gear_section(numbers["real_gear"]),
        *_differences(rows, err60, fig8, bands, probes, res),
        *_work_precision_text(numbers["work_precision"], res),
    ]
    return "\n".join(lines) + "\n"


def _work_precision_text(wp: dict[str, Any], res: Resolution) -> list[str]:
    """The work-precision diagram and the paper's cost ratio with one integrator for both."""
    r = wp["one_integrator"]
    return [
        "- **Work-precision** (like for like): over "
        f"{res.work_precision_points} random map points per model, at rtol {r['rtol']:g}, the dead zone "
        "integrated throughout by CVODE costs "
        f"{r['integrate_over_log685']:.1f} times log a1 = 685 integrated throughout by ARKODE per point "
        "(one general-purpose integrator for each, as the paper had), against the paper's "
        f"{r['paper']:.1f}; by its closed forms and contact basis "
        f"{r['basis_over_log685']:.2f} times log a1 = 685 by its default (the dead zone's closed forms "
        "outside its bands). Each cell: CPU time per point, median error of the exponent on "
        "the periodic points against rtol 1e-13:",
        "",
        wp["table"],
        "",
        "![work-precision](figures/work-precision.png)",
        "",
        "*Median error of the largest exponent on periodic points against CPU time per point, rtol 1e-6 "
        "... 1e-12 from left to right, every model and every path of the dead zone.*",
    ]


def _attractors_section(rows: list[dict[str, Any]], res: Resolution) -> list[str]:
    """Beyond the paper: the attractors of each model over a grid of initial states."""
    return [
        "## Beyond the paper: attractors by initial state",
        "",
        "From zero initial conditions a model can land on another attractor because its basins moved, not "
        "because its attractors differ. In the dead zone's bistable band (between its folds at omega = "
        f"0.4636 and 0.5317, F_e = 0.1), every model from a {res.attractor_grid} x {res.attractor_grid} grid "
        "of initial states over x0 in [-2, 2], x0' in [-0.6, 0.6]: each attractor with its basin fraction "
        "and exponent, and the dead zone's attractor of the same period nearest to it (the distance between "
        "their stroboscopic points, and that attractor's basin fraction):",
        "",
        *attractor_table(rows),
        "",
    ]


def _curves_step(
    base: ModelParams,
    cmp: Any,
    res: Resolution,
    out: Path,
    figs: Path,
    store: Path,
    progress: bool,
    workers: int | str | None,
) -> dict[str, Any]:
    """The dead zone's curves over the Fig. 3 window against its map, and
    every model's curves in ``res.shift_window`` against the dead zone's."""
    common = {"base": base, "kinds": res.curve_kinds, "workers": workers, "progress": False}
    models = [DEADZONE, Backlash.cubic(), Backlash.modcubic(), LOG60, LOG685, LOG6980]

    def curve_set(m: Backlash, window: Any, rows: Any, where: str) -> Callable[..., CurveSet]:
        return partial(bifurcation_curves, m, window=window, rows=rows, store=store / where, **common)

    # Seven sets at once: each continues its curves in waves and waits for a
    # wave's slowest curve, a core's idle time when they run one by one.
    over_map, *computed = run_concurrently(
        [
            curve_set(DEADZONE, res.curves_window, res.curve_rows, "curves-deadzone"),
            *(curve_set(m, res.shift_window, res.shift_rows, f"shift-{m.slug}") for m in models),
        ],
        workers=workers,
        progress=progress,
        desc="curves: sets",
    )
    over_map.save(out / "curves-deadzone.json")
    dz_map = cmp.maps[DEADZONE.name]
    explained = explain_map(over_map, dz_map, row=0.1, margin=cmp.settings["margin"])
    sets = {m.name: cs for m, cs in zip(models, computed, strict=True)}
    reference = sets.pop(DEADZONE.name)
    family = {m.name: float(m.a1) for m in (LOG60, LOG685, LOG6980)}
    shift = curve_shift(reference, sets, family)
    paper_figures.curves_figure(over_map, dz_map, reference, sets, shift, figs / "curves.png")
    return {
        "over_map": over_map.summary() | {"codim2": over_map.codim2, "failures": over_map.failures},
        "rows": list(res.curve_rows),
        "explained": explained,
        "shift_window": [list(w) for w in res.shift_window],
        "shift_rows": list(res.shift_rows),
        "reference": {"curves": len(reference.curves), "failures": reference.failures},
        "shift": shift,
        "failures": {name: cs.failures for name, cs in sets.items() if cs.failures},
    }


def _curves_section(c: dict[str, Any]) -> list[str]:
    """Beyond the paper: the bifurcation curves over Fig. 3a and their shift by each smoothing."""
    from collections import Counter

    om = c["over_map"]
    ex = c["explained"]
    share, by_period = ex["contour_share"], ex["contour_share_by_period"]
    kinds = Counter((k["kind"], k["period"]) for k in om["curves"])
    points = Counter(p["kind"] for p in om["codim2"])
    (w0, w1), (f0, f1) = c["shift_window"]
    lines = [
        "## Beyond the paper: bifurcation curves in two parameters",
        "",
        "![curves](figures/curves.png)",
        "",
        "*(a) The dead zone's Lyapunov map (Fig. 3a) with its bifurcation curves (`gearsun curves`): "
        "folds black, period doublings green (thinner for higher periods), grazings dashed purple "
        "(the orbit touches |x| = 1 with x' = 0); codimension-two points marked. (b) Every model's curves "
        f"in {w0:g} <= omega <= {w1:g}, {f0:g} <= F_e <= {f1:g}, over the dead zone's (grey). (c) The median "
        "distance of the log model's curves from the dead zone's, by kind, against a1.*",
        "",
        "Seeded from one-parameter continuations along F_e = "
        + ", ".join(f"{r:g}" for r in c["rows"])
        + f" (from both ends of the omega range): {len(om['curves'])} curves over the Fig. 3 window ("
        + ", ".join(f"{k} of period {p}: {n}" for (k, p), n in sorted(kinds.items()))
        + f") and {len(om['codim2'])} codimension-two points ("
        + (", ".join(f"{n} {k}" for k, n in sorted(points.items())) or "none")
        + ")"
        + (f"; {len(om['failures'])} seeds failed" if om["failures"] else "")
        + ".",
        "",
        (
            f"**The map's boundaries.** {100 * share['any']:.1f} % of the map's "
            f"{int(share['contour_points'])} lambda = 0 contour samples in the window lie within "
            f"{100 * ex['distance']:g} % of the window of a computed curve (period doubling "
            f"{100 * share['period-doubling']:.1f} %, grazing {100 * share['grazing']:.1f} %, fold "
            f"{100 * share['fold']:.1f} %; a sample may lie near several). By kind and period:"
            if share["contour_points"]
            else "**The map's boundaries.** The map has no lambda = 0 contour samples in the window."
        ),
        "",
        "| curve | share of the zero contour within reach |",
        "|---|---|",
        *[f"| {k} | {100 * v:.1f} % |" for k, v in by_period.items() if k not in ("contour_points", "any")],
        "",
        f"Along the paper's row F_e = {ex['row']:.4g}, each edge of a chaotic zone (lambda > the map's "
        f"margin) and the curve crossing that row nearest to it; {ex['edges_explained']} of "
        f"{len(ex['edges'])} edges have one within half a map step ({0.5 * ex['map_step']:.4f}) plus "
        f"{100 * ex['distance']:g} % of the window:",
        "",
        "| edge (omega) | zone | nearest curve | crossing at | gap |",
        "|---|---|---|---|---|",
        *[
            f"| {e['omega']:.4f} | {'starts' if e['starts'] else 'ends'} | {e['curve'] or 'none'} | "
            f"{_fmt(e['at'], 5)} | {_fmt(e['gap'], 2)} |"
            for e in ex["edges"]
        ],
        "",
        f"**The smoothing's displacement.** In the window of panel (b), the dead zone has "
        f"{c['reference']['curves']} curves; for each, the nearest curve of the same kind and period of "
        "every model (one to one, nearest pairs first, none farther than 0.05: farther is another curve, "
        "not a displaced one) and their Hausdorff distance in (omega, F_e) over the stretch both cover; "
        "by kind, the curves matched and the median and largest distance:",
        "",
        "| model | curves | " + " | ".join(f"{k}: matched, median, max" for k in KINDS) + " |",
        "|---|---|" + "---|" * len(KINDS),
    ]
    for name, m in c["shift"]["models"].items():
        cells = []
        for k in KINDS:
            b = m["by_kind"].get(k)
            if not b:
                cells.append("-")
            elif not b["matched"]:
                cells.append(f"0/{b['curves']}, none matched")
            else:
                cells.append(f"{b['matched']}/{b['curves']}, {_fmt(b['median'], 2)}, {_fmt(b['max'], 2)}")
        lines.append(f"| {name} | {m['curves']} | " + " | ".join(cells) + " |")
    lines.append("")
    for kind, sc in c["shift"].get("scaling", {}).items():
        p, q = sc["exponent_of_median"], sc["exponent_per_curve"]
        if p is None or q is None:
            lines.append(f"- {kind} curves: too few matched for every a1 to fit a power law.")
            continue
        lo, hi = sc["exponent_range"]
        lines.append(
            f"- {kind} curves, the {sc['curves']} that every log model matched: median distance "
            + ", ".join(f"{d:.2g}" for d in sc["median_distance"])
            + f" at a1 = {', '.join(f'{a:g}' for a in sc['a1'])}, falling as a1^{p:.2f}; fitted curve by "
            f"curve, the exponent's median is {q:.2f} (from {lo:.2f} to {hi:.2f})."
        )
    lines += ["", *(f"Failed seeds of {n}: {len(f)}." for n, f in c["failures"].items()), ""]
    return lines


def _folds_section(f: dict[str, Any]) -> list[str]:
    """Beyond the paper: the folds of the period-1 branch of every model."""
    dz = f["deadzone"]
    up, down = f["sweep_jumps"]["up"], f["sweep_jumps"]["down"]
    lines = [
        "## Beyond the paper: periodic orbits by continuation",
        "",
        "![continuation](figures/continuation.png)",
        "",
        "*(a) The dead zone's periodic orbits at F_e = 0.1 by shooting and pseudo-arclength continuation "
        "(`gearsun continuation`): max x of the period-1 branch (navy) and of the period-2 branches born at "
        "its period doublings (green), stable solid, unstable dashed; folds (circles), period doublings "
        "(diamonds) and grazings (triangles, where the orbit touches |x| = 1 with x' = 0) located; under "
        "them the brute-force maxima from rest (grey) and the sweep up and down (triangles). (b) The "
        "largest distance between the log model's folds and the dead zone's, against a1.*",
        "",
        f"The dead zone's branch folds at omega = {', '.join(f'{v:.6f}' for v in dz)}; the sweep up and down "
        f"(31 values, step 0.005) jumps at {', '.join(f'{v:.4f}' for v in up)} up and "
        f"{', '.join(f'{v:.4f}' for v in down)} down: the folds are where the sweep's attractors end, and "
        "the unstable branch between them is the orbit that separates the two attractors.",
        "",
        "| model | folds (omega) | largest distance to the dead zone's |",
        "|---|---|---|",
        f"| dead zone | {', '.join(f'{v:.6f}' for v in dz)} | - |",
        *[
            f"| log a1 = {r['a1']:g} | {', '.join(f'{v:.6f}' for v in r['folds']) or 'none'} | "
            f"{_fmt(r['distance'], 3)} |"
            for r in f["log"]
        ],
        "",
        f"The distance falls as a1^-{f['order']:.2f} (least squares over the a1 in the table): at "
        "a1 = 685 the log model places the hysteresis loop's ends within "
        f"{_fmt(next((r['distance'] for r in f['log'] if r['a1'] == 685.0), float('nan')), 2)} "
        "in omega of the exact model's.",
        "",
    ]
    return lines


def _zone_cause(dz: dict[str, Any], up_zero: str, up_other: str, third_zero: str, third_other: str) -> str:
    """The chaotic-zone sentence, worded by what the probes found."""
    text = (
        f"- **Chaotic zones**: our dead zone's last zone on the map's row F_e = 0.1 is "
        f"{zones_text(dz['zones_map'][-1:])}, the paper's ends at 1.6-1.645. "
        "Over 1.50-1.66 it is chaotic from "
        f"zero initial conditions at {up_zero}"
    )
    if up_other != "none":
        text += (
            f" and chaotic only from another start at {up_other}: a chaotic attractor coexists with the "
            "periodic one there, so the zone's end depends on the attractor a computation falls into."
        )
    else:
        text += (
            ", and no other start is chaotic where zero initial conditions are not: the earlier end is not "
            "an effect of the initial state (the tests of every other candidate cause follow)."
        )
    if third_zero != "none" or third_other != "none":
        text += (
            f" Near 0.74-0.82 the motion is chaotic from zero at {third_zero} (from another start only at "
            f"{third_other}): a third, narrow zone, which a coarse grid steps over."
        )
    else:
        text += (
            " No start is chaotic over 0.74-0.82 on this row: the narrow zone seen there on finer maps lies "
            "at other F_e."
        )
    return text


def _common_range_sentence(fig8: dict[float, Any]) -> str:
    """The log a1 = 685 difference from the many-point, common-range dimensions."""
    parts, sigmas, n = [], [], 0
    for w, f8 in fig8.items():
        c = f8.get("common_range")
        if c and LOG685.name in c["differences"]:
            d = c["differences"][LOG685.name]
            parts.append(f"{_rel(d)} at {w:g}")
            sigmas.append(100 * SIGNIFICANCE * d["relative_sigma"])
            n = c["sets"][LOG685.name]["n_points"]
    if not parts:
        return ""
    return (
        f"From {n} points per section on one common radius range (Fig. 8's second table) the difference "
        "is " + " and ".join(parts) + f": a difference below about {min(sigmas):.1f}-{max(sigmas):.1f} % "
        "is not resolved even so. "
    )


def _edge(v: float | None) -> str:
    return "none" if v is None else f"{v:.2f}"


def _zone_tests_text(probes: dict[str, Any]) -> list[str]:
    """Each chaotic zone's edge under every candidate cause, and what explains it."""
    tests = probes.get("zone_tests")
    if not tests:
        return []
    out = []
    paper = {"second_zone_start": "1.2-1.25", "zone_end": "1.6-1.645"}
    label = {"second_zone_start": "the second zone's start", "zone_end": "the last zone's end"}
    for key in ("second_zone_start", "zone_end"):
        t = tests.get(key)
        if not t:
            continue
        trans = ", ".join(f"{_edge(v['edge'])} after {n} periods" for n, v in t["transient"].items())
        sens = ", ".join(f"{k}: {_edge(v)}" for k, v in t["parameters"].items())
        out.append(
            f"- **{label[key].capitalize()}** (F_e = 0.1, step {t['omega'][1] - t['omega'][0]:.2f}; the "
            f"paper's {paper[key]}): from zero initial conditions {trans}; over {_t_grid(tests)} initial "
            f"states (x0 in [-2, 2], x0' in [-0.6, 0.6]) the zone where any is chaotic has its edge at "
            f"{_edge(t['initial_states']['edge_any'])}; with h and F_av changed by 10 %: {sens}."
        )
    windows = probes.get("npsi2_after_zone") or []
    if windows:
        a, b = windows[0]
        out.append(
            f"  After the zone the dead zone's diagram has NPSI = 2 over {a:.3f}-{b:.3f} (the bifurcation "
            "diagram at F_e = 0.1), a periodic window: the paper's bifurcation-diagram edge 1.645 lies "
            "inside it, so a reading that counted the window as irregular would end the zone near its far "
            "end, and one that did not near its start."
        )
    end = tests.get("zone_end", {})
    moved = [v for v in end.get("parameters", {}).values() if v is not None]
    if moved:
        out.append(
            "  Neither the transient length nor the initial state moves either edge by more than one step, "
            f"and 10 % in h or F_av moves the end only to {min(moved):.2f}-{max(moved):.2f}: none of the "
            "tested causes brings the end to the paper's 1.6, and the difference stays unexplained by them; "
            "the paper's map is from zero initial conditions too, so it is not the initial state."
        )
    return out


def _t_grid(tests: dict[str, Any]) -> str:
    g = tests.get("grid", 0)
    return f"{g} x {g}"


def _separation_text(sep: dict[str, Any] | None) -> list[str]:
    """Separation times against the tolerance and the a1^-2 scaling."""
    if not sep:
        return []
    cells = []
    for row in sep["points"]:
        w = row["omega"]
        times = "; ".join(
            f"rtol {r:g}: {_fmt(row[f'{r:g}']['685'], 3)} and {_fmt(row[f'{r:g}']['6980'], 3)} "
            f"(horizon {_fmt(row[f'{r:g}']['horizon'], 3)})"
            for r in sep["rtols"]
        )
        gap = row[f"{sep['rtols'][-1]:g}"]["6980"] - row[f"{sep['rtols'][-1]:g}"]["685"]
        pred = row.get("predicted_gap")
        cells.append(
            f"at omega = {w:g}, {times}; the gap {gap:.1f} periods against {_fmt(pred, 3)} predicted"
        )
    return [
        "- **Separation times** (log a1 = 685 and 6980 from the dead zone, forcing periods, both computed "
        "at each rtol; horizon: the dead zone at that rtol against itself at 1e-13, the time the "
        "tolerance alone would take to separate them): " + "; ".join(cells) + ". The times do not move with "
        "the tolerance and lie well inside its horizon, so they measure the model error, not the "
        "integration. A model error of order a1^-2 grown at the dead zone's exponent separates after "
        "ln(0.05 / delta) / lambda, so a1 = 6980 should take 2 ln(6980 / 685) / (lambda T) periods longer "
        "than 685: the predicted gap beside the measured one."
    ]


def _mathieu_text(m: dict[str, Any] | None) -> list[str]:
    """The block of raised exponents near omega = 2 at small F_e."""
    if not m:
        return []
    lo, hi = m["tongue"]
    text = (
        f"- **The block at omega > 1.955, F_e < 0.02 of Fig. 3**: with the teeth in contact the dead zone "
        "is linear, the damped Mathieu equation x'' + 2h x' + (1 + alpha cos omega t) x = 0 about the static "
        "deflection. Outside its principal parametric resonance tongue the multipliers are a complex pair "
        f"and lambda = -h = {-m['h']:.4f} exactly; inside, over omega = {lo:.4f}-{hi:.4f} (scipy, the "
        f"fundamental matrix over a period), they are real and lambda rises to {m['lambda_at_2']:.4f} at "
        f"omega = 2, still negative, since alpha = {m['alpha']:.4f} is below the "
        f"{m['instability_alpha']:.3f} (4h) that instability needs. The block ends in F_e where the "
        "contact orbit first touches |x| = 1: "
        f"F_e = {m['grazing_f_e']:.4f} at omega = {m['grazing_omega']:.3f} (bisection on the dead zone's "
        "orbit), above which the teeth separate and the linear picture no longer holds."
    )
    mp = m.get("map")
    if mp and mp["points"]:
        text += (
            f" On our map, the {mp['points']} points at omega 1.8-2.2 with F_e up to {mp['f_e_max']:.4f} "
            "(teeth in contact) have the Mathieu exponent of their omega to "
            f"{mp['largest_difference']:.1e}"
        )
        if mp["omega_raised"]:
            a, b = mp["omega_raised"]
            text += (
                f", and rise above -h by more than 0.001 over omega = {a:.4f}-{b:.4f} (grid step "
                f"{mp['omega_step']:.4f}): the block is the tongue, cut off at the grazing F_e."
            )
        else:
            text += "; the grid has no point inside the tongue."
    return [text]


def _differences(
    rows: dict[str, Any],
    err60: dict[str, Any],
    fig8: dict[float, Any],
    bands: dict[str, Any],
    probes: dict[str, Any],
    res: Resolution,
) -> list[str]:
    """One sentence of cause per disagreement with the paper, measured where it can be."""
    dz, log = rows[DEADZONE.name], rows[LOG685.name]
    cost = probes["paper_algorithm"]
    ratio_ours = log["cpu_seconds"] / dz["cpu_seconds"]
    pa_dz, pa_log = cost[DEADZONE.name], cost[LOG685.name]
    d105, d14 = fig8[1.05]["vs_685"], fig8[1.4]["vs_685"]
    h_dz, h_60 = bands[DEADZONE.name]["harmonic"], bands[LOG60.name]["harmonic"]
    up_zero, up_other = _probe_text(probes["upper_zone_edge"])
    third_zero, third_other = _probe_text(probes["third_zone"])
    return [
        "## Where we differ from the paper, and why",
        "",
        _zone_cause(dz, up_zero, up_other, third_zero, third_other),
        *_zone_tests_text(probes),
        *_separation_text(probes.get("separation")),
        *_mathieu_text(probes.get("mathieu")),
        f"- **Correlation dimensions**: log a1 = 685 against the dead zone differs by {_rel(d105)} at 1.05 "
        "and "
        f"{_rel(d14)} at 1.4, against the paper's 0.4 % and 0.9 %; with {res.corrdim_points} points a "
        f"difference below about {100 * SIGNIFICANCE * d105['relative_sigma']:.1f} % cannot be told from the "
        "dimensions' own uncertainty, and the paper gives neither its uncertainty nor its point count. "
        + _common_range_sentence(fig8)
        + f"For log a1 = 60 at 1.05: {_rel(err60)} against the paper's 3.5 %.",
        f"- **Wavelet bands**: ours are ({h_dz[0]:.3f}, {h_dz[1]:.3f}) for the dead zone and ({h_60[0]:.3f}, "
        f"{h_60[1]:.3f}) for log a1 = 60 against the paper's (0.082, 0.657) and (0.167, 0.669); the upper "
        "ends are where the power falls below a quarter of the band's largest, the forcing lines left out by "
        "their measured leakage (the paper gives neither its wavelet's width nor its threshold).",
        "- **Cost**: with the paper's algorithm (two trajectories renormalised every period, rtol 1e-8) one "
        f"point costs {1e3 * pa_dz['per_point']:.1f} ms for the dead zone and "
        f"{1e3 * pa_log['per_point']:.1f} "
        f"ms for log a1 = 685 (mean over {pa_dz['points']} random points of the map's grid), i.e. "
        f"{pa_dz['map_500x500']:,.0f} s and {pa_log['map_500x500']:,.0f} s for a 500 x 500 map on one core, "
        "against the paper's 41,000 s and 10,000 s. The paper's log model is about 4x faster than its dead "
        f"zone; ours is {pa_log['per_point'] / pa_dz['per_point']:.0f}x slower (in the maps' configuration "
        f"{ratio_ours:.0f}x), because our dead zone is evaluated in closed form between its kinks, while a "
        "general-purpose integrator has to step through them.",
        "",
    ]
