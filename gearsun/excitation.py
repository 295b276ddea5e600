"""The mesh stiffness and the transmission error of a real gear: periodic
profiles beyond the paper's first harmonic.

The paper's model keeps one harmonic of each, ``k(t) = 1 + alpha cos(omega t)``
and the forcing ``F_e omega^2 cos(omega t)``; a spur gear's stiffness and
static transmission error carry higher harmonics too. A :class:`Stiffness`
gives ``k(t)``, a :class:`TransmissionError` the forcing, each a finite sum of
harmonics of the mesh frequency, carried by :class:`gearsun.ModelParams`
(``replace(stiffness=..., error=...)``). The exact dead zone keeps its closed
forms with them: the free flight ``v' + 2 h v = F(t)`` is solved in closed form
for any finite sum of harmonics; contact, linear with T-periodic
coefficients, goes through its Floquet basis as before for a smooth
stiffness, and under a rectangular one is in closed form too, piece by piece
between the switches, where k is constant. Integrated (the smooth models, or
the dead zone with ``free_flight=False, contact_basis=False``), every switch
is a stop the integrator restarts from.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from gearsun import _validate
from gearsun.errors import InputError

#: The most harmonics a profile may have (the C core's GS_MAX_HARMONICS).
MAX_HARMONICS = 32
#: Phases at which a stiffness profile is checked to stay positive, per harmonic.
_CHECK_SAMPLES = 256


def harmonic_list(name: str, harmonics: Any) -> tuple[tuple[float, float], ...]:
    """``harmonics`` as ((amplitude, phase), ...), harmonic j + 1 at index j,
    checked (InputError naming ``name``)."""
    if isinstance(harmonics, (str, bytes)):
        raise InputError(f"{name} must be a list of (amplitude, phase) pairs, got {harmonics!r}")
    try:
        pairs = list(harmonics)
    except TypeError:
        raise InputError(f"{name} must be a list of (amplitude, phase) pairs, got {harmonics!r}") from None
    if not 1 <= len(pairs) <= MAX_HARMONICS:
        raise InputError(f"{name} must have between 1 and {MAX_HARMONICS} harmonics, got {len(pairs)}")
    out = []
    for j, pair in enumerate(pairs, start=1):
        try:
            amplitude, phase = pair
        except (TypeError, ValueError):
            msg = f"{name}: harmonic {j} must be an (amplitude, phase) pair, got {pair!r}"
            raise InputError(msg) from None
        out.append(
            (
                _validate.real(f"{name}: harmonic {j}'s amplitude", amplitude),
                _validate.real(f"{name}: harmonic {j}'s phase", phase),
            )
        )
    return tuple(out)


def _series(harmonics: tuple[tuple[float, float], ...], theta: np.ndarray) -> np.ndarray:
    """sum_j a_j cos(j theta + phi_j)."""
    return sum(a * np.cos(j * theta + phi) for j, (a, phi) in enumerate(harmonics, start=1))


@dataclass(frozen=True)
class Stiffness:
    """The mesh stiffness relative to its mean, k(t).

    Three shapes (``kind``):

    - ``"harmonics"``: 1 + sum_j a_j cos(j omega t + phi_j), ``terms[j - 1]``
      harmonic j's (amplitude, phase); :meth:`harmonic` is the paper's
      1 + alpha cos(omega t), which :class:`gearsun.ModelParams` keeps as its
      ``alpha``.
    - ``"rectangular"``: a spur gear's alternation between n and n + 1 tooth
      pairs in contact (n = floor(contact_ratio)): ``ratio`` times the
      n-pair stiffness while (omega t - phase) mod 2 pi < 2 pi (contact_ratio - n),
      normalised to a mean of 1. Its switches are exact stops of the
      integration.
    - ``"table"``: a measured or computed profile over one mesh period,
      ``samples`` of (phase, value), interpolated periodically by its
      Fourier series through the samples (exact interpolation with an odd
      number of them up to 65, the least-squares series of (n - 1) // 2
      harmonics, at most 32, otherwise), relative to its mean; the series is
      what is integrated (``terms``).

    ``scale`` multiplies any shape's variation about its mean of 1,
    k = 1 + scale (k_shape - 1): 1 is the shape as given, 0 a constant
    stiffness (a parameter of maps, diagrams and continuation as
    ``stiffness_scale``). Positive at every phase (checked).

    Examples
    --------
    >>> s = Stiffness.harmonics([(0.2, 0.0), (0.05, 1.0)])
    >>> round(float(s.at(np.array([0.0]))[0]), 6)
    1.227015
    >>> r = Stiffness.rectangular(1.6, 1.8)
    >>> round(r.high, 6), round(r.low, 6), round(0.6 * r.high + 0.4 * r.low, 12)
    (1.216216, 0.675676, 1.0)
    >>> round(dataclasses.replace(r, scale=0.5).high, 6)
    1.108108
    """

    terms: tuple[tuple[float, float], ...] = ()
    kind: str = "harmonics"
    contact_ratio: float = 0.0
    ratio: float = 1.0
    phase: float = 0.0
    samples: tuple[tuple[float, float], ...] = ()
    scale: float = 1.0

    def __post_init__(self) -> None:
        if self.kind not in _STIFFNESS_KINDS:
            kinds = ", ".join(_STIFFNESS_KINDS)
            raise InputError(f"stiffness kind must be one of {kinds}, got {self.kind!r}")
        object.__setattr__(self, "scale", _validate.real("the stiffness's scale", self.scale))
        if self.kind == "rectangular":
            cr = _validate.real("contact_ratio", self.contact_ratio)
            if not 1.0 <= cr < 3.0:
                raise InputError(f"contact_ratio must be in [1, 3), got {cr:g}")
            ratio = _validate.real("ratio", self.ratio, minimum=0.0, strict=True)
            object.__setattr__(self, "contact_ratio", cr)
            object.__setattr__(self, "ratio", ratio)
            object.__setattr__(self, "phase", _validate.real("phase", self.phase))
            if not min(self.low, self.high) > 0.0:
                lowest = min(self.low, self.high)
                raise InputError(
                    f"the mesh stiffness must be positive at every phase; its least is {lowest:.6g}"
                )
            return
        if self.kind == "table":
            samples = _table_samples(self.samples)
            object.__setattr__(self, "samples", samples)
            object.__setattr__(self, "terms", _fourier_terms(samples))
        object.__setattr__(self, "terms", harmonic_list("stiffness", self.terms))
        if self.kind == "harmonic" and (len(self.terms) != 1 or self.terms[0][1] != 0.0 or self.scale != 1.0):
            raise InputError("a 'harmonic' stiffness has one harmonic of phase 0 (its alpha), unscaled")
        theta = np.linspace(0.0, 2.0 * math.pi, _CHECK_SAMPLES * len(self.terms), endpoint=False)
        lowest = float(np.min(self.at(theta)))
        if not lowest > 0.0:
            raise InputError(f"the mesh stiffness must be positive at every phase; its least is {lowest:.6g}")

    @classmethod
    def harmonic(cls, alpha: float) -> Stiffness:
        """The paper's stiffness 1 + alpha cos(omega t)."""
        return cls(((alpha, 0.0),), kind="harmonic")

    @classmethod
    def harmonics(cls, harmonics: Any) -> Stiffness:
        """1 + sum_j a_j cos(j omega t + phi_j) from [(a_1, phi_1), (a_2, phi_2), ...]."""
        return cls(harmonics)  # checked by __post_init__

    @classmethod
    def rectangular(cls, contact_ratio: float, ratio: float, phase: float = 0.0) -> Stiffness:
        """The rectangular wave of a gear with this contact ratio (in [1, 3)):
        ``ratio`` (> 0) times the stiffness of one tooth pair fewer while
        (omega t - phase) mod 2 pi < 2 pi (contact_ratio - floor(contact_ratio))."""
        return cls(kind="rectangular", contact_ratio=contact_ratio, ratio=ratio, phase=phase)

    @classmethod
    def table(cls, phase: Any, values: Any) -> Stiffness:
        """A one-period profile: stiffness ``values`` (> 0, any unit: the
        profile is taken relative to its mean) at the mesh phases ``phase``
        (rad, increasing, spanning less than 2 pi, or exactly 2 pi with the
        first value repeated)."""
        try:
            ph, vals = np.asarray(phase, dtype=float).ravel(), np.asarray(values, dtype=float).ravel()
        except (TypeError, ValueError):
            raise InputError("a stiffness table's phase and values must be numbers") from None
        if ph.size != vals.size:
            raise InputError(f"a stiffness table needs one value per phase, got {ph.size} and {vals.size}")
        return cls(kind="table", samples=tuple(zip(ph.tolist(), vals.tolist(), strict=True)))

    @property
    def width(self) -> float:
        """The high part's length in mesh phase (rad); 0 but for a rectangular wave."""
        if self.kind != "rectangular":
            return 0.0
        return 2.0 * math.pi * (self.contact_ratio - math.floor(self.contact_ratio))

    @property
    def series(self) -> tuple[tuple[float, float], ...]:
        """The harmonics (a_j, phi_j) of k = 1 + sum_j a_j cos(j theta + phi_j)
        with the scale applied (none for a rectangular wave)."""
        return tuple((self.scale * a, phi) for a, phi in self.terms)

    def _scaled(self, k: float) -> float:
        # the shape's value itself at scale 1, bit for bit
        return k if self.scale == 1.0 else 1.0 + self.scale * (k - 1.0)

    @property
    def low(self) -> float:
        """A rectangular wave's stiffness outside its high part (a mean of 1 over a period)."""
        f = self.width / (2.0 * math.pi)
        return self._scaled(1.0 / ((1.0 - f) + self.ratio * f))

    @property
    def high(self) -> float:
        """A rectangular wave's stiffness in its high part."""
        f = self.width / (2.0 * math.pi)
        return self._scaled(self.ratio * (1.0 / ((1.0 - f) + self.ratio * f)))

    def at(self, theta: np.ndarray) -> np.ndarray:
        """k at the mesh phases theta = omega t."""
        theta = np.asarray(theta, dtype=float)
        if self.kind == "rectangular":
            return np.where(np.mod(theta - self.phase, 2.0 * math.pi) < self.width, self.high, self.low)
        return 1.0 + _series(self.series, theta)

    def switch_times(self, omega: float, t0: float, t1: float) -> np.ndarray:
        """The times in (t0, t1) where a rectangular wave switches (none for harmonics)."""
        if self.width == 0.0:
            return np.empty(0)
        m0, m1 = (
            math.floor((omega * t0 - self.phase) / (2 * math.pi)) - 1,
            math.ceil((omega * t1 - self.phase) / (2 * math.pi)),
        )
        base = self.phase + 2 * math.pi * np.arange(m0, m1 + 1)
        t = np.sort(np.concatenate([base, base + self.width]) / omega)
        return t[(t > t0) & (t < t1)]

    def to_dict(self) -> dict[str, Any]:
        """A plain dict (JSON), read back by :meth:`from_dict`; the scale only
        where it is not 1 (so a profile's saved form and fingerprint stay
        those of the shape alone)."""
        scale = {} if self.scale == 1.0 else {"scale": self.scale}
        if self.kind == "rectangular":
            shape = {"contact_ratio": self.contact_ratio, "ratio": self.ratio, "phase": self.phase}
            return {"kind": self.kind, **shape, **scale}
        if self.kind == "table":
            return {
                "kind": self.kind,
                "phases": [p for p, _ in self.samples],
                "values": [v for _, v in self.samples],
                **scale,
            }
        return {"kind": self.kind, "harmonics": [list(h) for h in self.terms], **scale}

    @classmethod
    def from_dict(cls, d: Any) -> Stiffness:
        """The inverse of :meth:`to_dict`."""
        if isinstance(d, Stiffness):
            return d
        shapes = {
            "harmonic": {"kind", "harmonics"},
            "harmonics": {"kind", "harmonics"},
            "rectangular": {"kind", "contact_ratio", "ratio", "phase"},
            "table": {"kind", "phases", "values"},
        }
        kind = d.get("kind", "harmonics") if isinstance(d, dict) else None
        # every key of its shape (kind, phase and scale may be left out), no other
        keys = set(d) if kind in shapes else set()
        if kind not in shapes or not keys - {"scale"} <= shapes[kind] <= keys | {"kind", "phase"}:
            raise InputError(
                "a stiffness is {'kind': 'harmonics', 'harmonics': [[a, phi], ...]} or "
                f"{{'kind': 'rectangular', 'contact_ratio': ..., 'ratio': ..., 'phase': ...}}, got {d!r}"
            )
        if kind == "rectangular":
            s = cls.rectangular(d["contact_ratio"], d["ratio"], d.get("phase", 0.0))
        elif kind == "table":
            s = cls.table(d["phases"], d["values"])
        else:
            s = cls(d["harmonics"], kind=kind)
        return s if d.get("scale", 1.0) == 1.0 else dataclasses.replace(s, scale=d["scale"])


