"""The paper's figures as the paper prints them: one file per figure, its
panels lettered a, b, ... in the paper's order, drawn with the single-panel
functions of :mod:`gearsun.plots`."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from gearsun import plots
from gearsun.params import Backlash


def _grid(n: int, cols: int, size: tuple[float, float]) -> tuple[Any, list[Any]]:
    plt = plots._pyplot()
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(size[0] * cols, size[1] * rows), squeeze=False)
    flat = list(axes.flat)
    for ax in flat[n:]:
        ax.set_visible(False)
    for k, ax in enumerate(flat[:n]):
        plots.panel_letter(ax, "abcdefghij"[k])
    return fig, flat[:n]


def fig2(path: str | Path) -> Any:
    """Fig. 2: the cubic (a), modified cubic (b) and log a1 = 10 (c) against the dead zone."""
    fig, axes = _grid(3, 3, (4.2, 3.6))
    for ax, model in zip(axes, (Backlash.cubic(), Backlash.modcubic(), Backlash.log(10.0)), strict=True):
        plots.backlash_figure([model], ax=ax)
    return plots.finish(fig, path)


def bifurcation_panels(diagrams: list[Any], path: str | Path, cols: int = 2) -> Any:
    """Figs. 4 and 7: a bifurcation diagram with its NPSI strip per panel."""
    plt = plots._pyplot()
    n = len(diagrams)
    rows = (n + cols - 1) // cols
    fig = plt.figure(figsize=(6.2 * min(cols, n), 4.6 * rows))
    outer = fig.add_gridspec(rows, min(cols, n), hspace=0.45, wspace=0.25)
    for k, d in enumerate(diagrams):
        inner = outer[k // cols, k % cols].subgridspec(2, 1, height_ratios=[3, 1.2], hspace=0.08)
        ax = fig.add_subplot(inner[0])
        ax_n = fig.add_subplot(inner[1], sharex=ax)
        plots.bifurcation_figure(d, axes=(ax, ax_n))
        ax.tick_params(labelbottom=False)
        plots.panel_letter(ax, "abcdefgh"[k])
    return _save(fig, path)


def _save(fig: Any, path: str | Path | None) -> Any:
    """Write a figure laid out by its own grid specification (tight_layout
    cannot lay out nested grids): the bounding box is trimmed instead."""
    if path is not None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=150, bbox_inches="tight")
        plots._pyplot().close(fig)
    return fig


def fig5(
    trajectories: list[Any], spectra: list[Any], sections: list[Any], dims: list[Any], path: str | Path
) -> Any:
    """Fig. 5: time histories (a), amplitude spectra (b), Poincaré sections (c)."""
    plt = plots._pyplot()
    fig = plt.figure(figsize=(13, 7.2))
    g = fig.add_gridspec(2, 2, width_ratios=[1.5, 1], hspace=0.55, wspace=0.25)
    ax_a, ax_b, ax_c = fig.add_subplot(g[0, 0]), fig.add_subplot(g[1, 0]), fig.add_subplot(g[:, 1])
    plots.time_history_figure(trajectories, ax=ax_a)
    plots.spectrum_figure(spectra, ax=ax_b)
    plots.poincare_figure(sections, dimensions=dims, ax=ax_c)
    for ax, letter in ((ax_a, "a"), (ax_b, "b"), (ax_c, "c")):
        plots.panel_letter(ax, letter)
    return _save(fig, path)


def fig6(spectrograms: list[Any], path: str | Path) -> Any:
    """Fig. 6: wavelet power of each model, one panel each (a-d), on one colour
    scale, each with its cone of influence."""
    fig, axes = _grid(len(spectrograms), 2, (6.2, 3.8))
    top = max(float(sg.power.max()) for sg in spectrograms)
    for ax, sg in zip(axes, spectrograms, strict=True):
        plots.spectrogram_figure(sg, ax=ax, vmax=top)
    return plots.finish(fig, path)


def fig8(sections: dict[float, tuple[list[Any], list[Any]]], path: str | Path) -> Any:
    """Fig. 8: Poincaré sections with their correlation dimensions, a row per
    omega and a panel per model side by side on shared axes (overlaid, the
    last-drawn points hide the others)."""
    plt = plots._pyplot()
    n_rows, n_cols = len(sections), max(len(secs) for secs, _ in sections.values())
    fig, axes = plt.subplots(n_rows, n_cols, figsize=(4.0 * n_cols, 4.2 * n_rows), squeeze=False)
    k = 0
    for row, (secs, dims) in zip(axes, sections.values(), strict=True):
        colors = plots.model_colors([s.backlash for s in secs])
        for ax, sec, dim, color in zip(row, secs, dims, colors, strict=True):
            ax.plot(sec.points[:, 0], sec.points[:, 1], ".", ms=1.0, color=color)
            p = sec.params
            title = f"{sec.backlash.name}, $\\omega$={p.omega:g}"
            ax.set_title(f"{title}\n$D_2$ = {dim.value:.3f} ± {dim.uncertainty:.3f}", fontsize=8)
            ax.set_xlabel("$x$")
            plots.panel_letter(ax, "abcdefghij"[k])
            k += 1
        plots.xdot_ylabel(row[0])
        for ax in row[1:]:
            ax.sharex(row[0])
            ax.sharey(row[0])
            ax.tick_params(labelleft=False)
    return plots.finish(fig, path)


def fig9(histories: list[tuple[list[Any], float]], path: str | Path) -> Any:
    """Fig. 9: time histories from zero initial conditions, a row per (model,
    omega): x(t) of both models (the dead zone drawn on top, thinner, so both
    show) with the separation time marked, and beside it log10 |x_a - x_b|,
    whose straight rise is the exponential growth of the difference."""
    plt = plots._pyplot()
    n = len(histories)
    fig, axes = plt.subplots(
        n, 2, figsize=(12.5, 2.5 * n), squeeze=False, gridspec_kw={"width_ratios": [2, 1]}
    )
    for k, ((trajs, sep), (ax, ax_d)) in enumerate(zip(histories, axes, strict=True)):
        colors = plots.model_colors([tr.backlash for tr in trajs])
        # approximations first and wider, the dead zone over them
        order = sorted(range(len(trajs)), key=lambda i: trajs[i].backlash.model == "deadzone")
        for i in order:
            tr = trajs[i]
            dz = tr.backlash.model == "deadzone"
            ax.plot(tr.t / tr.period, tr.x, color=colors[i], lw=0.7 if dz else 1.6, label=tr.backlash.name)
        a, b = trajs[0], trajs[1]
        diff = np.abs(a.x - b.x)
        ax_d.semilogy(a.t / a.period, np.maximum(diff, 1e-16), color="0.2", lw=0.7)
        ax_d.axhline(0.05, color="0.5", ls="--", lw=0.7, label="separation threshold 0.05")
        for axis in (ax, ax_d):
            if np.isfinite(sep):
                axis.axvline(sep, color="0.4", ls=":", lw=0.9)
        p = a.params
        sep_text = f"separate at {sep:.1f} T" if np.isfinite(sep) else "do not separate"
        ax.set_title(
            f"{b.backlash.name} against the dead zone, $\\omega$={p.omega:g}: {sep_text}",
            loc="left",
            fontsize=8,
            x=0.04,
        )
        ax.set_ylabel("$x$")
        ax_d.set_ylabel(r"$|x_a - x_b|$")
        plots.panel_letter(ax, "abcdefghijklmnop"[2 * k])
        plots.panel_letter(ax_d, "abcdefghijklmnop"[2 * k + 1])
        if k == 0:
            ax.legend(loc="lower left", bbox_to_anchor=(0.0, 1.12), ncol=3, fontsize=7, frameon=False)
            ax_d.legend(loc="lower left", bbox_to_anchor=(0.0, 1.12), fontsize=7, frameon=False)
    for axis in axes[-1]:
        axis.set_xlabel(plots.TIME_LABEL)
    return plots.finish(fig, path)


def zone_figure(
    example: list[Any], scans: list[dict[str, Any]], labels: list[Backlash], path: str | Path
) -> Any:
    """What the paper's "2T-periodic" zone is: (a) x over four forcing periods of
    a point in it and of the dead zone, (b) their phase portraits with the
    stroboscopic points and the minima (the NPSI crossings), (c) NPSI and (d)
    the stroboscopic period over omega from the a1 study's scans."""
    fig, axes = _grid(4, 2, (6.2, 3.9))
    ax_a, ax_b, ax_c, ax_d = axes
    plots.time_history_figure(example, ax=ax_a)
    colors = plots.model_colors([t.backlash for t in example])
    for tr, c in zip(example, colors, strict=True):
        ax_b.plot(tr.x, tr.v, color=c, lw=0.8, label=tr.backlash.name)
        ax_b.plot(tr.poincare[:, 0], tr.poincare[:, 1], "o", color=c, ms=6, mfc="none")
        mins = tr.extrema_x[~tr.extrema_is_max]
        ax_b.plot(mins, np.zeros_like(mins), "x", color=c, ms=7)
    ax_b.plot([], [], "o", color="k", mfc="none", label="stroboscopic points")
    ax_b.plot([], [], "x", color="k", label=r"minima ($\dot{x}$ = 0, $-$ to $+$)")
    ax_b.axhline(0.0, color="0.6", lw=0.5)
    ax_b.set_xlabel("$x$")
    plots.xdot_ylabel(ax_b)
    ax_b.legend(loc="lower left", bbox_to_anchor=(0.0, 1.0), ncol=2, fontsize=7, frameon=False)
    colors = plots.model_colors(labels)
    for scan, model, c in zip(scans, labels, colors, strict=True):
        w = np.asarray(scan["scan_omega"])
        ax_c.step(w, scan["scan_npsi"], where="mid", color=c, lw=1, label=model.name)
        ax_d.step(w, scan["scan_period"], where="mid", color=c, lw=1, label=model.name)
    for ax, label in ((ax_c, "NPSI"), (ax_d, "stroboscopic period")):
        ax.set_xlabel(r"$\omega$")
        ax.set_ylabel(label)
        ax.set_yticks([0, 1, 2, 3, 4])
        ax.set_ylim(-0.2, 4.2)
        ax.legend(loc="lower left", bbox_to_anchor=(0.0, 1.0), ncol=4, fontsize=7, frameon=False)
    return plots.finish(fig, path)


