"""The exception hierarchy of gearsun."""

from __future__ import annotations


class GearsunError(Exception):
    """Base class of every error gearsun raises."""


class InputError(GearsunError, ValueError):
    """An argument is invalid; the message names it."""


class StoreError(GearsunError, OSError):
    """A sweep's finished results could not be written to its store (a full
    disk, a vanished directory): the sweep stops, since every result computed
    after it would be lost as well; what the store holds is kept."""


class SolverError(GearsunError, RuntimeError):
    """The integrator failed.

    Attributes
    ----------
    flag:
        Name of the CVODE return flag (e.g. ``"CV_TOO_MUCH_WORK"``), or ``""``
        when the failure was outside the integrator (a closed-form segment).
    time:
        Dimensionless time at which the failure happened.
    """

    def __init__(self, message: str, flag: str = "", time: float = float("nan")) -> None:
        super().__init__(message)
        self.flag = flag
        self.time = time
