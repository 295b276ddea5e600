"""Matplotlib figures.  Every function takes a result object and returns the
figure; with a path it also writes the file (PNG, PDF or SVG by extension)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from gearsun import paper
from gearsun.errors import InputError

if TYPE_CHECKING:
    from gearsun.simulate import Trajectory

#: Axis labels of the parameters a sweep, map or continuation varies.
PARAMETER_LABEL = {
    "omega": r"$\omega$",
    "f_e": "$F_e$",
    "f_av": r"$F_{av}$",
    "h": "$h$",
    "alpha": r"$\alpha$",
    "contact_ratio": r"$\varepsilon_\alpha$",
    "stiffness_scale": "stiffness scale",
    "a1": "$a_1$",
}
DEADZONE_COLOR = "#c0392b"  # red, as in the paper's time histories
APPROX_COLOR = "navy"
#: The approximations' colours in the order they are drawn, and their names
#: (the report's captions are written from these, so text and figure agree).
APPROX_COLORS = (APPROX_COLOR, "darkorange", "seagreen", "purple")
COLOR_NAMES = {
    DEADZONE_COLOR: "red",
    "navy": "navy",
    "darkorange": "orange",
    "seagreen": "green",
    "purple": "purple",
}
#: Axis labels with their units: the model is dimensionless, its time tau
#: in units of 1/omega_0, so lambda is per unit of tau.
LAMBDA_LABEL = r"$\lambda$ (per unit of $\tau$)"
TIME_LABEL = r"$\tau / T$ (forcing periods)"


def profile_label(params: Any, short: bool = False) -> str:
    """A title's note on a model beyond the paper's harmonics, such as
    ", rectangular stiffness (contact ratio 1.648, ratio 1.75)" (``short``:
    ", rectangular k"); empty for the paper's."""
    s = getattr(params, "stiffness", None)
    e = getattr(params, "error", None)
    if short:
        return (f", {s.kind} k" if s is not None else "") + (", TE harmonics" if e is not None else "")
    parts = []
    if s is not None:
        if s.kind == "rectangular":
            parts.append(f"rectangular stiffness (contact ratio {s.contact_ratio:.4g}, ratio {s.ratio:.3g})")
        else:
            parts.append(f"stiffness: {len(s.terms)} harmonics" + (" (table)" if s.kind == "table" else ""))
        if s.scale != 1.0:
            parts[-1] += f" scaled by {s.scale:.3g}"
    if e is not None:
        parts.append(f"transmission error: {len(e.terms)} harmonics")
    return "".join(", " + p for p in parts)


def wrapped(text: str, width: int = 60) -> str:
    """A title broken at spaces into lines of at most ``width`` characters,
    so that a long one (a profile's note) stays inside the figure."""
    import textwrap

    return "\n".join(textwrap.wrap(text, width)) or text


def _pyplot() -> Any:
    import matplotlib

    if matplotlib.get_backend().lower() not in ("agg", "pdf", "svg") and not _has_display():
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _has_display() -> bool:
    import os

    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def _fig_ax(ax: Any, figsize: tuple[float, float]) -> tuple[Any, Any]:
    """``ax`` and its figure, or a new figure of ``figsize`` with one axes."""
    if ax is not None:
        return ax.figure, ax
    return _pyplot().subplots(figsize=figsize)


def xdot_ylabel(ax: Any, text: str = r"$\dot{x}$") -> None:
    """The x' axis label, upright: rotated, the dot over the x reads as "·x"."""
    ax.set_ylabel(text, rotation=0, labelpad=14)


def panel_letter(ax: Any, letter: str) -> None:
    """The paper's bold panel letter at the top left, outside the axes."""
    ax.text(-0.12, 1.04, letter, transform=ax.transAxes, fontsize=12, fontweight="bold", va="bottom")


def model_colors(models: list[Any]) -> list[str]:
    """The colour of each model as drawn: red for the dead zone, the
    approximations in ``APPROX_COLORS`` order (the first navy)."""
    out, k = [], 0
    for m in models:
        if m.model == "deadzone":
            out.append(DEADZONE_COLOR)
        else:
            out.append(APPROX_COLORS[k % len(APPROX_COLORS)])
            k += 1
    return out


def color_caption(models: list[Any]) -> str:
    """``"dead zone (red), log a1=60 (navy)"``: the models with their colours, for captions."""
    return ", ".join(
        f"{m.name} ({COLOR_NAMES[c]})" for m, c in zip(models, model_colors(models), strict=True)
    )


def finish(fig: Any, path: str | Path | None) -> Any:
    """Lay out ``fig`` and write it to ``path`` when given."""
    fig.tight_layout()
    if path is not None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=150)
        # written out: release pyplot's reference so long runs do not pile up figures
        _pyplot().close(fig)
    return fig


