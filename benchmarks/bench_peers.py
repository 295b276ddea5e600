"""Peer benchmark of the smooth backlash models: gearsun beside jitcode_lyap,
scipy and a hand-written Dormand-Prince 5(4) in C, side by side in one run.

The same work everywhere: the largest Lyapunov exponent at F_e = 0.1, zero
initial state, 200 transient + 300 averaged forcing periods, rtol 1e-8,
atol 1e-10, one process. Contenders, interleaved point by point and round by
round (minimum of ``--repeats``), so that the shared machine's drift hits all
alike:

- gearsun, the paper's algorithm (two trajectories, renormalised every
  period), default solver; the tangent method; the tangent method with early stop;
- jitcode_lyap (``pip install '.[bench]'``): right-hand side compiled from
  symbols, scipy's DOPRI5, tangent method, initial tangent vector (1, 0) so
  that repeats are identical, renormalised every period;
- the yardsticks, ``benchmarks/yardstick/dopri5.c`` (compiled here with the
  system's cc), a hand-written DOPRI5: the paper's algorithm with the two
  trajectories one 4-component system sharing its steps ("yardstick shared",
  the least work that algorithm allows, and what gearsun does), the same
  with each trajectory apart ("yardstick apart"), and the tangent method
  ("yardstick tangent"); for the modified cubic also both with its kinks
  located as gearsun locates them ("yardstick kinks", "yardstick tangent
  kinks"); gearsun's ratios are taken against the shared one (for the
  modified cubic the kink-locating one) and, for its tangent method,
  against the tangent one (likewise);
- scipy (``--scipy``): the paper's algorithm with ``solve_ivp`` DOP853, once
  per point (it is slow).

Run: ``python benchmarks/bench_peers.py [--repeats 3] [--scipy] [--out benchmarks/peers.json]``.
Prints a markdown report; the JSON keeps every number.
"""

from __future__ import annotations

import argparse
import ctypes
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from gearsun import Backlash, ModelParams, lyapunov, reference

sys.path.insert(0, str(Path(__file__).parent))
from bench_lyapunov import machine

PAPER = ModelParams.paper()
OMEGAS = (0.5, 0.7, 1.05, 1.4, 1.8)
F_E = 0.1
TRANSIENT, AVERAGE = 200, 300
RTOL, ATOL = 1e-8, 1e-10
MODELS = {
    "cubic": Backlash.cubic(),
    "modcubic": Backlash.modcubic(),
    "log a1=60": Backlash.log(60.0),
    "log a1=685": Backlash.log(685.0),
    "log a1=6980": Backlash.log(6980.0),
}
MODEL_NUMBER = {"cubic": 1, "modcubic": 2, "log": 3, "linear": 4}


def yardstick(out: Path | None = None) -> ctypes.CDLL:
    """Compile benchmarks/yardstick/dopri5.c (to ``out``, or load it from
    there when it exists) and load it."""
    src = Path(__file__).parent / "yardstick" / "dopri5.c"
    if out is None:
        out = Path(tempfile.mkdtemp(prefix="gearsun-yardstick-")) / "libdopri5.so"
    if not out.exists():
        subprocess.run(["cc", "-O2", "-shared", "-fPIC", "-o", str(out), str(src), "-lm"], check=True)
    lib = ctypes.CDLL(str(out))
    for fn in (
        lib.yard_lyapunov,
        lib.yard_lyapunov_shared,
        lib.yard_lyapunov_tangent,
        lib.yard_lyapunov_kinks,
        lib.yard_lyapunov_tangent_kinks,
    ):
        fn.restype = ctypes.c_double
        fn.argtypes = (
            [ctypes.c_int]
            + [ctypes.c_double] * 8
            + [ctypes.c_long] * 2
            + [ctypes.c_double] * 3
            + [ctypes.POINTER(ctypes.c_long)] * 2
        )
    return lib


def kinks_located(b: Backlash) -> bool:
    """Whether a model is measured against the yardstick's kink-locating
    versions (the modified cubic, whose kinks gearsun locates)."""
    return b.model == "modcubic"


def run_yardstick(lib: ctypes.CDLL, b: Backlash, p: ModelParams, variant: str = "shared") -> dict:
    """One point of a yardstick: ``variant`` "apart", "shared" or "tangent", or
    for the modified cubic "kinks" or "tangent kinks" (its kinks located)."""
    fn = {
        "apart": lib.yard_lyapunov,
        "shared": lib.yard_lyapunov_shared,
        "tangent": lib.yard_lyapunov_tangent,
        "kinks": lib.yard_lyapunov_kinks,
        "tangent kinks": lib.yard_lyapunov_tangent_kinks,
    }
    steps, rejected = ctypes.c_long(), ctypes.c_long()
    t0 = time.perf_counter()
    value = fn[variant](
        MODEL_NUMBER[b.model],
        b.a1,
        b.a2,
        b.a3,
        p.h,
        p.alpha,
        p.f_av,
        p.f_e,
        p.omega,
        TRANSIENT,
        AVERAGE,
        1e-5,
        RTOL,
        ATOL,
        ctypes.byref(steps),
        ctypes.byref(rejected),
    )
    seconds = time.perf_counter() - t0
    n = TRANSIENT + AVERAGE
    # apart: both trajectories' steps, each of a 2-component system; else the 4-component system's
    attempts = steps.value + rejected.value
    return {
        "seconds": seconds,
        "value": value,
        "steps_per_period": steps.value / n,
        "rejected_per_period": rejected.value / n,
        "us_per_step": 1e6 * seconds / attempts,
    }


