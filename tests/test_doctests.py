"""The examples in the public docstrings run and give what they show."""

import doctest
import importlib

import pytest

MODULES = [
    "gearsun.params",
    "gearsun.simulate",
    "gearsun.lyapunov",
    "gearsun.maps",
    "gearsun.analysis.bifurcation",
    "gearsun.analysis.spectra",
    "gearsun.analysis.corrdim",
    "gearsun.analysis.poincare",
    "gearsun.study.compare",
    "gearsun.study.optimize_a1",
    "gearsun.study.uncertainty",
    "gearsun.coexistence.attractors",
    "gearsun.orbits.shooting",
    "gearsun.orbits.branch",
    "gearsun.orbits.curveset",
    "gearsun.sweep",
    "gearsun.regimes",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(
        module, extraglobs={"np": importlib.import_module("numpy")}, optionflags=doctest.ELLIPSIS
    )
    assert result.failed == 0
    assert result.attempted > 0
