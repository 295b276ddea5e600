"""Subcommands ``gearsun bifurcation``, ``spectrum``, ``wavelet`` and ``poincare``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from gearsun import _validate
from gearsun.cli.common import (
    add_model_args,
    add_output_args,
    add_workers_arg,
    failed_chunks,
    model_from_args,
    parse_range,
    tolerances,
    write_outputs,
)
from gearsun.errors import InputError
from gearsun.params import PARAMETERS, Backlash


def cmd_bifurcation(args: argparse.Namespace) -> int:
    from gearsun.analysis.bifurcation import bifurcation

    values = parse_range(args.values if args.values else args.omega, "values" if args.values else "omega")
    if args.parameter != "omega" and not args.values:
        raise InputError(f"--parameter {args.parameter} needs --values START:STOP:N")
    base, backlash = model_from_args(args, args.at_omega)
    d = bifurcation(
        backlash,
        omega=values,
        values=values,
        parameter=args.parameter,
        base=base,
        transient=args.transient,
        record=args.record,
        workers=args.workers,
        store=args.store,
        progress=not args.quiet,
        **tolerances(args, 1e-9, 1e-11),
    )
    write_outputs(args, d, d.to_dict(), d.plot)
    return failed_chunks(args, d.settings["failures"])


def _models(args: argparse.Namespace) -> tuple[Any, list[Backlash]]:

    params, backlash = model_from_args(args, args.omega)
    models = [backlash]
    if args.with_deadzone and backlash.model != "deadzone":
        models.insert(0, Backlash.deadzone())
    return params, models


def cmd_spectrum(args: argparse.Namespace) -> int:
    from gearsun import plots
    from gearsun.analysis.poincare import time_histories
    from gearsun.analysis.spectra import spectrum

    _validate.count("--peaks", args.peaks, minimum=1)  # before the computation, not after
    params, models = _models(args)
    tol = tolerances(args, 1e-9, 1e-11)
    spectra = [spectrum(params, m, window=args.window, transient=args.transient, **tol) for m in models]
    summary = {
        "params": params.to_dict(),
        "window": args.window,
        # each peak named: frequency in units of omega, and its amplitude
        "peaks": {
            s.backlash.name: [{"frequency": f, "amplitude": a} for f, a in s.peaks(args.peaks)]
            for s in spectra
        },
    }
    history = args.plot.with_name(args.plot.stem + "-history" + args.plot.suffix) if args.plot else None

    def figure(path: Path) -> None:
        plots.spectrum_figure(spectra, path)
        if args.history:
            trajs = time_histories(params, models, periods=args.history, transient=args.transient, **tol)
            plots.time_history_figure(trajs, history)

    write_outputs(args, spectra[-1], summary, figure)
    if history is not None and args.history:
        # said on stderr: --json keeps stdout one JSON document
        print(f"time-history figure written to {history}", file=sys.stderr if args.json else sys.stdout)
    return 0


def cmd_wavelet(args: argparse.Namespace) -> int:
    from gearsun.analysis.spectra import spectrogram

    params, backlash = model_from_args(args, args.omega)
    sg = spectrogram(
        params,
        backlash,
        window=args.window,
        n=args.n,
        transient=args.transient,
        wavelet=args.wavelet,
        **tolerances(args, 1e-9, 1e-11),
    )
    lo, hi = sg.active_band()
    summary = {
        "params": params.to_dict(),
        "backlash": backlash.to_dict(),
        "settings": sg.settings,
        "active_band": [lo, hi],
    }
    write_outputs(args, sg, summary, sg.plot)
    return 0


def cmd_poincare(args: argparse.Namespace) -> int:
    from gearsun import plots
    from gearsun.analysis.corrdim import relative_error
    from gearsun.analysis.poincare import poincare_section

    params, models = _models(args)
    tol = tolerances(args, 1e-9, 1e-11)
    sections = [
        poincare_section(params, m, n_points=args.points, transient=args.transient, **tol) for m in models
    ]
    dims = [s.correlation_dimension() for s in sections] if args.corrdim else None
    summary: dict[str, Any] = {
        "params": params.to_dict(),
        "points": args.points,
        "models": [m.name for m in models],
    }
    if dims:
        summary["correlation_dimension"] = {m.name: d.to_dict() for m, d in zip(models, dims, strict=True)}
        if len(dims) == 2:
            summary["relative_error"] = relative_error(dims[1], dims[0])
    write_outputs(args, sections[-1], summary, lambda path: plots.poincare_figure(sections, path, dims))
    return 0


def register(sub: Any) -> dict[str, Any]:
    """Add the analysis subcommands to ``sub``; returns their functions."""

    b = sub.add_parser("bifurcation", help="bifurcation and NPSI diagram (paper Fig. 4)")
    add_model_args(b)
    b.add_argument("--omega", default="0.2:2.0:300", help="START:STOP:N of omega (0.2:2.0:300)")
    b.add_argument("--parameter", choices=PARAMETERS, default="omega", help="swept parameter")
    b.add_argument("--values", help="START:STOP:N of the swept parameter when it is not omega")
    b.add_argument("--at-omega", type=float, default=1.05, help="omega when sweeping another parameter")
    b.add_argument("--transient", type=int, default=300, help="periods discarded at each value (300)")
    b.add_argument("--record", type=int, default=100, help="periods recorded at each value (100)")
    add_workers_arg(b)
    b.add_argument("--store", type=Path, help="directory of finished chunks: a rerun resumes")
    b.add_argument("--quiet", action="store_true", help="no progress bar")
    add_output_args(b)

    s = sub.add_parser("spectrum", help="amplitude spectrum and time history (paper Fig. 5)")
    add_model_args(s)
    s.add_argument("--omega", type=float, default=1.05, help="omega (1.05)")
    s.add_argument("--window", type=int, default=350, help="periods in the FFT window (350)")
    s.add_argument("--transient", type=int, default=200, help="periods discarded (200)")
    s.add_argument("--peaks", type=int, default=5, help="peaks listed (5)")
    s.add_argument(
        "--history",
        type=int,
        default=20,
        help="periods of the time-history figure written beside --plot as NAME-history.SUFFIX; 0: none (20)",
    )
    s.add_argument("--with-deadzone", action="store_true", help="overlay the exact dead zone")
    add_output_args(s)

    w = sub.add_parser("wavelet", help="wavelet and STFT spectrograms (paper Fig. 6)")
    add_model_args(w)
    w.add_argument("--omega", type=float, default=1.05, help="omega (1.05)")
    w.add_argument("--window", type=int, default=400, help="periods in the window (400)")
    w.add_argument("--n", type=int, default=2048, help="samples in the window (2048)")
    w.add_argument("--transient", type=int, default=200, help="periods discarded (200)")
    w.add_argument("--wavelet", default="cmor1.5-1.0", help="PyWavelets continuous wavelet (cmor1.5-1.0)")
    add_output_args(w)

    pc = sub.add_parser("poincare", help="Poincaré section and correlation dimension (paper Figs. 5c, 8)")
    add_model_args(pc)
    pc.add_argument("--omega", type=float, default=1.05, help="omega (1.05)")
    pc.add_argument("--points", type=int, default=5000, help="stroboscopic points (5000)")
    pc.add_argument("--transient", type=int, default=200, help="periods discarded (200)")
    pc.add_argument("--corrdim", action="store_true", help="Grassberger-Procaccia correlation dimension")
    pc.add_argument("--with-deadzone", action="store_true", help="overlay the exact dead zone")
    add_output_args(pc)
    return {
        "bifurcation": cmd_bifurcation,
        "spectrum": cmd_spectrum,
        "wavelet": cmd_wavelet,
        "poincare": cmd_poincare,
    }
