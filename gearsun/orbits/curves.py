"""Two-parameter continuation of the codimension-one bifurcations of
kT-periodic orbits: fold curves (a multiplier at +1), period-doubling curves
(at -1) and grazing curves (an extremum of the orbit on a kink, |x| = 1 for
the dead zone, 1/a2 for the modified cubic), with the codimension-two points
on them located.

Each curve solves the standard extended system on the stroboscopic map,
u = (x, v, p1, p2):

    P^k(z) - z = 0,   c(z, p) = 0,

with c = det(M - I) for a fold, det(M + I) for a period doubling (M the
monodromy matrix the C core integrates with the orbit) and the distance of
the orbit's extremum from the kink for a grazing: three equations in four
unknowns, a curve followed by pseudo-arclength continuation in coordinates
scaled by the window, its Jacobian by central differences.

What can meet on these curves is limited by the flow's volume contraction:
det M = exp(-2 h k T) lies in (0, 1) (Liouville: the divergence of eq. (5)
is -2h), so two multipliers are never both on the unit circle. There is no
Neimark-Sacker (a complex pair has modulus exp(-h k T) < 1), and no
fold-flip, 1:1 or 1:2 resonance (their multiplier pairs (1, -1), (1, 1),
(-1, -1) have determinants -1 and 1). What remains, and is located: cusps on
fold curves (where the curve's projection onto the parameter plane turns
back, its tangent's parameter part through zero) and the nonsmooth points
where a fold or period-doubling curve meets grazing (the number of kink
crossings per period changes along the curve)."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import brentq

from gearsun import _validate
from gearsun.errors import InputError, SolverError
from gearsun.orbits.shooting import (
    ConvergenceError,
    StroboscopicMap,
    augmented_newton,
    multipliers,
    solver_options,
)
from gearsun.params import Backlash, ModelParams, model_at, parameter_value
from gearsun.results import load_json, save_json, short_repr

FOLD, PERIOD_DOUBLING, GRAZING = "fold", "period-doubling", "grazing"
KINDS = (FOLD, PERIOD_DOUBLING, GRAZING)
#: Largest move of the multiplier that is not on the unit circle in one step.
_MAX_MULTIPLIER_MOVE = 0.1
_CORRECTOR_ITER = 8
#: The defining condition's tolerance (det(M -+ I), or the extremum's distance from the kink).
_CONDITION_TOL = 1e-7
#: An extremum this close to a kink (in x) is on it (where the steps have shrunk to the floor).
_AT_KINK = 1e-4
#: A fold or period-doubling curve whose orbit stays this close to a kink (in x) at two
#: consecutive points meets grazing.
_NEAR_GRAZING = 1e-6


def kink_position(backlash: Backlash) -> float | None:
    """|x| at the kinks of f (where f' jumps), None for a smooth model."""
    if backlash.model == "deadzone":
        return 1.0
    if backlash.model == "modcubic":
        return 1.0 / float(backlash.a2)
    return None


@dataclass
class Curve:
    """A continued curve of one codimension-one bifurcation in two parameters.

    ``points`` (n, 2) the (axes[0], axes[1]) values; ``states`` (n, 2) the
    orbit's stroboscopic point at t = 0; ``multipliers`` (n, 2) complex,
    largest modulus first; ``kinks`` kink crossings per orbit; ``special``
    the codimension-two points located on it (kind, index, x, y, note);
    ``stop`` why each end stopped (two reasons: the curve runs both ways
    from its seed)."""

    __repr__ = short_repr

    kind: str
    period: int
    axes: tuple[str, str]
    points: np.ndarray
    states: np.ndarray
    multipliers: np.ndarray
    kinks: np.ndarray
    special: list[dict[str, Any]]
    stop: list[str]
    backlash: Backlash
    base: ModelParams
    settings: dict[str, Any] = field(default_factory=dict)

    def __len__(self) -> int:
        return int(self.points.shape[0])

    def to_dict(self) -> dict[str, Any]:
        """Plain data (for JSON and :meth:`save`)."""
        return {
            "kind": self.kind,
            "period": self.period,
            "axes": list(self.axes),
            "points": self.points.tolist(),
            "states": self.states.tolist(),
            "multipliers": [[[float(m.real), float(m.imag)] for m in row] for row in self.multipliers],
            "kinks": self.kinks.tolist(),
            "special": self.special,
            "stop": self.stop,
            "backlash": self.backlash.to_dict(),
            "base": self.base.to_dict(),
            "settings": self.settings,
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Curve:
        """The inverse of :meth:`to_dict`, with its input checked."""
        try:
            kind = str(d["kind"])
            if kind not in KINDS:
                raise InputError(f"unknown curve kind {kind!r}")
            mu = np.array(d["multipliers"], dtype=float)
            return cls(
                kind=kind,
                period=int(d["period"]),
                axes=(str(d["axes"][0]), str(d["axes"][1])),
                points=np.array(d["points"], dtype=float).reshape(-1, 2),
                states=np.array(d["states"], dtype=float).reshape(-1, 2),
                multipliers=(mu[..., 0] + 1j * mu[..., 1]).reshape(-1, 2),
                kinks=np.array(d["kinks"], dtype=int),
                special=list(d["special"]),
                stop=[str(s) for s in d["stop"]],
                backlash=Backlash.from_dict(d["backlash"]),
                base=ModelParams(**d["base"]),
                settings=dict(d.get("settings", {})),
            )
        except (KeyError, TypeError, ValueError, IndexError) as exc:
            raise InputError(f"not a bifurcation curve: {exc}") from exc

    def save(self, path: str | Path) -> Path:
        """Write the curve as JSON (atomically), with the parameters that made it."""
        return save_json(path, "bifurcation-curve", {"curve": self.to_dict()})

    @classmethod
    def load(cls, path: str | Path) -> Curve:
        """Read a file written by :meth:`save`."""
        data = load_json(path, "bifurcation-curve")
        if not isinstance(data.get("curve"), dict):
            raise InputError(f"{path} holds no curve")
        return cls.from_dict(data["curve"])

    def plot(self, ax: Any = None, **style: Any) -> Any:
        """Draw the curve in its parameter plane (matplotlib axes returned)."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(5, 4))
        colors = {FOLD: "black", PERIOD_DOUBLING: "tab:green", GRAZING: "tab:purple"}
        line = "-" if self.kind != GRAZING else "--"
        ax.plot(self.points[:, 0], self.points[:, 1], line, color=colors[self.kind], **style)
        for s in self.special:
            ax.plot(s["x"], s["y"], "o", mfc="white", mec="red", ms=5)
        ax.set_xlabel(self.axes[0])
        ax.set_ylabel(self.axes[1])
        return ax


class _System:
    """The extended system of one curve and its Jacobian, in scaled coordinates
    q = (x, v, (p1 - lo1) / w1, (p2 - lo2) / w2)."""

    def __init__(
        self,
        base: ModelParams,
        backlash: Backlash,
        axes: tuple[str, str],
        window: tuple[tuple[float, float], tuple[float, float]],
        period: int,
        kind: str,
        rtol: float,
        atol: float,
    ) -> None:
        self.base, self.backlash, self.axes, self.kind = base, backlash, axes, kind
        self.window = window
        self.period, self.rtol, self.atol = period, rtol, atol
        self.fmap = StroboscopicMap(
            base, backlash, axes[0], period, solver_options(rtol, atol, continued=backlash)
        )
        self.scale = np.array([1.0, 1.0, window[0][1] - window[0][0], window[1][1] - window[1][0]])
        self.offset = np.array([0.0, 0.0, window[0][0], window[1][0]])
        self.kink = kink_position(backlash)
        #: the finite differences' direction (backward where forward ones straddle a grazing)
        self.fd_sign = 1.0
        if kind == GRAZING and self.kink is None:
            raise InputError(f"{backlash.name} has no kinks: no grazing curves")

    def u(self, q: np.ndarray) -> np.ndarray:
        return self.offset + self.scale * q

    def q(self, u: np.ndarray) -> np.ndarray:
        return (u - self.offset) / self.scale

    def _set_second(self, value: float) -> None:
        # the first axis is the map's own parameter; the second is set into
        # the map's base before each evaluation (a new handle only for a1)
        self.fmap.base, self.fmap.backlash = model_at(self.base, self.backlash, self.axes[1], value)

    def flow(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        self._set_second(float(u[3]))
        return self.fmap(u[:2], float(u[2]))

    def record(self, u: np.ndarray) -> dict[str, Any]:
        self._set_second(float(u[3]))
        return self.fmap.record(u[:2], float(u[2]), samples_per_period=0)

    def condition(self, u: np.ndarray, m: np.ndarray) -> float:
        if self.kind == FOLD:
            return float(np.linalg.det(m - np.eye(2)))
        if self.kind == PERIOD_DOUBLING:
            return float(np.linalg.det(m + np.eye(2)))
        gap = self.contact(u)[1]
        if gap is None:
            raise ConvergenceError("the orbit has no extremum to graze")
        return gap

    def residual(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        u = self.u(q)
        if (u[2] <= 0 and self.axes[0] in ("omega", "h")) or (u[3] <= 0 and self.axes[1] in ("omega", "h")):
            raise ConvergenceError("the curve left the parameters' range")
        try:
            pz, m = self.flow(u)
        except InputError as exc:
            # a diverging Newton iterate outside the model's domain (omega
            # = 1e6, say) is a failed correction, which the corrector's
            # retries and the step control handle, not the seed's end
            raise ConvergenceError(f"the curve left the parameters' range: {exc}") from exc
        return np.concatenate([pz - u[:2], [self.condition(u, m)]]), m

    def jacobian(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """F(q), M and dF/dq (3 x 4): the orbit rows' state columns are M - I
        (the monodromy, exact), the rest forward differences (one flow per
        column: Newton needs a good Jacobian, not an exact one; the point's
        accuracy is the residual's)."""
        f0, m0 = self.residual(q)
        jac = np.empty((3, 4))
        for i in range(4):
            d = self.fd_sign * 1e-7 * max(1.0, abs(q[i]))
            e = np.zeros(4)
            e[i] = d
            jac[:, i] = (self.residual(q + e)[0] - f0) / d
        jac[:2, :2] = m0 - np.eye(2)
        return f0, m0, jac

    def contact(self, u: np.ndarray) -> tuple[int, float | None]:
        """From one recording of the orbit at u (unscaled): its kink crossings per period, and
        |x| - kink at its extremum nearest a kink (signed: > 0 beyond it;
        None without an extremum or a kink)."""
        if self.kink is None:
            return 0, None
        rec = self.record(u)
        ext = np.abs(rec["extrema_x"])
        gap = float(ext[np.argmin(np.abs(ext - self.kink))] - self.kink) if ext.size else None
        return int(rec["kink_times"].size), gap

    def grazing_distance(self, q: np.ndarray) -> float:
        """How far the orbit's extremum nearest a kink is from it (in x; inf without one)."""
        gap = self.contact(self.u(q))[1]
        return math.inf if gap is None else abs(gap)

    def kinks(self, q: np.ndarray) -> int:
        return self.contact(self.u(q))[0]

    def tighten(self) -> bool:
        """Integrate 10x tighter from now on (False at the floor, rtol 1e-13)."""
        if self.rtol <= 1e-13:
            return False
        self.fmap.close()
        self.rtol, self.atol = self.rtol / 10, self.atol / 10
        opts = solver_options(self.rtol, self.atol, continued=self.backlash)
        self.fmap = StroboscopicMap(self.base, self.backlash, self.axes[0], self.period, opts)
        return True

    def close(self) -> None:
        self.fmap.close()


def _tangent(jac: np.ndarray, previous: np.ndarray | None) -> np.ndarray:
    t = np.linalg.svd(jac)[2][-1]
    if previous is not None and float(t @ previous) < 0:
        t = -t
    return t


def _correct(
    sys: _System, q_pred: np.ndarray, direction: np.ndarray, tol: float, may_tighten: bool = False
) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Newton on [F(q); direction . (q - q_pred)] = 0; (q, M, dF, iterations).

    A failed corrector is tried again: with a kink, with backward
    differences (next to a grazing the flow is smooth on one side only, an
    orbit that crosses the kink depending on the state like a square root,
    and forward differences that straddle it give a Jacobian Newton diverges
    with); then with the flow integrated 10x tighter for the rest of the
    curve, where ``may_tighten`` (at the seed: a stiff smooth model's
    det(M - I) can carry more noise than its tolerance, 4e-7 for log
    a1 = 6980 at rtol 1e-10, 5e-8 at 1e-11; along the curve a failure is
    a step too long, and the step is halved instead)."""

    def run() -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
        # the defining condition carries the integration's noise (det(M - I)
        # from tangents integrated at rtol: about 1e-9 for a stiff log model),
        # so it is held to its own, looser tolerance, and the step to 1e-8
        return augmented_newton(
            sys.jacobian,
            q_pred,
            direction,
            step_small=lambda dq, q: float(np.linalg.norm(dq)) < 1e-8,
            converged=lambda f, q: float(np.linalg.norm(f[:2])) < tol and abs(float(f[2])) < _CONDITION_TOL,
            iterations=_CORRECTOR_ITER,
        )

    tighter = may_tighten and sys.rtol > 1e-13
    try:
        return run()
    except (ConvergenceError, SolverError):
        if sys.kink is None and not tighter:
            raise
    if sys.kink is not None:
        sys.fd_sign = -1.0
        try:
            return run()
        except (ConvergenceError, SolverError):
            if not tighter:
                raise
        finally:
            sys.fd_sign = 1.0
    sys.tighten()
    return run()


def _other_multiplier(kind: str, m: np.ndarray) -> complex:
    """The multiplier that is not the critical one (+1 for a fold, -1 for a
    period doubling), or the larger one for a grazing."""
    mu = multipliers(m)
    if kind == FOLD:
        return complex(mu[int(np.argmax(np.abs(mu - 1.0)))])
    if kind == PERIOD_DOUBLING:
        return complex(mu[int(np.argmax(np.abs(mu + 1.0)))])
    return complex(mu[0])


def _march(
    sys: _System,
    q0: np.ndarray,
    t0: np.ndarray,
    m0: np.ndarray,
    step: float,
    min_step: float,
    max_step: float,
    max_points: int,
    tol: float,
) -> tuple[list[tuple[np.ndarray, np.ndarray, int]], list[dict[str, Any]], str]:
    """Follow the curve from q0 along t0; the accepted points (q, M, kink
    crossings per orbit), the special points between them and the stop
    reason."""
    special: list[dict[str, Any]] = []
    q, t, m, ds = q0, t0, m0, step
    k = sys.kinks(q)
    pts = [(q0, m0, k)]
    was_near = False
    while len(pts) < max_points:
        try:
            q_new, m_new, jac, it = _correct(sys, q + ds * t, t, tol)
            ok = float(np.linalg.norm(q_new - (q + ds * t))) <= 0.5 * ds
            ok = ok and abs(_other_multiplier(sys.kind, m_new) - _other_multiplier(sys.kind, m)) <= (
                _MAX_MULTIPLIER_MOVE
            )
        except (ConvergenceError, SolverError):
            ok = False
        if not ok:
            ds *= 0.5
            if ds < min_step:
                # a fold or period-doubling curve that meets grazing ends in a
                # nonsmooth point: the orbit's sensitivity to the state blows up
                # there (an extremum on the kink), and no step resolves it
                if sys.kind != GRAZING and sys.kink is not None and sys.grazing_distance(q) < _AT_KINK:
                    special.append(
                        _point(
                            sys, q, f"{sys.kind}-grazing", len(pts) - 1, f"the {sys.kind} curve meets grazing"
                        )
                    )
                    return pts, special, "meets grazing (a nonsmooth codimension-two point)"
                return pts, special, "step-size floor"
            continue
        t_new = _tangent(jac, t)
        # a cusp: the tangent's parameter part turns back
        if sys.kind == FOLD and float(t[2:] @ t_new[2:]) < 0:
            special.append(_locate_cusp(sys, q, t, ds, tol, len(pts)))
        k_new, gap = sys.contact(sys.u(q_new))
        if sys.kink is not None and sys.kind != GRAZING and k_new != k:
            special.append(_locate_grazing(sys, q, t, ds, tol, k, len(pts)))
        q, t, m, k = q_new, t_new, m_new, k_new
        pts.append((q, m, k))
        near = sys.kind != GRAZING and gap is not None and abs(gap) < _NEAR_GRAZING
        if near and was_near:
            # the curve has reached grazing without crossing it: closer, a fold
            # or period doubling runs along the grazing curve (at gaps of
            # 1e-8 over 1e-3 of omega, found on the dead zone's period-2
            # folds) in steps the orbit's square-root sensitivity keeps
            # below 1e-5 (its kink count flipping from step to step), with
            # nothing more to learn. One point that lands near a kink is not
            # enough: a curve that crosses grazing transversally can land
            # within 1e-6 of it with smaller steps.
            note = f"the {sys.kind} curve meets grazing"
            special.append(_point(sys, q, f"{sys.kind}-grazing", len(pts) - 1, note))
            return pts, special, "meets grazing (a nonsmooth codimension-two point)"
        was_near = near
        u = sys.u(q)
        for i, (lo, hi) in enumerate(sys.window):
            if not lo <= u[2 + i] <= hi:
                return pts, special, f"left the window ({sys.axes[i]} = {u[2 + i]:.6g})"
        if len(pts) > 10 and float(np.linalg.norm(q - q0)) < 0.5 * ds:
            return pts, special, "closed"
        if it <= 3:
            ds = min(1.5 * ds, max_step)
    return pts, special, "max points"


def _point(sys: _System, q: np.ndarray, kind: str, index: int, note: str) -> dict[str, Any]:
    u = sys.u(q)
    return {
        "kind": kind,
        "index": index,
        "x": float(u[2]),
        "y": float(u[3]),
        "state": u[:2].tolist(),
        "note": note,
    }


def _locate_cusp(
    sys: _System, q: np.ndarray, t: np.ndarray, ds: float, tol: float, index: int
) -> dict[str, Any]:
    """Brent on the tangent's parameter part projected on the previous one."""
    ref = t[2:].copy()

    def f(s: float) -> float:
        jac = _correct(sys, q + s * t, t, tol)[2]
        return float(_tangent(jac, t)[2:] @ ref)

    try:
        s = brentq(f, 0.0, ds, xtol=1e-10)
        qs = _correct(sys, q + s * t, t, tol)[0]
    except (ValueError, ConvergenceError, SolverError):
        qs = q
    return _point(sys, qs, "cusp", index, "the fold curve turns back in the parameter plane")


def _locate_grazing(
    sys: _System, q: np.ndarray, t: np.ndarray, ds: float, tol: float, k0: int, index: int
) -> dict[str, Any]:
    """The end of the curve's side with k0 kink crossings, where the orbit's
    gap to the kink closes: marched to in halving steps from q.

    The curve turns there (a corner: on the other side the orbit crosses the
    kink and the condition changes), so a bisection on the kink count along
    the step's straight line lands on the other side's branch, corrected
    across from the line: 3e-3 off the corner for a dead-zone period
    doubling at the default steps. On the side being left the curve is
    smooth up to the corner."""
    h, left = 0.5 * ds, ds  # the change lies within the step: march at most its length
    while h > 1e-9:
        if h > left:
            h *= 0.5
            continue
        try:
            q_new, _, jac, _ = _correct(sys, q + h * t, t, tol)
        except (ConvergenceError, SolverError):
            h *= 0.5
            continue
        k_new, gap = sys.contact(sys.u(q_new))
        if k_new != k0 or float(np.linalg.norm(q_new - (q + h * t))) > 0.5 * h:
            h *= 0.5
            continue
        q, t, left = q_new, _tangent(jac, t), left - h
        if gap is not None and abs(gap) < _NEAR_GRAZING:
            break
        # a step refused for a corrector that struggled, not for the kink
        # count, must not leave the rest of the way to 1e-7 steps
        h *= 2.0
    kind = f"{sys.kind}-grazing"
    return _point(sys, q, kind, index, f"the {sys.kind} curve meets grazing: the kink count changes")


def bifurcation_curve(
    backlash: Backlash,
    kind: str,
    start: tuple[float, float],
    state: Any,
    axes: tuple[str, str] = ("omega", "f_e"),
    window: tuple[tuple[float, float], tuple[float, float]] = ((0.2, 2.0), (0.0, 0.4)),
    base: ModelParams | None = None,
    period: int = 1,
    step: float = 0.01,
    min_step: float = 1e-6,
    max_step: float = 0.02,
    max_points: int = 2000,
    tol: float = 1e-10,
    rtol: float = 1e-10,
    atol: float = 1e-12,
) -> Curve:
    """Continue one bifurcation through the parameter plane ``axes``.

    Parameters
    ----------
    backlash, base:
        The model (``base``: the paper's gear by default).
    kind:
        "fold", "period-doubling" or "grazing".
    start:
        (axes[0], axes[1]) of a special point found by a one-parameter run
        (:func:`gearsun.continuation`) at the fixed axes[1], and ``state`` its
        stroboscopic point; the seed is refined by Newton with axes[1] held.
    window:
        ((lo, hi), (lo, hi)) for the two axes: each end of the curve stops
        where it leaves it. The continuation runs in coordinates scaled by it.
    step, min_step, max_step:
        Arclength steps in the scaled coordinates.
    """
    if kind not in KINDS:
        raise InputError(f"kind must be one of {', '.join(KINDS)}, got {kind!r}")
    if len(axes) != 2 or axes[0] == axes[1]:
        raise InputError(f"axes must be two different parameters, got {axes}")
    base = base if base is not None else ModelParams.paper()
    for a in axes:
        parameter_value(base, backlash, a)  # validates the name for this model
    (lo1, hi1), (lo2, hi2) = ((float(a), float(b)) for a, b in window)
    if not (lo1 < hi1 and lo2 < hi2):
        raise InputError(f"window must be ((lo, hi), (lo, hi)) with lo < hi, got {window}")
    period = _validate.count("period", period, minimum=1, maximum=1024)
    z0 = np.asarray(state, dtype=float).ravel()
    if z0.shape != (2,) or not np.all(np.isfinite(z0)):
        raise InputError(f"state must be a finite (x, v), got {state}")
    sys = _System(base, backlash, axes, ((lo1, hi1), (lo2, hi2)), period, kind, rtol, atol)
    try:
        q0 = sys.q(np.array([z0[0], z0[1], float(start[0]), float(start[1])]))
        # refine the seed with axes[1] held (the constraint picks q[3])
        q0, m0, jac, _ = _correct(sys, q0, np.array([0.0, 0.0, 0.0, 1.0]), tol, may_tighten=True)
        t0 = _tangent(jac, None)
        ends = []
        for sign in (1.0, -1.0):
            ends.append(_march(sys, q0, sign * t0, m0, step, min_step, max_step, max_points, tol))
    finally:
        sys.close()
    (fwd, sp_f, stop_f), (bwd, sp_b, stop_b) = ends
    ordered = [*reversed(bwd[1:]), *fwd]
    us = np.array([sys.u(q) for q, _, _ in ordered])
    # each special point's index: the curve point nearest to it (located
    # between two points, or at an end)
    scaled = us[:, 2:] / sys.scale[2:]

    def nearest(s: dict[str, Any]) -> int:
        return int(np.argmin(np.linalg.norm(scaled - np.array([s["x"], s["y"]]) / sys.scale[2:], axis=1)))

    special = [{**s, "index": nearest(s)} for s in [*sp_b, *sp_f]]
    mus = np.array([multipliers(m) for _, m, _ in ordered])
    kinks = np.array([k for _, _, k in ordered], dtype=int)
    return Curve(
        kind=kind,
        period=period,
        axes=(axes[0], axes[1]),
        points=us[:, 2:],
        states=us[:, :2],
        multipliers=mus,
        kinks=kinks,
        special=sorted(special, key=lambda s: s["index"]),
        stop=[stop_b, stop_f],
        backlash=backlash,
        base=base,
        settings={
            "step": step,
            "max_step": max_step,
            "tol": tol,
            "rtol": sys.rtol,
            "atol": sys.atol,
            "window": [[lo1, hi1], [lo2, hi2]],
        },
    )


def curve_distance(a: Curve, b: Curve) -> float:
    """The symmetric Hausdorff distance between two curves in their parameter
    plane over the stretch both cover (the smoothing error as a displacement
    of a bifurcation curve; a curve that stops early is compared where it
    exists): each curve through its points by a cubic spline in arclength,
    sampled every 1e-4 (a polyline's chords would put a floor of about
    curvature x spacing^2 / 8 under the distance, 1e-5 and more at the
    continuation's spacing, where the log model's curves at large a1 lie
    closer than that), each sample's exact distance to the other's samples'
    polyline, and a sample whose nearest point on the other curve is that
    curve's end lies beyond it and is left out."""
    if a.axes != b.axes:
        raise InputError("the curves lie in different parameter planes")
    worst = -math.inf
    pa, pb = resample_spline(a.points), resample_spline(b.points)
    for p, q in ((pa, pb), (pb, pa)):
        d, inner = _to_polyline(p, q)
        if inner.any():
            worst = max(worst, float(d[inner].max()))
    return worst if worst >= 0 else math.inf


def _to_polyline(points: np.ndarray, poly: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each point's distance to the polyline ``poly``, and whether its nearest
    point there is inside the polyline (not one of its two ends)."""
    from scipy.spatial import cKDTree

    q = resample_polyline(poly, 1e-3)  # short segments: the nearest one meets a nearest vertex
    if len(q) < 2:
        d = np.linalg.norm(points - q[0], axis=1)
        return d, np.zeros(len(points), dtype=bool)
    k = min(4, len(q))
    _, near = cKDTree(q).query(points, k=k)
    near = near.reshape(len(points), k)
    best = np.full(len(points), np.inf)
    inner = np.zeros(len(points), dtype=bool)
    last = len(q) - 2  # the index of the last segment
    for j in range(k):
        for seg in (near[:, j] - 1, near[:, j]):
            seg = np.clip(seg, 0, last)
            s0, s1 = q[seg], q[seg + 1]
            e = s1 - s0
            t = np.einsum("ij,ij->i", points - s0, e) / np.maximum(np.einsum("ij,ij->i", e, e), 1e-300)
            t = np.clip(t, 0.0, 1.0)
            d = np.linalg.norm(points - (s0 + t[:, None] * e), axis=1)
            end = ((seg == 0) & (t == 0.0)) | ((seg == last) & (t == 1.0))
            better = d < best
            best = np.where(better, d, best)
            inner = np.where(better, ~end, inner)
    return best, inner


def resample_spline(points: np.ndarray, spacing: float = 1e-4) -> np.ndarray:
    """The curve through ``points`` as a cubic spline in chord length (each
    coordinate), a sample every ``spacing``; a polyline for fewer than four
    distinct points."""
    from scipy.interpolate import CubicSpline

    p = np.asarray(points, dtype=float)
    step = np.linalg.norm(np.diff(p, axis=0), axis=1)
    keep = np.r_[True, step > 0]
    p = p[keep]
    if len(p) < 4:
        return resample_polyline(p, spacing)
    s = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))]
    n = max(2, int(np.ceil(s[-1] / spacing)) + 1)
    return CubicSpline(s, p, axis=0)(np.linspace(0.0, s[-1], n))


def resample_polyline(points: np.ndarray, spacing: float = 1e-5) -> np.ndarray:
    """The polyline through ``points``, a point every ``spacing``."""
    out = [points[:1]]
    for p, q in itertools.pairwise(points):
        n = max(1, int(np.ceil(np.linalg.norm(q - p) / spacing)))
        out.append(p + (q - p) * np.linspace(0.0, 1.0, n + 1)[1:, None])
    return np.concatenate(out)
