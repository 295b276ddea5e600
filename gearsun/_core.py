"""The one module that touches the cffi binding of libgearsun.

Everything else in gearsun calls the functions here; C statuses become
:class:`InputError` / :class:`SolverError`, numpy arrays become C buffers.
cffi releases the GIL for the duration of each C call, so threads run in
parallel.
"""

from __future__ import annotations

import threading
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from gearsun import _validate
from gearsun._gearsun_cffi import ffi, lib
from gearsun.errors import InputError, SolverError

if TYPE_CHECKING:  # the model classes call into this module, not the other way round
    from gearsun.params import Backlash, ModelParams

MODEL_CODES = {
    "deadzone": lib.GS_MODEL_DEADZONE,
    "cubic": lib.GS_MODEL_CUBIC,
    "modcubic": lib.GS_MODEL_MODCUBIC,
    "log": lib.GS_MODEL_LOG,
    "linear": lib.GS_MODEL_LINEAR,
}
METHOD_CODES = {
    "auto": lib.GS_METHOD_AUTO,
    "adams": lib.GS_METHOD_ADAMS,
    "bdf": lib.GS_METHOD_BDF,
    "erk": lib.GS_METHOD_ERK,
    "verner": lib.GS_METHOD_VERNER,
}

METHOD_NAMES = {code: name for name, code in METHOD_CODES.items()}


def resolved_method(
    method: str, backlash: Backlash, free_flight: bool = True, contact_basis: bool = True
) -> str:
    """The integrator of ``backlash``'s Lyapunov exponents that ``method``
    names, as the C library resolves ``"auto"`` (asked of a handle, see
    :attr:`Solver.exponent_method`): Adams for the dead zone;
    Dormand-Prince ``"erk"`` where the integration runs band by band (the
    log model at a1 >= 500 with ``free_flight`` and ``contact_basis``);
    Verner's ``"verner"`` for the other smooth models, the modified cubic
    with its kinks included.  Every other computation of an ``"auto"`` solver
    (trajectories, extrema, flows) runs Adams for the dead zone and
    Dormand-Prince for the smooth models (:attr:`Solver.method`)."""
    from gearsun.params import ModelParams  # the model classes import this module

    options = SolverOptions(method=method, free_flight=free_flight, contact_basis=contact_basis)
    with Solver(ModelParams.paper(), backlash, options) as s:
        return s.exponent_method


LYAP_CODES = {"benettin": lib.GS_LYAP_BENETTIN, "tangent": lib.GS_LYAP_TANGENT}

#: Status codes (for the per-point status arrays of sweeps).
OK = lib.GS_OK
ERR_SOLVER = lib.GS_ERR_SOLVER
ERR_DIVERGED = lib.GS_ERR_DIVERGED


def version() -> str:
    """Version of libgearsun."""
    return ffi.string(lib.gs_version()).decode()


def sundials_version_major() -> int:
    """Major version of the SUNDIALS the library was built against."""
    return int(lib.gs_sundials_version_major())


def status_message(status: int) -> str:
    """The C library's message for a status code."""
    return ffi.string(lib.gs_status_message(status)).decode()


def flag_name(flag: int) -> str:
    """The name of a CVODE return flag."""
    return ffi.string(lib.gs_cvode_flag_name(flag)).decode()


#: The dead zone's regions evaluated rather than integrated, by name (the
#: CLI's ``--dead-zone``): ``basis`` (default) evaluates both the flight and
#: the contact phases; ``flight`` integrates the contact phases; ``integrate``
#: integrates everything, root-locating every kink.
DEAD_ZONE_MODES = {
    "basis": {"free_flight": True, "contact_basis": True},
    "flight": {"free_flight": True, "contact_basis": False},
    "integrate": {"free_flight": False, "contact_basis": False},
}


