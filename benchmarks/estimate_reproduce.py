"""The cost of the five 500 x 500 maps of ``gearsun reproduce`` at the
paper's resolution, from a regular sub-grid spanning the same ranges (every
10th omega, every 20th F_e: 1/200 of the points), computed as the study
computes them (tangent method, early stop, ERK for the smooth models, rtol
1e-8).  The CPU seconds of the sample, times 200, over the workers, are the
estimate; the maps are nearly all of the run (see RESULTS.md).

Run: ``python benchmarks/estimate_reproduce.py [--workers 2] [--out FILE.json]``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_lyapunov import machine

from gearsun import Backlash, GearPair, lyapunov_map
from gearsun.study.compare import MAP_OPTIONS

MODELS = (Backlash.deadzone(), Backlash.cubic(), Backlash.modcubic(), Backlash.log(60.0), Backlash.log(685.0))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", type=Path)
    args = ap.parse_args()
    base = GearPair.paper().dimensionless()
    omega, f_e = np.linspace(0.2, 2.0, 500), np.linspace(0.0, 0.4, 500)
    sub_w, sub_f = omega[5::10], f_e[10::20]
    scale = omega.size * f_e.size / (sub_w.size * sub_f.size)
    rows, total = [], 0.0
    print(
        "| model | sample points | CPU s | ms per point | early-stopped | chaotic "
        "| 500 x 500 on the workers, h |"
    )
    print("|---|---|---|---|---|---|---|")
    for m in MODELS:
        r = lyapunov_map(m, sub_w, sub_f, base=base, progress=False, workers=args.workers, **MAP_OPTIONS)
        cpu = float(r.seconds.sum())
        hours = cpu * scale / args.workers / 3600
        total += hours
        row = {
            "model": m.name,
            "points": int(r.values.size),
            "cpu_seconds": cpu,
            "ms_per_point": 1e3 * cpu / r.values.size,
            "early_stopped": float(np.mean(r.periods_done < 500)),
            "chaotic": float(np.mean(r.values > 0)),
            "full_map_hours": hours,
        }
        rows.append(row)
        print(
            f"| {m.name} | {row['points']} | {cpu:.1f} | {row['ms_per_point']:.1f} "
            f"| {row['early_stopped']:.2f} | {row['chaotic']:.3f} | {hours:.2f} |",
            flush=True,
        )
    print(f"\nfive maps at 500 x 500 on {args.workers} workers: {total:.2f} h")
    if args.out:
        args.out.write_text(json.dumps({"machine": machine(), "rows": rows, "total_hours": total}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