def trajectory_figure(traj: Trajectory, path: str | Path | None = None) -> Any:
    """Time history x(t/T) and the phase portrait with the Poincaré points."""
    plt = _pyplot()
    fig, (ax_t, ax_p) = plt.subplots(1, 2, figsize=(11, 4), gridspec_kw={"width_ratios": [1.6, 1]})
    color = DEADZONE_COLOR if traj.backlash.model == "deadzone" else APPROX_COLOR
    T = traj.period
    if traj.t.size:
        ax_t.plot(traj.t / T, traj.x, color=color, lw=0.8)
        ax_p.plot(traj.x, traj.v, color=color, lw=0.4, alpha=0.6, label="trajectory")
    for edge in (-1.0, 1.0):
        ax_t.axhline(edge, color="0.6", lw=0.6, ls="--")
        ax_p.axvline(edge, color="0.6", lw=0.6, ls="--")
    ax_p.plot(traj.poincare[:, 0], traj.poincare[:, 1], ".", color="k", ms=3, label="Poincaré points")
    ax_t.set_xlabel(TIME_LABEL)
    ax_t.set_ylabel("$x$")
    p = traj.params
    ax_t.set_title(
        wrapped(rf"{traj.backlash.name}: $\omega$={p.omega:g}, $F_e$={p.f_e:g}" + profile_label(p), 90)
    )
    ax_p.set_xlabel("$x$")
    xdot_ylabel(ax_p)
    ax_p.set_title("phase portrait")
    ax_p.legend(loc="best", fontsize=8)
    return finish(fig, path)


def backlash_figure(
    models: list[Any], path: str | Path | None = None, x_max: float = 3.0, ax: Any = None
) -> Any:
    """f(x) of several backlash models against the dead zone (paper Fig. 2)."""
    from gearsun.params import Backlash

    own = ax is None
    fig, ax = _fig_ax(ax, (5, 4))
    x = np.linspace(-x_max, x_max, 1201)
    ax.plot(x, Backlash.deadzone()(x), color=DEADZONE_COLOR, lw=2, label="dead zone")
    for m, c in zip(models, model_colors(models), strict=True):
        ax.plot(x, m(x), lw=1.2, color=c, label=m.name)
    ax.set_xlabel("$x$")
    ax.set_ylabel("$f(x)$")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return finish(fig, path) if own or path is not None else fig


#: Lyapunov maps: a diverging colour map, white at lambda = 0 (blue: periodic,
#: red: chaotic), so the sign the maps are read for is the colour's side.
LAMBDA_CMAP = "RdBu_r"


def lambda_norm(vmin: float, vmax: float) -> Any:
    """The colour scale of a Lyapunov map: centred on zero, each side to its own extreme."""
    from matplotlib.colors import TwoSlopeNorm

    lo, hi = min(float(vmin), -1e-12), max(float(vmax), 1e-12)
    return TwoSlopeNorm(vcenter=0.0, vmin=lo, vmax=hi)


def lyapunov_map_figure(lmap: Any, ax: Any = None, path: str | Path | None = None) -> Any:
    """Map of the largest exponent over (omega, F_e) with the zero contour (Fig. 3), in a
    diverging colour map centred on lambda = 0."""
    plt = _pyplot()
    if ax is None:
        fig, ax = plt.subplots(figsize=(6.4, 4.8))
    else:
        fig = ax.figure
    values = np.ma.masked_invalid(lmap.values)
    mesh = ax.pcolormesh(
        lmap.omega,
        lmap.f_e,
        values,
        cmap=LAMBDA_CMAP,
        norm=lambda_norm(values.min(), values.max()) if values.count() else None,
        shading="nearest",
        rasterized=True,
    )
    if values.count() and lmap.omega.size > 1 and lmap.f_e.size > 1 and values.min() < 0 < values.max():
        ax.contour(lmap.omega, lmap.f_e, values.filled(-1.0), levels=[0.0], colors="k", linewidths=0.6)
    fig.colorbar(mesh, ax=ax, label="largest exponent " + LAMBDA_LABEL)
    x_name, y_name = getattr(lmap, "axes", ("omega", "f_e"))
    ax.set_xlabel(PARAMETER_LABEL[x_name])
    ax.set_ylabel(PARAMETER_LABEL[y_name])
    ax.set_title(wrapped(f"{lmap.backlash.name}, zero initial conditions" + profile_label(lmap.base)))
    return finish(fig, path)


#: NPSI above this counts as irregular (chaotic), as in the comparison's rule.
NPSI_CHAOS = 20
#: Where irregular NPSI is drawn: the top of its panel, labelled "> 20".
NPSI_TOP = 32


