"""Periodic orbits by shooting: Newton on P^k(z) - z = 0, where P is the
stroboscopic map over one forcing period and its Jacobian (the monodromy
matrix) comes from the tangent columns the C core integrates with the state
(for the dead zone through its closed forms and contact basis)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from gearsun import _core, _validate
from gearsun.errors import GearsunError, InputError, SolverError
from gearsun.params import Backlash, ModelParams, model_at, parameter_value
from gearsun.results import short_repr


class ConvergenceError(GearsunError, RuntimeError):
    """Newton's iteration for a periodic orbit did not converge; the message
    says after how many iterations and with what residual."""


class StroboscopicMap:
    """P^k and its Jacobian as functions of the state and of one parameter,
    on one reused C handle (a new one only when the backlash changes)."""

    def __init__(
        self,
        base: ModelParams,
        backlash: Backlash,
        parameter: str,
        period: int,
        options: _core.SolverOptions,
    ) -> None:
        parameter_value(base, backlash, parameter)  # validates the name
        self.base, self.backlash, self.parameter = base, backlash, parameter
        self.period = _validate.count("period", period, minimum=1, maximum=1024)
        self.options = options
        self._handle: _core.Solver | None = None
        self._key: tuple[Backlash, ModelParams] | None = None
        self.evaluations = 0

    def _solver(self, value: float) -> _core.Solver:
        params, backlash = model_at(self.base, self.backlash, self.parameter, value)
        if self._handle is None or self._key is None or self._key[0] != backlash:
            self.close()
            self._handle = _core.Solver(params, backlash, self.options)
        elif self._key[1] != params:
            self._handle.set_params(params)
        self._key = (backlash, params)
        return self._handle

    def __call__(
        self, z: np.ndarray, value: float, periods: int | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """P^k(z) and its Jacobian at the parameter ``value``."""
        self.evaluations += 1
        end, jac, _ = self._solver(value).flow(float(z[0]), float(z[1]), periods or self.period)
        if not (np.all(np.isfinite(end)) and np.all(np.isfinite(jac))):
            raise SolverError(f"the orbit left the representable range at {self.parameter} = {value:.10g}")
        return end, jac

    def parameter_derivative(self, z: np.ndarray, value: float) -> np.ndarray:
        """d P^k / d parameter by central differences (the parameter does not
        enter the tangent integration); the step is scaled to the value."""
        d = 1e-6 * max(1.0, abs(value))
        lo, hi = value - d, value + d
        # one-sided at the end of the parameter's range (h = 0, the smallest
        # omega or log a1): never a value the user did not ask for and the
        # model refuses
        if not self._valid(lo):
            lo = value
        elif not self._valid(hi):
            hi = value
        p_hi, _ = self(z, hi)
        p_lo, _ = self(z, lo)
        return (p_hi - p_lo) / (hi - lo)

    def _valid(self, value: float) -> bool:
        try:
            model_at(self.base, self.backlash, self.parameter, value)
        except InputError:
            return False
        return True

    def record(self, z: np.ndarray, value: float, samples_per_period: int = 128) -> dict[str, Any]:
        """One pass over the orbit from z: samples, extrema and kinks (as
        :meth:`gearsun._core.Solver.simulate` returns them)."""
        return self._solver(value).simulate(
            x0=float(z[0]),
            v0=float(z[1]),
            transient=0,
            periods=self.period,
            samples_per_period=samples_per_period,
            poincare_phase=0.0,
            extrema=True,
            kinks=True,
        )

    def close(self) -> None:
        """Free the C handle."""
        if self._handle is not None:
            self._handle.close()
            self._handle = None
            self._key = None

    def __enter__(self) -> StroboscopicMap:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def multipliers(monodromy: np.ndarray) -> np.ndarray:
    """Floquet multipliers, largest modulus first (complex)."""
    mu = np.linalg.eigvals(np.asarray(monodromy, dtype=float)).astype(complex)
    return mu[np.argsort(-np.abs(mu), kind="stable")]


@dataclass(frozen=True)
class Orbit:
    """A kT-periodic orbit: its stroboscopic point at t = 0 (mod kT), the
    parameter value, the monodromy matrix over kT and its multipliers."""

    __repr__ = short_repr

    state: np.ndarray
    period: int
    parameter: str
    value: float
    monodromy: np.ndarray
    residual: float
    iterations: int
    base: ModelParams
    backlash: Backlash
    settings: dict[str, Any] = field(default_factory=dict)

    @property
    def multipliers(self) -> np.ndarray:
        """Floquet multipliers of the k-period map, largest modulus first."""
        return multipliers(self.monodromy)

    @property
    def stable(self) -> bool:
        """Every multiplier inside the unit circle."""
        return bool(np.abs(self.multipliers).max() < 1.0)

    @property
    def params(self) -> ModelParams:
        """The model parameters of the orbit."""
        return model_at(self.base, self.backlash, self.parameter, self.value)[0]

    @property
    def model(self) -> Backlash:
        """The backlash model of the orbit (with the continued a1)."""
        return model_at(self.base, self.backlash, self.parameter, self.value)[1]

    def to_dict(self) -> dict[str, Any]:
        """Plain data (for JSON)."""
        mu = self.multipliers
        return {
            "state": self.state.tolist(),
            "period": self.period,
            "parameter": self.parameter,
            "value": self.value,
            "multipliers": [[float(m.real), float(m.imag)] for m in mu],
            "stable": self.stable,
            "residual": self.residual,
            "iterations": self.iterations,
            "backlash": self.model.to_dict(),
            "params": self.params.to_dict(),
        }


def newton(
    fmap: StroboscopicMap,
    z: np.ndarray,
    value: float,
    tol: float = 1e-10,
    max_iter: int = 30,
) -> tuple[np.ndarray, np.ndarray, float, int]:
    """Newton on P^k(z) - z at a fixed parameter, with step halving when the
    residual would grow; returns (z, monodromy, residual, iterations)."""
    z = np.asarray(z, dtype=float).copy()
    pz, m = fmap(z, value)
    g = pz - z
    r = float(np.linalg.norm(g))
    for it in range(1, max_iter + 1):
        # least squares: M - I is singular where a start lies in a free flight
        # that never reaches a kink (x may shift freely there)
        dz = np.linalg.lstsq(m - np.eye(2), -g, rcond=None)[0]
        lam = 1.0
        while True:
            cand = z + lam * dz
            try:
                pc, mc = fmap(cand, value)
            except SolverError:
                pc = None
            if pc is not None:
                gc = pc - cand
                rc = float(np.linalg.norm(gc))
                if rc < r or rc < tol:
                    break
            lam *= 0.5
            if lam < 1e-4:
                raise ConvergenceError(
                    f"Newton stalled at {fmap.parameter} = {value:.10g} after {it} iterations "
                    f"(residual {r:.3g})"
                )
        z, m, g, r = cand, mc, gc, rc
        if r < tol * max(1.0, float(np.abs(z).max())) and float(np.linalg.norm(lam * dz)) < 1e3 * tol:
            return z, m, r, it
    raise ConvergenceError(
        f"Newton did not converge at {fmap.parameter} = {value:.10g} in {max_iter} iterations "
        f"(residual {r:.3g})"
    )


def augmented_newton(
    jacobian: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]],
    u_pred: np.ndarray,
    direction: np.ndarray,
    step_small: Callable[[np.ndarray, np.ndarray], bool],
    converged: Callable[[np.ndarray, np.ndarray], bool],
    guard: Callable[[np.ndarray], None] | None = None,
    iterations: int = 8,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """The corrector of a pseudo-arclength continuation: Newton on
    [F(u); direction . (u - u_pred)] = 0 from u_pred.

    ``jacobian(u)`` gives (F, M, dF/du); the iteration stops when
    ``step_small(du, u)`` and then, re-evaluated at the new u,
    ``converged(F, u)``; ``guard(u)`` may raise ConvergenceError before each
    evaluation (a parameter out of its range). Returns (u, M, dF, iterations)."""
    u = u_pred.copy()
    for it in range(1, iterations + 1):
        if guard is not None:
            guard(u)
        f, m, jac = jacobian(u)
        a = np.vstack([jac, direction])
        rhs = -np.concatenate([f, [direction @ (u - u_pred)]])
        try:
            du = np.linalg.solve(a, rhs)
        except np.linalg.LinAlgError as exc:
            raise ConvergenceError("singular corrector matrix") from exc
        u = u + du
        if step_small(du, u):
            f, m, jac = jacobian(u)
            if converged(f, u):
                return u, m, jac, it
    raise ConvergenceError("the corrector did not converge")


def check_newton(tol: float, max_iter: int = 30, transient: int = 0) -> tuple[float, int, int]:
    """Newton's tolerance (1e-14 to 1e-4: looser accepts points that are not
    orbits), its iteration limit and the transient, validated."""
    tol = _validate.real("tol", tol)
    if not 1e-14 <= tol <= 1e-4:
        raise InputError(f"tol must be in [1e-14, 1e-4], got {tol:g}")
    max_iter = _validate.count("max_iter", max_iter, minimum=1, maximum=1000)
    transient = _validate.count("transient", transient, minimum=0, maximum=10**7)
    return tol, max_iter, transient


def check_model(params: Any, backlash: Any) -> None:
    """InputError unless ``params`` is a ModelParams and ``backlash`` a Backlash."""
    if not isinstance(params, ModelParams):
        raise InputError(f"params must be a gearsun.ModelParams, got {type(params).__name__}")
    if not isinstance(backlash, Backlash):
        raise InputError(f"backlash must be a gearsun.Backlash (e.g. Backlash.log(685)), got {backlash!r}")


def state_guess(guess: Any) -> np.ndarray:
    """A start (x, v) for Newton, checked: two finite numbers."""
    try:
        z0 = np.asarray(guess, dtype=float)
    except (TypeError, ValueError):
        z0 = np.empty(0)
    if z0.shape != (2,) or not np.all(np.isfinite(z0)):
        raise InputError(f"guess must be a finite (x, v) pair, got {guess!r}")
    return z0


def least_period(fmap: StroboscopicMap, z: np.ndarray, value: float, tol: float) -> int:
    """The least d dividing the map's k with P^d(z) = z (to Newton's
    tolerance, scaled up by the iterates' error): a 2T search that lands on
    a T-periodic orbit has found a T-periodic orbit."""
    k = fmap.period
    scale = max(1.0, float(np.abs(z).max()))
    for d in range(1, k):
        if k % d == 0:
            back = fmap(z, value, periods=d)[0]
            if float(np.linalg.norm(back - z)) < 1e3 * tol * scale:
                return d
    return k


def find_orbit(
    fmap: StroboscopicMap,
    value: float,
    guess: np.ndarray | None,
    transient: int,
    tol: float,
    max_iter: int = 30,
) -> tuple[np.ndarray, np.ndarray, float, int]:
    """A periodic orbit of ``fmap`` at the parameter ``value``: Newton from
    ``guess``, or (None) from the state reached after ``transient`` periods
    from rest.  An orbit whose least period divides the map's k is refined
    at that period, and ``fmap.period`` set to it.  Returns (z, monodromy,
    residual, iterations)."""
    if guess is None:
        guess = fmap(np.zeros(2), value, periods=transient)[0] if transient else np.zeros(2)
    z, m, r, it = newton(fmap, guess, value, tol, max_iter)
    least = least_period(fmap, z, value, tol)
    if least < fmap.period:
        fmap.period = least
        z, m, r, more = newton(fmap, z, value, tol, max_iter)
        it += more
    return z, m, r, it


def solver_options(rtol: float, atol: float, *, continued: Backlash | None = None) -> _core.SolverOptions:
    """The integrator settings of the shooting (tight: Newton converges to
    what the flow resolves).

    ``continued``: the model of a continuation, whose flows change the
    parameter at nearly every call (its corrector's iterates and parameter
    differences). The log model's closed forms at a1 >= 500 stand on the
    contact basis, which is built once per parameter point at a hundredth of
    the tolerance, most of such a flow's cost: a continuation integrates
    the log model throughout instead, 3.3x faster over a branch at a1 = 685
    and 6980, the special points the same to 1e-10 (benchmarks/RESULTS.md).
    The dead zone keeps its basis: its contact phases integrated at the
    flow's tolerance are 1.2x faster, but that tolerance's noise in the
    orbit's gap to the kink found one period-doubling-grazing corner twice."""
    basis = continued is None or continued.model != "log"
    return _core.SolverOptions(rtol=rtol, atol=atol, contact_basis=basis)


