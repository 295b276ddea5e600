"""Argument checks shared by the public functions; messages name the argument."""

from __future__ import annotations

import math
import numbers

import numpy as np

from gearsun.errors import InputError

#: Ranges the C library accepts (gearsun.h): the forcing frequency, so that
#: every time of a run and every count derived from the period stay finite
#: and representable; the log model's a1, below which its two softplus terms
#: cancel to rounding (f would lose x); relative tolerances well below 1.
RANGES = {"omega": (1e-6, 1e6), "a1 of the log model": (1e-3, math.inf), "rtol": (0.0, 1e-2)}


def within(name: str, value: float, key: str | None = None) -> float:
    """Return ``value`` if it lies in ``RANGES[key or name]`` (the lower end
    excluded when it is 0), or raise InputError naming ``name`` and the range."""
    lo, hi = RANGES[key or name]
    if not ((value > lo if lo == 0.0 else value >= lo) and value <= hi):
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
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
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
