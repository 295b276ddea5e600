"""Subcommand ``gearsun continuation``: branches of periodic orbits."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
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
    return {"continuation": cmd_continuation, **register_curves(sub)}


def _axis(text: str, name: str) -> tuple[str, float, float]:
    """NAME:LO:HI of a curve window's axis."""
    from gearsun.params import PARAMETERS

    parts = text.split(":")
    if len(parts) != 3 or parts[0] not in PARAMETERS:
        raise InputError(f"{name} must be NAME:LO:HI with NAME one of {', '.join(PARAMETERS)}, got {text!r}")
    lo, hi = _pair(f"{parts[1]}:{parts[2]}", name)
    if not lo < hi:
        raise InputError(f"{name} must have LO < HI, got {text!r}")
    return parts[0], lo, hi


def cmd_curves(args: argparse.Namespace) -> int:
    from gearsun.cli.common import failed_chunks, print_text, write_outputs
    from gearsun.maps import LyapunovMap
    from gearsun.orbits.curves import KINDS
    from gearsun.orbits.curveset import bifurcation_curves

    xn, x0, x1 = _axis(args.x, "--x")
    yn, y0, y1 = _axis(args.y, "--y")
    if xn == yn:
        raise InputError("--x and --y must name two different parameters")
    kinds = tuple(k.strip() for k in args.kinds.split(",") if k.strip())
    if not kinds or set(kinds) - set(KINDS):
        raise InputError(f"--kinds must be among {', '.join(KINDS)}, got {args.kinds!r}")
    rows = None
    if args.rows:
        try:
            rows = [float(v) for v in args.rows.split(",")]
        except ValueError:
            raise InputError(f"--rows must be numbers separated by commas, got {args.rows!r}") from None
    overlay = LyapunovMap.load(args.overlay_map) if args.overlay_map else None
    if overlay is not None and tuple(overlay.axes) != (xn, yn):
        raise InputError(f"the map's axes {overlay.axes} are not the curves' ({xn}, {yn})")
    base, backlash = model_from_args(args, args.omega)
    curves = bifurcation_curves(
        backlash,
        axes=(xn, yn),
        window=((x0, x1), (y0, y1)),
        rows=rows,
        base=base,
        kinds=kinds,
        workers=args.workers,
        store=args.store,
        progress=not args.json and not args.quiet,
    )
    summary = curves.summary()
    if overlay is not None:
        summary["contour_share"] = curves.contour_share(overlay)

    def text(summary: dict[str, Any]) -> None:
        # a line per curve and per special point: the generic table would
        # print every curve's points
        print(f"{len(curves.curves)} curves of {backlash.name} over {xn} x {yn}:")
        for c in curves.curves:
            print(f"  {c.kind}, period {c.period}: {len(c)} points, ends: {'; '.join(c.stop)}")
        print(f"{len(curves.codim2)} codimension-two points:")
        for p in curves.codim2:
            print(f"  {p['kind']} (period {p['period']}) at {xn} = {p['x']:.6g}, {yn} = {p['y']:.6g}")
        if overlay is not None:
            print_text({"share of the lambda = 0 contour near a curve": summary["contour_share"]})

    write_outputs(args, curves, summary, lambda path: curves.plot(path, lyap_map=overlay), text)
    return failed_chunks(args, curves.failures)


def register_curves(sub: Any) -> dict[str, Any]:
    """Add ``gearsun curves``; returns its function."""
    from gearsun import _validate
    from gearsun.cli.common import add_workers_arg

    c = sub.add_parser(
        "curves",
        help="bifurcation curves in two parameters (folds, period doublings, grazings) and their "
        "codimension-two points, seeded from one-parameter runs",
    )
    add_model_args(c, point=False, rtol=1e-10, atol=1e-12)
    c.add_argument("--x", default="omega:0.3:0.8", help="NAME:LO:HI of the first axis (omega:0.3:0.8)")
    c.add_argument("--y", default="f_e:0.02:0.3", help="NAME:LO:HI of the second axis (f_e:0.02:0.3)")
    c.add_argument("--rows", help="values of the second axis to seed from, A,B,... (three across the window)")
    c.add_argument(
        "--kinds",
        default="fold,period-doubling,grazing",
        help="curves to follow (fold,period-doubling,grazing)",
    )
    c.add_argument("--omega", type=float, default=0.5, help="omega when it is not an axis (0.5)")
    c.add_argument(
        "--overlay-map", type=Path, help="a Lyapunov map (.npz) to draw under the curves and measure"
    )
    c.add_argument("--store", type=Path, help="directory of finished chunks: a rerun resumes")
    add_workers_arg(c)
    c.add_argument("--quiet", action="store_true", help="no progress counter")
    c.add_argument("--out", type=Path, help="write the curves (.json)")
    c.add_argument("--plot", type=_validate.figure_path, help="write the figure (.png, .pdf, .svg)")
    c.add_argument("--json", action="store_true", help="print a JSON summary")
    return {"curves": cmd_curves}
