"""Start-up time of the command line: ``gearsun --version``, ``gearsun --help``
and a subcommand's ``--help``, each run as a fresh process (the median of
``--repeat`` runs, wall clock), and the modules ``import gearsun`` loads.

    python benchmarks/bench_startup.py --repeat 15 --out benchmarks/startup.json

Run from outside the source tree's root (it changes to a temporary
directory), so that the installed package is timed.
"""

from __future__ import annotations

import argparse
import json
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from datetime import datetime, timezone
from pathlib import Path

CASES = {
    "gearsun --version": ["--version"],
    "gearsun --help": ["--help"],
    "gearsun map --help": ["map", "--help"],
}
#: The target (README): each under half a second.
TARGET_SECONDS = 0.5


def _command() -> list[str]:
    exe = shutil.which("gearsun", path=str(Path(sys.executable).parent))
    return [exe] if exe else [sys.executable, "-m", "gearsun"]


def time_case(args: list[str], repeat: int) -> list[float]:
    """Wall seconds of ``repeat`` fresh runs of the command with ``args``."""
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run([*_command(), *args], check=True, capture_output=True, cwd=tempfile.gettempdir())
        out.append(time.perf_counter() - t0)
    return out


def heavy_modules() -> list[str]:
    """Which of scipy, matplotlib and PyWavelets ``import gearsun`` loads."""
    code = (
        "import sys, gearsun; print(' '.join(m for m in ('scipy', 'matplotlib', 'pywt') if m in sys.modules))"
    )
    res = subprocess.run(
        [sys.executable, "-c", code], check=True, capture_output=True, text=True, cwd=tempfile.gettempdir()
    )
    return res.stdout.split()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=15, help="runs per case (15)")
    parser.add_argument("--out", type=Path, help="write the results as JSON")
    args = parser.parse_args()
    results = {}
    for name, argv in CASES.items():
        times = time_case(argv, args.repeat)
        results[name] = {"median_s": statistics.median(times), "min_s": min(times), "max_s": max(times)}
        verdict = "ok" if results[name]["median_s"] < TARGET_SECONDS else "OVER"
        spread = f"(min {min(times):.3f}, max {max(times):.3f})"
        print(f"{name:24s} median {results[name]['median_s']:.3f} s {spread} {verdict}")
    heavy = heavy_modules()
    print(f"import gearsun loads: {', '.join(heavy) or 'none of scipy, matplotlib, pywt'}")
    if args.out:
        args.out.write_text(
            json.dumps(
                {
                    "date": datetime.now(timezone.utc).isoformat(timespec="seconds"),
                    "machine": platform.processor() or platform.machine(),
                    "python": platform.python_version(),
                    "repeat": args.repeat,
                    "cases": results,
                    "import_gearsun_loads": heavy,
                },
                indent=1,
            )
        )
    return 0 if all(r["median_s"] < TARGET_SECONDS for r in results.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