def run_gearsun(b: Backlash, p: ModelParams, method: str, early_stop: bool) -> dict:
    r = lyapunov(
        p, b, transient=TRANSIENT, average=AVERAGE, rtol=RTOL, atol=ATOL, method=method, early_stop=early_stop
    )
    steps = r.stats["steps"]
    return {
        "seconds": r.seconds,
        "value": r.value,
        "steps_per_period": steps / r.periods_done,
        "rhs_per_step": r.stats["rhs_evals"] / max(steps, 1),
        "us_per_step": 1e6 * r.seconds / max(steps, 1),
    }


def jitcode_model(b: Backlash):
    """A compiled jitcode_lyap of the model with omega and F_e as control parameters, or None."""
    try:
        import symengine as se
        from jitcode import jitcode, jitcode_lyap, t, y
    except ImportError:
        return None

    def absolute(u):
        return se.Piecewise((u, u > 0), (-u, True))

    def softplus(z):  # ln(1 + e^z) without overflow, as gearsun evaluates it
        return se.Piecewise((z + se.log(1 + se.exp(-z)), z > 0), (se.log(1 + se.exp(z)), True))

    x = y(0)
    if b.model == "cubic":
        f = b.a1 * x + b.a2 * x**3
    elif b.model == "modcubic":
        f = b.a1 * (absolute(b.a2 * x - 1) - absolute(b.a2 * x + 1)) + b.a3 * x**3
    else:
        f = (softplus(b.a1 * (x - 1)) - softplus(-b.a1 * (x + 1))) / b.a1
    omega, f_e = se.Symbol("omega"), se.Symbol("f_e")
    c = se.cos(omega * t)
    rhs = [y(1), PAPER.f_av + f_e * omega**2 * c - 2 * PAPER.h * y(1) - (1 + PAPER.alpha * c) * f]
    ode = jitcode_lyap(rhs, n_lyap=1, control_pars=[omega, f_e], verbose=False, simplify=False)
    ode.generate_f_C(simplify=False)
    # setuptools, which jitcode compiles with, reads the working directory's
    # pyproject.toml: compile away from the repository.
    here = os.getcwd()
    os.chdir(tempfile.mkdtemp(prefix="gearsun-jitcode-"))
    try:
        ode.compile_C(extra_compile_args=["-O2"], verbose=False)
    finally:
        os.chdir(here)
    ode.set_parameters(1.0, F_E)
    ode.set_integrator("dopri5", atol=ATOL, rtol=RTOL)
    return ode, jitcode.set_initial_value


def run_jitcode(model, p: ModelParams) -> dict:
    ode, set_full_state = model
    t0 = time.perf_counter()
    ode.set_parameters(p.omega, p.f_e)
    set_full_state(ode, np.array([0.0, 0.0, 1.0, 0.0]), 0.0)
    total = 0.0
    for n in range(1, TRANSIENT + AVERAGE + 1):
        _, local, _ = ode.integrate(n * p.period)
        if n > TRANSIENT:
            total += local[0]
    seconds = time.perf_counter() - t0
    return {"seconds": seconds, "value": total / AVERAGE}


