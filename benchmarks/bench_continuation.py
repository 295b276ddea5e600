"""Where a two-parameter continuation's time goes.

Default: ``bifurcation_curves`` of a model over omega 0.3-0.8, F_e 0.02-0.3
from the row F_e = 0.1, on an executor that runs each chunk in this process
(so that one profile sees all of it): CPU seconds, curves, their points and
the SHA-256 of the curves' dict (equal digests: the same curves to the byte).
``--profile``: under cProfile, the functions with the most own time.

``--branch``: instead, the period-1 branch over omega 0.40-0.56 (the
paper's hysteresis band) from its lower end, twice: on the continuation's
own flows and on the flows of one orbit at one parameter point (for the log
model at a1 >= 500 the zoned closed forms on the contact basis, which a
continuation no longer uses); CPU seconds and the special points of each.

``--flows N``: instead, N one-period flows of the model at omega = 0.5,
F_e = 0.1 alternating between two omegas 1e-7 apart (what a continuation's
parameter differences do), at the continuation's tolerance; for a count of
the flows alone run it under ``valgrind --tool=callgrind --collect-atstart=no
--toggle-collect=gs_flow``.

Run: ``python benchmarks/bench_continuation.py [--model deadzone|log60|log685|log6980|cubic] [--profile]
[--branch] [--flows N]``.
"""

from __future__ import annotations

import argparse
import cProfile
import hashlib
import json
import pstats
import time
from concurrent.futures import Executor, Future
from typing import Any

from gearsun import Backlash, ModelParams, _core, continuation
from gearsun.orbits import branch as branch_module
from gearsun.orbits.curveset import bifurcation_curves
from gearsun.orbits.shooting import solver_options

MODELS = {
    "deadzone": Backlash.deadzone(),
    "log60": Backlash.log(60.0),
    "log685": Backlash.log(685.0),
    "log6980": Backlash.log(6980.0),
    "cubic": Backlash.cubic(),
}


class InProcess(Executor):
    """Runs each chunk at submission, in this process."""

    def submit(self, fn: Any, /, *args: Any, **kwargs: Any) -> Future:
        fut: Future = Future()
        try:
            fut.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # the sweep's own handling sees it, as from a pool
            fut.set_exception(exc)
        return fut


def curves(backlash: Backlash) -> dict[str, Any]:
    """The continuation's CPU time and a digest of what it found."""
    t0 = time.process_time()
    cs = bifurcation_curves(
        backlash, window=((0.3, 0.8), (0.02, 0.3)), rows=(0.1,), executor=InProcess(), progress=False
    )
    cpu = time.process_time() - t0
    digest = hashlib.sha256(json.dumps(cs.to_dict(), sort_keys=True, default=str).encode()).hexdigest()
    return {"cpu_s": round(cpu, 2), "curves": len(cs.curves), "sha256": digest[:16]}


def flows(backlash: Backlash, n: int) -> dict[str, Any]:
    """n one-period flows alternating between two nearby omegas."""
    p = ModelParams.paper().replace(omega=0.5, f_e=0.1)
    s = _core.Solver(p, backlash, solver_options(1e-10, 1e-12, continued=backlash))
    t0 = time.process_time()
    for i in range(n):
        s.set_params(p.replace(omega=0.5 + 1e-7 * (i % 2)))
        _, _, stats = s.flow(0.9, 0.1, 1)
    return {"cpu_s": round(time.process_time() - t0, 3), "flows": n, "last_stats": stats}


def branches(backlash: Backlash) -> dict[str, Any]:
    """The period-1 branch over the hysteresis band on a continuation's flows
    and on one orbit's flows (the options ``periodic_orbit`` uses)."""
    own = branch_module.solver_options
    out = {}
    for name, options in (("continuation", own), ("one orbit", lambda rtol, atol, **_: own(rtol, atol))):
        branch_module.solver_options = options
        try:
            t0 = time.process_time()
            b = continuation(backlash, bounds=(0.40, 0.56), start=0.40)
            cpu = time.process_time() - t0
        finally:
            branch_module.solver_options = own
        out[name] = {
            "cpu_s": round(cpu, 2),
            "points": len(b.values),
            "special": [[s.kind, s.value] for s in b.special],
        }
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", choices=sorted(MODELS), default="deadzone")
    ap.add_argument("--profile", action="store_true", help="under cProfile")
    ap.add_argument("--flows", type=int, default=0, help="time N flows instead of a continuation")
    ap.add_argument("--branch", action="store_true", help="one branch on either flows instead")
    args = ap.parse_args(argv)
    backlash = MODELS[args.model]
    if args.branch:
        print(json.dumps({"model": args.model, **branches(backlash)}))
        return 0
    if args.flows:
        print(json.dumps({"model": args.model, **flows(backlash, args.flows)}))
        return 0
    if not args.profile:
        print(json.dumps({"model": args.model, **curves(backlash)}))
        return 0
    prof = cProfile.Profile()
    prof.enable()
    out = curves(backlash)
    prof.disable()
    print(json.dumps({"model": args.model, **out}))
    pstats.Stats(prof).sort_stats("tottime").print_stats(25)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