@dataclass(frozen=True)
class SolverOptions:
    """Integrator settings shared by every computation.

    ``method`` is ``"auto"`` (the default, which measures fastest:
    ``"adams"`` for the dead zone, ``"erk"`` for the smooth models, and for
    their Lyapunov exponents ``"verner"`` but the zoned log model's; see
    :func:`resolved_method`) or ``"adams"``
    (Adams-Moulton, fixed-point iteration) or ``"bdf"`` (BDF, Newton with a
    dense linear solver) or ``"erk"`` (ARKODE's explicit Dormand-Prince 5(4)
    Runge-Kutta, which restarts at full order after a kink) or ``"verner"``
    (the same with Verner's 7(6) pair, which lands on every output: ARKODE's
    interpolant between its longer steps is far less accurate; extrema and
    kinks are still located on that interpolant).
    ``free_flight``: the dead zone's motion inside the backlash, where f = 0 and
    the equation is linear, is evaluated in closed form.
    ``contact_basis``: the dead zone's contact phases, linear with T-periodic
    coefficients, are evaluated from their fundamental matrix and periodic
    solution over one forcing period, integrated once per parameter point at
    a hundredth of ``rtol`` and interpolated (quintic Hermite); with both on,
    the integrator builds only that basis.  The basis has one node per 0.1
    time units (at least 64 a period), at most 65,536 intervals: 96 bytes an
    interval kept per solver handle (so at most 6.3 MB, and 9.4 MB while it
    is built), 6 kB at the paper's omega = 1.05; periods longer than 6,554
    time units (omega below about 9.6e-4) integrate their contact phases
    instead.  Every other per-point buffer is a few kB.
    With both on, the log model with a1 >= 500 is evaluated so too where
    a1 |x -/+ 1| > 40, where its f and f' equal the dead zone's in double
    precision (so the integrator would solve the dead zone's equations
    there), and integrated only inside the bands |x -/+ 1| <= 40 / a1: a
    trajectory, its tangent vectors, the tangent method's exponents and
    periodic orbits (the paper's two-trajectory exponents stay one
    integrated pair; a continuation integrates it throughout, see
    :func:`gearsun.orbits.shooting.solver_options`). Both off integrate it
    throughout.
    """

    rtol: float = 1e-9
    atol: float = 1e-11
    method: str = "auto"
    max_step: float = 0.0
    max_steps: int = 100000
    free_flight: bool = True
    contact_basis: bool = True

    def __post_init__(self) -> None:
        _validate.within("rtol", _validate.real("rtol", self.rtol))
        _validate.real("atol", self.atol, minimum=0.0, strict=True)
        _validate.real("max_step", self.max_step, minimum=0.0)
        _validate.count("max_steps", self.max_steps, minimum=1, maximum=2**31 - 1)
        if self.method not in METHOD_CODES:
            raise InputError(f"method must be one of {', '.join(METHOD_CODES)}, got {self.method!r}")


def _set_profiles(c: Any, p: ModelParams) -> None:
    """The stiffness and transmission-error profiles of ``p`` into the C struct ``c``."""
    s = p.stiffness
    if s is not None and s.width > 0.0:  # rectangular (with an integral contact ratio: k = 1)
        c.rect, c.rect_high, c.rect_low, c.rect_phase, c.rect_width = 1, s.high, s.low, s.phase, s.width
    for prefix, profile in (("stiffness", p.stiffness), ("error", p.error)):
        terms = () if profile is None else profile.series
        setattr(c, f"n_{prefix}", len(terms))
        amp, phase = getattr(c, f"{prefix}_amp"), getattr(c, f"{prefix}_phase")
        for j, (a, phi) in enumerate(terms):
            amp[j], phase[j] = a, phi


def _params(p: ModelParams) -> Any:
    c = ffi.new("gs_params_t *")
    c.h, c.alpha, c.f_av, c.f_e, c.omega = p.h, p.alpha, p.f_av, p.f_e, p.omega
    _set_profiles(c, p)
    return c


