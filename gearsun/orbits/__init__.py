"""Periodic orbits: shooting on the stroboscopic map, their continuation
in a parameter with the bifurcations along the branch, and the curves of
those bifurcations in two parameters."""

from gearsun.orbits.branch import Branch, SpecialPoint, continuation
from gearsun.orbits.curves import Curve, bifurcation_curve
from gearsun.orbits.curveset import CurveSet, bifurcation_curves
from gearsun.orbits.shooting import ConvergenceError, Orbit, periodic_orbit

__all__ = [
    "Branch",
    "ConvergenceError",
    "Curve",
    "CurveSet",
    "Orbit",
    "SpecialPoint",
    "bifurcation_curve",
    "bifurcation_curves",
    "continuation",
    "periodic_orbit",
]