def npsi_axis(ax: Any, values: Any, counts: Any, log_x: bool = False) -> None:
    """NPSI as steps on a base-2 axis with ticks 1, 2, 4, 8, 16 and "> 20"
    (irregular, drawn at the top)."""
    counts = np.asarray(counts, dtype=float)
    shown = np.where(counts > NPSI_CHAOS, NPSI_TOP, np.clip(counts, 1, NPSI_CHAOS))
    ax.step(values, shown, where="mid", color="k", lw=0.8)
    ax.set_yscale("log", base=2)
    ticks = [1, 2, 4, 8, 16, NPSI_TOP]
    ax.set_yticks(ticks, [str(t) for t in ticks[:-1]] + [f"> {NPSI_CHAOS}"])
    ax.minorticks_off()
    ax.set_ylim(0.8, NPSI_TOP * 1.25)
    ax.set_ylabel("NPSI")
    if log_x:
        ax.set_xscale("log")


def bifurcation_figure(diagram: Any, path: str | Path | None = None, axes: Any = None) -> Any:
    """Maxima (navy) and minima (red) of x over the parameter, NPSI below (Fig. 4);
    ``axes``: the (extrema, NPSI) pair to draw into."""
    plt = _pyplot()
    if axes is None:
        fig, (ax, ax_n) = plt.subplots(
            2, 1, figsize=(7.5, 6), sharex=True, gridspec_kw={"height_ratios": [3, 1.2]}
        )
    else:
        ax, ax_n = axes
        fig = ax.figure
    for v, mx, mn in zip(diagram.values, diagram.maxima, diagram.minima, strict=True):
        ax.plot(np.full(mx.size, v), mx, ".", ms=1.0, color=APPROX_COLOR, alpha=0.6)
        ax.plot(np.full(mn.size, v), mn, ".", ms=1.0, color=DEADZONE_COLOR, alpha=0.6)
    ax.plot([], [], "s", color=APPROX_COLOR, ms=4, label="maxima")
    ax.plot([], [], "s", color=DEADZONE_COLOR, ms=4, label="minima")
    # above the data: the extrema fill the panel's whole height
    ax.legend(loc="lower left", bbox_to_anchor=(0.0, 1.0), ncol=2, fontsize=7, frameon=False)
    ax.set_ylabel("$x$")
    ax.set_title(diagram.backlash.name + profile_label(diagram.base), loc="right", fontsize=9)
    log_x = diagram.parameter == "a1"
    if log_x:
        ax.set_xscale("log")
    npsi_axis(ax_n, diagram.values, diagram.npsi, log_x=log_x)
    ax_n.set_xlabel(PARAMETER_LABEL[diagram.parameter])
    return finish(fig, path) if axes is None or path is not None else fig


def _legend_above(ax: Any, **kw: Any) -> None:
    """A legend in a row above the axes, where it cannot cover data."""
    ax.legend(loc="lower left", bbox_to_anchor=(0.0, 1.0), ncol=4, fontsize=7, frameon=False, **kw)


def time_history_figure(
    trajectories: list[Any], path: str | Path | None = None, ax: Any = None, mark: float | None = None
) -> Any:
    """x(t/T) of several models over the same window (red: dead zone);
    ``mark``: a time (in periods) drawn as a dotted line, e.g. a separation time."""
    own = ax is None
    fig, ax = _fig_ax(ax, (9, 3.2))
    colors = model_colors([tr.backlash for tr in trajectories])
    for tr, c in zip(trajectories, colors, strict=True):
        ax.plot(tr.t / tr.period, tr.x, color=c, lw=0.9, label=tr.backlash.name)
    if mark is not None and np.isfinite(mark):
        ax.axvline(mark, color="0.4", ls=":", lw=0.9, label=f"separated by 0.05 at {mark:.1f} T")
    ax.set_xlabel(TIME_LABEL)
    ax.set_ylabel("$x$")
    p = trajectories[0].params
    ax.set_title(rf"$\omega$={p.omega:g}, $F_e$={p.f_e:g}", loc="right", fontsize=9)
    _legend_above(ax)
    return finish(fig, path) if own or path is not None else fig


def spectrum_figure(
    spectra: list[Any], path: str | Path | None = None, f_max: float = 3.0, ax: Any = None
) -> Any:
    """Amplitude spectra of several models (Fig. 5b), frequency in units of omega."""
    own = ax is None
    fig, ax = _fig_ax(ax, (7, 3.5))
    colors = model_colors([s.backlash for s in spectra])
    for s, c in zip(spectra, colors, strict=True):
        keep = s.frequency <= f_max
        ax.semilogy(
            s.frequency[keep], np.maximum(s.amplitude[keep], 1e-12), color=c, lw=0.8, label=s.backlash.name
        )
    ax.set_xlabel(r"frequency / $\omega$")
    ax.set_ylabel("amplitude of $x$")
    ax.set_title(
        f"{spectra[0].settings['window']}-period window, {spectra[0].settings['window_fn']}",
        loc="right",
        fontsize=9,
    )
    _legend_above(ax)
    return finish(fig, path) if own or path is not None else fig