_STIFFNESS_KINDS = ("harmonic", "harmonics", "rectangular", "table")


def _table_samples(samples: Any) -> tuple[tuple[float, float], ...]:
    """A stiffness table's (phase, value) pairs, checked; a closing sample at
    phase + 2 pi that repeats the first is dropped."""
    try:
        arr = np.asarray(samples, dtype=float)
    except (TypeError, ValueError):
        raise InputError("a stiffness table's phase and values must be numbers") from None
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 3:
        raise InputError("a stiffness table needs at least 3 (phase, value) samples")
    if not np.all(np.isfinite(arr)):
        raise InputError("a stiffness table's phases and values must be finite")
    ph, vals = arr[:, 0], arr[:, 1]
    if not np.all(np.diff(ph) > 0):
        raise InputError("a stiffness table's phases must increase")
    span = ph[-1] - ph[0]
    if math.isclose(span, 2 * math.pi, rel_tol=1e-12):
        if not math.isclose(vals[-1], vals[0], rel_tol=1e-9):
            raise InputError(
                f"a stiffness table over a whole period must end where it begins (periodic): "
                f"{vals[0]:g} at phase {ph[0]:g}, {vals[-1]:g} at {ph[-1]:g}"
            )
        ph, vals = ph[:-1], vals[:-1]
    elif span > 2 * math.pi:
        raise InputError(f"a stiffness table spans one mesh period (2 pi) at most, got {span:g} rad")
    if not np.all(vals > 0):
        raise InputError("a stiffness table's values must be positive")
    return tuple(zip(ph.tolist(), vals.tolist(), strict=True))


