import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gearsun import Backlash, InputError


def test_table1_defaults():
    c = Backlash.cubic()
    assert (c.a1, c.a2) == (-0.1667, 0.1667)
    m = Backlash.modcubic()
    assert (m.a1, m.a2, m.a3) == (0.0283, 1.1569, 0.146)
    assert Backlash.log().a1 == 60.0


@pytest.mark.parametrize(
    ("backlash", "formula"),
    [
        (Backlash.deadzone(), lambda x: np.where(x > 1, x - 1, np.where(x < -1, x + 1, 0.0))),
        (Backlash.cubic(), lambda x: -0.1667 * x + 0.1667 * x**3),
        (Backlash.modcubic(), lambda x: 0.0283 * (abs(1.1569 * x - 1) - abs(1.1569 * x + 1)) + 0.146 * x**3),
        (Backlash.log(60.0), lambda x: np.log((1 + np.exp(60 * (x - 1))) / (1 + np.exp(-60 * (x + 1)))) / 60),
        (Backlash.linear(), lambda x: x),
    ],
)
def test_against_formula(backlash, formula):
    x = np.linspace(-3, 3, 601)
    np.testing.assert_allclose(backlash(x), formula(x), rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize(
    "backlash", [Backlash.cubic(), Backlash.modcubic(), Backlash.log(60.0), Backlash.log(6980.0)]
)
def test_derivative_matches_finite_difference(backlash):
    x = np.array([-2.5, -1.3, -0.4, 0.3, 0.95, 1.05, 2.2])
    h = 1e-6
    fd = (backlash(x + h) - backlash(x - h)) / (2 * h)
    np.testing.assert_allclose(backlash.derivative(x), fd, rtol=1e-5, atol=1e-6)


def test_deadzone_derivative_switches_at_kinks():
    d = Backlash.deadzone().derivative(np.array([-1.5, -0.5, 0.5, 1.5]))
    assert d.tolist() == [1.0, 0.0, 0.0, 1.0]


@pytest.mark.parametrize("backlash", [Backlash.deadzone(), Backlash.modcubic(), Backlash.log(685.0)])
def test_continuous_at_kinks(backlash):
    for edge in (-1.0, 1.0):
        left, right = backlash(np.array([edge - 1e-10, edge + 1e-10]))
        assert abs(left - right) < 1e-8


@pytest.mark.parametrize("a1", [10.0, 60.0, 685.0, 6980.0, 1e4])
def test_log_approaches_deadzone(a1):
    x = np.linspace(-3, 3, 60001)
    err = np.max(np.abs(Backlash.log(a1)(x) - Backlash.deadzone()(x)))
    # the largest gap is at the kinks, ln 2 / a1
    assert err == pytest.approx(math.log(2) / a1, rel=1e-3)
    assert np.all(np.isfinite(Backlash.log(a1).derivative(x)))


def test_log_no_overflow_far_out():
    x = np.array([-1e6, -50.0, 50.0, 1e6])
    f = Backlash.log(1e4)(x)
    np.testing.assert_allclose(f, Backlash.deadzone()(x), rtol=1e-12)


def test_bad_models():
    with pytest.raises(InputError, match="model"):
        Backlash("spline")
    with pytest.raises(InputError, match="a1"):
        Backlash.log(0.0)
    with pytest.raises(InputError, match="a1"):
        Backlash.log(float("nan"))
    with pytest.raises(InputError, match="a3"):
        Backlash.from_name("cubic", a3=1.0)


def test_slugs_are_file_safe_and_distinct():
    assert Backlash.log(685).slug == "log_a1_685"
    assert Backlash.cubic(a1=-0.1667).slug != Backlash.cubic(a1=0.1667).slug
    assert "(" not in Backlash.modcubic().slug and " " not in Backlash.modcubic().slug


def test_names():
    assert Backlash.log(685).name == "log(a1=685)"
    assert Backlash.from_name("log", a1=420).a1 == 420
    assert Backlash.from_dict(Backlash.modcubic().to_dict()) == Backlash.modcubic()


def _log_model_by_its_formula(a1: float, x: float) -> tuple[float, float]:
    """The log model's f and f' by a separate softplus and sigmoid (one exp
    each, as the core formed them before they shared one), in Python's
    doubles and the C library's exp and log1p, so the comparison below can
    be exact."""

    def softplus(z: float) -> float:
        if z > 40.0:
            return z
        if z < -40.0:
            return 0.0
        return max(z, 0.0) + math.log1p(math.exp(-abs(z)))

    def sigmoid(z: float) -> float:
        if z > 40.0:
            return 1.0
        if z < -40.0:
            return 0.0
        if z >= 0.0:
            return 1.0 / (1.0 + math.exp(-z))
        e = math.exp(z)
        return e / (1.0 + e)

    z1, z2 = a1 * (x - 1.0), -a1 * (x + 1.0)
    return (softplus(z1) - softplus(z2)) / a1, sigmoid(z1) + sigmoid(z2)


@settings(max_examples=300, deadline=None)
@given(
    a1=st.sampled_from([1e-3, 0.7, 20.0, 39.9, 60.0, 685.0, 6980.0]) | st.floats(1e-3, 1e5),
    x=st.floats(-5.0, 5.0) | st.sampled_from([-1.0, 1.0, 0.0, 1.0 + 40.0 / 685.0, -1.0 - 40.0 / 60.0]),
)
def test_log_model_f_and_derivative_together_equal_the_separate_formulas_to_the_bit(a1, x):
    # The core evaluates f and f' of the log model from shared exponentials
    # (gs_backlash_f_df, what the tangent method's right-hand side calls):
    # they must be the separate functions' values exactly, not to a tolerance.
    f, df = Backlash.log(a1)(np.array([x])), Backlash.log(a1).derivative(np.array([x]))
    want_f, want_df = _log_model_by_its_formula(a1, x)
    assert (f[0].hex(), df[0].hex()) == (want_f.hex(), want_df.hex())
