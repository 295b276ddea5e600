"""Model parameters: the physical gear pair (paper Table 2), its dimensionless
form (paper section 2.1) and the backlash characteristics (eqs. 6-10, Table 1)."""

from __future__ import annotations

import dataclasses
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import tomllib

from gearsun import _validate, paper
from gearsun.errors import InputError
from gearsun.excitation import Stiffness, TransmissionError, harmonic_list

#: The largest gear file read: a description has a few hundred bytes.
_GEAR_FILE_BYTES = 1 << 20

#: The dimensionless mesh frequency the paper's single-point figures use.
PAPER_OMEGA = paper.OMEGA


#: The model's numbers, validated in this order (the first bad one is named).
_SCALARS = ("h", "alpha", "f_av", "f_e", "omega")
_SCALAR_SET = frozenset(_SCALARS)


@dataclass(frozen=True)
class ModelParams:
    """Dimensionless parameters of eq. (5).

    ``x'' + 2 h x' + [1 + alpha cos(omega t)] f(x) = f_av + f_e omega^2 cos(omega t)``

    Examples
    --------
    >>> p = ModelParams.paper()
    >>> round(p.h, 5), p.f_e, p.omega
    (0.08984, 0.1, 1.05)
    >>> p.replace(omega=0.5).omega
    0.5
    """

    h: float
    alpha: float
    f_av: float
    f_e: float
    omega: float
    #: A mesh stiffness of another shape (then ``alpha`` is 0: the profile
    #: holds the whole of k(t)); None for 1 + alpha cos(omega t).
    stiffness: Stiffness | None = None
    #: Transmission-error harmonics (then ``f_e`` is 0); None for the
    #: paper's f_e omega^2 cos(omega t).
    error: TransmissionError | None = None

    def __post_init__(self) -> None:
        for name in _SCALARS:
            object.__setattr__(self, name, _validate.real(name, getattr(self, name)))
        self._check_scalars()
        stiffness = None if self.stiffness is None else Stiffness.from_dict(self.stiffness)
        if stiffness is not None and stiffness.kind == "harmonic":
            # the paper's model has one spelling, alpha, so that its results
            # and stores do not depend on how it was asked for
            object.__setattr__(self, "alpha", stiffness.series[0][0])
            stiffness = None
        object.__setattr__(self, "stiffness", stiffness)
        error = None if self.error is None else TransmissionError.from_dict(self.error)
        object.__setattr__(self, "error", error)
        self._check_profiles()

    def _check_scalars(self) -> None:
        _validate.within("omega", self.omega)
        if self.h < 0:
            raise InputError(f"h must be >= 0, got {self.h}")

    def _check_profiles(self) -> None:
        stiffness, error = self.stiffness, self.error
        if stiffness is not None and self.alpha != 0.0:
            raise InputError(
                f"alpha is the harmonic stiffness's amplitude: with a stiffness profile it must be 0, "
                f"got {self.alpha}"
            )
        if error is not None and self.f_e != 0.0:
            raise InputError(
                f"f_e is the harmonic transmission error's amplitude: with error harmonics it must be 0, "
                f"got {self.f_e}"
            )

    @classmethod
    def paper(cls) -> ModelParams:
        """The paper's gear (Table 2) at omega = 1.05, F_e = 0.1."""
        return GearPair.paper().dimensionless()

    @property
    def period(self) -> float:
        """The forcing period 2 pi / omega."""
        return 2.0 * math.pi / self.omega

    def mesh_stiffness(self, t: Any) -> np.ndarray:
        """k(t), the mesh stiffness relative to its mean, at times ``t``."""
        t = np.asarray(t, dtype=float)
        if self.stiffness is not None:
            return self.stiffness.at(self.omega * t)
        return 1.0 + self.alpha * np.cos(self.omega * t)

    def forcing(self, t: Any) -> np.ndarray:
        """The right-hand side's forcing F_av + (transmission error) at times ``t``."""
        t = np.asarray(t, dtype=float)
        if self.error is not None:
            return self.f_av + self.error.forcing(self.omega, t)
        return self.f_av + self.f_e * self.omega**2 * np.cos(self.omega * t)

    def replace(self, **changes: Any) -> ModelParams:
        """A copy with some fields changed (validated again). A stiffness
        profile sets ``alpha`` to 0 and error harmonics ``f_e``, unless they
        are given too; ``stiffness=None`` and ``error=None`` go back to the
        paper's harmonic (give alpha and f_e then)."""
        unknown = set(changes) - _FIELDS
        if unknown:
            raise InputError(f"unknown model parameter(s): {', '.join(sorted(unknown))}")
        if changes.keys() <= _SCALAR_SET:
            # Only numbers change (a continuation or a sweep does this per
            # point, tens of thousands of times): the profiles are already
            # validated, so only the new numbers and the rules on them are
            # checked, as __post_init__ checks them.
            new = object.__new__(type(self))
            new.__dict__.update(self.__dict__)
            for name in _SCALARS:  # in __post_init__'s order, so the first bad one is named
                if name in changes:
                    object.__setattr__(new, name, _validate.real(name, changes[name]))
            new._check_scalars()
            new._check_profiles()
            return new
        if changes.get("stiffness") is not None:
            changes.setdefault("alpha", 0.0)
        if changes.get("error") is not None:
            changes.setdefault("f_e", 0.0)
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """The fields as a plain dict (JSON); the profiles only when set, so
        that the paper's model keeps the dict (and the store fingerprints) it
        always had."""
        d: dict[str, Any] = {name: getattr(self, name) for name in ("h", "alpha", "f_av", "f_e", "omega")}
        if self.stiffness is not None:
            d["stiffness"] = self.stiffness.to_dict()
        if self.error is not None:
            d["error"] = self.error.to_dict()
        return d


