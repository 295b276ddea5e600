"""gearsun: event-exact dynamics of a spur gear pair with backlash, and what smooth backlash models distort.

Bad input exits with status 2 and one line on stderr; a solver failure exits
with status 1; no traceback is shown for either.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import signal
import sys
import threading
from collections.abc import Callable, Sequence

from gearsun.cli import analysis, attractors, lyapunov, orbits, physical, simulate, study
from gearsun.cli.common import Command, _join_negative_values, _Parser
from gearsun.errors import GearsunError, InputError, SolverError

__all__ = ["build_parser", "entry", "main"]


#: Two or three examples per subcommand, shown at the end of its --help
#: (the tests parse every one of them).
EXAMPLES: dict[str, tuple[str, ...]] = {
    "params": ("gearsun params --json", "gearsun params --toml examples/gear.toml"),
    "simulate": (
        "gearsun simulate --model log --a1 685 --omega 1.4 --plot run.png --out run.npz --json",
        "gearsun simulate --omega 0.5 --periods 50 --transient 300 --plot phase.png",
    ),
    "lle": (
        "gearsun lle --omega 1.4 --spectrum --json",
        "gearsun lle --omega 1.4 --dead-zone integrate",
        "gearsun lle --model log --a1 685 --method tangent --early-stop",
    ),
    "map": (
        "gearsun map --omega 0.2:2.0:500 --fe 0:0.4:500 --store map-store --out map.npz --plot map.png",
        "gearsun map --axes omega,h --x 0.2:2.0:100 --y 0.02:0.2:40 --fe 0.1 --plot map-h.png",
        "gearsun map --omega 0.2:2.0:100 --fe 0:0.4:100 --scheduler tcp://127.0.0.1:8786",
    ),
    "bifurcation": (
        "gearsun bifurcation --omega 0.2:2.0:300 --plot bif.png --out bif.npz",
        "gearsun bifurcation --model log --parameter a1 --values 60:7000:40 --at-omega 0.45 --plot fig7.png",
    ),
    "spectrum": (
        "gearsun spectrum --model log --a1 60 --with-deadzone --plot spectrum.png",
        "gearsun spectrum --omega 1.4 --peaks 8 --json",
    ),
    "wavelet": (
        "gearsun wavelet --omega 1.05 --plot wavelet.png",
        "gearsun wavelet --model log --a1 60 --json",
    ),
    "poincare": (
        "gearsun poincare --model log --a1 685 --with-deadzone --corrdim --plot poincare.png --json",
        "gearsun poincare --omega 1.4 --plot section.png",
    ),
    "optimize-a1": (
        "gearsun optimize-a1 --json --plot omega1.png",
        "gearsun optimize-a1 --a1 30:420:12 --workers 2",
    ),
    "reproduce": ("gearsun reproduce --out paper --quick", "gearsun reproduce --out paper-full"),
    "basins": (
        "gearsun basins --omega 0.5 --x0 -2:2:40 --v0 -0.6:0.6:40 --plot basins.png",
        "gearsun basins --omega 0.5 --store basins-store --json",
    ),
    "hysteresis": (
        "gearsun hysteresis --values 0.40:0.55:31 --plot hysteresis.png --json",
        "gearsun hysteresis --parameter f_e --values 0.05:0.2:31 --plot hysteresis-fe.png",
    ),
    "multistability": (
        "gearsun multistability --omega 0.3:1.0:15 --fe 0.02:0.2:10 --plot multistability.png",
        "gearsun multistability --axes omega,h --x 0.4:0.6:11 --y 0.05:0.1:6 --json",
    ),
    "continuation": (
        "gearsun continuation --bounds 0.40:0.56 --overlay 81 --plot frc.png --out branch.npz --json",
        "gearsun continuation --model log --a1 685 --parameter f_e --bounds 0.02:0.2 --start 0.1 --omega 0.5",
        "gearsun continuation --direction -1 --bounds 0.40:0.56",
    ),
    "curves": (
        "gearsun curves --x omega:0.3:0.8 --y f_e:0.02:0.3 --rows 0.1,0.2 --plot curves.png --out c.json",
        "gearsun curves --kinds fold --rows 0.1 --json",
        "gearsun curves --x omega:0.3:0.8 --y f_e:0.02:0.3 --overlay-map map.npz --plot explained.png",
    ),
    "physical": ("gearsun physical --omega 0.5:1.5:11", "gearsun physical --rated --json"),
    "regimes": (
        "gearsun regimes --rpm 1000:40000:80 --torque 5:100:40 --plot regimes.png --json",
        "gearsun regimes --model log --a1 685 --store regimes-store",
    ),
}


def build_parser() -> tuple[argparse.ArgumentParser, dict[str, Command]]:
    """The argument parser and the function of each subcommand."""
    parser = _Parser(prog="gearsun", description=__doc__.splitlines()[0] if __doc__ else None)
    from gearsun import __version__

    parser.add_argument("--version", action="version", version=f"gearsun {__version__}")
    sub = parser.add_subparsers(dest="command", parser_class=_Parser, metavar="COMMAND")
    commands: dict[str, Command] = {}
    for group in (simulate, lyapunov, analysis, study, attractors, orbits, physical):
        commands.update(group.register(sub))
    # Each subcommand's --help opens with its one-line description and ends
    # with its examples.
    for action in sub._choices_actions:
        sub.choices[action.dest].description = action.help
        lines = EXAMPLES.get(action.dest, ())
        sub.choices[action.dest].epilog = (
            "examples:\n" + "\n".join(f"  {e}" for e in lines) if lines else None
        )
    return parser, commands


class _Terminated(BaseException):
    """SIGTERM, raised where the command is, so that it cleans up as on Ctrl-C."""


#: The process that installed the SIGTERM handler: a worker forked from it
#: inherits the handler, and must die on SIGTERM, not raise.
_HANDLER_PID: int | None = None


#: Seconds an interrupted command has to clean up (its pool's workers are
#: terminated and joined for at most 5 s each) before the process ends anyway.
_GRACE_SECONDS = 10.0
_watchdog: threading.Timer | None = None


def _arm_watchdog(status: int) -> None:
    """End the process with ``status`` if it has not exited ``_GRACE_SECONDS``
    after the first interrupt: a stop must never hang (under heavy load a
    command was seen to hang after Ctrl-C, where was not found), and by then
    nothing is left to save: finished chunks are already in the store,
    written whole."""
    global _watchdog
    if _watchdog is not None:
        return

    def expire() -> None:
        try:
            word = "interrupted" if status == 128 + signal.SIGINT else "terminated"
            grace = f"{_GRACE_SECONDS:g} s"
            sys.stderr.write(f"gearsun: {word}, still stopping {grace} after the signal: exiting now\n")
            sys.stderr.flush()
            sys.stdout.flush()
        finally:
            os._exit(status)

    _watchdog = threading.Timer(_GRACE_SECONDS, expire)
    _watchdog.daemon = True
    _watchdog.start()


def _disarm_watchdog() -> None:
    global _watchdog
    if _watchdog is not None:
        _watchdog.cancel()
        _watchdog = None


def _signal_handler(status: int, exc: type[BaseException]) -> Callable[[int, object], None]:
    def handler(signum: int, frame: object) -> None:
        if os.getpid() != _HANDLER_PID:
            # a pool worker forked before its start-up reset the signal: the
            # parent is stopping it, and it has nothing to clean up
            os._exit(status)
        _arm_watchdog(status)
        raise exc

    return handler


_on_sigterm = _signal_handler(128 + signal.SIGTERM, _Terminated)
_on_sigint = _signal_handler(128 + signal.SIGINT, KeyboardInterrupt)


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
    global _HANDLER_PID
    _HANDLER_PID = os.getpid()
    handlers = {signal.SIGTERM: _on_sigterm, signal.SIGINT: _on_sigint}
    previous = {sig: signal.signal(sig, h) for sig, h in handlers.items()}
    try:
        return _run(commands[args.command], args)
    finally:
        _disarm_watchdog()  # a caller in the same process goes on (tests, scripts)
        for sig, h in handlers.items():
            if signal.getsignal(sig) is h:
                signal.signal(sig, previous[sig])


def entry() -> None:
    """The ``gearsun`` program: :func:`main`, then exit with its status.

    After an interrupt or SIGTERM the process ends at once (standard streams
    flushed): the command has stopped its workers and its store is whole, and
    the interpreter's own shutdown, which joins every thread, must not be able
    to hold the process after a Ctrl-C."""
    status = main()
    if status in (128 + signal.SIGINT, 128 + signal.SIGTERM):
        for stream in (sys.stdout, sys.stderr):
            with contextlib.suppress(OSError, ValueError):  # closed, or its reader gone
                stream.flush()
        os._exit(status)
    sys.exit(status)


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
