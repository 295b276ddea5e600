"""gearsun: event-exact nonlinear dynamics of a spur gear pair with backlash.

The dead-zone backlash is integrated exactly with SUNDIALS CVODE (the
integrator stops at every kink |x| = 1); the smooth approximations of the
backlash (cubic, modified cubic, logarithmic) are integrated adaptively, so
the distortion each approximation brings can be measured.
"""

import importlib
import importlib.util
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

if importlib.util.find_spec("gearsun._gearsun_cffi") is None:
    import os as _os

    _here = _os.path.dirname(_os.path.abspath(__file__))
    raise ImportError(
        f"gearsun's compiled core (gearsun._gearsun_cffi) is not in {_here}: this is the source "
        "tree, which shadows the installed package when Python runs from the repository's root. "
        "Run from another directory, or install it in place: pip install -e . (with "
        "meson-python, ninja and cffi installed, --no-build-isolation)"
    )

# The core (numpy and the C library only) is imported at once: its modules
# ``gearsun.simulate`` and ``gearsun.lyapunov`` share their names with the
# functions, which must win.
from gearsun._core import SolverOptions
from gearsun.errors import GearsunError, InputError, SolverError, StoreError
from gearsun.excitation import Stiffness, TransmissionError
from gearsun.lyapunov import LyapunovResult, lyapunov
from gearsun.maps import LyapunovMap, lyapunov_map
from gearsun.params import Backlash, GearPair, ModelParams
from gearsun.simulate import Trajectory, simulate

#: Where each other public name lives: imported on first use, so that
#: ``import gearsun`` and ``gearsun --version`` do not pay for scipy,
#: matplotlib and the study.
_PUBLIC = {
    "A1Fit": "gearsun.study.optimize_a1",
    "A1Study": "gearsun.study.optimize_a1",
    "Attractor": "gearsun.coexistence.attractors",
    "AttractorSet": "gearsun.coexistence.attractors",
    "BasinMap": "gearsun.coexistence.attractors",
    "BifurcationDiagram": "gearsun.analysis.bifurcation",
    "Branch": "gearsun.orbits",
    "Comparison": "gearsun.study.compare",
    "ConvergenceError": "gearsun.orbits",
    "Curve": "gearsun.orbits",
    "CurveSet": "gearsun.orbits",
    "CorrelationDimension": "gearsun.analysis.corrdim",
    "HysteresisSweep": "gearsun.coexistence.attractors",
    "MultistabilityMap": "gearsun.coexistence.attractors",
    "Orbit": "gearsun.orbits",
    "PhysicalResponse": "gearsun.physical",
    "PoincareSection": "gearsun.analysis.poincare",
    "SpecialPoint": "gearsun.orbits",
    "Spectrogram": "gearsun.analysis.spectra",
    "Spectrum": "gearsun.analysis.spectra",
    "TwoDofSolution": "gearsun.physical",
    "attractors": "gearsun.coexistence.attractors",
    "basins": "gearsun.coexistence.attractors",
    "bifurcation": "gearsun.analysis.bifurcation",
    "bifurcation_curve": "gearsun.orbits",
    "bifurcation_curves": "gearsun.orbits",
    "compare": "gearsun.study.compare",
    "compare_sections": "gearsun.analysis.poincare",
    "continuation": "gearsun.orbits",
    "correlation_dimension": "gearsun.analysis.corrdim",
    "fit_omega1": "gearsun.study.optimize_a1",
    "hysteresis": "gearsun.coexistence.attractors",
    "multistability": "gearsun.coexistence.attractors",
    "npsi": "gearsun.analysis.bifurcation",
    "omega1": "gearsun.study.optimize_a1",
    "omega1_readings": "gearsun.study.optimize_a1",
    "optimise_a1": "gearsun.study.optimize_a1",
    "optimize_a1": "gearsun.study.optimize_a1",
    "periodic_orbit": "gearsun.orbits",
    "physical_response": "gearsun.physical",
    "physical_sweep": "gearsun.physical",
    "poincare_section": "gearsun.analysis.poincare",
    "reference": "gearsun.reference",
    "reproduce": "gearsun.study.reproduce",
    "spectrogram": "gearsun.analysis.spectra",
    "spectrum": "gearsun.analysis.spectra",
    "time_histories": "gearsun.analysis.poincare",
    "two_dof": "gearsun.physical",
}