def poincare_figure(
    sections: list[Any],
    path: str | Path | None = None,
    dimensions: list[Any] | None = None,
    ax: Any = None,
) -> Any:
    """Poincaré sections of several models overlaid (Figs. 5c, 8)."""
    own = ax is None
    fig, ax = _fig_ax(ax, (5.5, 4.8))
    colors = model_colors([s.backlash for s in sections])
    for i, (s, c) in enumerate(zip(sections, colors, strict=True)):
        label = s.backlash.name
        if dimensions is not None:
            d = dimensions[i]
            label += f", $D_2$ = {d.value:.3f} ± {d.uncertainty:.3f}"
        ax.plot(s.points[:, 0], s.points[:, 1], ".", ms=1.2, color=c, label=label)
    ax.set_xlabel("$x$")
    xdot_ylabel(ax)
    p = sections[0].params
    ax.set_title(rf"$\omega$={p.omega:g}, $F_e$={p.f_e:g}", loc="right", fontsize=9)
    ax.legend(loc="upper left", bbox_to_anchor=(0.0, -0.14), fontsize=7, markerscale=6, frameon=False)
    return finish(fig, path) if own or path is not None else fig


def corrdim_figure(dim: Any, ax: Any = None, path: str | Path | None = None) -> Any:
    """log C(r) against log r with the fitted scaling region."""
    plt = _pyplot()
    if ax is None:
        fig, ax = plt.subplots(figsize=(5, 4))
    else:
        fig = ax.figure
    ok = dim.counts > 0
    ax.loglog(dim.radii[ok], dim.counts[ok], "o", ms=3, color="k", label="C(r)")
    lo, hi = dim.fit_range
    sel = (dim.radii >= lo) & (dim.radii <= hi)
    r = dim.radii[sel]
    c0 = dim.counts[sel][0]
    ax.loglog(
        r,
        c0 * (r / r[0]) ** dim.value,
        "-",
        color=DEADZONE_COLOR,
        lw=2,
        label=f"slope {dim.value:.3f} ± {dim.uncertainty:.3f}",
    )
    ax.axvspan(lo, hi, color=DEADZONE_COLOR, alpha=0.1)
    ax.set_xlabel("$r$")
    ax.set_ylabel("$C(r)$")
    ax.legend(fontsize=8)
    return finish(fig, path)


def _cwt_panel(sg: Any, ax: Any, vmax: float | None = None) -> Any:
    """The wavelet power map with its cone of influence: outside it (within one
    period of a frequency from the window's ends) the wavelet reaches past the
    data, and the power there is shaded.  ``vmax``: the top of the colour
    scale, shared by the panels of one figure."""
    from matplotlib.colors import LogNorm

    T = sg.params.period
    top = float(vmax) if vmax is not None else float(sg.power.max())
    power = np.maximum(sg.power, top * 1e-6)
    mesh = ax.pcolormesh(
        sg.t / T,
        sg.frequency,
        power,
        shading="nearest",
        cmap="jet",
        norm=LogNorm(vmin=top * 1e-4, vmax=top),
        rasterized=True,
    )
    start, end = sg.t[0] / T, sg.t[-1] / T
    f = sg.frequency
    left, right = np.minimum(start + 1.0 / f, end), np.maximum(end - 1.0 / f, start)
    ax.fill_betweenx(f, start, left, color="white", alpha=0.55, lw=0)
    ax.fill_betweenx(f, right, end, color="white", alpha=0.55, lw=0)
    inside = left < right  # below that frequency no time lies inside the cone
    ax.plot(np.where(inside, left, np.nan), f, color="k", lw=0.6, ls="--")
    ax.plot(np.where(inside, right, np.nan), f, color="k", lw=0.6, ls="--")
    ax.set_xlim(start, end)
    ax.set_yscale("log")
    ax.set_xlabel(TIME_LABEL)
    ax.set_ylabel(r"frequency / $\omega$")
    ax.set_title(f"{sg.backlash.name}, CWT ({sg.settings['wavelet']})", loc="right", fontsize=9)
    return mesh


def spectrogram_figure(
    sg: Any, path: str | Path | None = None, ax: Any = None, vmax: float | None = None
) -> Any:
    """Wavelet power map (left, its cone of influence dashed and shaded outside)
    and STFT magnitude (right), frequency in units of omega (Fig. 6); with
    ``ax``, the wavelet map alone in it, on a colour scale up to ``vmax``."""
    plt = _pyplot()
    from matplotlib.colors import LogNorm

    if ax is not None:
        mesh = _cwt_panel(sg, ax, vmax)
        ax.figure.colorbar(mesh, ax=ax, label="wavelet power")
        return finish(ax.figure, path) if path is not None else ax.figure
    fig, (ax_w, ax_s) = plt.subplots(1, 2, figsize=(12, 4.2), sharey=True)
    T = sg.params.period
    mesh = _cwt_panel(sg, ax_w)
    fig.colorbar(mesh, ax=ax_w, label="wavelet power")
    keep = sg.stft_frequency > 0
    mag = np.maximum(sg.stft_magnitude[keep], sg.stft_magnitude.max() * 1e-6)
    mesh2 = ax_s.pcolormesh(
        sg.stft_t / T,
        sg.stft_frequency[keep],
        mag,
        shading="nearest",
        cmap="jet",
        norm=LogNorm(vmin=mag.max() * 1e-4, vmax=mag.max()),
        rasterized=True,
    )
    fig.colorbar(mesh2, ax=ax_s, label="STFT magnitude")
    ax_s.set_xlabel(TIME_LABEL)
    ax_s.set_title("STFT (Hann)", loc="right", fontsize=9)
    ax_s.set_ylim(sg.frequency.min(), sg.frequency.max())
    ax_s.set_xlim(sg.t[0] / T, sg.t[-1] / T)
    return finish(fig, path)


