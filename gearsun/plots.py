"""Matplotlib figures.  Every function takes a result object and returns the
figure; with a path it also writes the file (PNG, PDF or SVG by extension)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from gearsun.simulate import Trajectory

DEADZONE_COLOR = "#c0392b"  # red, as in the paper's time histories
APPROX_COLOR = "navy"


def _pyplot() -> Any:
    import matplotlib

    if matplotlib.get_backend().lower() not in ("agg", "pdf", "svg") and not _has_display():
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _has_display() -> bool:
    import os

    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def finish(fig: Any, path: str | Path | None) -> Any:
    """Lay out ``fig`` and write it to ``path`` when given."""
    fig.tight_layout()
    if path is not None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=150)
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
    ax_t.set_xlabel(r"$\tau / T$")
    ax_t.set_ylabel("$x$")
    p = traj.params
    ax_t.set_title(rf"{traj.backlash.name}: $\omega$={p.omega:g}, $F_e$={p.f_e:g}")
    ax_p.set_xlabel("$x$")
    ax_p.set_ylabel(r"$\dot x$")
    ax_p.set_title("phase portrait")
    ax_p.legend(loc="best", fontsize=8)
    return finish(fig, path)


def backlash_figure(models: list[Any], path: str | Path | None = None, x_max: float = 3.0) -> Any:
    """f(x) of several backlash models against the dead zone (paper Fig. 2)."""
    from gearsun.params import Backlash

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(5, 4))
    x = np.linspace(-x_max, x_max, 1201)
    ax.plot(x, Backlash.deadzone()(x), color=DEADZONE_COLOR, lw=2, label="dead zone")
    for m in models:
        ax.plot(x, m(x), lw=1.2, label=m.name)
    ax.set_xlabel("$x$")
    ax.set_ylabel("$f(x)$")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return finish(fig, path)


def lyapunov_map_figure(lmap: Any, ax: Any = None, path: str | Path | None = None) -> Any:
    """Rainbow map of the largest exponent over (omega, F_e) with the zero contour (Fig. 3)."""
    plt = _pyplot()
    if ax is None:
        fig, ax = plt.subplots(figsize=(6.4, 4.8))
    else:
        fig = ax.figure
    values = np.ma.masked_invalid(lmap.values)
    mesh = ax.pcolormesh(lmap.omega, lmap.f_e, values, cmap="rainbow", shading="nearest", rasterized=True)
    if values.count() and lmap.omega.size > 1 and lmap.f_e.size > 1 and values.min() < 0 < values.max():
        ax.contour(lmap.omega, lmap.f_e, values.filled(-1.0), levels=[0.0], colors="k", linewidths=0.6)
    fig.colorbar(mesh, ax=ax, label=r"largest Lyapunov exponent $\lambda$")
    ax.set_xlabel(r"$\omega$")
    ax.set_ylabel(r"$F_e$")
    ax.set_title(f"{lmap.backlash.name}, zero initial conditions")
    return finish(fig, path)