#: Every field replace() accepts, from the class itself so that it cannot drift.
_FIELDS = frozenset(f.name for f in dataclasses.fields(ModelParams))


@dataclass(frozen=True)
class GearPair:
    """A single-stage spur gear pair in physical units (SI), paper Table 2.

    Examples
    --------
    >>> g = GearPair.paper()
    >>> round(g.dimensionless().f_av, 5)
    0.02499
    """

    module: float = 5e-3  #: m
    z1: int = 14
    z2: int = 85
    J1: float = 0.0011  #: kg m^2
    J2: float = 0.2811  #: kg m^2
    b: float = 3.57e3  #: N s / m
    c0: float = 5.03e8  #: N / m
    c1: float = 3.27e7  #: N / m
    e1: float = 1e-5  #: m
    power: float = 7.5e3  #: W, motor rating
    speed_rpm: float = 1450.0  #: motor speed
    mu: float = 0.8  #: load moment / drive moment
    backlash_factor: float = 0.04  #: backlash = factor * module
    pressure_angle: float = 20.0  #: degrees, of the standard basic rack
    addendum: float = 1.0  #: addendum coefficient: addendum = addendum * module
    #: The mesh stiffness as the rectangular wave of its one and two tooth
    #: pairs in contact, from the geometry by ISO 6336-1 (:meth:`iso_stiffness`),
    #: in place of c1 (TOML: [stiffness] shape = "rectangular").
    rectangular_stiffness: bool = False
    stiffness_phase: float = 0.0  #: rad, where the two-pair part begins (rectangular)
    #: The mesh stiffness as a one-period table of (phase in rad, stiffness in
    #: N/m), taken relative to its mean (TOML: [stiffness] phases, values).
    stiffness_table: tuple[tuple[float, float], ...] = ()
    #: The mesh stiffness's harmonics j = 1, 2, ... as (c_j in N/m, phase in rad):
    #: k = c0 + sum_j c_j cos(j omega t + phase_j), in place of c1 (TOML: [stiffness]).
    stiffness_harmonics: tuple[tuple[float, float], ...] = ()
    #: The transmission error's harmonics as (e_j in m, phase in rad), in place
    #: of e1 (TOML: [transmission_error]).
    error_harmonics: tuple[tuple[float, float], ...] = ()

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.name in ("stiffness_harmonics", "error_harmonics"):
                object.__setattr__(self, f.name, harmonic_list(f.name, value) if value else ())
            elif f.name == "stiffness_table":
                # checked as the Stiffness it becomes (whose samples may drop a closing one)
                samples = tuple(map(tuple, np.asarray(value, dtype=float).tolist())) if len(value) else ()
                if samples:
                    Stiffness(kind="table", samples=samples)
                object.__setattr__(self, f.name, samples)
            elif f.name == "rectangular_stiffness":
                if not isinstance(value, bool):
                    raise InputError(f"rectangular_stiffness must be true or false, got {value!r}")
            elif f.name == "stiffness_phase":
                _validate.real(f.name, value)
            elif f.name == "pressure_angle":
                if not 0.0 < _validate.real(f.name, value) < 45.0:
                    raise InputError(f"pressure_angle must be in (0, 45) degrees, got {value}")
            elif f.name in ("z1", "z2"):
                _validate.count(f.name, value, minimum=1, maximum=10**6)
            elif f.name == "mu":
                _validate.real(f.name, value, minimum=0.0)
            elif f.name in ("c1", "e1"):
                _validate.real(f.name, value)
            else:
                _validate.real(f.name, value, minimum=0.0, strict=True)
        # A gear whose derived quantities overflow (module = 1e300) is refused
        # here, not by an OverflowError in whatever uses it first.
        try:
            derived = [self.R1, self.R2, self.m_red, self.omega0, self.L_Z, self.M_N, self.delta]
            p = self.dimensionless()
            derived += [p.h, p.alpha, p.f_av, p.f_e, p.omega]
        except (OverflowError, ZeroDivisionError, InputError) as exc:
            raise InputError(f"this gear's derived quantities are out of range: {exc}") from None
        if not all(math.isfinite(v) for v in derived):
            raise InputError("this gear's derived quantities are not finite (a value far out of range?)")

    @classmethod
    def paper(cls) -> GearPair:
        """The hoist gear of the paper (Table 2, 7.5 kW motor at 1450 rpm)."""
        return cls()

    @classmethod
    def from_toml(cls, path: str | Path) -> GearPair:
        """Read a gear from a TOML file whose keys are this class's fields.

        Missing keys keep the paper's values; unknown keys, unknown tables
        and files of more than 1 MB are an error.  The keys may stand in a
        ``[gear]`` table or at the top level.
        """
        path = Path(path)
        try:
            size = path.stat().st_size
            if size > _GEAR_FILE_BYTES:
                raise InputError(
                    f"gear file {path} has {size:,} bytes: a gear description has a few hundred "
                    f"(at most {_GEAR_FILE_BYTES:,} are read)"
                )
            text = path.read_bytes().decode("utf-8")
        except OSError as exc:
            raise InputError(f"cannot read gear file {path}: {exc.strerror}") from None
        except UnicodeDecodeError as exc:
            raise InputError(
                f"gear file {path} is not UTF-8 text (byte {exc.start}): not a TOML file"
            ) from None
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise InputError(f"gear file {path} is not valid TOML: {exc}") from None
        except RecursionError:
            raise InputError(f"gear file {path} nests its arrays or tables too deeply") from None
        profiles = _profile_tables(data, path)
        if "gear" in data:
            table = data["gear"]
            if not isinstance(table, dict):
                raise InputError(f"'gear' in {path} must be a table ([gear]), got {type(table).__name__}")
            others = sorted(set(data) - {"gear"})
            if others:
                raise InputError(f"unknown table(s) or key(s) beside [gear] in {path}: {', '.join(others)}")
        else:
            table = data
        known = {f.name for f in dataclasses.fields(cls)} - _PROFILE_FIELDS
        unknown = set(table) - known
        if unknown:
            raise InputError(f"unknown key(s) in {path}: {', '.join(sorted(unknown))}")
        try:
            return cls(**table, **profiles)
        except InputError as exc:
            raise InputError(f"gear file {path}: {exc}") from None

    @property
    def R1(self) -> float:
        """Pitch radius of wheel 1, m."""
        return self.module * self.z1 / 2.0

    @property
    def R2(self) -> float:
        """Pitch radius of wheel 2, m."""
        return self.module * self.z2 / 2.0

    @property
    def m_red(self) -> float:
        """Reduced mass J1 J2 / (J2 R1^2 + J1 R2^2), kg."""
        return self.J1 * self.J2 / (self.J2 * self.R1**2 + self.J1 * self.R2**2)

    @property
    def omega0(self) -> float:
        """Natural frequency sqrt(c0 / m_red), rad/s (tau = omega0 t)."""
        return math.sqrt(self.c0 / self.m_red)

    @property
    def L_Z(self) -> float:
        """Half the backlash, m."""
        return self.backlash_factor * self.module / 2.0

    @property
    def omega_S(self) -> float:
        """Motor angular speed, rad/s."""
        return 2.0 * math.pi * self.speed_rpm / 60.0

    @property
    def M_N(self) -> float:
        """Drive torque P / omega_S, N m."""
        return self.power / self.omega_S

    @property
    def delta(self) -> float:
        """(R1/J1 + R2 mu/J2) M_N, m/s^2."""
        return (self.R1 / self.J1 + self.R2 * self.mu / self.J2) * self.M_N

    @property
    def omega_operating(self) -> float:
        """Dimensionless mesh frequency z1 omega_S / omega0 at the rated motor speed."""
        return self.z1 * self.omega_S / self.omega0

    def at(self, speed_rpm: float, torque: float) -> GearPair:
        """The same gear run at motor speed ``speed_rpm`` (1/min) transmitting
        the drive torque ``torque`` (N m): the power is set to torque x speed,
        so :attr:`M_N` is ``torque``, and :attr:`omega_operating` follows the speed."""
        speed = _validate.real("speed_rpm", speed_rpm, minimum=0.0, strict=True)
        torque = _validate.real("torque", torque, minimum=0.0, strict=True)
        return dataclasses.replace(self, speed_rpm=speed, power=torque * 2.0 * math.pi * speed / 60.0)

    def dimensionless(self, omega: float = PAPER_OMEGA) -> ModelParams:
        """The dimensionless parameters of eq. (5).

        ``omega`` is the paper's control parameter and defaults to its study
        value 1.05; :attr:`omega_operating` is the rated-speed value.
        """
        stiffness = error = None
        if sum(map(bool, (self.stiffness_harmonics, self.rectangular_stiffness, self.stiffness_table))) > 1:
            raise InputError("a gear's stiffness is one of harmonics, rectangular or a table")
        if self.stiffness_harmonics:
            stiffness = Stiffness.harmonics([(c / self.c0, phi) for c, phi in self.stiffness_harmonics])
        if self.rectangular_stiffness:
            stiffness = self.iso_stiffness()
        if self.stiffness_table:
            stiffness = Stiffness(kind="table", samples=self.stiffness_table)
        if self.error_harmonics:
            error = TransmissionError.harmonics([(e / self.L_Z, phi) for e, phi in self.error_harmonics])
        return ModelParams(
            h=self.b / (2.0 * math.sqrt(self.m_red * self.c0)),
            alpha=0.0 if stiffness else self.c1 / self.c0,
            f_av=self.m_red * self.delta / (self.L_Z * self.c0),
            f_e=0.0 if error else self.e1 / self.L_Z,
            omega=omega,
            stiffness=stiffness,
            error=error,
        )

    @property
    def contact_ratio(self) -> float:
        """The transverse contact ratio epsilon_alpha of the pair at the
        standard centre distance (no profile shift): the length of the path
        of contact over the base pitch."""
        alpha = math.radians(self.pressure_angle)
        r1, r2 = self.R1, self.R2
        ra1, ra2 = r1 + self.addendum * self.module, r2 + self.addendum * self.module
        rb1, rb2 = r1 * math.cos(alpha), r2 * math.cos(alpha)
        path = math.sqrt(ra1**2 - rb1**2) + math.sqrt(ra2**2 - rb2**2) - (r1 + r2) * math.sin(alpha)
        return path / (math.pi * self.module * math.cos(alpha))

    @property
    def single_pair_stiffness(self) -> float:
        """c', a single tooth pair's stiffness per unit face width, N/m^2, by
        ISO 6336-1 (method B: solid spur gears of steel, no profile shift,
        c' = C_M / q' with C_M = 0.8 and q' in mm um / N)."""
        q = 0.04723 + 0.15551 / self.z1 + 0.25791 / self.z2
        return 0.8 / q * 1e9

    @property
    def mesh_stiffness_iso(self) -> float:
        """c_gamma_alpha, the mean mesh stiffness per unit face width, N/m^2,
        by ISO 6336-1: c' (0.75 epsilon_alpha + 0.25)."""
        return self.single_pair_stiffness * (0.75 * self.contact_ratio + 0.25)

    def iso_stiffness(self) -> Stiffness:
        """The rectangular mesh stiffness of this gear: one pair c' where one
        pair is in contact, and where two are, the stiffness that makes the
        mean ISO 6336-1's c_gamma_alpha; relative to the mean (c0 stays the
        gear's mean stiffness)."""
        eps = self.contact_ratio
        if not 1.0 < eps < 2.0:
            msg = f"a rectangular stiffness needs a contact ratio in (1, 2), this gear has {eps:.4g}"
            raise InputError(msg)
        ratio = (self.mesh_stiffness_iso / self.single_pair_stiffness - (2.0 - eps)) / (eps - 1.0)
        return Stiffness.rectangular(eps, ratio, self.stiffness_phase)

    def to_dict(self) -> dict[str, Any]:
        """The fields as a plain dict (the profiles only when set)."""
        d = dataclasses.asdict(self)
        for name in ("stiffness_harmonics", "error_harmonics", "stiffness_table"):
            if d[name]:
                d[name] = [list(h) for h in d[name]]
            else:
                del d[name]
        if not self.rectangular_stiffness:
            del d["rectangular_stiffness"], d["stiffness_phase"]
        return d