def continuation_figure(
    branch: Any, diagram: Any, sweep: Any, convergence: dict[str, Any], path: str | Path | None = None
) -> Any:
    """(a) the dead zone's periodic orbits over the hysteresis region by
    continuation, over the brute-force diagram and the sweep up and down;
    (b) the distance of the log model's folds from the dead zone's against a1."""
    plt = plots._pyplot()
    fig, (ax_a, ax_b) = plt.subplots(1, 2, figsize=(12, 4.6), gridspec_kw={"width_ratios": [1.6, 1]})
    plots.response_curve_figure(branch, diagram=diagram, sweep=sweep, ax=ax_a)
    rows = [r for r in convergence["log"] if np.isfinite(r["distance"])]
    ax_b.loglog([r["a1"] for r in rows], [r["distance"] for r in rows], "o-", color=plots.APPROX_COLOR)
    for r in rows:
        ax_b.annotate(
            f"{r['a1']:g}", (r["a1"], r["distance"]), textcoords="offset points", xytext=(4, 4), fontsize=7
        )
    ax_b.set_xlabel("$a_1$ of the log model")
    ax_b.set_ylabel(r"largest $|\omega_{fold} - \omega_{fold, dead zone}|$")
    ax_b.set_title("folds of the log model against the dead zone's", loc="right", fontsize=9)
    plots.panel_letter(ax_a, "a")
    plots.panel_letter(ax_b, "b")
    return plots.finish(fig, path)


