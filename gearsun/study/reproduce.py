"""Reproduce the paper: Figs. 2-9, the model comparison and the a1 optimisation,
written to a directory with a ``report.md`` that puts each number beside the
paper's.  Every sweep goes through a store under ``DIR/store``, so an
interrupted run started again carries on."""

from __future__ import annotations

import json
import math
import platform
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from gearsun import plots
from gearsun.analysis.bifurcation import bifurcation
from gearsun.analysis.poincare import poincare_section, time_histories
from gearsun.analysis.spectra import spectrogram, spectrum
from gearsun.params import Backlash, GearPair, ModelParams
from gearsun.study.compare import PAPER_SECONDS, PAPER_ZONES, compare
from gearsun.study.optimize_a1 import PAPER_EQ12, optimize_a1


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

    @classmethod
    def full(cls) -> Resolution:
        """The paper's resolution: 500 x 500 maps."""
        return cls(500, 500, 500, (20, 30, 45, 60, 100, 150, 250, 420, 685, 1200, 2500, 6980), 41, 10000, 300)

    @classmethod
    def quick(cls) -> Resolution:
        """Minutes on two cores."""
        return cls(46, 21, 90, (20, 40, 60, 150, 685, 6980), 21, 3000, 60)


DEADZONE = Backlash.deadzone()
LOG60 = Backlash.log(60.0)
LOG685 = Backlash.log(685.0)
LOG6980 = Backlash.log(6980.0)


def _fmt(v: Any, digits: int = 4) -> str:
    if isinstance(v, float) and math.isinf(v):
        return "never"
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    if isinstance(v, float):
        return f"{v:.{digits}g}"
    return str(v)


def _zones(z: list[Any]) -> str:
    return ", ".join(f"({a:.3g}, {b:.3g})" for a, b in z) or "none"