#: The GearPair fields that the gear file's [stiffness] and [transmission_error] tables fill.
_PROFILE_FIELDS = {
    "stiffness_harmonics",
    "error_harmonics",
    "rectangular_stiffness",
    "stiffness_phase",
    "stiffness_table",
}


def _profile_tables(data: dict[str, Any], path: Path) -> dict[str, Any]:
    """The GearPair fields of a gear file's [stiffness] table (harmonics =
    [[c_j N/m, phase], ...], or shape = "rectangular" with an optional phase)
    and [transmission_error] table (harmonics = [[e_j m, phase], ...]),
    removed from ``data``."""
    out: dict[str, Any] = {}
    te = data.pop("transmission_error", None)
    if te is not None:
        if not isinstance(te, dict) or set(te) != {"harmonics"}:
            raise InputError(f"[transmission_error] in {path} holds one key, harmonics = [[e_j, phase], ...]")
        out["error_harmonics"] = te["harmonics"]
    st = data.pop("stiffness", None)
    if st is None:
        return out
    if isinstance(st, dict) and set(st) == {"harmonics"}:
        out["stiffness_harmonics"] = st["harmonics"]
    elif isinstance(st, dict) and st.get("shape") == "rectangular" and set(st) <= {"shape", "phase"}:
        out["rectangular_stiffness"] = True
        out["stiffness_phase"] = st.get("phase", 0.0)
    elif isinstance(st, dict) and set(st) == {"phases", "values"}:
        ph, vals = st["phases"], st["values"]
        if not isinstance(ph, list) or not isinstance(vals, list) or len(ph) != len(vals):
            raise InputError(f"[stiffness] in {path}: phases and values are two lists of one length")
        out["stiffness_table"] = list(zip(ph, vals, strict=True))
    else:
        raise InputError(
            f'[stiffness] in {path} holds harmonics = [[c_j, phase], ...], or shape = "rectangular" '
            f"(ISO 6336-1 from the geometry) with an optional phase, or a table phases = [...], "
            f"values = [...]; got {st!r}"
        )
    return out


