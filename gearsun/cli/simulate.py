"""``gearsun params`` and ``gearsun simulate``."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from gearsun import _validate
from gearsun.cli.common import (
    Command,
    add_dead_zone_arg,
    add_model_args,
    model_from_args,
    print_json,
    tolerances,
)
from gearsun.params import GearPair


def cmd_params(args: argparse.Namespace) -> int:
    gear = GearPair.from_toml(args.toml) if args.toml else GearPair.paper()
    dimless = gear.dimensionless()
    derived = {
        "R1": gear.R1,
        "R2": gear.R2,
        "m_red": gear.m_red,
        "omega0": gear.omega0,
        "L_Z": gear.L_Z,
        "M_N": gear.M_N,
        "delta": gear.delta,
        "omega_operating": gear.omega_operating,
    }
    data = {"physical": gear.to_dict(), "derived": derived, "dimensionless": dimless.to_dict()}
    if args.json:
        print_json(data)
        return 0
    from gearsun.params import UNITS

    for title, table in data.items():
        print(f"{title}:")
        for k, v in table.items():
            if isinstance(v, bool):
                print(f"  {k:16s} {str(v).lower()}")
            elif isinstance(v, (int, float)):
                print(f"  {k:16s} {v:<12.6g} {UNITS.get(k, '')}".rstrip())
            elif isinstance(v, dict) and "harmonics" not in v:  # a rectangular stiffness
                shape = ", ".join(f"{name} {x:.6g}" for name, x in v.items() if name != "kind")
                print(f"  {k:16s} {v['kind']}: {shape}")
            else:  # a profile's harmonics, one (amplitude, phase) pair each
                terms = v["harmonics"] if isinstance(v, dict) else v
                pairs = ", ".join(f"({a:.6g}, {phi:.6g})" for a, phi in terms)
                print(f"  {k:16s} {pairs} {UNITS.get(k, '')}".rstrip())
    return 0


def cmd_simulate(args: argparse.Namespace) -> int:
    from gearsun._core import DEAD_ZONE_MODES
    from gearsun.simulate import simulate

    params, backlash = model_from_args(args, args.omega)
    traj = simulate(
        params,
        backlash,
        periods=args.periods,
        transient=args.transient,
        samples_per_period=args.samples,
        x0=args.x0,
        v0=args.v0,
        **DEAD_ZONE_MODES[args.dead_zone],
        **tolerances(args, 1e-9, 1e-11),
    )
    if args.out:
        traj.save(args.out)
    if args.plot:
        traj.plot(args.plot)
    if args.json:
        print_json(
            {
                "params": params.to_dict(),
                "backlash": backlash.to_dict(),
                "settings": traj.settings,
                "stats": traj.stats,
                "n_samples": int(traj.t.size),
                "n_extrema": int(traj.extrema_t.size),
                "n_kinks": int(traj.kink_times.size),
                "poincare": traj.poincare,
                "x_range": [float(traj.x.min()), float(traj.x.max())] if traj.x.size else None,
            }
        )
    else:
        print(
            f"{backlash.name} omega={params.omega:g} F_e={params.f_e:g}: {traj.t.size} samples, "
            f"{traj.extrema_t.size} extrema, {traj.kink_times.size} kinks, "
            f"{traj.stats['steps']} integrator and {traj.stats['closed_form_steps']} closed-form steps"
        )
        for what, where in (("data", args.out), ("plot", args.plot)):
            if where:
                print(f"{what} written to {where}")
    return 0


def register(sub: Any) -> dict[str, Command]:
    """Add ``params`` and ``simulate`` to ``sub``; returns their functions."""
    p = sub.add_parser("params", help="physical and dimensionless parameters of a gear")
    p.add_argument("--toml", type=Path, help="gear description (default: the paper's gear)")
    p.add_argument("--json", action="store_true", help="print JSON")

    s = sub.add_parser("simulate", help="integrate one trajectory; time history and phase portrait")
    add_model_args(s)
    s.add_argument("--omega", type=float, default=1.05, help="dimensionless mesh frequency (1.05)")
    s.add_argument("--periods", type=int, default=50, help="forcing periods recorded (50)")
    s.add_argument("--transient", type=int, default=200, help="forcing periods discarded (200)")
    s.add_argument("--samples", type=int, default=64, help="samples per period (64)")
    add_dead_zone_arg(s)
    s.add_argument("--x0", type=float, default=0.0, help="initial x (0)")
    s.add_argument("--v0", type=float, default=0.0, help="initial x' (0)")
    s.add_argument("--out", type=Path, help="write the trajectory (.npz)")
    s.add_argument("--plot", type=_validate.figure_path, help="write the figure (.png, .pdf, .svg)")
    s.add_argument("--json", action="store_true", help="print a JSON summary")
    return {"params": cmd_params, "simulate": cmd_simulate}