def comparison_figure(comparison: Any, path: str | Path | None = None) -> Any:
    """Lyapunov maps of the reference and every model on one colour scale
    (Fig. 3 layout), panels lettered a, b, ..."""
    plt = _pyplot()
    maps = list(comparison.maps.values())
    n = len(maps)
    cols = min(n, 2)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(6.2 * cols, 4.6 * rows), squeeze=False)
    finite = np.concatenate([m.values[np.isfinite(m.values)] for m in maps])
    vmin, vmax = (float(finite.min()), float(finite.max())) if finite.size else (-1.0, 1.0)
    for k, (ax, m) in enumerate(zip(axes.flat, maps, strict=False)):
        mesh = ax.pcolormesh(
            m.omega,
            m.f_e,
            np.ma.masked_invalid(m.values),
            cmap=LAMBDA_CMAP,
            norm=lambda_norm(vmin, vmax),
            shading="nearest",
            rasterized=True,
        )
        if m.omega.size > 1 and m.f_e.size > 1 and np.nanmin(m.values) < 0 < np.nanmax(m.values):
            ax.contour(
                m.omega, m.f_e, np.nan_to_num(m.values, nan=-1.0), levels=[0.0], colors="k", linewidths=0.6
            )
        ax.set_title(m.backlash.name + profile_label(m.base, short=True), loc="right", fontsize=9)
        ax.set_xlabel(r"$\omega$")
        ax.set_ylabel("$F_e$")
        panel_letter(ax, "abcdefgh"[k])
        fig.colorbar(mesh, ax=ax, label=LAMBDA_LABEL)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    return finish(fig, path)


def a1_fit_figure(study: Any, path: str | Path | None = None) -> Any:
    """omega1(a1) by both readings (an ``A1Study``, or one ``A1Fit``), the fits
    of eq. (12), the paper's curve, and the residuals of each fit below."""
    plt = _pyplot()
    fig, (ax, ax_r) = plt.subplots(
        2, 1, figsize=(6.4, 5.6), sharex=True, gridspec_kw={"height_ratios": [3, 1.3]}
    )
    if hasattr(study, "jump_fit"):
        fits = [
            (study.zone_fit, "o", APPROX_COLOR),
            (study.other_edge_fit, "^", "seagreen"),
            (study.jump_fit, "s", DEADZONE_COLOR),
        ]
        closes = study.closes
    else:
        fits, closes = [(study, "o", APPROX_COLOR)], None
    fits = [f for f in fits if f[0] is not None]
    a_min = min(f.a1.min() for f, _, _ in fits)
    a_max = max(f.a1.max() for f, _, _ in fits)
    a = np.geomspace(max(a_min / 2, 1.0), a_max * 2, 300)
    for fit, marker, color in fits:
        ax.plot(
            fit.a1, fit.omega1, marker, ms=4, color=color, mfc="none", label=f"{fit.reading or 'measured'}"
        )
        # solid over the fitted a1, dashed where it extrapolates
        inside = (a >= fit.a1.min()) & (a <= fit.a1.max())
        ax.plot(
            a[inside],
            fit.predict(a[inside]),
            "-",
            color=color,
            lw=1,
            label=f"fit: asymptote {fit.asymptote:.4f} ± {fit.asymptote_err:.4f}, r/q = {fit.half:.2f} ± "
            f"{fit.half_err:.2f} (dashed: extrapolated)",
        )
        for part in (a < fit.a1.min(), a > fit.a1.max()):
            ax.plot(a[part], fit.predict(a[part]), "--", color=color, lw=0.8, alpha=0.7)
        ax_r.plot(fit.a1, 1e3 * fit.residuals, marker, ms=4, color=color, mfc="none")
    ax.plot(a, paper.eq12(a), ":", color="0.3", lw=1.2, label="paper eq. (12)")
    if closes is not None:
        ax.axvline(
            closes["a1"], color="0.5", ls="-.", lw=0.8, label=f"2T zone closes, a1 = {closes['a1']:.0f}"
        )
    ax.set_xscale("log")
    ax.set_ylabel(r"$\omega_1$")
    ax.legend(loc="lower left", bbox_to_anchor=(0.0, 1.0), fontsize=6.5, frameon=False, ncol=1)
    ax_r.axhline(0.0, color="0.5", lw=0.6)
    ax_r.set_ylabel(r"residual ($10^{-3}$)")
    ax_r.set_xlabel("$a_1$")
    return finish(fig, path)


