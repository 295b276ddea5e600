"""Subcommands ``gearsun optimize-a1`` and ``gearsun reproduce``."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from gearsun import _validate
from gearsun.cli.common import print_json


def cmd_optimize_a1(args: argparse.Namespace) -> int:
    from gearsun import plots
    from gearsun.study.optimize_a1 import optimize_a1

    values = _a1_values(args.a1)
    fit, points = optimize_a1(values, omega_range=(args.omega_min, args.omega_max), n_scan=args.scan)
    if args.plot:
        plots.a1_fit_figure(fit, args.plot)
    data = fit.to_dict()
    data["omega1_points"] = [{k: p[k] for k in ("a1", "omega1", "bracket", "rule")} for p in points]
    if args.json:
        print_json(data)
    else:
        print(
            f"omega1(a1) = {data['p']:.4f} a1 / ({data['q']:.3f} a1 + {data['r']:.4f}); "
            f"asymptote {data['asymptote']:.4f} ± {data['asymptote_err']:.4f}"
        )
        print(
            f"a1 for 1 % error: {data['a1_1pct']:.0f}; for 0.1 %: {data['a1_01pct']:.0f} "
            f"(paper: 685 and 6980)"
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
        default="20,40,60,100,150,250,420,685,1200,2500,6980",
        help="comma-separated a1 values, or START:STOP:N (log-spaced)",
    )
    o.add_argument("--omega-min", type=float, default=0.35, help="lower end of the omega1 search (0.35)")
    o.add_argument("--omega-max", type=float, default=0.5, help="upper end of the omega1 search (0.5)")
    o.add_argument("--scan", type=int, default=31, help="scan points before bisection (31)")
    o.add_argument("--plot", type=_validate.figure_path, help="figure of the fit (.png, .pdf, .svg)")
    o.add_argument("--json", action="store_true", help="print JSON: p, q, r, asymptote, a1_1pct, a1_01pct")

    r = sub.add_parser("reproduce", help="Figs. 2-9 of the paper and report.md with its numbers beside ours")
    r.add_argument(
        "--out", type=Path, required=True, help="output directory (its store/ makes a rerun resume)"
    )
    r.add_argument("--quick", action="store_true", help="reduced resolution, minutes on two cores")
    r.add_argument("--workers", type=int, help="worker processes (default: all cores)")
    r.add_argument("--quiet", action="store_true", help="no progress bars")
    return {"optimize-a1": cmd_optimize_a1, "reproduce": cmd_reproduce}
