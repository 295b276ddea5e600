"""Subcommands ``gearsun basins``, ``hysteresis`` and ``multistability``."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from gearsun.cli.common import (
    add_axes_args,
    add_model_args,
    add_output_args,
    add_workers_arg,
    failed_chunks,
    map_grids,
    model_from_args,
    parse_range,
    tolerances,
    write_outputs,
)
from gearsun.params import PARAMETERS


def cmd_basins(args: argparse.Namespace) -> int:
    from gearsun.coexistence.attractors import basins

    params, backlash = model_from_args(args, args.omega)
    b = basins(
        params,
        backlash,
        parse_range(args.x0, "x0"),
        parse_range(args.v0, "v0"),
        transient=args.transient,
        record=args.record,
        workers=args.workers,
        store=args.store,
        progress=not args.quiet,
        **tolerances(args, 1e-9, 1e-11),
    )
    summary = {
        "params": params.to_dict(),
        "backlash": backlash.to_dict(),
        "wall_seconds": b.wall_seconds,
        "failures": b.settings["failures"],
        "attractors": [
            {
                "label": a.label,
                "period": a.period,
                "exponent": a.exponent,
                "basin_fraction": a.basin_fraction,
                "point": a.points[-1].tolist(),
            }
            for a in b.attractors
        ],
    }
    write_outputs(args, b, summary, b.plot)
    return failed_chunks(args, b.settings["failures"])


def cmd_hysteresis(args: argparse.Namespace) -> int:
    from gearsun.coexistence.attractors import hysteresis

    base, backlash = model_from_args(args, 1.05)
    h = hysteresis(
        backlash,
        parse_range(args.values, "values"),
        parameter=args.parameter,
        base=base,
        transient=args.transient,
        record=args.record,
        **tolerances(args, 1e-9, 1e-11),
    )
    write_outputs(args, h, h.to_dict(), h.plot)
    return 0


def cmd_multistability(args: argparse.Namespace) -> int:
    from gearsun.coexistence.attractors import multistability

    axes, xs, ys, base, backlash = map_grids(args)
    m = multistability(
        backlash,
        xs,
        ys,
        base=base,
        axes=axes,
        transient=args.transient,
        record=args.record,
        workers=args.workers,
        store=args.store,
        progress=not args.quiet,
        **tolerances(args, 1e-9, 1e-11),
    )
    summary = {
        "axes": list(m.axes),
        "omega": m.omega.tolist(),
        "f_e": m.f_e.tolist(),
        "counts": m.counts.tolist(),
        "max_attractors": int(m.counts.max()),
        "failures": m.settings["failures"],
        "wall_seconds": m.wall_seconds,
    }
    write_outputs(args, m, summary, m.plot)
    return failed_chunks(args, m.settings["failures"])


def _sweep_args(p: argparse.ArgumentParser) -> None:
    add_workers_arg(p)
    p.add_argument("--store", type=Path, help="directory of finished chunks: a rerun resumes")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def register(sub: Any) -> dict[str, Any]:
    """Add the coexisting-attractor subcommands to ``sub``; returns their functions."""

    b = sub.add_parser("basins", help="basins of attraction over a grid of initial states")
    add_model_args(b)
    b.add_argument("--omega", type=float, default=0.5, help="omega (0.5)")
    b.add_argument(
        "--x0", default="-2:2:40", help="START:STOP:N of x0 (write --x0=-2:2:40 for a negative START)"
    )
    b.add_argument("--v0", default="-0.6:0.6:40", help="START:STOP:N of x0' (--v0=-0.6:0.6:40)")
    b.add_argument("--transient", type=int, default=300, help="periods before classifying (300)")
    b.add_argument("--record", type=int, default=64, help="stroboscopic points per state (64)")
    _sweep_args(b)
    add_output_args(b)

    h = sub.add_parser(
        "hysteresis", help="parameter sweep up and down with the state carried (jumps, coexisting branches)"
    )
    add_model_args(h)
    h.add_argument("--parameter", choices=PARAMETERS, default="omega", help="swept parameter")
    h.add_argument("--values", default="0.40:0.55:31", help="START:STOP:N (0.40:0.55:31)")
    h.add_argument("--transient", type=int, default=200, help="periods per value before recording (200)")
    h.add_argument("--record", type=int, default=40, help="periods recorded per value (40)")
    add_output_args(h)

    m = sub.add_parser("multistability", help="number of coexisting attractors over (omega, F_e)")
    add_model_args(m, point=False)
    add_axes_args(m, omega="0.3:1.0:15", f_e="0.02:0.2:10")
    m.add_argument("--transient", type=int, default=300, help="periods before classifying (300)")
    m.add_argument("--record", type=int, default=48, help="stroboscopic points per state (48)")
    _sweep_args(m)
    add_output_args(m)
    return {
        "basins": cmd_basins,
        "hysteresis": cmd_hysteresis,
        "multistability": cmd_multistability,
    }
