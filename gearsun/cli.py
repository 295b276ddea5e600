"""gearsun: event-exact dynamics of a spur gear pair with backlash, and what smooth backlash models distort.

Bad input exits with status 2 and one line on stderr; a solver failure exits
with status 1; no traceback is shown for either.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from gearsun import _validate
from gearsun.errors import GearsunError, InputError, SolverError
from gearsun.params import MODELS, Backlash, GearPair, ModelParams


class _HelpFormatter(argparse.HelpFormatter):
    """Shows each option's default, unless its help already states it."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        default = action.default
        if (
            default in (None, False, argparse.SUPPRESS)
            or action.option_strings == []
            or "default" in text
            or f"({default})" in text
        ):
            return text
        return f"{text} (default: %(default)s)"


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error message (status 2) and defaults in --help."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", _HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message}\n")


#: A value such as -2:2:10 or -0.5: argparse would take it for an option.
_NEGATIVE_VALUE = re.compile(r"-[0-9.][0-9.eE+-]*(:-?[0-9.][0-9.eE+-]*:[0-9]+)?")


def _join_negative_values(argv: Sequence[str]) -> list[str]:
    """``--x0 -2:2:10`` as ``--x0=-2:2:10``: an option followed by a negative
    number or range takes it as its value."""
    out: list[str] = []
    for arg in argv:
        if out and out[-1].startswith("--") and "=" not in out[-1] and _NEGATIVE_VALUE.fullmatch(arg):
            out[-1] = f"{out[-1]}={arg}"
        else:
            out.append(arg)
    return out


def parse_range(text: str, name: str) -> np.ndarray:
    """``"W"`` or ``"START:STOP:N"`` (N points, both ends included) as an array."""
    parts = text.split(":")
    try:
        if len(parts) == 1:
            return np.array([float(parts[0])])
        if len(parts) != 3:
            raise ValueError
        start, stop, n = float(parts[0]), float(parts[1]), int(parts[2])
    except ValueError:
        raise InputError(f"--{name} must be a number or START:STOP:N, got {text!r}") from None
    if n < 1:
        raise InputError(f"--{name}: the number of points must be >= 1, got {n}")
    _validate.memory(f"--{name}'s {n} points", 8 * n)
    if not (math.isfinite(start) and math.isfinite(stop)):
        raise InputError(f"--{name}: range ends must be finite")
    return np.linspace(start, stop, n)


def _json_default(obj: Any) -> Any:
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def print_json(data: dict[str, Any]) -> None:
    """Write ``data`` as JSON to stdout (NaN as null)."""

    def clean(o: Any) -> Any:
        if isinstance(o, float) and not math.isfinite(o):
            return None
        if isinstance(o, dict):
            return {k: clean(v) for k, v in o.items()}
        if isinstance(o, (list, tuple)):
            return [clean(v) for v in o]
        return o

    text = json.dumps(data, default=_json_default)
    print(json.dumps(clean(json.loads(text)), indent=2))


def _text(value: Any) -> str:
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, (list, tuple)):
        if len(value) > 12:
            flat = np.asarray(value, dtype=object).ravel()
            return f"{len(value)} values, from {_text(flat[0])} to {_text(flat[-1])}"
        return "[" + ", ".join(_text(v) for v in value) + "]"
    if isinstance(value, dict):
        return ", ".join(f"{k}={_text(v)}" for k, v in value.items())
    return str(value)


def print_text(data: dict[str, Any], indent: str = "") -> None:
    """Write ``data`` as readable text: one ``key: value`` a line, nested
    tables indented, long series summarised by their length and ends."""
    for key, value in data.items():
        if isinstance(value, dict) and value and any(isinstance(v, (dict, list)) for v in value.values()):
            print(f"{indent}{key}:")
            print_text(value, indent + "  ")
        elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            print(f"{indent}{key}:")
            for item in value:
                print(f"{indent}  - {_text(item)}")
        else:
            print(f"{indent}{key}: {_text(value)}")


def add_model_args(p: argparse.ArgumentParser, point: bool = True) -> None:
    """--model, --a1/--a2/--a3, --toml, tolerances and, for one point, --fe."""
    p.add_argument("--model", choices=MODELS, default="deadzone", help="backlash model (default deadzone)")
    p.add_argument("--a1", type=float, help="coefficient a1 (default: Table 1)")
    p.add_argument("--a2", type=float, help="coefficient a2 (cubic, modcubic)")
    p.add_argument("--a3", type=float, help="coefficient a3 (modcubic)")
    if point:
        p.add_argument("--fe", type=float, help="F_e (default: from the gear, 0.1)")
    p.add_argument("--toml", type=Path, help="gear description (default: the paper's gear)")
    p.add_argument("--rtol", type=float, default=None, help="relative tolerance, in (0, 1e-2] (default 1e-9)")
    p.add_argument("--atol", type=float, default=None, help="absolute tolerance (default 1e-11)")


