"""What a map column integrated as one batch would cost in steps.

A batch integrates the points of one map column (one omega, every F_e) as one
system with one step sequence.  To keep every point at the tolerance, a step
must pass every point's error test, so the batch's error norm is the largest
of its points' norms and its steps are those of the hardest point at each
instant.  Its gain is ARKODE's fixed per-step machinery paid once for the
column; its cost is every point taking the union of all points' small steps.

This benchmark measures the second: a DOPRI5 with the yardstick's PI control
(benchmarks/yardstick/dopri5.c: beta 0.04, safety 0.9, step ratio 0.2-10;
rtol 1e-8, atol 1e-10 on the state, as the maps), vectorised over the points
in numpy, with gearsun's own right-hand side (``ModelParams.mesh_stiffness``,
``ModelParams.forcing``, ``Backlash.__call__``).  It counts step attempts of a
column of ``--points`` F_e values in 0..0.4 as one batch and of every tenth
of them alone, from rest (as the maps start) over periods 0-40 and, settled,
over periods 200-240.  The ratio is the batch's attempts over the mean
single point's.

Run: ``python benchmarks/batch_steps.py [--points 500] [--models cubic,log60] [--out FILE.json]``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_lyapunov import machine

from gearsun import Backlash, ModelParams

# Dormand-Prince 5(4): nodes, stages, the 5th-order weights and their
# difference from the embedded 4th-order ones.
C = (0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0)
A = (
    (),
    (1 / 5,),
    (3 / 40, 9 / 40),
    (44 / 45, -56 / 15, 32 / 9),
    (19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729),
    (9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656),
    (35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84),
)
B = np.array([*A[6], 0.0])  # first same as last: the last stage is the solution
E = B - np.array([5179 / 57600, 0.0, 7571 / 16695, 393 / 640, -92097 / 339200, 187 / 2100, 1 / 40])

MODELS = {
    "cubic": Backlash.cubic(),
    "modcubic": Backlash.modcubic(),
    "log60": Backlash.log(60.0),
    "log685": Backlash.log(685.0),
}


def attempts(
    backlash: Backlash,
    params: ModelParams,
    fe: np.ndarray,
    windows: list[tuple[int, int]],
    rtol: float = 1e-8,
) -> list[int]:
    """Step attempts (accepted + rejected) of the points ``fe`` as one batch, per window of periods."""
    atol = 1e-10
    omega = params.omega
    period = 2.0 * np.pi / omega
    fe = np.asarray(fe, dtype=float)

    unforced = params.replace(f_e=0.0)

    def f(t: float, y: np.ndarray) -> np.ndarray:
        k = float(params.mesh_stiffness(t))
        force = float(unforced.forcing(t)) + fe * omega**2 * np.cos(omega * t)
        return np.array([y[1], force - 2.0 * params.h * y[1] - k * backlash(y[0])])

    y = np.zeros((2, fe.size))
    t, h, err_old = 0.0, 1e-3, 1e-4
    k1 = f(t, y)
    counts = []
    for start, end in windows:
        n = 0
        for target, counting in ((start * period, False), (end * period, True)):
            while t < target:
                h = min(h, target - t)
                stages = [k1]
                for s in range(1, 7):
                    ys = y + h * sum(a * stages[j] for j, a in enumerate(A[s]) if a)
                    stages.append(f(t + C[s] * h, ys))
                ynew = y + h * sum(b * stages[j] for j, b in enumerate(B) if b)
                err_vec = h * sum(e * stages[j] for j, e in enumerate(E) if e)
                scale = atol + rtol * np.maximum(np.abs(y), np.abs(ynew))
                err = float(np.sqrt(np.mean((err_vec / scale) ** 2, axis=0)).max())
                n += counting
                if err <= 1.0:
                    fac = 0.9 * err**-0.17 * err_old**0.04 if err > 0.0 else 10.0
                    h_next = h * min(10.0, max(0.2, fac))
                    err_old = max(err, 1e-4)
                    t, y, k1 = t + h, ynew, stages[6]
                    h = h_next
                else:
                    h *= max(0.2, 0.9 * err**-0.2)
        counts.append(n)
    return counts


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=500, help="F_e values in the column")
    ap.add_argument("--models", default="cubic,log60,log685")
    ap.add_argument("--omegas", default="0.5,1.05,1.8")
    ap.add_argument("--out", type=Path)
    args = ap.parse_args(argv)
    windows = [(0, 40), (200, 240)]
    fe = np.linspace(0.0, 0.4, args.points)
    singles = fe[:: max(1, args.points // 10)]
    rows = []
    print("| model | omega | periods | batch attempts | mean single attempts | ratio |")
    print("|---|---|---|---|---|---|")
    for name in args.models.split(","):
        for omega in (float(w) for w in args.omegas.split(",")):
            params = ModelParams.paper().replace(omega=omega)
            batch = attempts(MODELS[name], params, fe, windows)
            alone = np.array([attempts(MODELS[name], params, np.array([v]), windows) for v in singles])
            for i, (start, end) in enumerate(windows):
                mean = float(alone[:, i].mean())
                row = {
                    "model": name,
                    "omega": omega,
                    "periods": [start, end],
                    "batch_attempts": batch[i],
                    "mean_single_attempts": mean,
                    "max_single_attempts": int(alone[:, i].max()),
                    "ratio": batch[i] / mean,
                }
                rows.append(row)
                print(
                    f"| {name} | {omega:g} | {start}-{end} | {batch[i]} | {mean:.0f} | {row['ratio']:.2f} |",
                    flush=True,
                )
    if args.out is not None:
        args.out.write_text(
            json.dumps({"machine": machine(), "points": args.points, "rows": rows}, indent=1) + "\n"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