#: Units of a GearPair's fields and derived quantities (for printing; "" is dimensionless).
UNITS = {
    "module": "m",
    "z1": "",
    "z2": "",
    "J1": "kg m^2",
    "J2": "kg m^2",
    "b": "N s/m",
    "c0": "N/m",
    "c1": "N/m",
    "e1": "m",
    "power": "W",
    "speed_rpm": "1/min",
    "mu": "",
    "backlash_factor": "",
    "pressure_angle": "deg",
    "stiffness_phase": "rad",
    "stiffness_harmonics": "(N/m, rad)",
    "error_harmonics": "(m, rad)",
    "R1": "m",
    "R2": "m",
    "m_red": "kg",
    "omega0": "rad/s",
    "L_Z": "m",
    "M_N": "N m",
    "delta": "m/s^2",
    "omega_operating": "",
}

MODELS = ("deadzone", "cubic", "modcubic", "log", "linear")
_COEFFICIENTS = {
    "deadzone": (),
    "cubic": ("a1", "a2"),
    "modcubic": ("a1", "a2", "a3"),
    "log": ("a1",),
    "linear": (),
}


@dataclass(frozen=True)
class Backlash:
    """A backlash characteristic f(x); call it on an array to evaluate it.

    Examples
    --------
    >>> import numpy as np
    >>> Backlash.deadzone()(np.array([-2.0, 0.5, 3.0])).tolist()
    [-1.0, 0.0, 2.0]
    >>> Backlash.log(60.0).name
    'log(a1=60)'
    """

    model: str
    a1: float = 0.0
    a2: float = 0.0
    a3: float = 0.0
    coefficients: tuple[str, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.model not in MODELS:
            raise InputError(f"model must be one of {', '.join(MODELS)}, got {self.model!r}")
        object.__setattr__(self, "coefficients", _COEFFICIENTS[self.model])
        for name in ("a1", "a2", "a3"):
            object.__setattr__(self, name, _validate.real(name, getattr(self, name)))
        if self.model == "log":
            _validate.within("a1 of the log model", self.a1)

    @classmethod
    def deadzone(cls) -> Backlash:
        """The discontinuous dead zone, eq. (6): integrated exactly."""
        return cls("deadzone")

    @classmethod
    def cubic(cls, a1: float = -0.1667, a2: float = 0.1667) -> Backlash:
        """The cubic polynomial a1 x + a2 x^3, eq. (8)."""
        return cls("cubic", a1, a2)

    @classmethod
    def modcubic(cls, a1: float = 0.0283, a2: float = 1.1569, a3: float = 0.146) -> Backlash:
        """The modified cubic a1 (|a2 x - 1| - |a2 x + 1|) + a3 x^3, eq. (9)."""
        return cls("modcubic", a1, a2, a3)

    @classmethod
    def log(cls, a1: float = 60.0) -> Backlash:
        """The logarithmic (softplus) approximation, eq. (10)."""
        return cls("log", a1)

    @classmethod
    def linear(cls) -> Backlash:
        """f(x) = x: no backlash, for analytic checks."""
        return cls("linear")

    @classmethod
    def from_name(
        cls, model: str, a1: float | None = None, a2: float | None = None, a3: float | None = None
    ) -> Backlash:
        """Build a model by name; coefficients left as None take Table 1's values."""
        factories = {
            "deadzone": cls.deadzone,
            "cubic": cls.cubic,
            "modcubic": cls.modcubic,
            "log": cls.log,
            "linear": cls.linear,
        }
        if model not in factories:
            raise InputError(f"model must be one of {', '.join(MODELS)}, got {model!r}")
        given = {k: v for k, v in (("a1", a1), ("a2", a2), ("a3", a3)) if v is not None}
        extra = set(given) - set(_COEFFICIENTS[model])
        if extra:
            raise InputError(f"the {model} model takes no coefficient {', '.join(sorted(extra))}")
        return factories[model](**given)

    @property
    def name(self) -> str:
        """A short label such as ``log(a1=685)``."""
        if not self.coefficients:
            return self.model
        args = ", ".join(f"{c}={getattr(self, c):g}" for c in self.coefficients)
        return f"{self.model}({args})"

    @property
    def slug(self) -> str:
        """The name made safe for file names, e.g. ``log_a1_685`` (signs kept)."""
        return re.sub(r"[^A-Za-z0-9.\-]+", "_", self.name).strip("_")

    def __call__(self, x: np.ndarray | float) -> np.ndarray:
        """f(x), evaluated by the C core."""
        from gearsun import _core

        return _core.backlash_eval(self, x)[0]

    def derivative(self, x: np.ndarray | float) -> np.ndarray:
        """f'(x), evaluated by the C core."""
        from gearsun import _core

        return _core.backlash_eval(self, x)[1]

    def to_dict(self) -> dict[str, Any]:
        """Model name and its coefficients."""
        return {"model": self.model, **{c: getattr(self, c) for c in self.coefficients}}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Backlash:
        """Inverse of :meth:`to_dict`."""
        return cls(data["model"], *(float(data.get(c, 0.0)) for c in ("a1", "a2", "a3")))


#: What a sweep, a map or a continuation can vary: the five parameters of
#: eq. (5), the backlash's first coefficient, and two of a stiffness profile:
#: a rectangular wave's contact ratio and the scale of any profile's
#: variation about its mean (:attr:`Stiffness.scale`, 1 as given).
PARAMETERS = ("omega", "f_e", "f_av", "h", "alpha", "a1", "contact_ratio", "stiffness_scale")
#: The parameters that reshape the stiffness profile (rebuilt point by point).
PROFILE_PARAMETERS = ("contact_ratio", "stiffness_scale")


def _profile(base: ModelParams, name: str) -> Stiffness:
    s = base.stiffness
    if name == "contact_ratio" and (s is None or s.kind != "rectangular"):
        raise InputError(
            "contact_ratio is a parameter of a rectangular stiffness: "
            "base=ModelParams.paper().replace(stiffness=Stiffness.rectangular(...)) (or the gear file's "
            '[stiffness] shape = "rectangular")'
        )
    if s is None:
        raise InputError(
            "stiffness_scale scales a stiffness profile (base=ModelParams.paper().replace(stiffness=...), "
            "or the gear file's [stiffness]); the paper's harmonic stiffness's amplitude is alpha"
        )
    return s


def _check_parameter(name: str, backlash: Backlash) -> None:
    if name not in PARAMETERS:
        raise InputError(f"parameter must be one of {', '.join(PARAMETERS)}, got {name!r}")
    if name == "a1" and "a1" not in backlash.coefficients:
        raise InputError(f"the {backlash.model} model has no coefficient a1 to vary")


def model_at(base: ModelParams, backlash: Backlash, name: str, value: float) -> tuple[ModelParams, Backlash]:
    """``base`` and ``backlash`` with the parameter ``name`` (one of
    :data:`PARAMETERS`) set to ``value``, validated."""
    _check_parameter(name, backlash)
    if name == "a1":
        return base, dataclasses.replace(backlash, a1=float(value))
    if name == "contact_ratio":
        return base.replace(
            stiffness=dataclasses.replace(_profile(base, name), contact_ratio=value)
        ), backlash
    if name == "stiffness_scale":
        return base.replace(stiffness=dataclasses.replace(_profile(base, name), scale=value)), backlash
    return base.replace(**{name: float(value)}), backlash


def check_values(base: ModelParams, backlash: Backlash, name: str, values: np.ndarray) -> None:
    """Raise InputError, naming the value, unless every value of ``values``
    gives a valid model as parameter ``name``: checked before a sweep starts,
    so that workers never see a value they would reject."""
    for value in np.unique(values):
        try:
            model_at(base, backlash, name, float(value))
        except InputError as exc:
            raise InputError(f"{name} = {value:g} of the grid: {exc}") from None


def parameter_value(base: ModelParams, backlash: Backlash, name: str) -> float:
    """The current value of the parameter ``name``."""
    _check_parameter(name, backlash)
    if name == "contact_ratio":
        return _profile(base, name).contact_ratio
    if name == "stiffness_scale":
        return _profile(base, name).scale
    return float(backlash.a1 if name == "a1" else getattr(base, name))


def map_axes(axes: Any, backlash: Backlash) -> tuple[str, str]:
    """The (columns, rows) parameters of a map: two different names of
    :data:`PARAMETERS` that the model has."""
    try:
        x_name, y_name = axes
    except (TypeError, ValueError):
        raise InputError(f"axes must be two parameter names, got {axes!r}") from None
    if x_name == y_name:
        raise InputError(f"the two axes must differ, got {x_name!r} twice")
    for name in (x_name, y_name):
        _check_parameter(name, backlash)
    return x_name, y_name