def basin_figure(bmap: Any, path: str | Path | None = None) -> Any:
    """Basins of attraction: one colour per attractor, named in the legend."""
    plt = _pyplot()
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    fig, ax = plt.subplots(figsize=(6.2, 5))
    n = len(bmap.attractors)
    colors = ["0.85", "0.6", *(plt.get_cmap("tab10")(i % 10) for i in range(n))]
    ax.pcolormesh(
        bmap.x0,
        bmap.v0,
        bmap.labels + 2,
        cmap=ListedColormap(colors),
        vmin=-0.5,
        vmax=n + 1.5,
        shading="nearest",
        rasterized=True,
    )
    handles = [
        Patch(
            color=colors[i + 2],
            label=f"{a.label}, {100 * a.basin_fraction:.0f} %"
            + ("" if np.isnan(a.exponent) else f", λ = {a.exponent:.3f}"),
        )
        for i, a in enumerate(bmap.attractors)
    ]
    for i, a in enumerate(bmap.attractors):
        ax.plot(a.points[:, 0], a.points[:, 1], ".", ms=3, color="k" if a.period else colors[i + 2])
    if (bmap.labels == -1).any():
        handles.append(Patch(color=colors[1], label="failed / escaped"))
    if (bmap.labels == -2).any():
        handles.append(Patch(color=colors[0], label="unstable orbit"))
    ax.legend(handles=handles, fontsize=7, loc="upper right")
    ax.set_xlabel("$x_0$")
    xdot_ylabel(ax, r"$\dot{x}_0$")
    p = bmap.params
    ax.set_title(rf"basins of attraction, {bmap.backlash.name}, $\omega$={p.omega:g}, $F_e$={p.f_e:g}")
    return finish(fig, path)


def hysteresis_figure(sweep: Any, path: str | Path | None = None) -> Any:
    """Steady maxima for the upward (navy) and downward (red) sweeps, jumps marked."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 4))
    for maxima, color, dx in ((sweep.up, "navy", 0.0), (sweep.down, DEADZONE_COLOR, 0.0)):
        for v, m in zip(sweep.values, maxima, strict=True):
            ax.plot(np.full(m.size, v + dx), m, ".", ms=1.5, color=color)
    for j in sweep.jumps_up:
        ax.axvline(j, color="navy", ls="--", lw=0.8)
    for j in sweep.jumps_down:
        ax.axvline(j, color=DEADZONE_COLOR, ls=":", lw=0.8)
    ax.plot([], [], "s", color="navy", label=f"up (jumps at {', '.join(f'{j:.3g}' for j in sweep.jumps_up)})")
    ax.plot(
        [],
        [],
        "s",
        color=DEADZONE_COLOR,
        label=f"down (jumps at {', '.join(f'{j:.3g}' for j in sweep.jumps_down)})",
    )
    ax.legend(fontsize=8)
    ax.set_xlabel(PARAMETER_LABEL[sweep.parameter])
    ax.set_ylabel("maxima of $x$")
    ax.set_title(f"{sweep.backlash.name}: parameter sweep up and down, state carried")
    return finish(fig, path)


def multistability_figure(mmap: Any, path: str | Path | None = None) -> Any:
    """Number of coexisting attractors over (omega, F_e)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    top = max(int(mmap.counts.max()), 1)
    cmap = plt.get_cmap("viridis", top + 1).with_extremes(bad="lightgrey")  # a failed chunk's row (count -1)
    mesh = ax.pcolormesh(
        mmap.omega,
        mmap.f_e,
        np.ma.masked_less(mmap.counts, 0),
        cmap=cmap,
        vmin=-0.5,
        vmax=top + 0.5,
        shading="nearest",
        rasterized=True,
    )
    fig.colorbar(mesh, ax=ax, label="attractors found", ticks=range(top + 1))
    ax.set_xlabel(PARAMETER_LABEL[mmap.axes[0]])
    ax.set_ylabel(PARAMETER_LABEL[mmap.axes[1]])
    ax.set_title(
        f"{mmap.backlash.name}: multistability, {len(mmap.settings['initial_conditions'])} initial states"
    )
    return finish(fig, path)


