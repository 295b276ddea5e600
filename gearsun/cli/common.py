"""Shared helpers of the command line: the parser class, ranges, model and
tolerance options, output options and printing. Imports no command module."""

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

from gearsun import _validate, paper
from gearsun._core import DEAD_ZONE_MODES
from gearsun.errors import InputError
from gearsun.params import MODELS, Backlash, GearPair, ModelParams

#: A subcommand's function: parsed arguments in, exit status out.
Command = Callable[[argparse.Namespace], int]


class _HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Shows each option's default, unless its help already states it; the
    examples at the end keep their lines."""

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


#: A value such as -2:2:10, -0.5, -0.4:0.5 or -1,0.2: argparse would take it for an option.
_NEGATIVE_VALUE = re.compile(r"-[0-9.][0-9.eE+-]*([:,]-?[0-9.][0-9.eE+-]*)*")


def _join_negative_values(argv: Sequence[str]) -> list[str]:
    """``--x0 -2:2:10`` as ``--x0=-2:2:10``: an option followed by a negative
    number, range, pair (``--bounds -0.4:0.5``) or state (``--guess -1,0.2``)
    takes it as its value."""
    out: list[str] = []
    for arg in argv:
        if out and out[-1].startswith("--") and "=" not in out[-1] and _NEGATIVE_VALUE.fullmatch(arg):
            out[-1] = f"{out[-1]}={arg}"
        else:
            out.append(arg)
    return out


def _workers(text: str) -> int | str:
    """``--workers``: a whole number >= 1 or ``auto`` (the cores this process may use)."""
    if text.strip().lower() == "auto":
        return "auto"
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number >= 1 or 'auto', got {text!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1 or 'auto', got {n}")
    return n


def add_workers_arg(p: argparse.ArgumentParser, what: str = "worker processes") -> None:
    """``--workers N|auto``: never more than the sweep has chunks."""
    p.add_argument(
        "--workers",
        type=_workers,
        help=f"{what}: N >= 1, or auto for every core this process may use "
        "(default auto; never more than there are chunks)",
    )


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
            try:
                numbers = np.asarray(value, dtype=float).ravel()
            except (TypeError, ValueError):
                numbers = None
            if numbers is not None and np.isfinite(numbers).any():
                # the range, not the first and last values (an NPSI of 1 ... 1 may reach 101 between)
                lo, hi = np.nanmin(numbers), np.nanmax(numbers)
                return f"{len(value)} values, min {_text(lo.item())}, max {_text(hi.item())}"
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


def add_model_args(
    p: argparse.ArgumentParser, point: bool = True, rtol: float = 1e-9, atol: float = 1e-11
) -> None:
    """--model, --a1/--a2/--a3, --toml, tolerances (their defaults as given, for
    the help) and, for one point, --fe."""
    p.add_argument("--model", choices=MODELS, default="deadzone", help="backlash model (default deadzone)")
    p.add_argument("--a1", type=float, help="coefficient a1 (default: Table 1)")
    p.add_argument("--a2", type=float, help="coefficient a2 (cubic, modcubic)")
    p.add_argument("--a3", type=float, help="coefficient a3 (modcubic)")
    if point:
        p.add_argument("--fe", type=float, help="F_e (default: from the gear, 0.1)")
    p.add_argument("--toml", type=Path, help="gear description (default: the paper's gear)")

    def short(v: float) -> str:  # 1e-9, not Python's 1e-09
        return f"{v:g}".replace("e-0", "e-")

    p.add_argument(
        "--rtol",
        type=float,
        default=None,
        help=f"relative tolerance, in [1e-14, 0.01] (default {short(rtol)})",
    )
    p.add_argument("--atol", type=float, default=None, help=f"absolute tolerance (default {short(atol)})")


def model_from_args(
    args: argparse.Namespace, omega: float, f_e: float | None = None
) -> tuple[ModelParams, Backlash]:
    """The dimensionless parameters and the backlash model named on the command line;
    F_e is ``f_e``, else ``--fe``, else the gear's."""
    gear = GearPair.from_toml(args.toml) if args.toml else GearPair.paper()
    params = gear.dimensionless(omega=omega)
    if f_e is None and isinstance(getattr(args, "fe", None), float):  # a map's --fe is its grid
        f_e = args.fe
    if f_e is not None:
        params = params.replace(f_e=f_e)
    return params, Backlash.from_name(args.model, args.a1, args.a2, args.a3)


def tolerances(args: argparse.Namespace, rtol: float, atol: float) -> dict[str, float]:
    """rtol/atol from the command line or the given defaults."""
    return {
        "rtol": args.rtol if args.rtol is not None else rtol,
        "atol": args.atol if args.atol is not None else atol,
    }


def add_output_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", type=Path, help="write the result (.npz)")
    p.add_argument("--plot", type=_validate.figure_path, help="write the figure (.png, .pdf, .svg)")
    p.add_argument("--json", action="store_true", help="print a JSON summary")


