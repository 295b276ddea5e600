"""Independent pure-scipy implementations, for validation and benchmarks.

They integrate the same equation with ``scipy.integrate.solve_ivp`` (DOP853)
and locate the dead zone's kinks with terminal events, so they share no code
with the C core.  They are slow; use them on short runs.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from scipy.integrate import solve_ivp

from gearsun.params import Backlash, ModelParams


def region_of(x: float, v: float, a: float) -> int:
    """Region of (x, v); on a boundary the velocity, or with v = 0 the
    acceleration ``a``, says which side the motion enters."""
    direction = v if v != 0.0 else a
    if x > 1.0 or (x == 1.0 and direction > 0):
        return 1
    if x < -1.0 or (x == -1.0 and direction < 0):
        return -1
    return 0


def backlash_value(backlash: Backlash, x: float) -> float:
    """f(x) written out again from eqs. (6)-(10), independently of the C core."""
    a1, a2, a3 = backlash.a1, backlash.a2, backlash.a3
    if backlash.model == "deadzone":
        return x - 1.0 if x > 1.0 else (x + 1.0 if x < -1.0 else 0.0)
    if backlash.model == "cubic":
        return a1 * x + a2 * x**3
    if backlash.model == "modcubic":
        return a1 * (abs(a2 * x - 1.0) - abs(a2 * x + 1.0)) + a3 * x**3
    if backlash.model == "log":
        return (np.logaddexp(0.0, a1 * (x - 1.0)) - np.logaddexp(0.0, -a1 * (x + 1.0))) / a1
    return x


def _make_rhs(p: ModelParams, backlash: Backlash, region: int, k_held: float | None = None):
    """The right-hand side in ``region``; ``k_held`` is a rectangular
    stiffness's value between two of its switches."""
    w2fe = p.f_e * p.omega**2
    # the profiles written out again (the paper's harmonic in closed form)
    k_terms = () if p.stiffness is None else p.stiffness.terms
    e_terms = () if p.error is None else p.error.terms

    def rhs(t: float, y: np.ndarray) -> list[float]:
        c = math.cos(p.omega * t)
        w = p.omega
        k = 1 + p.alpha * c + sum(a * math.cos(j * w * t + phi) for j, (a, phi) in enumerate(k_terms, 1))
        if k_held is not None:
            k = k_held
        load = p.f_av + w2fe * c
        load += sum(e * (j * w) ** 2 * math.cos(j * w * t + phi) for j, (e, phi) in enumerate(e_terms, 1))
        if backlash.model == "deadzone":
            f = 0.0 if region == 0 else y[0] - region
        else:
            f = backlash_value(backlash, y[0])
        return [y[1], load - 2 * p.h * y[1] - k * f]

    return rhs


def kink_events(region: int, x_of: Callable[[float, np.ndarray], float] | None = None) -> list:
    """Terminal ``solve_ivp`` events for the boundaries the motion can leave
    ``region`` through, with their directions (a crossing back into the region
    just entered, from roundoff, is not an exit); ``x_of(t, y)`` is the
    dimensionless x of a state (default ``y[0]``). In region 0 the events are
    [upper, lower], as :func:`next_region` expects."""
    x_of = x_of or (lambda t, y: y[0])

    def upper(t: float, y: np.ndarray) -> float:
        return x_of(t, y) - 1.0

    def lower(t: float, y: np.ndarray) -> float:
        return x_of(t, y) + 1.0

    upper.terminal = lower.terminal = True
    if region == 1:
        upper.direction = -1
        return [upper]
    if region == -1:
        lower.direction = 1
        return [lower]
    upper.direction, lower.direction = 1, -1
    return [upper, lower]


def next_region(region: int, fired: int) -> int:
    """The region after event ``fired`` of :func:`kink_events` (``region``) ended a segment."""
    if region != 0:
        return 0
    return 1 if fired == 0 else -1


def integrate(
    p: ModelParams,
    backlash: Backlash,
    y0: tuple[float, float],
    t0: float,
    t1: float,
    t_eval: np.ndarray | None = None,
    rtol: float = 1e-12,
    atol: float = 1e-14,
) -> tuple[np.ndarray, np.ndarray]:
    """State at ``t1`` (and at ``t_eval`` if given, as a (2, n) array)."""
    y = np.array(y0, dtype=float)
    t = t0
    samples = [] if t_eval is None else [None] * len(t_eval)
    deadzone = backlash.model == "deadzone"
    region = region_of(y[0], y[1], float(p.forcing(t0)) - 2 * p.h * y[1])
    # a rectangular stiffness: integrated switch to switch (events known in advance)
    switches = [] if p.stiffness is None else list(p.stiffness.switch_times(p.omega, t0, t1))
    while t < t1:
        while switches and switches[0] <= t:
            switches.pop(0)
        t_stop = switches[0] if switches else t1
        k_held = None
        if p.stiffness is not None and p.stiffness.kind == "rectangular":
            k_held = float(p.stiffness.at(p.omega * 0.5 * (t + t_stop)))
        events = kink_events(region) if deadzone else None
        sol = solve_ivp(
            _make_rhs(p, backlash, region, k_held),
            (t, t_stop),
            y,
            method="DOP853",
            rtol=rtol,
            atol=atol,
            events=events,
            dense_output=t_eval is not None,
        )
        t_end = sol.t[-1]
        if t_eval is not None:
            for i, te in enumerate(t_eval):
                if samples[i] is None and t <= te <= t_end:
                    samples[i] = sol.sol(te)
        y = sol.y[:, -1].copy()
        if sol.status == 1:  # a kink: the crossing direction decides the new region
            fired = 0 if sol.t_events[0].size else 1
            y = (sol.y_events[fired][-1]).copy()
            t_end = sol.t_events[fired][-1]
            region = next_region(region, fired)
        t = t_end
    if t_eval is None:
        return y, np.empty((2, 0))
    return y, np.array(samples).T


def lyapunov_benettin(
    p: ModelParams,
    backlash: Backlash,
    transient: int,
    average: int,
    eps0: float = 1e-5,
    rtol: float = 1e-10,
    atol: float = 1e-12,
) -> float:
    """The two-trajectory largest exponent, renormalised every forcing period."""
    T = p.period
    ref = np.zeros(2)
    e = eps0 / math.sqrt(2.0)
    pert = ref + e
    total = 0.0
    for n in range(1, transient + average + 1):
        ref, _ = integrate(p, backlash, tuple(ref), (n - 1) * T, n * T, rtol=rtol, atol=atol)
        pert, _ = integrate(p, backlash, tuple(pert), (n - 1) * T, n * T, rtol=rtol, atol=atol)
        d = float(np.hypot(*(pert - ref)))
        if n > transient:
            total += math.log(d / eps0)
        pert = ref + eps0 * (pert - ref) / d
    return total / (average * T)