def _backlash(b: Backlash) -> Any:
    c = ffi.new("gs_backlash_t *")
    c.model = MODEL_CODES[b.model]
    c.a1, c.a2, c.a3 = b.a1, b.a2, b.a3
    return c


def _options(o: SolverOptions) -> Any:
    c = ffi.new("gs_options_t *")
    c.rtol, c.atol, c.max_step, c.max_steps = o.rtol, o.atol, o.max_step, o.max_steps
    c.method = METHOD_CODES[o.method]
    c.free_flight = int(o.free_flight)
    c.contact_basis = int(o.contact_basis)
    return c


def _buffer(arr: np.ndarray, ctype: str = "double[]") -> Any:
    return ffi.from_buffer(ctype, arr, require_writable=True)


def _stats(s: Any) -> dict[str, int]:
    """The work of a run: integrator steps and right-hand sides, the dead
    zone's closed-form steps (flight, contact basis), integrator restarts and
    kink crossings, transient included."""
    return {
        "steps": s.steps,
        "rhs_evals": s.rhs_evals,
        "closed_form_steps": s.closed_steps,
        "switches": s.switches,
        "restarts": s.reinits,
        "kinks": s.kinks,
    }


class Solver:
    """A libgearsun solver handle (CVODE memory reused across calls).

    Use as a context manager, or call :meth:`close`.
    """

    def __init__(self, params: ModelParams, backlash: Backlash, options: SolverOptions) -> None:
        self._handle = None
        # One call at a time: the C handle holds one integration's state, and
        # the C core releases the GIL, so a second thread would corrupt it.
        self._lock = threading.Lock()
        out = ffi.new("gs_solver_t **")
        status = lib.gs_solver_new(_params(params), _backlash(backlash), _options(options), out)
        if status != lib.GS_OK:
            raise InputError(status_message(status))
        self._handle = out[0]
        method, exponent_method = ffi.new("int *"), ffi.new("int *")
        lib.gs_solver_methods(self._handle, method, exponent_method)
        #: The integrator of trajectories, extrema and flows, "auto" resolved.
        self.method: str = METHOD_NAMES[method[0]]
        #: The integrator of the Lyapunov exponents, "auto" resolved.
        self.exponent_method: str = METHOD_NAMES[exponent_method[0]]

    @contextmanager
    def _use(self) -> Iterator[Any]:
        """The C handle for one call: InputError when closed, or when another
        thread is using it (give each thread its own Solver)."""
        if not self._lock.acquire(blocking=False):
            raise InputError("this Solver is in use by another thread: give each thread its own Solver")
        try:
            if self._handle is None:
                raise InputError("this Solver is closed")
            yield self._handle
        finally:
            self._lock.release()

    def close(self) -> None:
        """Free the C handle (idempotent; waits for a call in another thread to end)."""
        lock = getattr(self, "_lock", None)
        if lock is None:  # __init__ failed before the lock existed
            return
        with lock:
            if self._handle is not None:
                lib.gs_solver_free(self._handle)
                self._handle = None

    def __enter__(self) -> Solver:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __del__(self) -> None:
        self.close()

    def _raise(self, status: int) -> None:
        if status in (lib.GS_ERR_SOLVER, lib.GS_ERR_DIVERGED, lib.GS_ERR_KINK):
            flag, t = ffi.new("int *"), ffi.new("double *")
            lib.gs_solver_error(self._handle, flag, t)
            # Flag 0: stopped outside the integrator (a closed-form segment), no flag to name.
            name = flag_name(flag[0]) if flag[0] != 0 else ""
            if name and self.method in ("erk", "verner"):  # ARKODE's flags have CVODE's numbers
                name = "ARK_" + name.removeprefix("CV_")
            where = f": {name}" if name else ""
            raise SolverError(
                f"{status_message(status)}{where} at t = {t[0]:.6g}", flag=name, time=float(t[0])
            )
        raise InputError(status_message(status))

    def set_params(self, params: ModelParams) -> None:
        """Change the model parameters, keeping the CVODE memory."""
        with self._use() as handle:
            status = lib.gs_solver_set_params(handle, _params(params))
            if status != lib.GS_OK:
                self._raise(status)

    def simulate(
        self,
        *,
        x0: float,
        v0: float,
        transient: int,
        periods: int,
        samples_per_period: int,
        poincare_phase: float,
        extrema: bool,
        kinks: bool,
    ) -> dict[str, Any]:
        """One integration; returns the arrays of :class:`gs_sim_output_t`."""
        req = ffi.new("gs_sim_request_t *")
        req.x0, req.v0, req.transient, req.periods = x0, v0, transient, periods
        req.samples_per_period, req.poincare_phase = samples_per_period, poincare_phase
        req.record_extrema, req.record_kinks = int(extrema), int(kinks)
        n_samples = periods * samples_per_period + 1 if samples_per_period > 0 else 0
        # A first guess for the event buffers; C reports the real counts and
        # the call is repeated once with room for all of them.
        capacity = 8 * periods + 16
        nbytes = 8 * (3 * n_samples + 2 * periods + 6 * capacity)
        _validate.memory("the samples and events of this simulation", nbytes)
        while True:
            t, x, v = (np.empty(n_samples) for _ in range(3))
            poincare = np.empty((periods, 2))
            ext_t, ext_x, ext_v = np.empty(capacity), np.empty(capacity), np.empty(capacity)
            ext_max = np.empty(capacity, dtype=np.intc)
            kink_t, kink_x = np.empty(capacity), np.empty(capacity)
            out = ffi.new("gs_sim_output_t *")
            out.t, out.x, out.v = _buffer(t), _buffer(x), _buffer(v)
            out.poincare = _buffer(poincare)
            out.extrema_t, out.extrema_x, out.extrema_v = _buffer(ext_t), _buffer(ext_x), _buffer(ext_v)
            out.extrema_is_max = _buffer(ext_max, "int[]")
            out.extrema_capacity = capacity
            out.kink_t, out.kink_x, out.kinks_capacity = _buffer(kink_t), _buffer(kink_x), capacity
            with self._use() as handle:
                status = lib.gs_simulate(handle, req, out)
                if status not in (lib.GS_OK, lib.GS_TRUNCATED):
                    self._raise(status)
            if status != lib.GS_TRUNCATED:
                break
            capacity = max(out.n_extrema, out.n_kinks) + 1
        ne, nk = out.n_extrema, out.n_kinks if kinks else 0  # n_kinks counts unrecorded ones too
        return {
            "t": t,
            "x": x,
            "v": v,
            "poincare": poincare,
            "extrema_t": ext_t[:ne].copy(),
            "extrema_x": ext_x[:ne].copy(),
            "extrema_v": ext_v[:ne].copy(),
            "extrema_is_max": ext_max[:ne].astype(bool),
            "kink_times": kink_t[:nk].copy(),
            "kink_x": kink_x[:nk].copy(),
            "x_end": out.x_end,
            "v_end": out.v_end,
            # kinks: those of the recorded window, as kink_times has them; the
            # transient's are in kinks_with_transient
            "stats": {
                **_stats(out.stats),
                "kinks": out.n_kinks,
                "kinks_with_transient": out.stats.kinks,
            },
        }

    def lyapunov(self, request: dict[str, Any], running_capacity: int) -> dict[str, Any]:
        """Lyapunov exponents at the handle's parameters."""
        req = lyap_request(request)
        running = np.empty(max(running_capacity, 1))
        res = ffi.new("gs_lyap_result_t *")
        res.running, res.running_capacity = _buffer(running), running_capacity
        with self._use() as handle:
            status = lib.gs_lyapunov(handle, req, res)
            if status != lib.GS_OK:
                self._raise(status)
        return {
            "lambda1": res.lambda1,
            "lambda2": res.lambda2,
            "running": running[: res.n_running].copy(),
            "periods_done": res.periods_done,
            "orbit_period": res.orbit_period,
            "stats": _stats(res.stats),
        }

    def flow(self, x0: float, v0: float, periods: int) -> tuple[np.ndarray, np.ndarray, dict[str, int]]:
        """The stroboscopic map over ``periods`` forcing periods from (x0, v0) at
        t = 0: the end state, its 2 x 2 Jacobian (the monodromy matrix) and the
        integrator's statistics."""
        state, jac = np.empty(2), np.empty(4)
        stats = ffi.new("gs_stats_t *")
        with self._use() as handle:
            status = lib.gs_flow(handle, x0, v0, periods, _buffer(state), _buffer(jac), stats)
            if status != lib.GS_OK:
                self._raise(status)
        return state, jac.reshape(2, 2), _stats(stats)


