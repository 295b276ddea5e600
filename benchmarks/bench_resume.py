"""What a resumed reproduction costs against a whole one.

Runs ``reproduce`` twice into one directory at ``Resolution.tiny()`` (the
tests' resolution): the first run computes everything, the second takes the
sweeps' chunks and the in-process steps' results from the store. Prints
both wall times and the steps the second took from the store; ``--out``
writes them as JSON.

    python benchmarks/bench_resume.py [--workers 2] [--out resume.json]
"""

from __future__ import annotations

import argparse
import json
import platform
import tempfile
import time
from pathlib import Path

from gearsun.study.reproduce import Resolution, reproduce


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", type=Path)
    args = ap.parse_args()
    runs = []
    with tempfile.TemporaryDirectory() as d:
        for _ in range(2):
            t0 = time.perf_counter()
            reproduce(d, resolution=Resolution.tiny(), progress=False, workers=args.workers)
            seconds = time.perf_counter() - t0
            kept = json.loads((Path(d) / "numbers.json").read_text())["steps_kept"]
            runs.append({"seconds": seconds, "steps_kept": kept["steps"]})
            print(f"run {len(runs)}: {seconds:.1f} s, steps taken from the store: {kept['steps'] or 'none'}")
    if args.out:
        record = {"date": time.strftime("%Y-%m-%d %H:%M %Z"), "machine": platform.node(), "runs": runs}
        args.out.write_text(json.dumps(record, indent=1))


if __name__ == "__main__":
    main()
