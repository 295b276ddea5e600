"""Lyapunov benchmark: tolerance choice, per-point cost of every backlash model,
the scipy implementation of the same algorithm, and the canonical 500 x 500
dead-zone map (extrapolated from a sub-grid spanning the same ranges).

Run: ``python benchmarks/bench_lyapunov.py [--grid 50] [--out benchmarks/results.json]``.
Prints a markdown report; the JSON keeps every number.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from gearsun import Backlash, ModelParams, lyapunov, lyapunov_map, reference
from gearsun._core import DEAD_ZONE_MODES

PAPER = ModelParams.paper()
TEST_OMEGAS = (0.5, 0.7, 1.0, 1.4, 1.8)  # at F_e = 0.1: periodic, 2T, chaotic, chaotic, periodic
LONG = {"transient": 200, "average": 300, "eps0": 1e-5, "renorm_periods": 1}
MODELS = (
    Backlash.deadzone(),
    Backlash.cubic(),
    Backlash.modcubic(),
    Backlash.log(60.0),
    Backlash.log(685.0),
    Backlash.log(6980.0),
)


def machine() -> dict:
    cpu = "unknown"
    try:
        with open("/proc/cpuinfo") as fh:
            cpu = next((ln.split(":", 1)[1].strip() for ln in fh if ln.startswith("model name")), cpu)
    except OSError:
        pass
    from gearsun import _core

    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "sundials_major": _core.sundials_version_major(),
        "date": datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "commit": subprocess.run(  # the benchmarks' own checkout, wherever they are run from
            ["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=Path(__file__).parent
        ).stdout.strip(),
    }


def tolerance_study(method: str) -> dict:
    """Exponents at the test points for several tolerances against rtol = 1e-11."""
    out = {}
    ref = {
        w: lyapunov(
            PAPER.replace(omega=w), Backlash.deadzone(), method=method, rtol=1e-11, atol=1e-13, **LONG
        ).value
        for w in TEST_OMEGAS
    }
    out["1e-11"] = ref
    for rtol in (1e-7, 1e-8, 1e-9, 1e-10):
        out[f"{rtol:g}"] = {
            w: lyapunov(
                PAPER.replace(omega=w), Backlash.deadzone(), method=method, rtol=rtol, atol=rtol / 100, **LONG
            ).value
            for w in TEST_OMEGAS
        }
    return out


#: (method, solver, early_stop, dead-zone mode): the paper's algorithm, then
#: the fast paths, each with the contact phases from the Floquet basis (the
#: default) and integrated (``flight``, the previous default).
CONFIGS = (
    ("benettin", "adams", False, "basis"),
    ("tangent", "adams", True, "basis"),
    ("benettin", "adams", False, "flight"),
    ("tangent", "adams", True, "flight"),
    ("tangent", "erk", True, "flight"),
)


def per_point_times(rtol: float, method: str, solver: str, early_stop: bool, mode: str) -> dict:
    rows = {}
    # The mode only concerns the dead zone; the smooth models are timed once per integrator.
    models = MODELS if mode == "basis" else MODELS[:1]
    for b in models:
        times, values = [], []
        for w in TEST_OMEGAS:
            r = lyapunov(
                PAPER.replace(omega=w),
                b,
                method=method,
                rtol=rtol,
                atol=rtol / 100,
                early_stop=early_stop,
                solver=solver,
                **DEAD_ZONE_MODES[mode],
                **LONG,
            )
            times.append(r.seconds)
            values.append(r.value)
        rows[b.name] = {"seconds": times, "mean_seconds": float(np.mean(times)), "values": values}
    return rows


def scipy_ratio(rtol: float) -> dict:
    """The same Benettin algorithm (transient 200, average 300, renormalised every
    period) in scipy (DOP853 + kink events) and in gearsun with each integrator,
    at the test points; gearsun's time is the best of three runs."""
    out = {}
    for w in TEST_OMEGAS:
        p = PAPER.replace(omega=w)
        t0 = time.perf_counter()
        lam_scipy = reference.lyapunov_benettin(
            p, Backlash.deadzone(), LONG["transient"], LONG["average"], rtol=rtol, atol=rtol / 100
        )
        row = {"scipy_seconds": time.perf_counter() - t0, "scipy_value": lam_scipy}
        for solver, mode in (("adams", "basis"), ("adams", "flight"), ("erk", "flight")):
            runs = [
                lyapunov(
                    p,
                    Backlash.deadzone(),
                    rtol=rtol,
                    atol=rtol / 100,
                    solver=solver,
                    **DEAD_ZONE_MODES[mode],
                    **LONG,
                )
                for _ in range(3)
            ]
            best = min(r.seconds for r in runs)
            row[f"{solver}-{mode}"] = {
                "seconds": best,
                "ratio": row["scipy_seconds"] / best,
                "value": runs[0].value,
            }
        out[w] = row
    return out


def canonical_map(n: int, rtol: float, method: str, solver: str, early_stop: bool, mode: str) -> dict:
    omega = np.linspace(0.2, 2.0, n)
    f_e = np.linspace(0.0, 0.4, n)
    m = lyapunov_map(
        Backlash.deadzone(),
        omega,
        f_e,
        rtol=rtol,
        atol=rtol / 100,
        method=method,
        solver=solver,
        early_stop=early_stop,
        progress=False,
        **DEAD_ZONE_MODES[mode],
        **LONG,
    )
    s = m.summary()
    scale = (500 * 500) / (n * n)
    return {
        "grid": n,
        "method": method,
        "solver": solver,
        "early_stop": early_stop,
        "dead_zone": mode,
        "wall_seconds": m.wall_seconds,
        "cpu_seconds": s["cpu_seconds"],
        "extrapolated_500x500_wall_seconds": m.wall_seconds * scale,
        "chaotic_fraction": s["chaotic_fraction"],
        "early_stopped": s["early_stopped"],
        "failed": s["failed"],
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grid", type=int, default=50, help="sub-grid size for the map (50)")
    ap.add_argument("--rtol", type=float, default=1e-8, help="tolerance for the timings (1e-8)")
    ap.add_argument("--out", default="benchmarks/results.json")
    args = ap.parse_args()
    report = {"machine": machine(), "rtol": args.rtol, "command": " ".join(sys.argv)}
    report["tolerance_benettin"] = tolerance_study("benettin")
    report["tolerance_tangent"] = tolerance_study("tangent")
    for config in CONFIGS:
        report[f"per_point {_tag(*config)}"] = per_point_times(args.rtol, *config)
    report["scipy"] = scipy_ratio(args.rtol)
    for config in CONFIGS:
        report[f"map {_tag(*config)}"] = canonical_map(args.grid, args.rtol, *config)
    with open(args.out, "w") as fh:
        json.dump(report, fh, indent=1, default=float)
    print(json.dumps(report, indent=1, default=float))


def _tag(method: str, solver: str, early: bool, mode: str) -> str:
    return f"{method}-{solver}" + ("-early" if early else "") + f"-{mode}"


if __name__ == "__main__":
    main()
