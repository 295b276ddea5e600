"""The log model's zoned evaluation against its integration throughout, on
the reproduction's map sample: ``estimate_reproduce.py``'s 1,250-point
sub-grid of the 500 x 500 map (every 10th omega, every 20th F_e), computed
as the study computes its maps (tangent method, early stop, ERK, rtol 1e-8),
once with the default options (the dead zone's closed forms outside the
bands |x -/+ 1| <= 40 / a1) and once with ``free_flight=False,
contact_basis=False`` (integrated throughout). Reported: CPU ms a point,
the chaotic share, and the points whose exponents' signs differ.

``--per-point``: instead, the paper's algorithm (two trajectories, 200 + 300
periods, rtol 1e-8, F_e = 0.1) per point at omega = 0.5 ... 1.8, one process,
the best of three runs: the dead zone, the log model by default and
integrated throughout.

Run: ``python benchmarks/bench_zoned.py [--a1 685,6980] [--workers 2] [--per-point] [--out FILE.json]``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_lyapunov import machine

from gearsun import Backlash, GearPair, ModelParams, lyapunov, lyapunov_map
from gearsun.study.compare import MAP_OPTIONS

WAYS = {"zoned": {}, "integrated": {"free_flight": False, "contact_basis": False}}


def _best_ms(run: object, repeats: int = 3) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        run()  # type: ignore[operator]
        times.append(time.perf_counter() - t0)
    return 1e3 * min(times)


def per_point(a1_values: list[float]) -> list[dict[str, float]]:
    """The paper's algorithm per point: the dead zone, and each log model both ways."""
    opts = {"transient": 200, "average": 300, "rtol": 1e-8, "atol": 1e-10}
    rows = []
    print(
        "| omega | dead zone ms | " + " | ".join(f"log a1={a:g} ms (integrated ms)" for a in a1_values) + " |"
    )
    print("|---|---|" + "---|" * len(a1_values))
    for w in (0.5, 0.7, 1.05, 1.4, 1.8):
        p = ModelParams.paper().replace(omega=w, f_e=0.1)
        row = {"omega": w, "deadzone": _best_ms(lambda p=p: lyapunov(p, Backlash.deadzone(), **opts))}
        for a1 in a1_values:
            b = Backlash.log(a1)
            row[f"log {a1:g}"] = _best_ms(lambda p=p, b=b: lyapunov(p, b, **opts))
            row[f"log {a1:g} integrated"] = _best_ms(
                lambda p=p, b=b: lyapunov(p, b, **opts, **WAYS["integrated"])
            )
        rows.append(row)
        cells = " | ".join(f"{row[f'log {a:g}']:.1f} ({row[f'log {a:g} integrated']:.1f})" for a in a1_values)
        print(f"| {w} | {row['deadzone']:.1f} | {cells} |")
    return rows


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--a1", default="685,6980", help="comma-separated values of a1")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--per-point", action="store_true", help="the paper's algorithm per point instead")
    ap.add_argument("--out", type=Path)
    args = ap.parse_args()
    if args.per_point:
        rows = per_point([float(v) for v in args.a1.split(",")])
        if args.out:
            args.out.write_text(json.dumps({"machine": machine(), "per_point_ms": rows}, indent=1))
        return 0
    base = GearPair.paper().dimensionless()
    omega, f_e = np.linspace(0.2, 2.0, 500)[5::10], np.linspace(0.0, 0.4, 500)[10::20]
    rows = []
    print(
        "| a1 | zoned ms a point | integrated ms a point | ratio | chaotic (zoned / integrated) "
        "| signs differ |"
    )
    print("|---|---|---|---|---|---|")
    for a1 in (float(v) for v in args.a1.split(",")):
        maps = {
            way: lyapunov_map(
                Backlash.log(a1),
                omega,
                f_e,
                base=base,
                progress=False,
                workers=args.workers,
                **MAP_OPTIONS,
                **kw,
            )
            for way, kw in WAYS.items()
        }
        ms = {way: 1e3 * float(m.seconds.sum()) / m.values.size for way, m in maps.items()}
        z, i = maps["zoned"].values, maps["integrated"].values
        differ = (z > 0) != (i > 0)
        row = {
            "a1": a1,
            "ms_per_point": ms,
            "chaotic": {way: float(np.mean(m.values > 0)) for way, m in maps.items()},
            "signs_differ": [[float(a), float(b)] for a, b in zip(z[differ], i[differ], strict=True)],
        }
        rows.append(row)
        print(
            f"| {a1:g} | {ms['zoned']:.2f} | {ms['integrated']:.2f} | {ms['integrated'] / ms['zoned']:.2f} | "
            f"{row['chaotic']['zoned']:.3f} / {row['chaotic']['integrated']:.3f} | "
            f"{int(differ.sum())} of {z.size}: "
            f"{', '.join(f'({a:.4f}, {b:.4f})' for a, b in row['signs_differ'])} |"
        )
    if args.out:
        args.out.write_text(
            json.dumps({"machine": machine(), "points": int(omega.size * f_e.size), "rows": rows}, indent=1)
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