class _Steps:
    """Announces "step k of N: what" on stderr with the time so far and an
    overall estimate of the time left.  The estimate weighs each step by the
    trajectories it integrates (its points times periods) and assumes the
    steps still to come cost what the finished ones did per trajectory; a
    resumed run's loaded chunks make the first estimates short."""

    def __init__(self, steps: list[tuple[str, float]], enabled: bool) -> None:
        self.steps, self.enabled = steps, enabled
        self.total = sum(w for _, w in steps)
        self.k, self.done, self.t0 = 0, 0.0, time.perf_counter()

    def next(self) -> None:
        if self.k > 0:
            self.done += self.steps[self.k - 1][1]
        what = self.steps[self.k][0]
        self.k += 1
        if not self.enabled:
            return
        elapsed = time.perf_counter() - self.t0
        left = ""
        if self.done > 0:
            left = f", about {_minutes(elapsed * (self.total - self.done) / self.done)} left"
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
    workers: int | None = None,
) -> Path:
    """Write every figure and ``report.md`` to ``out``; returns the report's path."""
    out = Path(out)
    figs = out / "figures"
    figs.mkdir(parents=True, exist_ok=True)
    store = out / "store"
    res = resolution or (Resolution.quick() if quick else Resolution.full())
    t_start = time.perf_counter()
    gear = GearPair.paper()
    base = gear.dimensionless()
    numbers: dict[str, Any] = {"resolution": res.__dict__}
    # Weights: each step's seconds per unit of work (map point, diagram point,
    # Poincare point, a1 scan point) as measured on the quick run on 2 cores,
    # 2026-12-15; the estimate then scales with how fast this machine runs.
    steps = _Steps(
        [
            ("Fig. 2, the backlash characteristics", 0.0),
            (
                "Figs. 3-4 and the comparison: maps and bifurcation diagrams of five models",
                5 * (0.0169 * res.map_omega * res.map_fe + 0.082 * res.bif_omega),
            ),
            (
                "Fig. 5, time histories, spectra and Poincare sections at omega = 1.05",
                0.0027 * res.corrdim_points,
            ),
            ("Fig. 6, wavelet spectrograms", 4.0),
            ("Fig. 7, bifurcation diagrams over omega for a1 = 60, 420, 685, 6980", 0.45 * res.fig7_omega),
            ("the a1 optimisation (eq. 12)", 0.26 * len(res.a1_values) * res.a1_scan),
            ("Fig. 8, Poincare sections and correlation dimensions", 0.0013 * res.corrdim_points),
            ("Fig. 9, time histories", 3.0),
            ("report.md", 0.0),
        ],
        progress,
    )

    # Fig. 2: the characteristics
    steps.next()
    for tag, model in (("a", Backlash.cubic()), ("b", Backlash.modcubic()), ("c", Backlash.log(10.0))):
        plots.backlash_figure([model], figs / f"fig2{tag}.png")

    # Fig. 3 and 4, and the comparison: maps and bifurcation diagrams of every model
    steps.next()
    models = [Backlash.cubic(), Backlash.modcubic(), LOG60, LOG685]
    cmp = compare(
        models,
        reference=DEADZONE,
        base=base,
        omega=np.linspace(0.2, 2.0, res.map_omega),
        f_e=np.linspace(0.0, 0.4, res.map_fe),
        bifurcation_omega=np.linspace(0.2, 2.0, res.bif_omega),
        corrdim_points=res.corrdim_points,
        store=store,
        progress=progress,
        workers=workers,
    )
    cmp.plot(figs / "fig3-maps.png")
    for m in cmp.maps.values():
        m.plot(path=figs / f"fig3-{m.backlash.slug}.png")
        m.save(out / f"map-{m.backlash.slug}.npz")
    for d in cmp.diagrams.values():
        d.save(out / f"bifurcation-{d.backlash.slug}.npz")
        if d.backlash in (DEADZONE, LOG60, LOG685):
            d.plot(figs / f"fig4-{d.backlash.slug}.png")
    numbers["comparison"] = cmp.to_dict()

    sections: dict[tuple[float, Backlash], tuple[Any, Any]] = {}

    def section(w: float, model: Backlash) -> tuple[Any, Any]:
        """Poincaré section and its dimension, computed once for Figs. 5 and 8."""
        if (w, model) not in sections:
            s = poincare_section(base.replace(omega=w), model, n_points=res.corrdim_points)
            sections[w, model] = (s, s.correlation_dimension())
        return sections[w, model]

    # Fig. 5: time histories, spectra, Poincaré sections at omega = 1.05
    steps.next()
    p105 = base.replace(omega=1.05)
    plots.time_history_figure(time_histories(p105, [DEADZONE, LOG60], periods=20), figs / "fig5a.png")
    plots.spectrum_figure([spectrum(p105, m, window=350) for m in (DEADZONE, LOG60)], figs / "fig5b.png")
    secs, dims = zip(*(section(1.05, m) for m in (DEADZONE, LOG60)), strict=True)
    plots.poincare_figure(list(secs), figs / "fig5c.png", list(dims))
    err60 = abs(dims[1].value - dims[0].value) / dims[0].value

    # Fig. 6: wavelet spectrograms
    steps.next()
    bands = {}
    for tag, model in (("a", DEADZONE), ("b", LOG60), ("c", Backlash.log(370.0)), ("d", LOG685)):
        sg = spectrogram(p105, model, window=400, n=res.wavelet_n)
        sg.plot(figs / f"fig6{tag}.png")
        bands[model.name] = sg.active_band()
    numbers["wavelet_bands"] = bands

    # Fig. 7: bifurcation diagrams over omega for a series of a1
    steps.next()
    for a1 in (60.0, 420.0, 685.0, 6980.0):
        d = bifurcation(
            Backlash.log(a1),
            omega=np.linspace(0.3, 0.6, res.fig7_omega),
            base=base,
            store=store / f"fig7-{a1:g}",
            progress=progress,
            workers=workers,
        )
        d.plot(figs / f"fig7-a1-{a1:g}.png")

    # a1 optimisation (eq. 12)
    steps.next()
    fit, points = optimize_a1(res.a1_values, base=base, n_scan=res.a1_scan)
    plots.a1_fit_figure(fit, figs / "fig7-omega1-fit.png")
    numbers["a1_fit"] = fit.to_dict()
    numbers["omega1_points"] = points

    # Fig. 8: Poincaré sections and correlation dimensions at 1.05 and 1.4
    steps.next()
    fig8 = {}
    for w in (1.05, 1.4):
        s, d = zip(*(section(w, m) for m in (DEADZONE, LOG685, LOG6980)), strict=True)
        plots.poincare_figure(list(s), figs / f"fig8-omega{w:g}.png", list(d))
        fig8[w] = {m.name: dd.to_dict() for m, dd in zip((DEADZONE, LOG685, LOG6980), d, strict=True)}
        fig8[w]["error_685"] = abs(d[1].value - d[0].value) / d[0].value
        fig8[w]["error_6980"] = abs(d[2].value - d[0].value) / d[0].value
    numbers["corrdim"] = {f"{k:g}": v for k, v in fig8.items()}

    # Fig. 9: time histories, dead zone against log a1 = 685 and 6980
    steps.next()
    for a1, tag in ((685.0, "a"), (6980.0, "b")):
        for w in (1.05, 1.4, 0.7):
            trajs = time_histories(
                base.replace(omega=w), [DEADZONE, Backlash.log(a1)], periods=20, transient=200
            )
            plots.time_history_figure(trajs, figs / f"fig9{tag}-omega{w:g}.png")

    steps.next()
    numbers["seconds"] = time.perf_counter() - t_start
    (out / "numbers.json").write_text(json.dumps(numbers, indent=1, default=_json))
    report = _report(gear, base, cmp, fit, points, err60, dims, bands, fig8, res, numbers["seconds"], quick)
    path = out / "report.md"
    path.write_text(report)
    return path