def write_outputs(
    args: argparse.Namespace,
    result: Any,
    summary: dict[str, Any],
    figure: Any,
    text: Callable[[dict[str, Any]], None] = print_text,
) -> None:
    """Save, draw and print (``text(summary)``, or ``--json``) what the command was asked for."""
    if args.out:
        result.save(args.out)
    if args.plot:
        figure(args.plot)
    if args.json:
        print_json(summary)
    else:
        text(summary)
        for what, where in (("data", args.out), ("figure", args.plot)):
            if where:
                print(f"{what} written to {where}")


def failed_chunks(args: argparse.Namespace, failures: Sequence[str]) -> int:
    """The exit status of a sweep: 0, or 1 with each failed chunk on stderr
    (its result is incomplete, and the status must say so)."""
    if not failures:
        return 0
    again = " (a rerun with the same --store computes only those)" if getattr(args, "store", None) else ""
    print(f"gearsun {args.command}: {len(failures)} chunk(s) failed{again}:", file=sys.stderr)
    for line in failures:
        print(f"  {line}", file=sys.stderr)
    return 1


def add_dead_zone_arg(p: argparse.ArgumentParser) -> None:
    """``--dead-zone basis|flight|integrate``: which regions are evaluated rather than integrated."""
    p.add_argument(
        "--dead-zone",
        choices=tuple(DEAD_ZONE_MODES),
        default="basis",
        help="dead zone: flight in closed form and contact from its Floquet basis (default), "
        "closed-form flight with integrated contact, or integrated throughout; the log model with "
        "a1 >= 500 uses the first two outside its bands |x -/+ 1| <= 40/a1 by default, 'flight' "
        "or 'integrate' integrate it throughout",
    )


def add_axes_args(p: argparse.ArgumentParser, omega: str, f_e: str) -> None:
    """``--omega``/``--fe`` (the default (omega, F_e) grids ``omega`` and ``f_e``,
    or one value each when they are not axes), ``--axes X,Y`` and the grids
    ``--x``/``--y`` of a map over other parameters."""
    p.add_argument(
        "--omega",
        help=f"START:STOP:N of omega ({omega}); with --axes not naming omega, "
        f"its one value (default {paper.OMEGA:g})",
    )
    p.add_argument(
        "--fe",
        help=f"START:STOP:N of F_e ({f_e}); with --axes not naming f_e, its one value "
        "(default: from the gear, 0.1)",
    )
    p.add_argument(
        "--axes",
        default="omega,f_e",
        help="the columns' and rows' parameters, two of omega, f_e, f_av, h, alpha, a1 (omega,f_e); "
        "other than the default, their grids are --x and --y",
    )
    p.add_argument("--x", help="START:STOP:N of the columns' parameter (with --axes)")
    p.add_argument("--y", help="START:STOP:N of the rows' parameter (with --axes)")
    p.set_defaults(_grid_defaults=(omega, f_e))


def _single(text: str, name: str, axes: tuple[str, ...]) -> float:
    values = parse_range(text, name)
    if values.size != 1:
        raise InputError(
            f"--{name} is not an axis of this map ({','.join(axes)}): give it one value, got {text!r}"
        )
    return float(values[0])


def map_grids(
    args: argparse.Namespace,
) -> tuple[tuple[str, str], np.ndarray, np.ndarray, ModelParams, Backlash]:
    """The axes, the (columns, rows) grids, the base parameters and the model
    named on the command line.

    The parameters that are not axes come from the gear (``--toml``, else the
    paper's), with ``--omega`` and ``--fe`` as single values over it."""
    names = tuple(n.strip() for n in args.axes.split(","))
    if len(names) != 2:
        raise InputError(f"--axes must be two names X,Y, got {args.axes!r}")
    omega_grid, fe_grid = args._grid_defaults
    if names == ("omega", "f_e") and args.x is None and args.y is None:
        xs = parse_range(args.omega or omega_grid, "omega")
        ys = parse_range(args.fe or fe_grid, "fe")
        base, backlash = model_from_args(args, paper.OMEGA)
        return names, xs, ys, base, backlash  # type: ignore[return-value]
    if args.x is None or args.y is None:
        raise InputError("--axes other than omega,f_e needs --x START:STOP:N and --y START:STOP:N")
    for name, flag in (("omega", "omega"), ("f_e", "fe")):
        if name in names and getattr(args, flag) is not None:
            raise InputError(f"{name} is an axis: give its grid with --x or --y, not --{flag}")
    omega = paper.OMEGA if args.omega is None or "omega" in names else _single(args.omega, "omega", names)
    f_e = None if args.fe is None or "f_e" in names else _single(args.fe, "fe", names)
    base, backlash = model_from_args(args, omega, f_e=f_e)
    return names, parse_range(args.x, "x"), parse_range(args.y, "y"), base, backlash  # type: ignore[return-value]
