"""Pseudo-arclength continuation of kT-periodic orbits in one parameter,
through folds, stable and unstable parts alike, with the bifurcations along
the branch located: folds (a multiplier at +1), period doublings (at -1,
with a switch onto the 2kT branch) and, for the models whose f' jumps (the
dead zone, the modified cubic), grazing: the orbit touching a kink with zero
velocity, where the number of impacts per period changes.  That last one is
a discontinuity-induced bifurcation: the multipliers do not see it."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from gearsun import _validate
from gearsun.errors import InputError, SolverError
from gearsun.orbits.shooting import (
    ConvergenceError,
    StroboscopicMap,
    augmented_newton,
    check_model,
    check_newton,
    find_orbit,
    multipliers,
    solver_options,
    state_guess,
)
from gearsun.params import Backlash, ModelParams, model_at, parameter_value
from gearsun.results import load_npz, save_npz, short_repr
from gearsun.sweep import progress_bar

#: The amplitude measures of an orbit recorded along a branch.
MEASURES = ("max_x", "min_x", "peak_to_peak", "rms")
#: Kinds of special point.
FOLD, PERIOD_DOUBLING, GRAZING = "fold", "period-doubling", "grazing"
#: Why a branch ended.
STOP_BOUND, STOP_FLOOR, STOP_NEWTON, STOP_POINTS, STOP_CLOSED, STOP_REJOINED = (
    "parameter bound",
    "step-size floor",
    "failed Newton",
    "most points",
    "closed loop",
    "rejoined the branch of half the period",
)
# Successive tangents further apart than this angle mean the step jumped:
# it is retried shorter.
_MAX_TURN = np.cos(np.radians(20.0))
# A step is retried shorter when the multipliers move more than this between
# its ends, or when at its midpoint they stray from the average of its ends by
# more than half of it: a pair of crossings of -1 or +1 inside one step (a
# short period-doubling window) leaves both ends alike, the midpoint not.
_MAX_MULTIPLIER_MOVE = 0.2
# ... and when the corrector moves the point further than this fraction of
# the step from the predictor (it has converged onto another branch).
_MAX_CORRECTION = 0.5
# Newton iterations per corrector before the step is retried shorter.
_CORRECTOR_ITER = 8


@dataclass(frozen=True)
class SpecialPoint:
    """A located bifurcation on a branch (``index``: it lies between branch
    points index - 1 and index)."""

    __repr__ = short_repr

    kind: str
    index: int
    value: float
    state: np.ndarray
    multipliers: np.ndarray
    note: str
    measures: dict[str, float] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """Plain data (for JSON)."""
        return {
            "kind": self.kind,
            "index": self.index,
            "value": self.value,
            "state": self.state.tolist(),
            "multipliers": [[float(m.real), float(m.imag)] for m in self.multipliers],
            "note": self.note,
            "measures": self.measures,
        }


@dataclass
class Branch:
    """A continued branch of kT-periodic orbits.

    ``values`` (n,) of ``parameter``; ``states`` (n, 2) the stroboscopic
    points at t = 0; ``multipliers`` (n, 2) complex, largest modulus first;
    ``stable`` (n,); ``measures`` the amplitude of x over the orbit (max,
    min, peak to peak, RMS); ``kinks`` the kink crossings per orbit (models
    with kinks, else 0); ``special`` the located bifurcations; ``stop`` why
    it ended; ``children`` the 2kT branches switched onto at period
    doublings."""

    parameter: str
    period: int
    values: np.ndarray
    states: np.ndarray
    multipliers: np.ndarray
    stable: np.ndarray
    measures: dict[str, np.ndarray]
    kinks: np.ndarray
    special: list[SpecialPoint]
    stop: str
    backlash: Backlash
    base: ModelParams
    settings: dict[str, Any] = field(default_factory=dict)
    children: list[Branch] = field(default_factory=list)

    def __len__(self) -> int:
        return int(self.values.size)

    def points(self, kind: str) -> list[SpecialPoint]:
        """The special points of one kind (this branch only)."""
        return [p for p in self.special if p.kind == kind]

    def walk(self) -> list[Branch]:
        """This branch and every branch switched onto from it, depth first."""
        out = [self]
        for c in self.children:
            out.extend(c.walk())
        return out

    def __repr__(self) -> str:
        """One line: period, range, points, special points, stop, children."""
        kinds: dict[str, int] = {}
        for p in self.special:
            kinds[p.kind] = kinds.get(p.kind, 0) + 1
        special = ", ".join(f"{n} {k}{'s' if n > 1 else ''}" for k, n in kinds.items()) or "none"
        span = f"[{self.values.min():.6g}, {self.values.max():.6g}]" if self.values.size else "[]"
        children = f"{len(self.children)} child" + ("" if len(self.children) == 1 else "ren")
        return (
            f"Branch(period={self.period}, {self.parameter} in {span}, {len(self)} points, "
            f"special: {special}, stop={self.stop!r}, {children}, "
            f"model={self.backlash.name})"
        )

    def to_dict(self) -> dict[str, Any]:
        """Plain data (for JSON), children included."""
        return {
            "parameter": self.parameter,
            "period": self.period,
            "backlash": self.backlash.to_dict(),
            "base": self.base.to_dict(),
            "values": self.values.tolist(),
            "states": self.states.tolist(),
            "multipliers": [[[float(m.real), float(m.imag)] for m in row] for row in self.multipliers],
            "stable": self.stable.tolist(),
            "measures": {k: v.tolist() for k, v in self.measures.items()},
            "kinks": self.kinks.tolist(),
            "special": [p.to_dict() for p in self.special],
            "stop": self.stop,
            "settings": self.settings,
            "children": [c.to_dict() for c in self.children],
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Branch:
        """The inverse of :meth:`to_dict`; InputError on anything that is not
        a whole, consistent branch."""
        try:
            branch = cls._from_dict(d)
        except InputError:
            raise
        except (KeyError, TypeError, ValueError, IndexError, AttributeError) as exc:
            raise InputError(f"not a branch: {type(exc).__name__} {exc}") from None
        n = branch.values.size
        sizes = {
            "states": branch.states.shape[0],
            "multipliers": branch.multipliers.shape[0],
            "stable": branch.stable.size,
            "kinks": branch.kinks.size,
            **{f"measures.{k}": v.size for k, v in branch.measures.items()},
        }
        wrong = [f"{k} ({v})" for k, v in sizes.items() if v != n]
        if wrong:
            raise InputError(f"not a consistent branch: {n} values but {', '.join(wrong)}")
        if any(not 0 <= p.index < max(n, 1) for p in branch.special):
            raise InputError("not a consistent branch: a special point's index lies outside it")
        return branch

    @classmethod
    def _from_dict(cls, d: dict[str, Any]) -> Branch:

        def cplx(rows: Any) -> np.ndarray:
            a = np.asarray(rows, dtype=float).reshape(-1, 2, 2)
            return a[..., 0] + 1j * a[..., 1]

        special = [
            SpecialPoint(
                p["kind"],
                int(p["index"]),
                float(p["value"]),
                np.asarray(p["state"], dtype=float),
                cplx([p["multipliers"]])[0],
                p["note"],
                {k: float(v) for k, v in p.get("measures", {}).items()},
            )
            for p in d["special"]
        ]
        return cls(
            d["parameter"],
            int(d["period"]),
            np.asarray(d["values"], dtype=float),
            np.asarray(d["states"], dtype=float).reshape(-1, 2),
            cplx(d["multipliers"]),
            np.asarray(d["stable"], dtype=bool),
            {k: np.asarray(v, dtype=float) for k, v in d["measures"].items()},
            np.asarray(d["kinks"], dtype=int),
            special,
            d["stop"],
            Backlash.from_dict(d["backlash"]),
            ModelParams(**d["base"]),
            d["settings"],
            [cls.from_dict(c) for c in d["children"]],
        )

    def save(self, path: str | Path) -> Path:
        """Write to an ``.npz`` file (or ``.json`` by the suffix) with the
        parameters that made it."""
        import json

        path = Path(path)
        if path.suffix == ".json":
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(json.dumps(self.to_dict(), indent=1))
            return path
        return save_npz(path, "branch", {"branch": self.to_dict()}, {})

    @classmethod
    def load(cls, path: str | Path) -> Branch:
        """Read a file written by :meth:`save`."""
        import json

        path = Path(path)
        if path.suffix == ".json":
            try:
                _validate.memory(f"the branch {path}", 8 * path.stat().st_size)
                data = json.loads(path.read_bytes().decode("utf-8"))
            except FileNotFoundError:
                raise InputError(f"cannot read {path}: no such file") from None
            except (OSError, UnicodeDecodeError, ValueError, RecursionError) as exc:
                raise InputError(f"cannot read {path}: not a branch's JSON ({exc})") from None
        else:
            meta, _ = load_npz(path, "branch")
            data = meta.get("branch")
        if not isinstance(data, dict):
            raise InputError(f"{path} does not hold a branch")
        try:
            return cls.from_dict(data)
        except InputError as exc:
            raise InputError(f"{path}: {exc}") from None

    def plot(
        self,
        path: str | Path | None = None,
        measure: str = "max_x",
        diagram: Any = None,
        sweep: Any = None,
    ) -> Any:
        """The response curve of ``measure`` over the parameter: stable solid,
        unstable dashed, the special points marked and named, over a
        brute-force bifurcation ``diagram`` and a hysteresis ``sweep`` when
        given."""
        from gearsun import plots

        return plots.response_curve_figure(self, path, measure=measure, diagram=diagram, sweep=sweep)


class _Continuer:
    """The state of one continuation run (one branch)."""

    def __init__(
        self, fmap: StroboscopicMap, bounds: tuple[float, float], tol: float, models_kinks: bool
    ) -> None:
        self.fmap, self.bounds, self.tol, self.has_kinks = fmap, bounds, tol, models_kinks

    # -- the extended system ---------------------------------------------------
    def jacobian(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """G(u) = P^k(z) - z, the monodromy M and dG/du = [M - I, dP/dp]."""
        z, p = u[:2], float(u[2])
        pz, m = self.fmap(z, p)
        dp = self.fmap.parameter_derivative(z, p)
        return pz - z, m, np.column_stack([m - np.eye(2), dp])

    @staticmethod
    def tangent(dg: np.ndarray, previous: np.ndarray | None, sign: float = 1.0) -> np.ndarray:
        """The unit null vector of the 2 x 3 matrix dG, oriented along ``previous``
        (or with its parameter component of sign ``sign``)."""
        t = np.cross(dg[0], dg[1])
        n = float(np.linalg.norm(t))
        if n == 0.0 or not np.isfinite(n):
            raise ConvergenceError("the branch's tangent is undefined (a singular point)")
        t /= n
        ref = float(t @ previous) if previous is not None else sign * t[2]
        return -t if ref < 0 else t

    def correct(self, u_pred: np.ndarray, direction: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Newton on [G(u); direction . (u - u_pred)] = 0 from u_pred; returns
        (u, M, dG) at the converged point."""

        def guard(u: np.ndarray) -> None:
            if not (self.bounds[0] - 1.0 < u[2] < self.bounds[1] + 1.0) or (
                self.fmap.parameter in ("omega", "h") and u[2] <= 0.0
            ):
                raise ConvergenceError("the corrector left the parameter range")

        u, m, dg, _ = augmented_newton(
            self.jacobian,
            u_pred,
            direction,
            step_small=lambda du, u: float(np.linalg.norm(du)) < 1e-9 * max(1.0, float(np.abs(u).max())),
            converged=lambda g, u: float(np.linalg.norm(g)) < self.tol * max(1.0, float(np.abs(u[:2]).max())),
            guard=guard,
            iterations=_CORRECTOR_ITER,
        )
        return u, m, dg

    def at_arclength(
        self, u0: np.ndarray, t0: np.ndarray, s: float
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The branch point at distance s along t0 from u0 (the corrector's constraint)."""
        return self.correct(u0 + s * t0, t0)

    def on_bound(self, u: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """The branch point on the parameter bound that the step from u along
        t crosses (the parameter held there, the state corrected), with its
        monodromy and tangent; None where the tangent runs along the bound
        or the corrector fails (the step past the bound is kept then)."""
        bound = self.bounds[1] if t[2] > 0 else self.bounds[0]
        if abs(t[2]) < 1e-6:
            return None
        s = (bound - u[2]) / t[2]
        if s <= 0:
            return None
        try:
            u_b, m_b, dg_b = self.correct(u + s * t, np.array([0.0, 0.0, 1.0]))
            return u_b, m_b, self.tangent(dg_b, t)
        except (ConvergenceError, SolverError):
            return None

    def kinks(self, u: np.ndarray) -> int:
        """Kink crossings over the orbit through u."""
        return int(self.fmap.record(u[:2], float(u[2]), samples_per_period=0)["kink_times"].size)

    # -- location of special points -----------------------------------------
    def locate(self, u0: np.ndarray, t0: np.ndarray, s1: float, test: Any) -> tuple[np.ndarray, np.ndarray]:
        """The point between u0 (s = 0) and s1 along t0 where ``test`` of the
        monodromy changes sign (Brent, to 1e-12 in s)."""

        def f(s: float) -> float:
            return float(test(self.at_arclength(u0, t0, s)[1]))

        s = brentq(f, 0.0, s1, xtol=1e-12, rtol=4 * np.finfo(float).eps, maxiter=100) if s1 > 0 else 0.0
        u, m, _ = self.at_arclength(u0, t0, s)
        return u, m

    def locate_turn(
        self, u0: np.ndarray, t0: np.ndarray, s1: float, sign: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """The extremum of the parameter between s = 0 and s1 along t0 (a fold:
        the parameter there is second order in the error of s, so a bounded
        Brent search to 1e-7 in s places it to far below 1e-8)."""
        res = minimize_scalar(
            lambda s: -sign * float(self.at_arclength(u0, t0, s)[0][2]),
            bounds=(0.0, s1),
            method="bounded",
            options={"xatol": 1e-7},
        )
        u, m, _ = self.at_arclength(u0, t0, float(res.x))
        return u, m

    def locate_grazing(
        self, u0: np.ndarray, t0: np.ndarray, s1: float, k0: int
    ) -> tuple[np.ndarray, np.ndarray]:
        """Bisection on the kink count between s = 0 (k0 kinks) and s1, until
        the two ends are 1e-10 apart in the parameter."""
        lo, hi = 0.0, s1
        u_lo = self.at_arclength(u0, t0, lo)[0]
        u_hi, m_hi, _ = self.at_arclength(u0, t0, hi)
        for _ in range(200):
            if abs(u_hi[2] - u_lo[2]) < 1e-10 and hi - lo < 1e-8:
                break
            mid = 0.5 * (lo + hi)
            u, m, _ = self.at_arclength(u0, t0, mid)
            if self.kinks(u) == k0:
                lo, u_lo = mid, u
            else:
                hi, u_hi, m_hi = mid, u, m
        # the first point past the grazing, a corrected point of the branch
        return u_hi, m_hi


def _record_measures(fmap: StroboscopicMap, u: np.ndarray) -> tuple[dict[str, float], int]:
    rec = fmap.record(u[:2], float(u[2]))
    x = rec["x"]
    ext = rec["extrema_x"]
    hi = float(max(x.max(), ext.max())) if ext.size else float(x.max())
    lo = float(min(x.min(), ext.min())) if ext.size else float(x.min())
    rms = float(np.sqrt(np.mean(x[:-1] ** 2)))
    return {"max_x": hi, "min_x": lo, "peak_to_peak": hi - lo, "rms": rms}, int(rec["kink_times"].size)


def _matched(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``b``'s two multipliers in the order that matches them closest to ``a``'s
    (eigenvalues carry no order of their own)."""
    straight = max(abs(a[0] - b[0]), abs(a[1] - b[1]))
    crossed = max(abs(a[0] - b[1]), abs(a[1] - b[0]))
    return b if straight <= crossed else b[::-1]


def _multiplier_distance(a: np.ndarray, b: np.ndarray) -> float:
    """The largest distance between two pairs of multipliers, matched."""
    return float(np.abs(a - _matched(a, b)).max())


def _resolved(
    c: _Continuer,
    u: np.ndarray,
    t: np.ndarray,
    m: np.ndarray,
    u_new: np.ndarray,
    m_new: np.ndarray,
    ds: float,
) -> bool:
    """Whether the step from u to u_new resolves the branch: the corrector
    stayed near the predictor, and the multipliers moved little and nearly
    linearly (checked at the step's midpoint), so no pair of bifurcations
    and no other branch lies inside it."""
    if float(np.linalg.norm(u_new - (u + ds * t))) > _MAX_CORRECTION * ds:
        return False
    mu_a, mu_b = multipliers(m), multipliers(m_new)
    if _multiplier_distance(mu_a, mu_b) > _MAX_MULTIPLIER_MOVE:
        return False
    try:
        _, m_mid, _ = c.at_arclength(u, t, 0.5 * float(t @ (u_new - u)))
    except (ConvergenceError, SolverError):
        # a midpoint Newton cannot reach (near a nearly nonsmooth turn of the
        # log model at large a1): the ends' checks stand; rejecting would only
        # shrink the step into the region Newton cannot resolve
        return True
    middle = 0.5 * (mu_a + _matched(mu_a, mu_b))
    if _multiplier_distance(middle, multipliers(m_mid)) > 0.5 * _MAX_MULTIPLIER_MOVE:
        return False
    # the tests' signs: a crossing and a crossing back inside the step
    for test in (_pd_test, _fold_test):
        ends = np.sign(test(m)), np.sign(test(m_new))
        if ends[0] == ends[1] and np.sign(test(m_mid)) != ends[0]:
            return False
    return True


def _pd_test(m: np.ndarray) -> float:
    return float(np.linalg.det(m + np.eye(2)))


def _fold_test(m: np.ndarray) -> float:
    return float(np.linalg.det(m - np.eye(2)))


def _describe(kind: str, value: float, parameter: str, extra: str = "") -> str:
    what = {
        FOLD: "a multiplier crosses +1 (saddle-node): the branch turns back",
        PERIOD_DOUBLING: "a multiplier crosses -1: a branch of twice the period is born",
        GRAZING: "the orbit touches a kink with zero velocity (grazing): the impacts per orbit change",
    }[kind]
    return f"{kind} at {parameter} = {value:.10g}: {what}{extra}"


def _special_between(
    c: _Continuer,
    u: np.ndarray,
    t: np.ndarray,
    m: np.ndarray,
    u_new: np.ndarray,
    t_new: np.ndarray,
    m_new: np.ndarray,
    s_end: float,
    kinks_before: int,
    half: Any,
) -> tuple[list[tuple[str, np.ndarray, np.ndarray, str]], np.ndarray | None]:
    """The folds, period doublings and grazings between two branch points,
    located, in the order of arclength; and the point where a 2kT branch
    turns on its kT parent (then nothing else is looked for)."""
    found = []
    if t[2] != 0.0 and np.sign(t_new[2]) != np.sign(t[2]):
        # where a multiplier crosses +1, det(M - I) changes sign along the arc:
        # Brent on it places the fold to 1e-12 in arclength; else (a turn
        # without that crossing) the parameter's extremum
        if np.sign(_fold_test(m)) != np.sign(_fold_test(m_new)):
            up, mp = c.locate(u, t, s_end, _fold_test)
        else:
            up, mp = c.locate_turn(u, t, s_end, float(np.sign(t[2])))
        # a 2kT branch turning where it meets its kT parent is the other end
        # of a period-doubling bubble, not a fold
        if half is not None and half(up):
            return [], up
        found.append((FOLD, up, mp, ""))
    if np.sign(_pd_test(m)) != np.sign(_pd_test(m_new)):
        up, mp = c.locate(u, t, s_end, _pd_test)
        found.append((PERIOD_DOUBLING, up, mp, ""))
    if c.has_kinks:
        k_new = c.kinks(u_new)
        if k_new != kinks_before:
            up, mp = c.locate_grazing(u, t, s_end, kinks_before)
            found.append((GRAZING, up, mp, f" ({kinks_before} -> {k_new} kink crossings per orbit)"))
    found.sort(key=lambda f: float(t @ (f[1] - u)))
    return found, None


@dataclass(frozen=True)
class _March:
    """How a run steps along a branch (the same for the branches switched onto)."""

    bounds: tuple[float, float]
    step: float
    min_step: float
    max_step: float
    max_points: int
    tol: float
    has_kinks: bool
    options: Any
    report: Any = None  # called with each accepted point (progress)


def _run(
    fmap: StroboscopicMap,
    u0: np.ndarray,
    t0: np.ndarray,
    march: _March,
    first_constraint: np.ndarray | None = None,
    half: Any = None,
    rejoin: Any = None,
) -> tuple[list[np.ndarray], list[np.ndarray], list[SpecialPoint], str]:
    """March along the branch from u0 (tangent t0); returns the points, their
    monodromies, the special points and why it stopped.  ``half(u)`` tells
    whether u lies on the branch of half the period (for a 2kT branch), and
    ``rejoin(u)`` gives the parent's period doubling it has reached."""
    bounds, min_step, max_step, has_kinks = march.bounds, march.min_step, march.max_step, march.has_kinks
    c = _Continuer(fmap, bounds, march.tol, has_kinks)
    u = u0.copy()
    m = c.jacobian(u)[1]
    t = t0
    us, ms, special = [u.copy()], [m], []
    kinks = [c.kinks(u)] if has_kinks else [0]
    ds = march.step
    stop = STOP_POINTS
    newton_failed = False
    n_steps = 0
    while len(us) < march.max_points:
        if ds < min_step:
            stop = STOP_NEWTON if newton_failed else STOP_FLOOR
            break
        # a switched branch's first step keeps its component along the
        # critical eigenvector (the kT branch is a solution too)
        first = first_constraint is not None and n_steps == 0
        direction = first_constraint if first else t
        try:
            u_new, m_new, dg_new = c.correct(u + ds * t, direction)
            t_new = c.tangent(dg_new, t)
        except (ConvergenceError, SolverError):
            newton_failed = True
            ds *= 0.5
            continue
        newton_failed = False
        if float(t_new @ t) < _MAX_TURN and not first:
            ds *= 0.5
            continue
        if first:
            t_new = c.tangent(dg_new, u_new - u)
        elif not _resolved(c, u, t, m, u_new, m_new, ds):
            ds *= 0.5
            continue
        past = not (bounds[0] <= u_new[2] <= bounds[1])
        if past:
            # end exactly on the bound: the orbit there, not the step past it
            on_bound = c.on_bound(u, t)
            if on_bound is not None:
                u_new, m_new, t_new = on_bound
        # the special points between u and u_new, located from u along t
        s_end = float(t @ (u_new - u))
        try:
            found, rejoined = _special_between(c, u, t, m, u_new, t_new, m_new, s_end, kinks[-1], half)
        except (ConvergenceError, SolverError, ValueError):
            # a special point that cannot be located is a step too long to
            # resolve it: retry the step shorter
            ds *= 0.5
            continue
        # each located point becomes a branch point too, so the branch's
        # stability changes exactly there
        for kind, up, mp, extra in found:
            us.append(up)
            ms.append(mp)
            kinks.append(kinks[-1])
            special.append(
                SpecialPoint(
                    kind,
                    len(us) - 1,
                    float(up[2]),
                    up[:2].copy(),
                    multipliers(mp),
                    _describe(kind, float(up[2]), fmap.parameter, extra),
                )
            )
        if rejoined is None and half is not None and len(us) > 2 and half(u_new):
            rejoined = u_new
        if rejoined is not None:
            # the 2kT branch has met its kT parent (the parent's other period
            # doubling, a bubble): end there, at the parent's located point
            end = rejoin(rejoined) if rejoin is not None else None
            if end is not None:
                us.append(np.array([end.state[0], end.state[1], end.value]))
                ms.append(fmap(end.state, end.value)[1])
                kinks.append(c.kinks(us[-1]) if has_kinks else 0)
                note = (
                    f"{PERIOD_DOUBLING} at {fmap.parameter} = {end.value:.10g}: the branch rejoins "
                    "its parent at the parent's period doubling (a bubble closes)"
                )
                mu = multipliers(ms[-1])
                special.append(
                    SpecialPoint(PERIOD_DOUBLING, len(us) - 1, end.value, end.state.copy(), mu, note)
                )
            stop = STOP_REJOINED
            break
        us.append(u_new)
        ms.append(m_new)
        kinks.append(c.kinks(u_new) if has_kinks else 0)
        u, t, m = u_new, t_new, m_new
        n_steps += 1
        if march.report is not None:
            march.report(fmap.period, float(u[2]))
        if past:
            stop = STOP_BOUND
            break
        if n_steps > 10 and float(np.linalg.norm(u - us[0])) < 0.5 * ds:
            stop = STOP_CLOSED
            break
        ds = min(ds * 1.3, max_step)
    return us, ms, special, stop


def continuation(
    backlash: Backlash | None = None,
    parameter: str = "omega",
    bounds: tuple[float, float] = (0.2, 2.0),
    start: float | None = None,
    base: ModelParams | None = None,
    period: int = 1,
    guess: Any = None,
    direction: int = 1,
    step: float = 0.01,
    min_step: float = 1e-7,
    max_step: float = 0.02,
    max_points: int = 5000,
    switch_doublings: int = 2,
    tol: float = 1e-10,
    rtol: float = 1e-10,
    atol: float = 1e-12,
    transient: int = 300,
    progress: bool = False,
) -> Branch:
    """Continue a kT-periodic orbit in ``parameter`` between ``bounds``.

    Parameters
    ----------
    backlash:
        The model (default: the dead zone).
    parameter:
        One of omega, f_e, f_av, h, alpha (the model's) or a1 (the backlash's).
    bounds:
        The parameter range; the run stops where the branch leaves it.
    start:
        The parameter value to start from (default: ``base``'s; for a1 the
        backlash's).
    base:
        The other parameters (default: the paper's gear).
    period:
        k of the starting orbit.
    guess:
        Its stroboscopic point (x, v) at t = 0; None for the state reached
        after ``transient`` periods from rest.
    direction:
        +1 to march towards larger parameter values from the start, -1
        towards smaller, 0 both ways (the branch then runs through the start).
    step, min_step, max_step:
        Arclength steps in (x, v, parameter): first, floor (below it the run
        stops: "step-size floor", or "failed Newton" when the last steps
        failed to converge) and ceiling.
    switch_doublings:
        At how many successive period doublings to switch onto the branch of
        twice the period (0: none).
    tol:
        Newton's tolerance on |P^k(z) - z|.
    progress:
        A counter of the points with the current period and parameter value,
        on a terminal.

    Returns
    -------
    Branch
        The branch with its special points, and the branches switched onto
        in ``children``.

    Examples
    --------
    >>> import gearsun
    >>> b = gearsun.continuation(gearsun.Backlash.deadzone(), bounds=(0.45, 0.55), start=0.45)
    >>> [round(p.value, 4) for p in sorted(b.points("fold"), key=lambda p: p.value)]
    [0.4636, 0.5317]
    """
    backlash = backlash if backlash is not None else Backlash.deadzone()
    base = base if base is not None else ModelParams.paper()
    check_model(base, backlash)
    try:
        lo, hi = bounds
    except (TypeError, ValueError):
        raise InputError(f"bounds must be two numbers (lo, hi), got {bounds!r}") from None
    lo, hi = _validate.real("bounds", lo), _validate.real("bounds", hi)
    if not lo < hi:
        raise InputError(f"bounds must be increasing, got {bounds!r}")
    p0 = parameter_value(base, backlash, parameter) if start is None else _validate.real("start", start)
    if not lo <= p0 <= hi:
        raise InputError(f"start {p0:g} is outside the bounds ({lo:g}, {hi:g})")
    if isinstance(direction, bool) or direction not in (1, -1, 0):
        raise InputError(f"direction must be 1, -1 or 0 (both ways), got {direction!r}")
    if (direction == -1 and p0 == lo) or (direction == 1 and p0 == hi):
        where = "lower" if direction == -1 else "upper"
        raise InputError(
            f"the start {p0:g} is the {where} bound and direction {direction:+d} marches out of the "
            "bounds at once: start inside them, or march the other way"
        )
    tol, _, transient = check_newton(tol, 30, transient)
    z_guess = state_guess(guess) if guess is not None else None
    for name, v in (("step", step), ("min_step", min_step), ("max_step", max_step)):
        _validate.real(name, v, minimum=0.0, strict=True)
    if not min_step <= step <= max_step:
        raise InputError("the steps must satisfy min_step <= step <= max_step")
    max_points = _validate.count("max_points", max_points, minimum=2)
    switch_doublings = _validate.count("switch_doublings", switch_doublings, minimum=0, maximum=6)
    base, backlash = model_at(base, backlash, parameter, p0)
    options = solver_options(rtol, atol, continued=backlash)
    settings = {
        "bounds": [lo, hi],
        "step": step,
        "min_step": min_step,
        "max_step": max_step,
        "max_points": max_points,
        "tol": tol,
        "rtol": rtol,
        "atol": atol,
        "transient": transient,
    }
    has_kinks = backlash.model in ("deadzone", "modcubic")
    with StroboscopicMap(base, backlash, parameter, period, options) as fmap:
        z = find_orbit(fmap, p0, z_guess, transient, tol)[0]
        if fmap.period < period:  # the orbit found has a shorter period: the branch is that orbit's
            settings["period_asked"] = period
        u0 = np.array([z[0], z[1], p0])
        c = _Continuer(fmap, (lo, hi), tol, has_kinks)
        t0 = c.tangent(c.jacobian(u0)[2], None, float(direction or 1))
        bar = progress_bar(None, f"continuation {backlash.name}", progress, unit="orbit")

        def report(period: int, value: float) -> None:
            bar.set_postfix_str(f"period {period}T, {parameter} = {value:.6g}", refresh=False)
            bar.update()

        march = _March((lo, hi), step, min_step, max_step, max_points, tol, has_kinks, options, report)
        us, ms, special, stop = _run(fmap, u0, t0, march)
        if direction == 0:
            # the other way from the same orbit, reversed in front of it, so
            # the branch runs from its lower end to its upper one
            d_us, d_ms, d_special, d_stop = _run(fmap, u0, -t0, march)
            n = len(d_us) - 1
            special = [dataclasses.replace(p, index=n - p.index) for p in d_special][::-1] + [
                dataclasses.replace(p, index=p.index + n) for p in special
            ]
            us, ms = d_us[::-1] + us[1:], d_ms[::-1] + ms[1:]
            stop = f"{d_stop} (one way), {stop} (the other)"
        branch = _assemble(fmap, us, ms, special, stop, base, backlash, settings)
    try:
        if switch_doublings:
            _switch(branch, switch_doublings, march)
    finally:
        bar.close()
    return branch


def _assemble(
    fmap: StroboscopicMap,
    us: list[np.ndarray],
    ms: list[np.ndarray],
    special: list[SpecialPoint],
    stop: str,
    base: ModelParams,
    backlash: Backlash,
    settings: dict[str, Any],
) -> Branch:
    u = np.array(us)
    mus = np.array([multipliers(m) for m in ms])
    meas: dict[str, list[float]] = {k: [] for k in MEASURES}
    kinks = []
    for p in us:
        values, k = _record_measures(fmap, p)
        for name in MEASURES:
            meas[name].append(values[name])
        kinks.append(k)
    for sp in special:
        sp.measures.update(_record_measures(fmap, np.array([sp.state[0], sp.state[1], sp.value]))[0])
    return Branch(
        fmap.parameter,
        fmap.period,
        u[:, 2].copy(),
        u[:, :2].copy(),
        mus,
        np.abs(mus).max(axis=1) < 1.0,
        {k: np.asarray(v) for k, v in meas.items()},
        np.asarray(kinks, dtype=int),
        special,
        stop,
        backlash,
        base,
        settings,
    )


def _switch(branch: Branch, depth: int, march: _March) -> None:
    """Onto the 2kT branch at each period doubling of ``branch``, recursively;
    a doubling that an earlier 2kT branch ended at (a bubble) is not
    switched at again."""
    pds = [p for p in branch.points(PERIOD_DOUBLING) if "rejoins" not in p.note]
    reached: list[float] = []
    for pd in pds:
        if any(abs(pd.value - r) < 1e-6 * max(1.0, abs(r)) for r in reached):
            continue
        base, backlash = branch.base, branch.backlash
        with StroboscopicMap(base, backlash, branch.parameter, 2 * branch.period, march.options) as fmap:
            m = fmap(pd.state, pd.value, periods=branch.period)[1]
            mu, vec = np.linalg.eig(m)
            i = int(np.argmin(np.abs(mu + 1.0)))
            w = np.real(vec[:, i])
            w /= np.linalg.norm(w)
            u0 = np.array([pd.state[0], pd.state[1], pd.value])
            direction = np.array([w[0], w[1], 0.0])
            try:

                def half(u: np.ndarray) -> bool:
                    z = u[:2]
                    back = fmap(z, float(u[2]), periods=branch.period)[0]
                    # Near the parent the 2kT orbit's distance from it grows as the
                    # square root of the parameter's, and a turn located to 1e-7
                    # in arclength is still some 1e-5 away: 1e-4 tells the
                    # parent's orbit from a 2kT one (their distance elsewhere
                    # is of order 1e-2) without being fooled by that.
                    return float(np.linalg.norm(back - z)) < 1e-4 * max(1.0, float(np.abs(z).max()))

                def rejoin(u: np.ndarray, here: SpecialPoint = pd) -> SpecialPoint | None:
                    others = [p for p in pds if p is not here]
                    return min(others, key=lambda p: abs(p.value - u[2])) if others else None

                # a first step long enough to leave the kT orbit the branch meets
                first = dataclasses.replace(march, step=max(march.step, 1e-3))
                us, ms, special, stop = _run(fmap, u0, direction, first, direction, half, rejoin)
            except (ConvergenceError, SolverError):
                continue
            if len(us) < 2:
                continue
            # the first corrected point must be a 2kT orbit, not the kT one again
            z1 = us[1][:2]
            back = fmap(z1, float(us[1][2]), periods=branch.period)[0]
            if float(np.linalg.norm(back - z1)) < 1e-7:
                continue
            child = _assemble(
                fmap, us, ms, special, stop, base, backlash, {**branch.settings, "from": pd.to_dict()}
            )
        branch.children.append(child)
        if stop == STOP_REJOINED:
            reached.append(float(child.values[-1]))
        if depth > 1:
            _switch(child, depth - 1, march)