def mesh_force_figure(resp: Any, path: str | Path | None = None, periods: int = 20) -> Any:
    """Dynamic mesh force (N) over the last ``periods`` mesh periods with the static force."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(9, 3.4))
    T = 2 * np.pi / (resp.params.omega * resp.gear.omega0)
    keep = resp.t >= resp.t[-1] - periods * T
    ax.plot(resp.t[keep] * 1e3, resp.mesh_force[keep] / 1e3, color=DEADZONE_COLOR, lw=0.8, label="mesh force")
    ax.axhline(resp.static_force / 1e3, color="k", ls="--", lw=0.8, label="static force")
    ax.set_xlabel("t [ms]")
    ax.set_ylabel("F [kN]")
    ax.set_title(
        f"{resp.backlash.name}, omega = {resp.params.omega:g}: dynamic factor "
        f"{resp.dynamic_factor:.2f}, contact loss {100 * resp.contact_loss:.0f} %"
    )
    ax.legend(fontsize=8)
    return finish(fig, path)


#: How each special point of a continued branch is drawn: marker, colour, label.
_SPECIAL_STYLE = {
    "fold": ("o", "black", "fold (multiplier +1)"),
    "period-doubling": ("D", "#8e44ad", "period doubling (multiplier -1)"),
    "grazing": ("^", "#d35400", "grazing (impacts change)"),
}
_MEASURE_LABEL = {
    "max_x": r"max $x$",
    "min_x": r"min $x$",
    "peak_to_peak": "peak-to-peak $x$",
    "rms": "RMS of $x$",
}
_PERIOD_COLORS = ("#1f3a93", "#16a085", "#b7950b", "#7f8c8d")


def response_curve_figure(
    branch: Any,
    path: str | Path | None = None,
    measure: str = "max_x",
    diagram: Any = None,
    sweep: Any = None,
    ax: Any = None,
) -> Any:
    """A continued branch (and those switched onto) as a response curve:
    ``measure`` over the parameter, stable solid, unstable dashed, colour by
    period, special points marked; the brute-force maxima of ``diagram``
    (grey dots) and the hysteresis ``sweep`` (up and down maxima, small
    markers) under it."""
    if measure not in _MEASURE_LABEL:
        raise InputError(f"measure must be one of {', '.join(_MEASURE_LABEL)}, got {measure!r}")
    own = ax is None
    fig, ax = _fig_ax(ax, (7.5, 4.6))
    if diagram is not None:
        for v, mx in zip(diagram.values, diagram.maxima, strict=True):
            ax.plot(np.full(mx.size, v), mx, ".", ms=1.5, color="0.65", zorder=1)
        ax.plot([], [], ".", color="0.65", label="brute force: maxima of $x$")
    if sweep is not None:
        for maxima, marker, label in ((sweep.up, "^", "sweep up"), (sweep.down, "v", "sweep down")):
            top = [m.max() if m.size else np.nan for m in maxima]
            ax.plot(sweep.values, top, marker, ms=3, mfc="none", color="0.35", lw=0, label=label, zorder=2)
    periods_drawn: set[int] = set()
    for br in branch.walk():
        y = br.measures[measure]
        color = _PERIOD_COLORS[min(int(np.log2(br.period)), len(_PERIOD_COLORS) - 1)]
        # each segment takes the stability of its end that is not a special
        # point (there a multiplier is on the unit circle); runs of equal
        # stability are drawn as one line
        special_at = {p.index for p in br.special}
        seg_stable = [bool(br.stable[i + 1] if i in special_at else br.stable[i]) for i in range(len(br) - 1)]
        start = 0
        for i in range(1, len(seg_stable) + 1):
            if i == len(seg_stable) or seg_stable[i] != seg_stable[start]:
                seg = slice(start, i + 1)
                ax.plot(
                    br.values[seg],
                    y[seg],
                    color=color,
                    lw=1.4,
                    ls="-" if seg_stable[start] else "--",
                    zorder=3,
                )
                start = i
        if br.period not in periods_drawn:
            periods_drawn.add(br.period)
            ax.plot([], [], color=color, lw=1.4, label=f"period {br.period}T")
    ax.plot([], [], color="0.2", ls="--", lw=1.0, label="unstable")
    seen: set[str] = set()
    for br in branch.walk():
        for p in br.special:
            if "rejoins" in p.note:
                continue
            marker, color, label = _SPECIAL_STYLE[p.kind]
            ax.plot(
                [p.value],
                [p.measures[measure]],
                marker,
                color=color,
                ms=5,
                mfc="white",
                mew=1.3,
                zorder=4,
                label=None if p.kind in seen else label,
            )
            seen.add(p.kind)
    # below the axes: above them it would meet the title, inside it the curves
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=4, fontsize=7, frameon=False)
    ax.set_xlabel(PARAMETER_LABEL[branch.parameter])
    ax.set_ylabel(_MEASURE_LABEL[measure])
    ax.set_title(f"{branch.backlash.name}: periodic orbits by continuation", loc="right", fontsize=9)
    return finish(fig, path) if own or path is not None else fig


#: Regime codes of an operating map and their names, in the order of
#: increasing violence (drawn in that order by :func:`regime_figure`).
NO_IMPACT, SINGLE_SIDED, DOUBLE_SIDED, CHAOTIC, FAILED = 0, 1, 2, 3, -1
REGIMES = {
    NO_IMPACT: "no impact",
    SINGLE_SIDED: "single-sided impact",
    DOUBLE_SIDED: "double-sided impact",
    CHAOTIC: "chaotic",
}
#: Colours of the impact regimes, from calm to violent.
_REGIME_COLORS = ("#2e86c1", "#27ae60", "#f39c12", "#c0392b")


def regime_figure(rmap: Any, path: str | Path | None = None) -> Any:
    """Impact regimes (left) and dynamic factor (right) over motor speed and
    drive torque, the gear's rated point starred."""
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.ticker import MaxNLocator

    plt = _pyplot()
    fig, (ax_r, ax_k) = plt.subplots(1, 2, figsize=(12, 4.6), sharey=True)
    cmap = ListedColormap(_REGIME_COLORS).with_extremes(bad="0.85")
    codes = np.ma.masked_less(rmap.regime, 0)
    ax_r.pcolormesh(
        rmap.rpm,
        rmap.torque,
        codes,
        cmap=cmap,
        norm=BoundaryNorm(np.arange(-0.5, 4.5), 4),
        shading="nearest",
        rasterized=True,
    )
    for code, name in REGIMES.items():
        share = float(np.mean(rmap.regime == code))
        ax_r.plot([], [], "s", color=_REGIME_COLORS[code], label=f"{name} ({100 * share:.0f} %)")
    if (rmap.regime < 0).any():
        ax_r.plot([], [], "s", color="0.85", label="integration failed")
    _legend_above(ax_r)
    ax_r.set_ylabel("drive torque / N m")
    mesh = ax_k.pcolormesh(
        rmap.rpm,
        rmap.torque,
        np.ma.masked_invalid(rmap.dynamic_factor),
        cmap="viridis",
        shading="nearest",
        rasterized=True,
    )
    fig.colorbar(mesh, ax=ax_k, label="dynamic factor (max mesh force / static force)")
    for ax in (ax_r, ax_k):
        ax.plot([rmap.gear.speed_rpm], [rmap.gear.M_N], "*", color="white", mec="black", ms=13, label=None)
        ax.set_xlabel("motor speed / min$^{-1}$")
        ax.xaxis.set_major_locator(MaxNLocator(5))
    ax_k.set_title(
        f"{rmap.backlash.name}; star: rated {rmap.gear.speed_rpm:g} min$^{{-1}}$, {rmap.gear.M_N:.1f} N m",
        loc="right",
        fontsize=9,
    )
    panel_letter(ax_r, "a")
    panel_letter(ax_k, "b")
    return finish(fig, path)


