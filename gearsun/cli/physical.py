"""Subcommands ``gearsun physical`` (the operating point in SI units) and
``gearsun regimes`` (the operating map over speed and torque)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from gearsun.cli.common import (
    add_model_args,
    add_output_args,
    add_workers_arg,
    failed_chunks,
    parse_range,
    print_json,
    tolerances,
    write_outputs,
)


def cmd_physical(args: argparse.Namespace) -> int:
    from gearsun.params import Backlash, GearPair
    from gearsun.physical import physical_response

    gear = GearPair.from_toml(args.toml) if args.toml else GearPair.paper()
    backlash = Backlash.from_name(args.model, args.a1, args.a2, args.a3)
    omegas = [gear.omega_operating] if args.rated else parse_range(args.omega, "omega")
    rows, last = [], None
    for w in omegas:
        last = physical_response(
            gear, backlash, float(w), f_e=args.fe, periods=args.periods, transient=args.transient
        )
        rows.append(last.to_dict())
    if args.out:
        last.save(args.out)
    if args.plot:
        last.plot(args.plot)
    if args.json:
        print_json({"gear": gear.to_dict(), "points": rows})
    else:
        print(
            f"{'omega':>8} {'f_mesh Hz':>10} {'F_max kN':>9} {'dyn.factor':>10} {'contact loss':>12} "
            f"{'impacts/T':>9}"
        )
        for r in rows:
            print(
                f"{r['omega']:8.4f} {r['mesh_frequency_hz']:10.1f} {r['max_mesh_force_N'] / 1e3:9.3f} "
                f"{r['dynamic_factor']:10.3f} {100 * r['contact_loss']:11.1f}% {r['impacts_per_period']:9.3f}"
            )
    return 0


def register(sub: Any) -> dict[str, Any]:
    """Add ``physical`` to ``sub``; returns its function."""

    ph = sub.add_parser("physical", help="mesh force, dynamic factor, contact loss, impacts (SI units)")
    add_model_args(ph)
    ph.add_argument("--omega", default="1.05", help="omega, or START:STOP:N for a sweep (1.05)")
    ph.add_argument("--rated", action="store_true", help="at the motor's rated speed instead of --omega")
    ph.add_argument("--periods", type=int, default=100, help="mesh periods recorded (100)")
    ph.add_argument("--transient", type=int, default=200, help="mesh periods discarded (200)")
    add_output_args(ph)
    return {"physical": cmd_physical, **_register_regimes(sub)}


def cmd_regimes(args: argparse.Namespace) -> int:
    from gearsun.params import Backlash, GearPair
    from gearsun.regimes import regimes

    gear = GearPair.from_toml(args.toml) if args.toml else GearPair.paper()
    backlash = Backlash.from_name(args.model, args.a1, args.a2, args.a3)
    rmap = regimes(
        gear,
        backlash,
        parse_range(args.rpm, "rpm"),
        parse_range(args.torque, "torque"),
        transient=args.transient,
        record=args.record,
        average=args.average,
        workers=args.workers,
        store=args.store,
        progress=not args.quiet and not args.json,
        **tolerances(args, 1e-9, 1e-11),
    )
    write_outputs(args, rmap, rmap.to_dict(), rmap.plot)
    return failed_chunks(args, rmap.settings["failures"])


def _register_regimes(sub: Any) -> dict[str, Any]:
    """Add ``gearsun regimes`` to ``sub``."""
    r = sub.add_parser(
        "regimes",
        help="operating map over motor speed and torque: no / single-sided / double-sided impact, chaos; "
        "dynamic factor",
    )
    add_model_args(r, point=False)
    r.add_argument("--rpm", default="1000:40000:40", help="START:STOP:N motor speed, 1/min (1000:40000:40)")
    r.add_argument("--torque", default="5:100:20", help="START:STOP:N drive torque, N m (5:100:20)")
    r.add_argument("--transient", type=int, default=200, help="periods from rest before recording (200)")
    r.add_argument("--record", type=int, default=50, help="periods recorded for the deflection range (50)")
    r.add_argument("--average", type=int, default=300, help="periods of the exponent's average (300)")
    add_workers_arg(r)
    r.add_argument("--store", type=Path, help="directory of finished chunks: a rerun resumes")
    r.add_argument("--quiet", action="store_true", help="no progress bar")
    add_output_args(r)
    return {"regimes": cmd_regimes}
