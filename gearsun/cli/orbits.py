"""Subcommand ``gearsun continuation``: branches of periodic orbits."""

from __future__ import annotations

import argparse
import math
from typing import Any

import numpy as np

from gearsun.cli.common import add_model_args, add_output_args, model_from_args, tolerances, write_outputs
from gearsun.errors import InputError

#: gearsun.orbits.branch.MEASURES, named here so that the parser does not
#: import the continuation (and scipy) before a command needs it.
MEASURE_NAMES = ("max_x", "min_x", "peak_to_peak", "rms")


def _pair(text: str, name: str) -> tuple[float, float]:
    try:
        a, b = (float(v) for v in text.split(":" if ":" in text else ","))
        if not (math.isfinite(a) and math.isfinite(b)):
            raise ValueError
    except ValueError:
        raise InputError(f"{name} must be two numbers A:B, got {text!r}") from None
    return a, b


def branch_summary(branch: Any) -> dict[str, Any]:
    """What a reader wants first: every branch's range, stop and special points."""
    return {
        "parameter": branch.parameter,
        "backlash": branch.backlash.to_dict(),
        "branches": [
            {
                "period": br.period,
                "points": len(br),
                "range": [float(br.values.min()), float(br.values.max())],
                "stop": br.stop,
                "special": [
                    {
                        "kind": p.kind,
                        "value": p.value,
                        # complex, as [re, im]: a fold's +1 and a doubling's -1 differ in sign only
                        "multipliers": [[float(m.real), float(m.imag)] for m in p.multipliers],
                        "note": p.note,
                    }
                    for p in br.special
                ],
            }
            for br in branch.walk()
        ],
    }


def cmd_continuation(args: argparse.Namespace) -> int:
    from gearsun.analysis.bifurcation import bifurcation
    from gearsun.coexistence.attractors import hysteresis
    from gearsun.orbits import continuation

    base, backlash = model_from_args(args, args.omega)
    lo, hi = _pair(args.bounds, "--bounds")
    guess = _pair(args.guess, "--guess") if args.guess else None
    tol = tolerances(args, 1e-10, 1e-12)
    branch = continuation(
        backlash,
        parameter=args.parameter,
        bounds=(lo, hi),
        # without --start the branch starts at the bound it marches away from
        start=args.start if args.start is not None else (hi if args.direction == -1 else lo),
        base=base,
        period=args.period,
        guess=guess,
        direction=args.direction,
        step=args.step,
        max_step=args.max_step,
        min_step=args.min_step,
        switch_doublings=args.doublings,
        progress=not args.json and not args.quiet,
        **tol,
    )

    def figure(path: Any) -> Any:
        diagram = sweep = None
        if args.overlay > 0:
            # both sweep any of the continued parameters, from the same base and model
            diagram = bifurcation(
                backlash,
                parameter=args.parameter,
                values=np.linspace(lo, hi, args.overlay),
                base=base,
                progress=not args.json and not args.quiet,
            )
            sweep = hysteresis(backlash, np.linspace(lo, hi, max(args.overlay // 4, 8)), args.parameter, base)
        return branch.plot(path, measure=args.measure, diagram=diagram, sweep=sweep)

    write_outputs(args, branch, branch_summary(branch), figure)
    return 0


def register(sub: Any) -> dict[str, Any]:
    """Add the periodic-orbit subcommands to ``sub``; returns their functions."""
    from gearsun.params import PARAMETERS

    c = sub.add_parser(
        "continuation",
        help="branches of periodic orbits, stable and unstable, with folds, period doublings and grazings",
    )
    add_model_args(c, rtol=1e-10, atol=1e-12)
    c.add_argument("--parameter", choices=PARAMETERS, default="omega", help="continued parameter (omega)")
    c.add_argument("--bounds", default="0.40:0.56", help="LO:HI of the parameter (0.40:0.56)")
    c.add_argument("--start", type=float, help="starting value (default: LO; HI with --direction -1)")
    c.add_argument("--omega", type=float, default=0.4, help="omega when another parameter is continued (0.4)")
    c.add_argument("--period", type=int, default=1, help="k of the starting kT-periodic orbit (1)")
    c.add_argument("--guess", help="X,V: the orbit's state at t = 0 (default: reached from rest)")
    c.add_argument(
        "--direction",
        type=int,
        choices=(1, -1, 0),
        default=1,
        help="+1 up from the start, -1 down, 0 both (1)",
    )
    c.add_argument("--step", type=float, default=0.01, help="first arclength step (0.01)")
    c.add_argument("--max-step", type=float, default=0.02, help="largest arclength step (0.02)")
    c.add_argument("--min-step", type=float, default=1e-7, help="smallest step before stopping")
    c.add_argument("--doublings", type=int, default=2, help="period doublings to switch branch at (2)")
    c.add_argument("--measure", choices=MEASURE_NAMES, default="max_x", help="amplitude drawn (max_x)")
    c.add_argument(
        "--overlay",
        type=int,
        default=0,
        help="N > 0: draw over a brute-force diagram of N values and a hysteresis sweep (0)",
    )
    c.add_argument("--quiet", action="store_true", help="no progress counter")
    add_output_args(c)
    return {"continuation": cmd_continuation}