def __getattr__(name: str) -> Any:
    module = _PUBLIC.get(name)
    if module is None:
        raise AttributeError(f"module 'gearsun' has no attribute {name!r}")
    value = importlib.import_module(module)
    if name != "reference":
        value = getattr(value, name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_PUBLIC))


if TYPE_CHECKING:  # for type checkers and editors: the names as they are
    from gearsun import reference
    from gearsun._core import SolverOptions
    from gearsun.analysis.bifurcation import BifurcationDiagram, bifurcation, npsi
    from gearsun.analysis.corrdim import CorrelationDimension, correlation_dimension
    from gearsun.analysis.poincare import PoincareSection, compare_sections, poincare_section, time_histories
    from gearsun.analysis.spectra import Spectrogram, Spectrum, spectrogram, spectrum
    from gearsun.coexistence.attractors import (
        Attractor,
        AttractorSet,
        BasinMap,
        HysteresisSweep,
        MultistabilityMap,
        attractors,
        basins,
        hysteresis,
        multistability,
    )
    from gearsun.errors import GearsunError, InputError, SolverError, StoreError
    from gearsun.excitation import Stiffness, TransmissionError
    from gearsun.lyapunov import LyapunovResult, lyapunov
    from gearsun.maps import LyapunovMap, lyapunov_map
    from gearsun.orbits import (
        Branch,
        ConvergenceError,
        Curve,
        CurveSet,
        Orbit,
        SpecialPoint,
        bifurcation_curve,
        bifurcation_curves,
        continuation,
        periodic_orbit,
    )
    from gearsun.params import Backlash, GearPair, ModelParams
    from gearsun.physical import PhysicalResponse, TwoDofSolution, physical_response, physical_sweep, two_dof
    from gearsun.simulate import Trajectory, simulate
    from gearsun.study.compare import Comparison, compare
    from gearsun.study.optimize_a1 import (
        A1Fit,
        A1Study,
        fit_omega1,
        omega1,
        omega1_readings,
        optimise_a1,
        optimize_a1,
    )
    from gearsun.study.reproduce import reproduce

__all__ = [
    "A1Fit",
    "A1Study",
    "Attractor",
    "AttractorSet",
    "Backlash",
    "BasinMap",
    "BifurcationDiagram",
    "Branch",
    "Comparison",
    "ConvergenceError",
    "CorrelationDimension",
    "Curve",
    "CurveSet",
    "GearPair",
    "GearsunError",
    "HysteresisSweep",
    "InputError",
    "LyapunovMap",
    "LyapunovResult",
    "ModelParams",
    "MultistabilityMap",
    "Orbit",
    "PhysicalResponse",
    "PoincareSection",
    "SolverError",
    "SolverOptions",
    "SpecialPoint",
    "Spectrogram",
    "Spectrum",
    "Stiffness",
    "StoreError",
    "Trajectory",
    "TransmissionError",
    "TwoDofSolution",
    "__version__",
    "attractors",
    "basins",
    "bifurcation",
    "bifurcation_curve",
    "bifurcation_curves",
    "compare",
    "compare_sections",
    "continuation",
    "correlation_dimension",
    "fit_omega1",
    "hysteresis",
    "lyapunov",
    "lyapunov_map",
    "multistability",
    "npsi",
    "omega1",
    "omega1_readings",
    "optimise_a1",
    "optimize_a1",
    "periodic_orbit",
    "physical_response",
    "physical_sweep",
    "poincare_section",
    "reference",
    "reproduce",
    "simulate",
    "spectrogram",
    "spectrum",
    "time_histories",
    "two_dof",
]
