"""gearsun's short-vector operations against SUNDIALS' serial ones, to the bit.

The integrators' state vectors (2-6 components) carry operations written for
short vectors (csrc/integrator.c): each must take the serial version's cases
in its order and give its results bit for bit, so that no number gearsun
computes depends on them. ``gs_vector_check`` runs both on the same inputs.
"""

from gearsun._gearsun_cffi import ffi, lib
from hypothesis import given, settings
from hypothesis import strategies as st

#: gs_vector_check's mismatch bits, in order
OPERATIONS = [
    "linear combination of 1",
    "linear combination of 2",
    "linear combination",
    "linear combination in place",
    "scale",
    "scale in place",
    "linear sum",
    "linear sum into x",
    "linear sum into y",
    "wrms norm",
    "weighted squares",
    "abs",
    "add constant",
    "inverse",
]

values = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, width=64)
# the serial operations branch on coefficients 1, -1 and equal or opposite pairs
coefficients = st.one_of(st.sampled_from([1.0, -1.0, 0.0, 0.5, -2.0]), values)


def mismatches(n: int, X: list, c: list, a: float, b: float) -> list:
    out = ffi.new("int *")
    status = lib.gs_vector_check(n, len(c), ffi.new("double[]", X), ffi.new("double[]", c), a, b, out)
    assert status == lib.GS_OK
    return [op for i, op in enumerate(OPERATIONS) if out[0] >> i & 1]


@settings(max_examples=400, deadline=None)
@given(data=st.data(), n=st.integers(1, 8), nvec=st.integers(3, 16))
def test_short_vector_operations_equal_the_serial_ones_to_the_bit(data, n, nvec):
    X = data.draw(st.lists(values, min_size=n * nvec, max_size=n * nvec))
    c = data.draw(st.lists(coefficients, min_size=nvec, max_size=nvec))
    a = data.draw(coefficients)
    b = data.draw(st.one_of(coefficients, st.sampled_from([a, -a])))
    assert mismatches(n, X, c, a, b) == []


def test_every_case_of_the_linear_sum_is_reached():
    # the serial linear sum's branches, each by its coefficients
    x = [0.1 * (i + 1) for i in range(12)]
    for a, b in [(1, 1), (1, -1), (-1, 1), (1, 3), (3, 1), (-1, 3), (3, -1), (3, 3), (3, -3), (3, 5)]:
        assert mismatches(4, x, [0.5, 1.0, -1.0], float(a), float(b)) == []


def test_bad_requests_are_refused():
    X, c, out = ffi.new("double[]", 200), ffi.new("double[]", 20), ffi.new("int *")
    assert lib.gs_vector_check(9, 3, X, c, 1.0, 1.0, out) == lib.GS_ERR_REQUEST
    assert lib.gs_vector_check(4, 2, X, c, 1.0, 1.0, out) == lib.GS_ERR_REQUEST
    assert lib.gs_vector_check(4, 17, X, c, 1.0, 1.0, out) == lib.GS_ERR_REQUEST
    assert lib.gs_vector_check(4, 3, ffi.NULL, c, 1.0, 1.0, out) == lib.GS_ERR_NULL
