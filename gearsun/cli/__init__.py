"""gearsun: event-exact dynamics of a spur gear pair with backlash, and what smooth backlash models distort.

Bad input exits with status 2 and one line on stderr; a solver failure exits
with status 1; no traceback is shown for either.
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading
from collections.abc import Sequence

from gearsun.cli import analysis, attractors, lyapunov, orbits, physical, simulate, study
from gearsun.cli.common import Command, _join_negative_values, _Parser
from gearsun.errors import GearsunError, InputError, SolverError

__all__ = ["build_parser", "main"]


def build_parser() -> tuple[argparse.ArgumentParser, dict[str, Command]]:
    """The argument parser and the function of each subcommand."""
    parser = _Parser(prog="gearsun", description=__doc__.splitlines()[0] if __doc__ else None)
    from gearsun import __version__

    parser.add_argument("--version", action="version", version=f"gearsun {__version__}")
    sub = parser.add_subparsers(dest="command", parser_class=_Parser, metavar="COMMAND")
    commands: dict[str, Command] = {}
    for group in (simulate, lyapunov, analysis, study, attractors, orbits, physical):
        commands.update(group.register(sub))
    # Each subcommand's --help opens with its one-line description.
    for action in sub._choices_actions:
        sub.choices[action.dest].description = action.help
    return parser, commands


class _Terminated(BaseException):
    """SIGTERM, raised where the command is, so that it cleans up as on Ctrl-C."""


def _on_sigterm(signum: int, frame: object) -> None:
    raise _Terminated


def _hold_signals() -> None:
    """After the first interrupt: the command is already stopping (its pool's
    workers terminated); further Ctrl-C or SIGTERM must not cut that short."""
    if threading.current_thread() is threading.main_thread():
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, signal.SIG_IGN)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    parser, commands = build_parser()
    args = parser.parse_args(_join_negative_values(sys.argv[1:] if argv is None else argv))
    if args.command is None:
        parser.print_help()
        return 2
    if threading.current_thread() is not threading.main_thread():  # signals go to the main thread only
        return _run(commands[args.command], args)
    previous = signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        return _run(commands[args.command], args)
    finally:
        if signal.getsignal(signal.SIGTERM) is _on_sigterm:
            signal.signal(signal.SIGTERM, previous)


def _run(command: Command, args: argparse.Namespace) -> int:
    try:
        return command(args)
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
        _hold_signals()
        print(f"gearsun {args.command}: interrupted", file=sys.stderr)
        return 130
    except _Terminated:
        _hold_signals()
        print(f"gearsun {args.command}: terminated", file=sys.stderr)
        return 143
    except BrokenPipeError:  # the reader (e.g. head) went away: nothing more to say
        sys.stderr.close()
        return 0
    except MemoryError:
        print(f"gearsun {args.command}: error: not enough memory for this request", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"gearsun {args.command}: error: {exc}", file=sys.stderr)
        return 2
