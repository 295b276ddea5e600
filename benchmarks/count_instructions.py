"""Instructions per Lyapunov point, gearsun against the shared-step yardstick,
counted by valgrind's callgrind inside the C call only (noise-free, unlike
wall time on a shared machine).

Each contender runs in its own child process under

    valgrind --tool=callgrind --collect-atstart=no --toggle-collect=FUNCTION

so that only the instructions of ``gs_lyapunov`` (gearsun's C entry, the
integrator, the right-hand sides and libm included) or of the yardstick's
``yard_lyapunov_shared`` / ``yard_lyapunov_tangent`` (through the static
function both reach; for the modified cubic their kink-locating versions,
``yard_lyapunov_kinks`` / ``yard_lyapunov_tangent_kinks``, which gearsun's
own kink location is to be measured against) are counted. The same
point as ``bench_peers.py`` (F_e = 0.1, 200 + 300 periods, rtol 1e-8,
atol 1e-10). Needs valgrind (``apt-get install valgrind``).

Run: ``python benchmarks/count_instructions.py [--models "log a1=685,cubic"]
[--omegas 0.5,1.05] [--out benchmarks/instructions.json]
[--yardstick-from benchmarks/instructions.json]``. The last takes the
yardstick's counts from an earlier run of the same points instead of
counting them again (its code and the point unchanged, callgrind's counts
are the same from run to run); only gearsun is counted then.
``--gearsun-only`` counts gearsun alone, and admits the dead zone
(``--models deadzone``), which the yardstick does not integrate: for
comparing gearsun's builds with each other (its closed forms).
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from bench_lyapunov import machine
from bench_peers import F_E, MODELS, PAPER, kinks_located, run_gearsun, run_yardstick, yardstick

from gearsun import Backlash

CONTENDERS = {
    # name: (toggle-collect function, gearsun method or yardstick variant)
    "gearsun benettin": ("gs_lyapunov", "benettin"),
    "gearsun tangent": ("gs_lyapunov", "tangent"),
    # the two entries tail-jump to this one (a toggle on them would count nothing)
    "yardstick shared": ("shared_or_tangent", "shared"),
    "yardstick tangent": ("shared_or_tangent", "tangent"),
}


#: Models only gearsun integrates (``--gearsun-only``).
GEARSUN_ONLY = {"deadzone": Backlash.deadzone()}


def model_of(name: str) -> Backlash:
    return GEARSUN_ONLY[name] if name in GEARSUN_ONLY else MODELS[name]


def yard_variant(model: str, what: str) -> str:
    """The yardstick's variant for a model: "shared"/"tangent", or their
    kink-locating versions (:func:`bench_peers.kinks_located`)."""
    return {"shared": "kinks", "tangent": "tangent kinks"}[what] if kinks_located(MODELS[model]) else what


def child(contender: str, model: str, omega: float, lib_path: str) -> None:
    """One point, as the parent's valgrind counts it."""
    p = PAPER.replace(omega=omega, f_e=F_E)
    b = model_of(model)
    kind, what = contender.split()[0], CONTENDERS[contender][1]
    if kind == "gearsun":
        run_gearsun(b, p, what, early_stop=False)
    else:
        lib = yardstick(Path(lib_path))
        run_yardstick(lib, b, p, yard_variant(model, what))


def count(contender: str, model: str, omega: float, lib_path: Path) -> int:
    """Instructions inside the contender's C call, by callgrind."""
    fn = CONTENDERS[contender][0]
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "callgrind.out"
        cmd = [
            "valgrind",
            "--tool=callgrind",
            "--collect-atstart=no",
            f"--toggle-collect={fn}",
            f"--callgrind-out-file={out}",
            sys.executable,
            __file__,
            "--child",
            contender,
            model,
            str(omega),
            str(lib_path),
        ]
        subprocess.run(cmd, check=True, capture_output=True)
        text = out.read_text()
    m = re.search(r"^(?:summary|totals):\s+(\d+)", text, re.MULTILINE)
    if m is None:
        raise RuntimeError(f"no instruction total in callgrind's output for {contender}")
    return int(m.group(1))


def main() -> None:
    if len(sys.argv) > 1 and sys.argv[1] == "--child":
        child(sys.argv[2], sys.argv[3], float(sys.argv[4]), sys.argv[5])
        return
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--models", default="cubic,log a1=60,log a1=685,log a1=6980")
    ap.add_argument("--omegas", default="0.5,1.05,1.4,1.8")
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--yardstick-from", type=Path, default=None, help="an earlier run's JSON")
    ap.add_argument(
        "--gearsun-only", action="store_true", help="count gearsun alone (the dead zone admitted)"
    )
    args = ap.parse_args()
    alone = args.gearsun_only
    contenders = [c for c in CONTENDERS if c.startswith("gearsun")] if alone else list(CONTENDERS)
    earlier = {}
    if args.yardstick_from:
        for row in json.loads(args.yardstick_from.read_text())["points"]:
            earlier[(row["model"], row["omega"])] = row
    lib_path = Path("")
    if not alone:
        lib_path = Path(tempfile.mkdtemp(prefix="gearsun-yardstick-")) / "libdopri5.so"
        yardstick(lib_path)  # compiled once, loaded by each child
    report: dict = {"machine": machine(), "points": []}
    if args.yardstick_from and not alone:
        report["yardstick_from"] = str(args.yardstick_from)
    if alone:
        print("| model | omega | gearsun benettin | gearsun tangent |")
        print("|---|---|---|---|")
    else:
        print(
            "| model | omega | gearsun benettin | yardstick shared | ratio | gearsun tangent "
            "| yardstick tangent | ratio |"
        )
        print("|---|---|---|---|---|---|---|---|")
    for model in args.models.split(","):
        # (looked up first: an unknown name, or the dead zone beside the yardstick, stops before any count)
        b = model_of(model) if alone else MODELS[model]
        located = not alone and kinks_located(b)
        for omega in (float(w) for w in args.omegas.split(",")):
            row: dict = {"model": model, "omega": omega}
            if not alone:
                row["yardstick kinks located"] = located
            old = earlier.get((model, omega))
            reuse = old is not None and old.get("yardstick kinks located", False) == located
            for c in contenders:
                if c.startswith("yardstick") and reuse:
                    row[c] = old[c]
                else:
                    row[c] = count(c, model, omega, lib_path)
            report["points"].append(row)
            gb, gt = row["gearsun benettin"], row["gearsun tangent"]
            if alone:
                print(f"| {model} | {omega:g} | {gb / 1e6:.1f} M | {gt / 1e6:.1f} M |", flush=True)
                continue
            ys, yt = row["yardstick shared"], row["yardstick tangent"]
            label = f"{model} (kinks located)" if located else model
            print(
                f"| {label} | {omega:g} | {gb / 1e6:.1f} M | {ys / 1e6:.1f} M | {gb / ys:.2f} "
                f"| {gt / 1e6:.1f} M | {yt / 1e6:.1f} M | {gt / yt:.2f} |",
                flush=True,
            )
    if args.out:
        args.out.write_text(json.dumps(report, indent=1))


if __name__ == "__main__":
    main()