def _json(o: Any) -> Any:
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.generic):
        return o.item()
    return str(o)


def _report(
    gear: GearPair,
    base: ModelParams,
    cmp: Any,
    fit: Any,
    points: list[dict[str, Any]],
    err60: float,
    dims: list[Any],
    bands: dict[str, Any],
    fig8: dict[float, Any],
    res: Resolution,
    seconds: float,
    quick: bool,
) -> str:
    rows = {r["model"]: r for r in cmp.rows}
    dz = rows[DEADZONE.name]
    f = fit.to_dict()
    lines = [
        '# gearsun: reproduction of "Modelling of the gear backlash"',
        "",
        f"Made by `gearsun reproduce{' --quick' if quick else ''}` in {seconds:.0f} s on "
        f"{platform.node() or 'this machine'} ({platform.machine()}, Python {platform.python_version()}), "
        f"{time.strftime('%Y-%m-%d %H:%M %Z')}. Maps {res.map_omega} x {res.map_fe} (omega x F_e), "
        f"bifurcation diagrams {res.bif_omega} frequencies, {res.corrdim_points} Poincaré points. "
        "Every number is ours unless the column says paper.",
        "",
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
        "![cubic](figures/fig2a.png) ![modified cubic](figures/fig2b.png) ![log a1 = 10](figures/fig2c.png)",
        "",
        "## Fig. 3: Lyapunov maps and the comparison of the models",
        "",
        "![maps](figures/fig3-maps.png)",
        "",
        cmp.table(),
        "",
        "| quantity | gearsun | paper |",
        "|---|---|---|",
        f"| chaotic zones at F_e = 0.1, dead zone, from the map | {_zones(dz['zones_map'])} | "
        f"{_zones(PAPER_ZONES['map'])} |",
        f"| same, from the bifurcation diagram (NPSI > {cmp.settings['npsi_chaos']}) | "
        f"{_zones(dz['zones_bifurcation'])} | {_zones(PAPER_ZONES['bifurcation'])} |",
    ]
    for name, r in rows.items():
        paper_s = PAPER_SECONDS.get(r["family"])
        lines.append(
            f"| map CPU time, {name} ({res.map_omega} x {res.map_fe}) | {r['cpu_seconds']:.1f} s | "
            f"{'-' if paper_s is None else f'{paper_s:,.0f} s (500 x 500)'} |"
        )
    ratio = rows[LOG685.name]["cpu_seconds"] / dz["cpu_seconds"]
    lines += [
        f'| log a1 = 685 time / dead zone time | {ratio:.2f} | about 1/4 ("nearly four times" faster) |',
        "",
        "## Fig. 4: bifurcation and NPSI diagrams (F_e = 0.1)",
        "",
        f"![dead zone](figures/fig4-{DEADZONE.slug}.png) ![log 60](figures/fig4-{LOG60.slug}.png) "
        f"![log 685](figures/fig4-{LOG685.slug}.png)",
        "",
        "## Fig. 5: omega = 1.05, dead zone (red) and log a1 = 60 (navy)",
        "",
        "![time histories](figures/fig5a.png) ![spectra](figures/fig5b.png) ![Poincaré](figures/fig5c.png)",
        "",
        "| quantity | gearsun | paper |",
        "|---|---|---|",
        f"| correlation dimension, dead zone | {dims[0].value:.3f} ± {dims[0].uncertainty:.3f} | - |",
        f"| relative error of the dimension, log a1 = 60 | {100 * err60:.1f} % | about 3.5 % |",
        "",
        "## Fig. 6: wavelet spectrograms at omega = 1.05",
        "",
        "![a](figures/fig6a.png) ![b](figures/fig6b.png) ![c](figures/fig6c.png) ![d](figures/fig6d.png)",
        "",
        "| model | band with time-averaged power >= 10 % of its peak (units of omega) | paper |",
        "|---|---|---|",
        f"| dead zone | ({bands[DEADZONE.name][0]:.3f}, {bands[DEADZONE.name][1]:.3f}) | (0.082, 0.657) |",
        f"| log a1 = 60 | ({bands[LOG60.name][0]:.3f}, {bands[LOG60.name][1]:.3f}) | (0.167, 0.669) |",
        f"| log a1 = 685 | ({bands[LOG685.name][0]:.3f}, {bands[LOG685.name][1]:.3f}) | (0.084, 0.669) |",
        "",
        "## Fig. 7 and section 3.3: the coefficient a1",
        "",
        "![a1 60](figures/fig7-a1-60.png) ![a1 420](figures/fig7-a1-420.png) "
        "![a1 685](figures/fig7-a1-685.png) ![a1 6980](figures/fig7-a1-6980.png)",
        "",
        "![omega1 fit](figures/fig7-omega1-fit.png)",
        "",
        f"Detection rule: {points[0]['rule']} for "
        f"{sum(p['rule'] == points[0]['rule'] for p in points)} of {len(points)} values of a1 "
        "(see `gearsun.study.optimize_a1`); the boundary is refined by bisection to 2e-5 in omega.",
        "",
        "| quantity | gearsun | paper |",
        "|---|---|---|",
        f"| p (q fixed at 0.364) | {f['p']:.4f} ± {f['p_err']:.4f} | {PAPER_EQ12['p']} |",
        f"| q | {f['q']} (fixed: the form has two free parameters) | {PAPER_EQ12['q']} |",
        f"| r | {f['r']:.4f} ± {f['r_err']:.4f} | {PAPER_EQ12['r']} |",
        f"| asymptote p/q | {f['asymptote']:.4f} ± {f['asymptote_err']:.4f} | {PAPER_EQ12['asymptote']} |",
        f"| a1 for 1 % below the asymptote | {f['a1_1pct']:.0f} | {PAPER_EQ12['a1_1pct']:.0f} |",
        f"| a1 for 0.1 % below the asymptote | {f['a1_01pct']:.0f} | {PAPER_EQ12['a1_01pct']:.0f} |",
        f"| the paper's eq. (12) at a1 = 685, below its asymptote | - | "
        f"{100 * f['paper_eq12_error_at_685']:.2f} % (not 1 %) |",
        f"| the paper's eq. (12) at a1 = 6980, below its asymptote | - | "
        f"{100 * f['paper_eq12_error_at_6980']:.2f} % (not 0.1 %) |",
        "",
        "| a1 | omega1 | rule |",
        "|---|---|---|",
        *[f"| {p['a1']:g} | {p['omega1']:.5f} | {p['rule']} |" for p in points],
        "",
        "## Fig. 8: Poincaré sections and correlation dimensions",
        "",
        "![1.05](figures/fig8-omega1.05.png) ![1.4](figures/fig8-omega1.4.png)",
        "",
        "| quantity | gearsun | paper |",
        "|---|---|---|",
        f"| dimension error, log a1 = 685, omega = 1.05 | {100 * fig8[1.05]['error_685']:.2f} % | 0.4 % |",
        f"| dimension error, log a1 = 685, omega = 1.4 | {100 * fig8[1.4]['error_685']:.2f} % | 0.9 % |",
        f"| dimension, log a1 = 6980, omega = 1.05 | {fig8[1.05][LOG6980.name]['value']:.3f} | 1.237 |",
        f"| dimension error, log a1 = 6980, omega = 1.05 | {100 * fig8[1.05]['error_6980']:.2f} % | 0.08 % |",
        "",
        "## Fig. 9: dead zone (red) against log a1 = 685 (a) and 6980 (b)",
        "",
        "![a 1.05](figures/fig9a-omega1.05.png) ![a 1.4](figures/fig9a-omega1.4.png) "
        "![a 0.7](figures/fig9a-omega0.7.png)",
        "![b 1.05](figures/fig9b-omega1.05.png) ![b 1.4](figures/fig9b-omega1.4.png) "
        "![b 0.7](figures/fig9b-omega0.7.png)",
        "",
    ]
    seps = {name: r.get("separation_time", {}) for name, r in rows.items() if name != DEADZONE.name}
    lines += [
        "| model | time to separate by 0.05 at omega = 1.05 (chaotic) | at omega = 0.5 (periodic) |",
        "|---|---|---|",
    ]
    for name, s in seps.items():
        lines.append(f"| {name} | {_fmt(s.get('chaotic'))} | {_fmt(s.get('periodic'))} |")
    return "\n".join(lines) + "\n"
