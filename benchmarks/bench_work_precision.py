"""Work-precision of every model and every dead-zone path: CPU time per point
and the median error of the largest exponent on periodic points, for rtol
1e-6 ... 1e-12 (atol = rtol / 100), over random points of Fig. 3's window,
against the same computation at rtol 1e-13.

    python benchmarks/bench_work_precision.py --points 100 --out benchmarks/work-precision.json

``--algorithm paper`` (default): two trajectories, eq. (11), 200 + 300
periods; ``--algorithm map``: the study's maps (tangent, early stop, ERK for
the approximations).  One process, points one after another: the times are
CPU times of one core.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
from datetime import datetime, timezone
from pathlib import Path

from gearsun.study.compare import MAP_OPTIONS
from gearsun.study.work_precision import (
    CASES,
    RTOLS,
    work_precision,
    work_precision_figure,
    work_precision_table,
)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=100, help="random map points per model (100)")
    parser.add_argument("--algorithm", choices=("paper", "map"), default="paper")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, help="JSON of every result")
    parser.add_argument("--plot", type=Path, help="the work-precision diagram")
    args = parser.parse_args()
    options = (
        {} if args.algorithm == "paper" else {k: MAP_OPTIONS[k] for k in ("method", "early_stop", "solver")}
    )
    results = []
    for backlash, path in CASES:
        wp = work_precision(backlash, n_points=args.points, seed=args.seed, dead_zone=path, **options)
        results.append(wp)
        print(work_precision_table([wp]).splitlines()[-1], flush=True)
    print()
    print(work_precision_table(results))
    if args.plot:
        work_precision_figure(results, args.plot)
    if args.out:
        args.out.write_text(
            json.dumps(
                {
                    "date": datetime.now(timezone.utc).isoformat(timespec="seconds"),
                    "machine": platform.processor() or platform.machine(),
                    "python": platform.python_version(),
                    "algorithm": args.algorithm,
                    "points": args.points,
                    "rtols": list(RTOLS),
                    "results": [wp.to_dict() for wp in results],
                },
                indent=1,
            )
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