def _fourier_terms(samples: tuple[tuple[float, float], ...]) -> tuple[tuple[float, float], ...]:
    """The profile's Fourier series through the samples, relative to its
    mean: ((a_j, phi_j), ...) with k = 1 + sum_j a_j cos(j theta + phi_j)."""
    ph = np.array([p for p, _ in samples])
    vals = np.array([v for _, v in samples])
    n_h = min(MAX_HARMONICS, (ph.size - 1) // 2)
    cols = [np.ones_like(ph)]
    for j in range(1, n_h + 1):
        cols += [np.cos(j * ph), np.sin(j * ph)]
    coef, *_ = np.linalg.lstsq(np.column_stack(cols), vals, rcond=None)
    mean = coef[0]
    if not mean > 0:
        raise InputError("a stiffness table's mean must be positive")
    # a cos + b sin = A cos(theta + phi) with A cos(phi) = a, A sin(phi) = -b
    return tuple(
        (float(math.hypot(a, b) / mean), float(math.atan2(-b, a)))
        for a, b in zip(coef[1::2], coef[2::2], strict=True)
    )


@dataclass(frozen=True)
class TransmissionError:
    """The static transmission error's harmonics: harmonic j adds
    e_j (j omega)^2 cos(j omega t + phi_j) to the right-hand side, so
    [(F_e, 0)] is the paper's forcing, which :class:`gearsun.ModelParams`
    keeps as its ``f_e``.

    Examples
    --------
    >>> TransmissionError.harmonics([(0.1, 0.0), (0.02, 0.5)]).terms[1]
    (0.02, 0.5)
    """

    terms: tuple[tuple[float, float], ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "terms", harmonic_list("transmission error", self.terms))

    @classmethod
    def harmonics(cls, harmonics: Any) -> TransmissionError:
        """sum_j e_j (j omega)^2 cos(j omega t + phi_j) from [(e_1, phi_1), ...]."""
        return cls(harmonics)  # checked by __post_init__

    @property
    def series(self) -> tuple[tuple[float, float], ...]:
        """The harmonics (e_j, phi_j) as integrated (as :attr:`Stiffness.series`)."""
        return self.terms

    def forcing(self, omega: float, t: np.ndarray) -> np.ndarray:
        """The forcing term at times t (without F_av)."""
        t = np.asarray(t, dtype=float)
        w = omega
        return sum(e * (j * w) ** 2 * np.cos(j * w * t + phi) for j, (e, phi) in enumerate(self.terms, 1))

    def to_dict(self) -> dict[str, Any]:
        """A plain dict (JSON), read back by :meth:`from_dict`."""
        return {"harmonics": [list(h) for h in self.terms]}

    @classmethod
    def from_dict(cls, d: Any) -> TransmissionError:
        """The inverse of :meth:`to_dict`."""
        if isinstance(d, TransmissionError):
            return d
        if not isinstance(d, dict) or set(d) != {"harmonics"}:
            raise InputError(f"a transmission error is {{'harmonics': [[e, phi], ...]}}, got {d!r}")
        return cls(d["harmonics"])
