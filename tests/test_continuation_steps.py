"""Continuation that never steps over a bifurcation: a pair of crossings
inside one step, and a step so long that it lands on another branch."""

import math

import numpy as np
import pytest

from gearsun import Backlash, ModelParams, continuation


def _values(branch, kind):
    return sorted(p.value for p in branch.points(kind))


def test_a_short_period_doubling_window_is_not_stepped_over():
    # at F_e = 0.076 the period-2 window 0.55249-0.56436 is narrower than the
    # default step: both ends of a step over it have the same sign of det(M + I)
    base = ModelParams.paper().replace(f_e=0.076)
    b = continuation(Backlash.deadzone(), base=base, bounds=(0.45, 0.75), start=0.45, switch_doublings=0)
    fine = continuation(
        Backlash.deadzone(),
        base=base,
        bounds=(0.45, 0.75),
        start=0.45,
        switch_doublings=0,
        step=0.002,
        max_step=0.002,
    )
    pds = _values(b, "period-doubling")
    assert pds == pytest.approx(_values(fine, "period-doubling"), abs=1e-8)
    assert pds[:2] == pytest.approx([0.55249, 0.56436], abs=1e-5)
    assert _values(b, "fold") == pytest.approx(_values(fine, "fold"), abs=1e-7)


def test_a_too_long_step_does_not_jump_to_another_branch():
    b = continuation(
        Backlash.deadzone(), bounds=(0.40, 0.75), start=0.44, step=0.2, max_step=0.2, switch_doublings=0
    )
    assert _values(b, "fold") == pytest.approx([0.463572, 0.531709], abs=1e-6)
    assert _values(b, "period-doubling")[:2] == pytest.approx([0.515991, 0.527154], abs=1e-6)
    # consecutive points stay close: no jump of the step's length across the folds
    steps = np.linalg.norm(np.diff(np.column_stack([b.states, b.values]), axis=0), axis=1)
    assert steps.max() < 0.25


def test_no_neimark_sacker_a_complex_pair_lies_inside_the_unit_circle():
    # det M = exp(-2 h k T) < 1: a complex pair has modulus exp(-h k T), never 1
    base = ModelParams.paper()
    b = continuation(Backlash.deadzone(), bounds=(0.40, 0.56), start=0.40, switch_doublings=1)
    found = 0
    for br in b.walk():
        period = br.period * 2 * math.pi / br.values
        bound = np.exp(-base.h * period)
        complex_pair = np.abs(br.multipliers[:, 0].imag) > 1e-9
        found += int(complex_pair.sum())
        np.testing.assert_allclose(np.abs(br.multipliers[complex_pair, 0]), bound[complex_pair], rtol=1e-7)
        np.testing.assert_allclose(np.abs(br.multipliers[complex_pair, 1]), bound[complex_pair], rtol=1e-7)
        assert (bound < 1).all()
    assert found > 0  # the branch has complex pairs to check
