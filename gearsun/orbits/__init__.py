"""Periodic orbits: shooting on the stroboscopic map, and their continuation
in a parameter with the bifurcations along the branch."""

from gearsun.orbits.branch import Branch, SpecialPoint, continuation
from gearsun.orbits.shooting import ConvergenceError, Orbit, periodic_orbit

__all__ = ["Branch", "ConvergenceError", "Orbit", "SpecialPoint", "continuation", "periodic_orbit"]