#: How each kind of bifurcation curve is drawn.
CURVE_STYLE = {
    "fold": {"color": "black", "ls": "-", "lw": 1.4},
    "period-doubling": {"color": "#1b9e77", "ls": "-", "lw": 1.4},
    "grazing": {"color": "#7570b3", "ls": "--", "lw": 1.2},
}
#: Markers of the codimension-two points.
CODIM2_MARKER = {"cusp": "^", "fold-grazing": "o", "period-doubling-grazing": "s"}


def curves_figure(
    curve_set: Any, lyap_map: Any = None, path: str | Path | None = None, ax: Any = None
) -> Any:
    """Bifurcation curves in their parameter plane, over a Lyapunov map when given:
    folds black, period doublings green (thinner for higher periods), grazings
    dashed purple, codimension-two points marked."""
    plt = _pyplot()
    if ax is None:
        fig, ax = plt.subplots(figsize=(7.0, 5.0))
    else:
        fig = ax.figure
    if lyap_map is not None:
        lyapunov_map_figure(lyap_map, ax=ax)
    labelled: set[str] = set()
    for c in curve_set.curves:
        style = dict(CURVE_STYLE[c.kind])
        if c.kind == "period-doubling" and c.period > 1:
            style["lw"] = style["lw"] / c.period**0.5
        label = f"{c.kind} (period {c.period})"
        ax.plot(c.points[:, 0], c.points[:, 1], label=None if label in labelled else label, **style)
        labelled.add(label)
    for p in curve_set.codim2:
        marker = CODIM2_MARKER.get(p["kind"], "D")
        label = p["kind"] if p["kind"] not in labelled else None
        ax.plot(p["x"], p["y"], marker, mfc="white", mec="red", ms=6, mew=1.3, label=label)
        labelled.add(p["kind"])
    (x0, x1), (y0, y1) = curve_set.window
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_xlabel(PARAMETER_LABEL[curve_set.axes[0]])
    ax.set_ylabel(PARAMETER_LABEL[curve_set.axes[1]])
    ax.set_title(f"{curve_set.backlash.name}: bifurcation curves")
    ax.legend(fontsize=7, loc="upper right", framealpha=0.85)
    return finish(fig, path)