def periodic_orbit(
    params: ModelParams | None = None,
    backlash: Backlash | None = None,
    guess: Any = None,
    period: int = 1,
    tol: float = 1e-10,
    max_iter: int = 30,
    rtol: float = 1e-10,
    atol: float = 1e-12,
    transient: int = 300,
) -> Orbit:
    """A kT-periodic orbit by shooting from ``guess``.

    Parameters
    ----------
    params, backlash:
        The model (default: the paper's gear, the dead zone).
    guess:
        The stroboscopic point (x, v) at t = 0 to start Newton from; None for
        the point reached after ``transient`` periods from rest (the attractor
        there, when it is kT-periodic).
    period:
        k, the orbit's period in forcing periods; an orbit found whose least
        period is a divisor of k is returned with that period (and
        ``settings["period_asked"]`` = k).
    tol:
        Newton's tolerance on |P^k(z) - z|.

    Raises
    ------
    ConvergenceError
        When Newton does not converge (the message gives the residual).

    Examples
    --------
    >>> from gearsun import ModelParams, Backlash
    >>> o = periodic_orbit(ModelParams.paper().replace(omega=0.5), Backlash.deadzone())
    >>> o.stable
    True
    """
    params = params if params is not None else ModelParams.paper()
    backlash = backlash if backlash is not None else Backlash.deadzone()
    check_model(params, backlash)
    tol, max_iter, transient = check_newton(tol, max_iter, transient)
    options = solver_options(rtol, atol)
    z0 = state_guess(guess) if guess is not None else None
    asked = period
    with StroboscopicMap(params, backlash, "omega", period, options) as fmap:
        z, m, r, it = find_orbit(fmap, params.omega, z0, transient, tol, max_iter)
        period = fmap.period
    settings = {"tol": tol, "rtol": rtol, "atol": atol, "period_asked": asked}
    return Orbit(z, period, "omega", params.omega, m, r, it, params, backlash, settings)


def orbit_period(
    z: np.ndarray, fmap: StroboscopicMap, value: float, max_period: int = 16, tol: float = 1e-7
) -> int:
    """The least k <= max_period with |P^k(z) - z| < tol (0 if none)."""
    point = np.asarray(z, dtype=float)
    for k in range(1, max_period + 1):
        point = fmap(point, value, periods=1)[0]
        if float(np.linalg.norm(point - z)) < tol * max(1.0, float(np.abs(z).max())):
            return k
    return 0
