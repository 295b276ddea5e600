"""Subcommands ``gearsun lle`` (one point) and ``gearsun map`` (a grid)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from gearsun import _validate
from gearsun._core import DEAD_ZONE_MODES
from gearsun.cli.common import (
    add_axes_args,
    add_dead_zone_arg,
    add_model_args,
    add_workers_arg,
    failed_chunks,
    map_grids,
    model_from_args,
    print_json,
    tolerances,
)
from gearsun.errors import InputError


def _lyapunov_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--transient", type=int, default=200, help="forcing periods discarded (200)")
    p.add_argument("--average", type=int, default=300, help="forcing periods averaged (300)")
    p.add_argument("--eps0", type=float, default=1e-5, help="initial separation (1e-5)")
    p.add_argument("--renorm", type=int, default=1, help="renormalise every N periods (1)")
    p.add_argument(
        "--method",
        choices=("benettin", "tangent"),
        default="benettin",
        help="two trajectories (paper) or tangent space",
    )
    p.add_argument(
        "--early-stop",
        action="store_true",
        help="stop on a periodic attractor; exponent from its Floquet multipliers",
    )
    p.add_argument(
        "--solver",
        choices=("auto", "adams", "bdf", "erk", "verner"),
        default="auto",
        help="integrator: auto (default: CVODE Adams for the dead zone, ARKODE explicit RK for the "
        "smooth models), CVODE Adams, CVODE BDF, ARKODE Dormand-Prince 5(4), or ARKODE Verner 7(6)",
    )
    add_dead_zone_arg(p)
    p.add_argument("--x0", type=float, default=0.0, help="initial x (0)")
    p.add_argument("--v0", type=float, default=0.0, help="initial x' (0)")


def _options(args: argparse.Namespace) -> dict[str, Any]:
    return {
        "transient": args.transient,
        "average": args.average,
        "eps0": args.eps0,
        "renorm_periods": args.renorm,
        "method": args.method,
        "early_stop": args.early_stop,
        "x0": args.x0,
        "v0": args.v0,
        "solver": args.solver,
        **DEAD_ZONE_MODES[args.dead_zone],
    }


def cmd_lle(args: argparse.Namespace) -> int:
    from gearsun.lyapunov import lyapunov

    params, backlash = model_from_args(args, args.omega)
    res = lyapunov(
        params, backlash, spectrum=args.spectrum, **_options(args), **tolerances(args, 1e-9, 1e-11)
    )
    if args.json:
        print_json(res.to_dict())
    else:
        extra = f", spectrum {res.spectrum[0]:.6f} {res.spectrum[1]:.6f}" if res.spectrum else ""
        print(
            f"{backlash.name} omega={params.omega:g} F_e={params.f_e:g}: "
            f"lambda = {res.value:.6f}{extra} ({res.seconds:.3f} s)"
        )
    return 0


def cmd_map(args: argparse.Namespace) -> int:
    from gearsun.maps import lyapunov_map

    # the grid's own values replace the two axes' parameters point by point
    axes, omega, f_e, base, backlash = map_grids(args)
    executor, client = None, None
    if args.scheduler:
        if args.workers:
            raise InputError("give either --workers or --scheduler, not both")
        try:
            from distributed import Client
        except ImportError:
            raise InputError("--scheduler needs Dask: pip install 'gearsun[dask]'") from None
        if not args.connect_timeout > 0:
            raise InputError(f"--connect-timeout must be > 0 seconds, got {args.connect_timeout}")
        try:
            client = Client(args.scheduler, timeout=args.connect_timeout)
        except (OSError, TimeoutError, ValueError) as exc:  # ValueError: not an address
            raise InputError(f"cannot reach the Dask scheduler at {args.scheduler}: {exc}") from None
        executor = client.get_executor()
    try:
        lmap = lyapunov_map(
            backlash,
            omega,
            f_e,
            base=base,
            executor=executor,
            store=args.store,
            workers=args.workers,
            chunk_rows=args.chunk_rows,
            progress=not args.quiet,
            axes=axes,
            **_options(args),
            **tolerances(args, 1e-9, 1e-11),
        )
    finally:
        if client is not None:
            client.close()
    written = []
    if args.out:
        written.append(f"map written to {lmap.save(args.out)}")
    if args.plot:
        lmap.plot(path=args.plot)
        written.append(f"figure written to {args.plot}")
    summary = lmap.summary()
    if args.json:
        print_json(summary)
    else:
        print(
            f"{summary['model']}: {summary['points']} points in {summary['wall_seconds']:.1f} s "
            f"({summary['seconds_per_point'] * 1e3:.2f} ms per point), "
            f"{summary['failed']} failed, chaotic fraction {summary['chaotic_fraction']:.3f}"
        )
        print("; ".join(written) if written else "nothing written (give --out and/or --plot to keep the map)")
    return failed_chunks(args, summary["failures"])


def register(sub: Any) -> dict[str, Any]:
    """Add the Lyapunov subcommands to ``sub``; returns their functions."""

    p = sub.add_parser("lle", help="Lyapunov exponents at one point")
    add_model_args(p)
    p.add_argument("--omega", type=float, default=1.05, help="dimensionless mesh frequency (1.05)")
    _lyapunov_args(p)
    p.add_argument("--spectrum", action="store_true", help="both exponents (tangent method)")
    p.add_argument("--json", action="store_true", help="print JSON")

    m = sub.add_parser(
        "map", help="map of the largest exponent over (omega, F_e), paper Fig. 3, or two other parameters"
    )
    add_model_args(m, point=False)
    add_axes_args(m, omega="0.2:2.0:500", f_e="0:0.4:500")
    _lyapunov_args(m)
    add_workers_arg(m, "local worker processes")
    m.add_argument("--scheduler", help="Dask scheduler address, e.g. tcp://HOST:8786")
    m.add_argument("--connect-timeout", type=float, default=10.0, help="seconds to reach the scheduler")
    m.add_argument("--chunk-rows", type=int, default=1, help="F_e rows per chunk (1)")
    m.add_argument("--store", type=Path, help="directory of finished chunks: a rerun resumes")
    m.add_argument("--out", type=Path, help="write the map (.npz); nothing is written without it")
    m.add_argument("--plot", type=_validate.figure_path, help="figure (.png, .pdf, .svg)")
    m.add_argument("--quiet", action="store_true", help="no progress bar")
    m.add_argument("--json", action="store_true", help="print a JSON summary")
    return {"lle": cmd_lle, "map": cmd_map}
