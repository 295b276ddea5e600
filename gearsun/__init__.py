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
from gearsun.errors import GearsunError, InputError, SolverError, StoreError
from gearsun.lyapunov import LyapunovResult, lyapunov
from gearsun.maps import LyapunovMap, lyapunov_map
from gearsun.params import Backlash, GearPair, ModelParams
from gearsun.simulate import Trajectory, simulate

__version__ = "0.1.0"

__all__ = [
    "Backlash",
    "BifurcationDiagram",
    "CorrelationDimension",
    "GearPair",
    "GearsunError",
    "InputError",
    "LyapunovMap",
    "LyapunovResult",
    "ModelParams",
    "PoincareSection",
    "SolverError",
    "StoreError",
    "SolverOptions",
    "Spectrogram",
    "Spectrum",
    "Trajectory",
    "__version__",
    "bifurcation",
    "compare_sections",
    "correlation_dimension",
    "lyapunov",
    "lyapunov_map",
    "npsi",
    "poincare_section",
    "reference",
    "simulate",
    "spectrogram",
    "spectrum",
    "time_histories",
]