def model_from_args(
    args: argparse.Namespace, omega: float, f_e: float | None = None
) -> tuple[ModelParams, Backlash]:
    """The dimensionless parameters and the backlash model named on the command line;
    F_e is ``f_e``, else ``--fe``, else the gear's."""
    gear = GearPair.from_toml(args.toml) if args.toml else GearPair.paper()
    params = gear.dimensionless(omega=omega)
    f_e = f_e if f_e is not None else getattr(args, "fe", None)
    if f_e is not None:
        params = params.replace(f_e=f_e)
    return params, Backlash.from_name(args.model, args.a1, args.a2, args.a3)


def tolerances(args: argparse.Namespace, rtol: float, atol: float) -> dict[str, float]:
    """rtol/atol from the command line or the given defaults."""
    return {
        "rtol": args.rtol if args.rtol is not None else rtol,
        "atol": args.atol if args.atol is not None else atol,
    }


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
            print(f"  {k:16s} {v:<12.6g} {UNITS.get(k, '')}".rstrip())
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
            f"{traj.stats['steps']} steps"
        )
        for what, where in (("data", args.out), ("plot", args.plot)):
            if where:
                print(f"{what} written to {where}")
    return 0


Command = Callable[[argparse.Namespace], int]


def build_parser() -> tuple[argparse.ArgumentParser, dict[str, Command]]:
    """The argument parser and the function of each subcommand."""
    parser = _Parser(prog="gearsun", description=__doc__.splitlines()[0] if __doc__ else None)
    from gearsun import __version__

    parser.add_argument("--version", action="version", version=f"gearsun {__version__}")
    sub = parser.add_subparsers(dest="command", parser_class=_Parser, metavar="COMMAND")
    commands: dict[str, Command] = {}

    p = sub.add_parser("params", help="physical and dimensionless parameters of a gear")
    p.add_argument("--toml", type=Path, help="gear description (default: the paper's gear)")
    p.add_argument("--json", action="store_true", help="print JSON")
    commands["params"] = cmd_params

    from gearsun import cli_analysis, cli_attractors, cli_lyapunov, cli_physical, cli_study

    p = sub.add_parser("simulate", help="integrate one trajectory; time history and phase portrait")
    add_model_args(p)
    p.add_argument("--omega", type=float, default=1.05, help="dimensionless mesh frequency (1.05)")
    p.add_argument("--periods", type=int, default=50, help="forcing periods recorded (50)")
    p.add_argument("--transient", type=int, default=200, help="forcing periods discarded (200)")
    p.add_argument("--samples", type=int, default=64, help="samples per period (64)")
    cli_lyapunov.add_dead_zone_arg(p)
    p.add_argument("--x0", type=float, default=0.0, help="initial x (0)")
    p.add_argument("--v0", type=float, default=0.0, help="initial x' (0)")
    p.add_argument("--out", type=Path, help="write the trajectory (.npz)")
    p.add_argument("--plot", type=_validate.figure_path, help="write the figure (.png, .pdf, .svg)")
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    commands["simulate"] = cmd_simulate

    commands.update(cli_lyapunov.register(sub))
    commands.update(cli_analysis.register(sub))
    commands.update(cli_study.register(sub))
    commands.update(cli_attractors.register(sub))
    commands.update(cli_physical.register(sub))
    # Each subcommand's --help opens with its one-line description.
    for action in sub._choices_actions:
        sub.choices[action.dest].description = action.help
    return parser, commands


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    parser, commands = build_parser()
    args = parser.parse_args(_join_negative_values(sys.argv[1:] if argv is None else argv))
    if args.command is None:
        parser.print_help()
        return 2
    try:
        return commands[args.command](args)
    except InputError as exc:
        print(f"gearsun {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except SolverError as exc:
        print(f"gearsun {args.command}: solver failed: {exc}", file=sys.stderr)
        return 1
    except GearsunError as exc:
        print(f"gearsun {args.command}: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"gearsun {args.command}: interrupted", file=sys.stderr)
        return 130
    except MemoryError:
        print(f"gearsun {args.command}: error: not enough memory for this request", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"gearsun {args.command}: error: {exc}", file=sys.stderr)
        return 2