def run_scipy(b: Backlash, p: ModelParams) -> dict:
    t0 = time.perf_counter()
    value = reference.lyapunov_benettin(p, b, TRANSIENT, AVERAGE, rtol=RTOL, atol=ATOL)
    return {"seconds": time.perf_counter() - t0, "value": value}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--scipy", action="store_true", help="add scipy (one run per point)")
    ap.add_argument(
        "--models", default=",".join(MODELS), help="comma-separated subset of " + ", ".join(MODELS)
    )
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args()

    lib = yardstick()
    report: dict = {
        "machine": machine(),
        "settings": {
            "f_e": F_E,
            "transient": TRANSIENT,
            "average": AVERAGE,
            "rtol": RTOL,
            "atol": ATOL,
            "repeats": args.repeats,
        },
        "points": [],
    }
    for name in args.models.split(","):
        b = MODELS[name]
        t0 = time.perf_counter()
        jit = jitcode_model(b)
        compile_s = time.perf_counter() - t0
        for omega in OMEGAS:
            p = PAPER.replace(omega=omega, f_e=F_E)
            runners = {
                "gearsun benettin": lambda p=p, b=b: run_gearsun(b, p, "benettin", False),
                "gearsun tangent": lambda p=p, b=b: run_gearsun(b, p, "tangent", False),
                "gearsun tangent+early": lambda p=p, b=b: run_gearsun(b, p, "tangent", True),
                "yardstick shared": lambda p=p, b=b: run_yardstick(lib, b, p, "shared"),
                "yardstick apart": lambda p=p, b=b: run_yardstick(lib, b, p, "apart"),
                "yardstick tangent": lambda p=p, b=b: run_yardstick(lib, b, p, "tangent"),
            }
            if kinks_located(b):
                for v in ("kinks", "tangent kinks"):
                    runners[f"yardstick {v}"] = lambda p=p, b=b, v=v: run_yardstick(lib, b, p, v)
            if jit is not None:
                runners["jitcode_lyap"] = lambda p=p, jit=jit: run_jitcode(jit, p)
            best: dict[str, dict] = {}
            for _ in range(args.repeats):
                for key, run in runners.items():
                    out = run()
                    if key not in best or out["seconds"] < best[key]["seconds"]:
                        best[key] = out
            if args.scipy:
                best["scipy"] = run_scipy(b, p)
            row = {"model": name, "omega": omega, "jitcode_compile_s": compile_s if jit else None, **best}
            report["points"].append(row)
            print(_line(row), flush=True)
    print()
    print(markdown(report))
    if args.out:
        args.out.write_text(json.dumps(report, indent=1))


def _ratio(row: dict, a: str, b: str) -> float:
    if a not in row or b not in row:
        return math.nan
    return row[a]["seconds"] / row[b]["seconds"]


def _line(row: dict) -> str:
    return f"{row['model']:12s} {row['omega']:5.2f} " + " ".join(
        f"{k}={v['seconds'] * 1e3:.1f}ms" for k, v in row.items() if isinstance(v, dict)
    )


def _ms(row: dict, key: str) -> str:
    return f"{row[key]['seconds'] * 1e3:.1f}" if key in row else "-"


def _reference(row: dict, variant: str) -> str:
    """The yardstick gearsun is measured against: ``variant`` ("yardstick
    shared" or "yardstick tangent"), or its kink-locating version where the
    point has one (the modified cubic)."""
    kinks = variant.replace("shared", "").strip() + " kinks"
    return kinks if kinks in row else variant


def markdown(report: dict) -> str:
    """The report's table: times, ratios, steps per period and microseconds per step.
    For the modified cubic, the ratios, steps and microseconds are the
    kink-locating yardstick's (marked "k")."""
    m = report["machine"]
    lines = [
        f"Machine: {m['cpu']}, {m['cores']} cores, Python {m['python']}, SUNDIALS {m['sundials_major']}.x; "
        f"{m['date']}, commit {m['commit']}.",
        "",
        "| model | omega | gearsun benettin ms | tangent ms | tangent+early ms | jitcode ms "
        "| yardstick shared ms | apart ms | tangent ms | kinks ms | tangent kinks ms | scipy ms "
        "| jitcode / gearsun | gearsun / yardstick shared | gearsun tangent / yardstick tangent "
        "| gearsun steps/T | yardstick shared steps/T | gearsun us/step | yardstick shared us/step "
        "| lambda: gearsun / jitcode / yardstick shared |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in report["points"]:
        shared, tangent = _reference(r, "yardstick shared"), _reference(r, "yardstick tangent")
        mark = " (k)" if shared != "yardstick shared" else ""
        g, y = r["gearsun benettin"], r[shared]
        jit_value = r["jitcode_lyap"]["value"] if "jitcode_lyap" in r else math.nan
        cells = [
            r["model"],
            f"{r['omega']}",
            *(
                _ms(r, k)
                for k in (
                    "gearsun benettin",
                    "gearsun tangent",
                    "gearsun tangent+early",
                    "jitcode_lyap",
                    "yardstick shared",
                    "yardstick apart",
                    "yardstick tangent",
                    "yardstick kinks",
                    "yardstick tangent kinks",
                    "scipy",
                )
            ),
            f"{_ratio(r, 'jitcode_lyap', 'gearsun benettin'):.2f}",
            f"{_ratio(r, 'gearsun benettin', shared):.2f}{mark}",
            f"{_ratio(r, 'gearsun tangent', tangent):.2f}{mark}",
            f"{g['steps_per_period']:.1f}",
            f"{y['steps_per_period']:.1f}{mark}",
            f"{g['us_per_step']:.2f}",
            f"{y['us_per_step']:.2f}{mark}",
            f"{g['value']:.5f} / {jit_value:.5f} / {y['value']:.5f}{mark}",
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


if __name__ == "__main__":
    main()
