"""Subcommands ``gearsun optimize-a1`` and ``gearsun reproduce``."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from gearsun import _validate
from gearsun.cli.common import add_workers_arg, print_json


def cmd_optimize_a1(args: argparse.Namespace) -> int:
    from gearsun import plots
    from gearsun.study.optimize_a1 import optimize_a1

    values = _a1_values(args.a1)
    study = optimize_a1(
        values,
        omega_range=(args.omega_min, args.omega_max),
        n_scan=args.scan,
        workers=args.workers,
        store=args.store,
        progress=not args.json,
        closing=not args.no_closing,
    )
    if args.plot:
        plots.a1_fit_figure(study, args.plot)
    data = study.to_dict()
    if args.json:
        print_json(data)
        return 0
    for key, title in (
        ("zone", f"2T zone, {data['zone_edge']} edge (the paper's reading)"),
        ("jump", "amplitude jump"),
    ):
        f = data[key]
        if f is None:
            print(f"{title}: fewer than three a1 with a 2T zone, no fit")
            continue
        print(
            f"{title}: omega1(a1) = {f['p']:.4f} a1 / ({f['q']:.3f} a1 + {f['r']:.4f}); "
            f"asymptote {f['asymptote']:.4f} ± {f['asymptote_err']:.4f}; a1 for omega1 0.01 below it "
            f"(the paper's 1 %): {f['a1_1pct']:.0f} ± {f['a1_1pct_err']:.0f}, 0.001 below (0.1 %): "
            f"{f['a1_01pct']:.0f} ± {f['a1_01pct_err']:.0f} (relative 1 %: {f['a1_1pct_relative']:.0f} ± "
            f"{f['a1_1pct_relative_err']:.0f}); RMS residual {f['rms_residual']:.2g}"
        )
    if data["zone_closes"] is not None:
        lo, hi = data["zone_closes"]["bracket"]
        print(
            f"the 2T zone disappears at a1 = {data['zone_closes']['a1']:.1f} (between {lo:.1f} and {hi:.1f})"
        )
    print(
        "paper: 0.17 a1 / (0.364 a1 + 5.451), asymptote 0.467, a1 = 685 for 1 % and 6980 for 0.1 %; "
        "zone gone near 450"
    )
    return 0


def _a1_values(text: str) -> list[float]:
    """``"20,60,685"`` or ``"START:STOP:N"`` (log-spaced) as a list of a1 values."""
    import numpy as np

    from gearsun.errors import InputError

    try:
        if ":" in text:
            lo, hi, n = text.split(":")
            if int(n) < 1 or float(lo) <= 0:
                raise ValueError
            return list(np.geomspace(float(lo), float(hi), int(n)))
        return [float(v) for v in text.split(",")]
    except ValueError:
        raise InputError(
            f"--a1 must be comma-separated numbers or START:STOP:N with START > 0, got {text!r}"
        ) from None


def cmd_reproduce(args: argparse.Namespace) -> int:
    from gearsun.study.reproduce import reproduce

    path = reproduce(args.out, quick=args.quick, progress=not args.quiet, workers=args.workers)
    print(f"report written to {path}")
    return 0


def register(sub: Any) -> dict[str, Any]:
    """Add the study subcommands to ``sub``; returns their functions."""
    o = sub.add_parser("optimize-a1", help="fit eq. (12), omega1(a1) of the log model (paper section 3.3)")
    o.add_argument(
        "--a1",
        default="20,25,30,40,50,60,80,100,125,150,200,250,300,350,400,420,450,685,1200,6980",
        help="comma-separated a1 values, or START:STOP:N (log-spaced)",
    )
    o.add_argument("--omega-min", type=float, default=0.25, help="lower end of the omega1 search (0.25)")
    o.add_argument("--omega-max", type=float, default=0.5, help="upper end of the omega1 search (0.5)")
    o.add_argument("--scan", type=int, default=101, help="scan points per a1 before bisection (101)")
    add_workers_arg(o)
    o.add_argument(
        "--store", type=Path, help="directory of finished a1 values and closing probes: a rerun resumes"
    )
    o.add_argument("--no-closing", action="store_true", help="skip locating the a1 where the 2T zone closes")
    o.add_argument("--plot", type=_validate.figure_path, help="figure of the fit (.png, .pdf, .svg)")
    o.add_argument(
        "--json",
        action="store_true",
        help="print JSON: both readings' fits, the zone's closing and every point",
    )

    r = sub.add_parser("reproduce", help="Figs. 2-9 of the paper and report.md with its numbers beside ours")
    r.add_argument(
        "--out", type=Path, required=True, help="output directory (its store/ makes a rerun resume)"
    )
    r.add_argument("--quick", action="store_true", help="reduced resolution, minutes on two cores")
    add_workers_arg(r)
    r.add_argument("--quiet", action="store_true", help="no progress bars")
    return {"optimize-a1": cmd_optimize_a1, "reproduce": cmd_reproduce}
