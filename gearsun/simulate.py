"""Time series of the gear model: samples, stroboscopic Poincaré points,
extrema of x (roots of x' = 0) and the dead zone's kink times."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gearsun import _core, _validate
from gearsun._core import SolverOptions
from gearsun.errors import InputError
from gearsun.params import Backlash, ModelParams
from gearsun.results import load_npz, save_npz, short_repr

_ARRAYS = (
    "t",
    "x",
    "v",
    "poincare",
    "extrema_t",
    "extrema_x",
    "extrema_v",
    "extrema_is_max",
    "kink_times",
    "kink_x",
)


@dataclass(frozen=True)
class Trajectory:
    """One integration of eq. (5) and the settings that produced it.

    ``t, x, v`` are the uniform samples over the recorded window (the first at
    ``transient * T``, the last at ``(transient + periods) * T``); ``poincare``
    is (periods, 2) with the state at ``t = (transient + n + phase) T``;
    ``extrema_*`` are the local extrema of x in the window, located as roots
    of x' = 0 (``extrema_v`` is x' there, zero to the root tolerance);
    ``kink_times`` the times at which |x| crossed 1 (dead zone) or |a2 x| crossed 1
    (modified cubic), ``kink_x`` x there.
    ``stats``: the work along the whole run, transient included: integrator
    ``steps`` and ``rhs_evals``, ``closed_form_steps`` (the flight and
    contact-basis evaluations of the dead zone, and of the log model at
    a1 >= 500 outside its bands, where no integrator step is taken;
    building the basis, once per parameter point, is not counted),
    integrator ``restarts``; ``kinks`` the kink crossings in the recorded
    window (as many as ``kink_times`` holds when kinks are recorded) and
    ``kinks_with_transient`` those of the whole run.
    """

    __repr__ = short_repr

    params: ModelParams
    backlash: Backlash
    t: np.ndarray
    x: np.ndarray
    v: np.ndarray
    poincare: np.ndarray
    extrema_t: np.ndarray
    extrema_x: np.ndarray
    extrema_v: np.ndarray
    extrema_is_max: np.ndarray
    kink_times: np.ndarray
    kink_x: np.ndarray
    stats: dict[str, int]
    settings: dict[str, Any] = field(default_factory=dict)

    @property
    def period(self) -> float:
        """The forcing period 2 pi / omega."""
        return self.params.period

    @property
    def final_state(self) -> tuple[float, float]:
        """(x, v) at the end of the window."""
        return float(self.settings["x_end"]), float(self.settings["v_end"])

    def save(self, path: str | Path) -> Path:
        """Write to an ``.npz`` file with the parameters that made it."""
        meta = {
            "params": self.params.to_dict(),
            "backlash": self.backlash.to_dict(),
            "stats": self.stats,
            "settings": self.settings,
        }
        return save_npz(path, "trajectory", meta, {k: getattr(self, k) for k in _ARRAYS})

    @classmethod
    def load(cls, path: str | Path) -> Trajectory:
        """Read a file written by :meth:`save`."""
        meta, arrays = load_npz(path, "trajectory")
        return cls(
            params=ModelParams(**meta["params"]),
            backlash=Backlash.from_dict(meta["backlash"]),
            stats=meta["stats"],
            settings=meta["settings"],
            **arrays,
        )

    def plot(self, path: str | Path | None = None) -> Any:
        """Time history and phase portrait with the Poincaré points."""
        from gearsun import plots

        return plots.trajectory_figure(self, path)


def simulate(
    params: ModelParams,
    backlash: Backlash,
    periods: int,
    samples_per_period: int = 64,
    transient: int = 0,
    x0: float = 0.0,
    v0: float = 0.0,
    rtol: float = 1e-9,
    atol: float = 1e-11,
    *,
    poincare_phase: float = 0.0,
    extrema: bool = True,
    kinks: bool = True,
    method: str = "auto",
    max_step: float = 0.0,
    max_steps: int = 100000,
    free_flight: bool = True,
    contact_basis: bool = True,
) -> Trajectory:
    """Integrate eq. (5) and record the window after ``transient`` periods.

    The dead zone is integrated exactly, region by region: every |x| = 1 is
    root-located and the motion restarts in the new region.

    Parameters
    ----------
    params, backlash:
        The model.
    periods:
        Forcing periods recorded (> 0).
    samples_per_period:
        Uniform samples per forcing period (0: none, only events and Poincaré points).
    transient:
        Forcing periods integrated and discarded first.
    x0, v0:
        Initial state at t = 0.
    rtol, atol, method, max_step, max_steps:
        Integrator settings (see :class:`gearsun.SolverOptions`).
    poincare_phase:
        Phase in [0, 1) of the stroboscopic points within the period.
    extrema, kinks:
        Whether to record extrema of x and kink times.
    free_flight:
        Dead zone: evaluate the motion inside the backlash (f = 0, a linear
        equation) in closed form.
    contact_basis:
        Dead zone: evaluate the contact phases (linear, T-periodic
        coefficients) from their Floquet basis instead of integrating each
        (see :class:`gearsun.SolverOptions`).

    Examples
    --------
    >>> traj = simulate(ModelParams.paper().replace(omega=0.5), Backlash.deadzone(), periods=5,
    ...                 transient=100)
    >>> traj.x.shape, traj.poincare.shape
    ((321,), (5, 2))
    """
    periods = _validate.count("periods", periods, minimum=1)
    samples_per_period = _validate.count("samples_per_period", samples_per_period, minimum=0, maximum=10**6)
    transient = _validate.count("transient", transient, minimum=0)
    x0 = _validate.real("x0", x0)
    v0 = _validate.real("v0", v0)
    poincare_phase = _validate.real("poincare_phase", poincare_phase, minimum=0.0)
    if poincare_phase >= 1.0:
        raise InputError(f"poincare_phase must be < 1, got {poincare_phase}")
    if periods * max(samples_per_period, 1) > 10**9:
        raise InputError("periods * samples_per_period is too large (> 1e9 samples)")
    options = SolverOptions(
        rtol=rtol,
        atol=atol,
        method=method,
        max_step=max_step,
        max_steps=max_steps,
        free_flight=free_flight,
        contact_basis=contact_basis,
    )
    with _core.Solver(params, backlash, options) as solver:
        out = solver.simulate(
            x0=x0,
            v0=v0,
            transient=transient,
            periods=periods,
            samples_per_period=samples_per_period,
            poincare_phase=poincare_phase,
            extrema=extrema,
            kinks=kinks,
        )
    settings = {
        "periods": periods,
        "samples_per_period": samples_per_period,
        "transient": transient,
        "x0": x0,
        "v0": v0,
        "poincare_phase": poincare_phase,
        "rtol": rtol,
        "atol": atol,
        "method": method,
        "max_step": max_step,
        "max_steps": max_steps,
        "free_flight": free_flight,
        "contact_basis": contact_basis,
        "x_end": out["x_end"],
        "v_end": out["v_end"],
    }
    return Trajectory(
        params=params,
        backlash=backlash,
        stats=out["stats"],
        settings=settings,
        **{k: out[k] for k in _ARRAYS},
    )
