"""gearsun: event-exact nonlinear dynamics of a spur gear pair with backlash.

The dead-zone backlash is integrated exactly with SUNDIALS CVODE (the
integrator stops at every kink |x| = 1); the smooth approximations of the
backlash (cubic, modified cubic, logarithmic) are integrated adaptively, so
the distortion each approximation brings can be measured.
"""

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
from gearsun.lyapunov import LyapunovResult, lyapunov
from gearsun.maps import LyapunovMap, lyapunov_map
from gearsun.orbits import Branch, ConvergenceError, Orbit, SpecialPoint, continuation, periodic_orbit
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

__version__ = "0.1.0"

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
    "StoreError",
    "Trajectory",
    "TwoDofSolution",
    "__version__",
    "attractors",
    "basins",
    "bifurcation",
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
