"""Cost of a real gear's mesh stiffness: a dead-zone Lyapunov map with the
paper's harmonic stiffness beside the same map with the paper gear's
rectangular stiffness (ISO 6336-1 from its geometry, switches as exact
stops) and with two stiffness and two transmission-error harmonics.

The same grid, settings and executor for each; the maps alternate round by
round (minimum of ``--repeats``) so that the shared machine's drift hits all
alike. Reported: wall time of each and its ratio to the harmonic map's
(the target: the rectangular one at most 2x).

Run: ``python benchmarks/bench_stiffness.py [--n 60] [--repeats 2] [--workers 2]
[--out benchmarks/stiffness.json]``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

import numpy as np

from gearsun import Backlash, GearPair, ModelParams, Stiffness, TransmissionError, lyapunov_map


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=60, help="grid points per axis (n x n map)")
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args()
    paper = ModelParams.paper()
    gear = GearPair.paper()
    bases = {
        "harmonic (paper)": paper,
        "rectangular (ISO 6336-1)": paper.replace(stiffness=gear.iso_stiffness()),
        "2 + 2 harmonics": paper.replace(
            stiffness=Stiffness.harmonics([(paper.alpha, 0.0), (0.03, 0.7)]),
            error=TransmissionError.harmonics([(paper.f_e, 0.0), (0.03, -1.2)]),
        ),
    }
    omega = np.linspace(0.2, 2.0, args.n)
    # the error-harmonics map has F_e = 0 on its rows (the profile is the forcing)
    rows = np.linspace(0.0, 0.4, args.n)
    times: dict[str, list[float]] = {k: [] for k in bases}
    for _ in range(args.repeats):
        for name, base in bases.items():
            f_e = [0.0] * args.n if base.error is not None else rows
            t0 = time.perf_counter()
            m = lyapunov_map(
                Backlash.deadzone(), omega=omega, f_e=f_e, base=base, workers=args.workers, progress=False
            )
            times[name].append(time.perf_counter() - t0)
            assert np.isfinite(m.values).mean() > 0.99, name
    best = {k: min(v) for k, v in times.items()}
    ref = best["harmonic (paper)"]
    print(f"| stiffness | wall (s), best of {args.repeats} | ratio |")
    print("|---|---:|---:|")
    for k, v in best.items():
        print(f"| {k} | {v:.1f} | {v / ref:.2f} |")
    if args.out:
        args.out.write_text(
            json.dumps(
                {
                    "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
                    "machine": f"{platform.machine()}, {os.cpu_count()} cores",
                    "n": args.n,
                    "workers": args.workers,
                    "times": times,
                    "best": best,
                    "ratio": {k: v / ref for k, v in best.items()},
                },
                indent=1,
            )
            + "\n"
        )


if __name__ == "__main__":
    main()
