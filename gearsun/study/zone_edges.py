"""What opens and closes the log model's 2T zone, measured at each edge.

The zone (NPSI = 2 on a T-periodic orbit) is a property of the orbit's
waveform, not of its stability: it begins where a pair of extrema, one
minimum and one maximum, is born on the orbit (a point with x' = 0 and
x'' = 0 at once), and it ends either at the 2:1 superharmonic resonance of
the linearised contact or at the fold of the primary resonance, where the
orbit itself ends and the motion jumps.  This module measures both on the
orbits, so that omega1 is the edge chosen for what happens there."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from gearsun.errors import GearsunError
from gearsun.orbits.shooting import periodic_orbit
from gearsun.params import Backlash, ModelParams
from gearsun.simulate import simulate

#: How far inside the zone (in omega) the newborn extrema are measured.
INSIDE = 5e-4
#: An upper edge this close to the amplitude jump is the primary resonance's fold.
AT_JUMP = 2e-3


def newborn_extrema(backlash: Backlash, params: ModelParams, transient: int = 400) -> dict[str, Any]:
    """The pair of extrema of the T-periodic orbit at ``params`` that are closest
    in x (the pair born at the zone's lower edge, when ``params.omega`` lies just
    inside it): where they sit, and the balance of forces there.

    At a point of rest, x'' = load - contact force with the load
    F_av + F_e omega^2 cos(omega t) and the contact force (1 + alpha cos(omega t)) f(x);
    at the birth of the pair both vanish together, so the two nearly balance
    on the newborn pair.  ``dead_zone_force`` is f of the exact model at the
    same x, ``smoothing`` the log model's f minus it there."""
    tr = simulate(params, backlash, periods=1, samples_per_period=0, transient=transient, max_steps=10**7)
    x, t = tr.extrema_x, tr.extrema_t
    n = x.size
    if n < 4:
        return {"extrema": int(n), "pair": None}
    # adjacent (min, max) pairs around the period, the closest in x
    gaps = [abs(x[(k + 1) % n] - x[k]) for k in range(n)]
    k = int(np.argmin(gaps))
    pair = [k, (k + 1) % n]
    xs = float(np.mean(x[pair]))
    ts = float(np.mean(t[pair]))
    w = params.omega
    load = float(params.forcing(ts))
    stiff = float(params.mesh_stiffness(ts))
    f_log = float(backlash(np.array([xs]))[0])
    f_dz = float(Backlash.deadzone()(np.array([xs]))[0])
    return {
        "extrema": int(n),
        "pair": [float(v) for v in x[pair]],
        "x": xs,
        "phase": float((w * ts / (2 * math.pi)) % 1.0),
        "load": load,
        "contact_force": stiff * f_log,
        "dead_zone_force": stiff * f_dz,
        "smoothing": stiff * (f_log - f_dz),
    }


def zone_edge_causes(
    points: list[dict[str, Any]], base: ModelParams, f_av: float | None = None
) -> list[dict[str, Any]]:
    """For each a1 with a 2T zone (``points`` of :func:`omega1_readings`): at the
    lower edge, the newborn extrema and the orbit's largest multiplier modulus
    (far from 1: no bifurcation); at the upper edge, whether the orbit ends at
    the amplitude jump (the primary resonance's fold) or the pair merges
    again on a continuing orbit, with the 2:1 superharmonic resonance of the
    linearised contact beside it."""
    from gearsun.study.optimize_a1 import superharmonic_resonance

    f_av = base.f_av if f_av is None else f_av
    out = []
    for p in points:
        if not p["has_zone"]:
            continue
        a1, lo, hi, jump = p["a1"], p["zone_lower"], p["zone_upper"], p["jump"]
        model = Backlash.log(a1)
        inside = min(lo + INSIDE, 0.5 * (lo + hi))
        born = newborn_extrema(model, base.replace(omega=inside))
        before = newborn_extrema(model, base.replace(omega=max(lo - INSIDE, 1e-3)))
        try:
            orbit = periodic_orbit(base.replace(omega=lo), model)
            mu = float(np.abs(orbit.multipliers).max())
        except GearsunError:  # a failed shooting leaves the cell empty
            mu = math.nan
        sup = float(superharmonic_resonance(a1, f_av))
        after = newborn_extrema(model, base.replace(omega=hi + INSIDE))
        if abs(hi - jump) < AT_JUMP:
            cause = "fold of the primary resonance (the amplitude jumps)"
        elif after["extrema"] < born["extrema"]:
            cause = "the pair of extrema merges again"
        else:
            cause = "unresolved"
        out.append(
            {
                "a1": a1,
                "lower": lo,
                "extrema_below": before["extrema"],
                "extrema_inside": born["extrema"],
                "newborn": born,
                "largest_multiplier_at_lower": mu,
                "upper": hi,
                "extrema_above": after["extrema"],
                "superharmonic": sup,
                "jump": jump,
                "upper_cause": cause,
            }
        )
    return out


def eq12_misfit(a1: Any, residuals: Any) -> list[dict[str, Any]]:
    """The runs of same-sign residuals of an eq. (12) fit, in a1 order: where its
    form does not follow the data (a good form leaves residuals that change
    sign at random; long runs are its systematic misfit)."""
    a = np.asarray(a1, dtype=float)
    r = np.asarray(residuals, dtype=float)
    order = np.argsort(a)
    a, r = a[order], r[order]
    runs: list[dict[str, Any]] = []
    for ai, ri in zip(a, r, strict=True):
        sign = 1 if ri >= 0 else -1
        if runs and runs[-1]["sign"] == sign:
            run = runs[-1]
            run["a1"][1] = float(ai)
            run["largest"] = max(run["largest"], abs(float(ri)))
            run["points"] += 1
        else:
            runs.append({"sign": sign, "a1": [float(ai), float(ai)], "largest": abs(float(ri)), "points": 1})
    return runs
