"""Do a model's bifurcation curves depend on the continuation's step?

Finds a model's curves over a window (``bifurcation_curves``, the rows given),
then continues each one again from its point nearest a row with the default
steps (0.01, at most 0.02) and with steps ``--divide`` times smaller, and
reports for each curve the distance between the two (``curve_distance``, the
symmetric Hausdorff distance where both exist) and the special points of
both, matched by kind (the largest move of one).

Run: ``python benchmarks/curve_steps.py --model modcubic [--divide 4] [--out FILE.json]``.
"""

from __future__ import annotations

import argparse
import json
import time
from typing import Any

import numpy as np
from bench_lyapunov import machine

from gearsun import Backlash
from gearsun.orbits.curves import bifurcation_curve, curve_distance
from gearsun.orbits.curveset import bifurcation_curves

MODELS = {"deadzone": Backlash.deadzone(), "modcubic": Backlash.modcubic()}
WINDOW = ((0.3, 0.8), (0.02, 0.3))
ROWS = (0.1, 0.2)


def _largest_move(a: list[dict[str, Any]], b: list[dict[str, Any]]) -> float | None:
    """The largest distance from a special point of one run to the nearest of its kind in the other."""
    worst = None
    for p, q in ((a, b), (b, a)):
        for s in p:
            near = [np.hypot(s["x"] - t["x"], s["y"] - t["y"]) for t in q if t["kind"] == s["kind"]]
            d = min(near) if near else float("inf")
            worst = d if worst is None else max(worst, d)
    return worst


def compare(backlash: Backlash, divide: float) -> dict[str, Any]:
    """Each curve of ``backlash`` in the window at the default and at smaller steps."""
    t0 = time.perf_counter()
    cs = bifurcation_curves(backlash, window=WINDOW, rows=ROWS, workers=1, progress=False)
    rows = []
    for c in cs.curves:
        near_row = np.min(np.abs(c.points[:, 1][:, None] - np.array(ROWS)[None, :]), axis=1)
        k = int(np.argmin(near_row))
        runs = [
            bifurcation_curve(
                backlash,
                c.kind,
                (float(c.points[k, 0]), float(c.points[k, 1])),
                c.states[k],
                window=WINDOW,
                period=c.period,
                step=0.01 / d,
                max_step=0.02 / d,
                max_points=2000 * int(np.ceil(d)),
            )
            for d in (1.0, divide)
        ]
        default, smaller = runs
        rows.append(
            {
                "kind": c.kind,
                "period": c.period,
                "points": [len(default), len(smaller)],
                "distance": curve_distance(default, smaller),
                "special": [[{"kind": p["kind"], "x": p["x"], "y": p["y"]} for p in r.special] for r in runs],
                "special_largest_move": _largest_move(default.special, smaller.special),
                "stops": [list(r.stop) for r in runs],
            }
        )
    return {"model": backlash.name, "curves": rows, "wall_s": round(time.perf_counter() - t0, 1)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", choices=sorted(MODELS), default="modcubic")
    ap.add_argument("--divide", type=float, default=4.0)
    ap.add_argument("--out")
    args = ap.parse_args()
    result = {
        "machine": machine(),
        "window": WINDOW,
        "rows": ROWS,
        "divide": args.divide,
        **compare(MODELS[args.model], args.divide),
    }
    for r in result["curves"]:
        print(
            f"{r['kind']:16s} period {r['period']}: {r['points'][0]:4d}/{r['points'][1]:4d} points, "
            f"distance {r['distance']:.2e}, special points moved {r['special_largest_move']}"
        )
    if args.out:
        with open(args.out, "w") as fh:
            json.dump(result, fh, indent=1, default=float)


if __name__ == "__main__":
    main()