def lyap_request(r: dict[str, Any]) -> Any:
    """A ``gs_lyap_request_t`` from a dict of already validated settings."""
    req = ffi.new("gs_lyap_request_t *")
    lib.gs_lyap_request_default(req)
    req.x0, req.v0 = r["x0"], r["v0"]
    req.transient, req.average = r["transient"], r["average"]
    req.eps0, req.renorm_periods = r["eps0"], r["renorm_periods"]
    req.method = LYAP_CODES[r["method"]]
    req.spectrum = int(r["spectrum"])
    req.early_stop = int(r["early_stop"])
    req.max_orbit_period = r["max_orbit_period"]
    req.periodic_tol = r["periodic_tol"]
    return req


def lyapunov_batch(
    points: np.ndarray,
    backlash: Backlash,
    options: SolverOptions,
    request: dict[str, Any],
    profiles: ModelParams | list[ModelParams] | None = None,
) -> dict[str, np.ndarray]:
    """Exponents at many points; ``points`` is (n, 5): h, alpha, f_av, f_e, omega,
    with the stiffness and transmission-error profiles of ``profiles`` (none:
    the paper's harmonics; a list: point by point) at every point.

    Per-point failures are in ``status`` (0 ok) with NaN exponents.
    """
    pts = np.ascontiguousarray(points, dtype=float)
    n = pts.shape[0]
    cparams = ffi.new("gs_params_t[]", max(n, 1))
    for i, (h, alpha, f_av, f_e, omega) in enumerate(pts):
        cparams[i].h, cparams[i].alpha, cparams[i].f_av = h, alpha, f_av
        cparams[i].f_e, cparams[i].omega = f_e, omega
        if profiles is not None:
            _set_profiles(cparams[i], profiles[i] if isinstance(profiles, list) else profiles)
    out = {
        "lambda1": np.empty(n),
        "lambda2": np.empty(n),
        "status": np.empty(n, dtype=np.intc),
        "periods_done": np.empty(n, dtype=np.int64),
        "seconds": np.empty(n),
    }
    periods_done = np.empty(n, dtype=np.dtype("l"))
    status = lib.gs_lyapunov_batch(
        cparams,
        n,
        _backlash(backlash),
        _options(options),
        lyap_request(request),
        _buffer(out["lambda1"]),
        _buffer(out["lambda2"]),
        _buffer(out["status"], "int[]"),
        _buffer(periods_done, "long[]"),
        _buffer(out["seconds"]),
    )
    if status != lib.GS_OK:
        raise InputError(status_message(status))
    out["periods_done"][:] = periods_done
    return out


def backlash_eval(backlash: Backlash, x: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """f(x) and f'(x) of a backlash model, evaluated by the C core."""
    arr = np.ascontiguousarray(x, dtype=float)
    flat = arr.reshape(-1)
    f, df = np.empty_like(flat), np.empty_like(flat)
    status = lib.gs_backlash_eval(
        _backlash(backlash), ffi.from_buffer("double[]", flat), flat.size, _buffer(f), _buffer(df)
    )
    if status != lib.GS_OK:
        raise InputError(status_message(status))
    return f.reshape(arr.shape), df.reshape(arr.shape)