def curves_figure(
    explained: Any,
    lyap_map: Any,
    reference: Any,
    others: dict[str, Any],
    shift: dict[str, Any],
    path: str | Path | None = None,
) -> Any:
    """(a) The dead zone's bifurcation curves over its Lyapunov map (Fig. 3a);
    (b) the curves of every model in the window they are compared in, the
    dead zone's black underneath; (c) the median distance of the log model's
    curves from the dead zone's against a1, by kind."""
    plt = plots._pyplot()
    fig = plt.figure(figsize=(15, 5.0))
    grid = fig.add_gridspec(1, 3, width_ratios=[1.5, 1.1, 0.9])
    ax_a, ax_b, ax_c = (fig.add_subplot(g) for g in grid)
    plots.curves_figure(explained, lyap_map=lyap_map, ax=ax_a)
    ax_a.set_title("dead zone: bifurcation curves over its map", fontsize=10)
    models = [reference.backlash, *(cs.backlash for cs in others.values())]
    colors = dict(zip((m.name for m in models), plots.model_colors(models), strict=True))
    for c in reference.curves:
        ax_b.plot(c.points[:, 0], c.points[:, 1], color="black", lw=2.4, alpha=0.35)
    for name, cs in others.items():
        for k, c in enumerate(cs.curves):
            ls = "--" if c.kind == "grazing" else "-"
            ax_b.plot(
                c.points[:, 0], c.points[:, 1], ls, color=colors[name], lw=0.9, label=name if k == 0 else None
            )
    (x0, x1), (y0, y1) = reference.window
    ax_b.set_xlim(x0, x1)
    ax_b.set_ylim(y0, y1)
    ax_b.set_xlabel(plots.PARAMETER_LABEL[reference.axes[0]])
    ax_b.set_ylabel(plots.PARAMETER_LABEL[reference.axes[1]])
    ax_b.set_title("every model's curves, the dead zone's grey", fontsize=10)
    ax_b.legend(fontsize=7, loc="upper right", framealpha=0.85)
    for kind, sc in shift.get("scaling", {}).items():
        pts = [
            (a, d) for a, d in zip(sc["a1"], sc["median_distance"], strict=True) if np.isfinite(d) and d > 0
        ]
        if not pts:
            continue
        style = plots.CURVE_STYLE[kind]
        p = sc["exponent_of_median"]
        label = f"{kind}, {sc['curves']} curves" + (f" (a1^{p:.2f})" if p is not None else "")
        ax_c.loglog(*zip(*pts, strict=True), "o" + style["ls"], color=style["color"], label=label)
    ax_c.set_xlabel("$a_1$ of the log model")
    ax_c.set_ylabel("median Hausdorff distance to the dead zone's curve")
    ax_c.set_title("the smoothing's displacement of the curves", fontsize=10)
    ax_c.legend(fontsize=7)
    for ax, letter in ((ax_a, "a"), (ax_b, "b"), (ax_c, "c")):
        plots.panel_letter(ax, letter)
    return plots.finish(fig, path)
