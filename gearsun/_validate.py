"""Argument checks shared by the public functions; messages name the argument."""

from __future__ import annotations

import argparse
import math
import numbers
import os
from pathlib import Path

import numpy as np

from gearsun.errors import InputError

#: Ranges the C library accepts (gearsun.h): the forcing frequency, so that
#: every time of a run and every count derived from the period stay finite
#: and representable; the log model's a1, below which its two softplus terms
#: cancel to rounding (f would lose x); relative tolerances well below 1 and
#: above rounding (below it the steps shrink to nothing).
RANGES = {"omega": (1e-6, 1e6), "a1 of the log model": (1e-3, math.inf), "rtol": (1e-14, 1e-2)}


def within(name: str, value: float, key: str | None = None) -> float:
    """Return ``value`` if it lies in ``RANGES[key or name]`` (ends included),
    or raise InputError naming ``name`` and the range."""
    lo, hi = RANGES[key or name]
    if not lo <= value <= hi:
        raise InputError(f"{name} must be in [{lo:g}, {hi:g}], got {value:g}")
    return value


def real(name: str, value: object, *, minimum: float | None = None, strict: bool = False) -> float:
    """Return ``value`` as a finite float, or raise InputError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InputError(f"{name} must be a real number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise InputError(f"{name} must be finite, got {v}")
    if minimum is not None and (v <= minimum if strict else v < minimum):
        relation = ">" if strict else ">="
        raise InputError(f"{name} must be {relation} {minimum}, got {v}")
    return v


def count(name: str, value: object, *, minimum: int = 0, maximum: int = 10**9) -> int:
    """Return ``value`` as an int in [minimum, maximum], or raise InputError naming ``name``."""
    if isinstance(value, bool):
        raise InputError(f"{name} must be a whole number, got {value!r}")
    if not isinstance(value, numbers.Integral):
        if isinstance(value, numbers.Real) and float(value).is_integer():
            value = int(value)
        else:
            raise InputError(f"{name} must be a whole number, got {value!r}")
    v = int(value)
    if v < minimum or v > maximum:
        raise InputError(f"{name} must be between {minimum} and {maximum}, got {v}")
    return v


def grid(name: str, values: object, *, positive: bool = False) -> np.ndarray:
    """Return a non-empty 1-D float array of finite values, or raise InputError."""
    try:
        arr = np.atleast_1d(np.asarray(values, dtype=float))
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be an array of numbers: {exc}") from None
    if arr.ndim != 1 or arr.size == 0:
        raise InputError(f"{name} must be a non-empty 1-D array, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name} contains NaN or infinite values")
    if positive and np.any(arr <= 0):
        raise InputError(f"{name} must be > 0 everywhere, got min {arr.min()}")
    if name in RANGES:
        within(f"every {name}", float(arr.min()), name)
        within(f"every {name}", float(arr.max()), name)
    return arr


def memory(what: str, nbytes: int) -> None:
    """Raise InputError naming ``what`` and its size when ``nbytes`` exceeds
    the memory this process may have (the machine's, or a lower address-space
    limit set with ulimit): checked before allocating, so that a huge request
    is an error message, not a MemoryError or a machine swapping."""
    try:
        import resource

        limit = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
        for which in (resource.RLIMIT_AS, resource.RLIMIT_DATA):
            soft = resource.getrlimit(which)[0]
            if soft != resource.RLIM_INFINITY:
                limit = min(limit, soft)
    except (ImportError, AttributeError, ValueError, OSError):  # not a POSIX system
        return
    if nbytes > limit:
        raise InputError(
            f"{what} need {nbytes / 2**30:.1f} GiB, more than the {limit / 2**30:.1f} GiB of memory "
            "this process may use; ask for fewer points, periods or samples"
        )


def figure_path(text: str) -> Path:
    """A ``--plot`` argument: a path whose suffix is a format matplotlib writes,
    checked before any computation (argparse reports the error)."""
    from matplotlib.backend_bases import FigureCanvasBase

    path = Path(text)
    formats = FigureCanvasBase.get_supported_filetypes()
    if path.suffix.lstrip(".").lower() not in formats:
        raise argparse.ArgumentTypeError(
            f"{text!r}: the figure format is taken from the suffix, one of {', '.join(sorted(formats))}"
        )
    return path
