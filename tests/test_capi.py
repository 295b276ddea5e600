"""The C API called directly: bad pointers and values give error statuses, never a crash."""

import math

import pytest
from gearsun._gearsun_cffi import ffi, lib

NAN, INF = math.nan, math.inf


def _valid():
    p = ffi.new("gs_params_t *", {"h": 0.09, "alpha": 0.065, "f_av": 0.025, "f_e": 0.1, "omega": 1.05})
    b = ffi.new("gs_backlash_t *", {"model": lib.GS_MODEL_DEADZONE})
    o = ffi.new("gs_options_t *")
    lib.gs_options_default(o)
    return p, b, o


def _new(p, b, o):
    out = ffi.new("gs_solver_t **")
    st = lib.gs_solver_new(p, b, o, out)
    return st, out[0]


def test_null_pointers():
    p, b, o = _valid()
    assert lib.gs_solver_new(p, b, o, ffi.NULL) == lib.GS_ERR_NULL
    assert _new(ffi.NULL, b, o)[0] == lib.GS_ERR_NULL
    assert _new(p, ffi.NULL, o)[0] == lib.GS_ERR_NULL
    assert _new(p, b, ffi.NULL)[0] == lib.GS_ERR_NULL
    lib.gs_solver_free(ffi.NULL)
    req = ffi.new("gs_sim_request_t *")
    lib.gs_sim_request_default(req)
    out = ffi.new("gs_sim_output_t *")
    assert lib.gs_simulate(ffi.NULL, req, out) == lib.GS_ERR_NULL
    assert lib.gs_solver_set_params(ffi.NULL, p) == lib.GS_ERR_NULL
    lr = ffi.new("gs_lyap_request_t *")
    lib.gs_lyap_request_default(lr)
    res = ffi.new("gs_lyap_result_t *")
    assert lib.gs_lyapunov(ffi.NULL, lr, res) == lib.GS_ERR_NULL
    i, j = ffi.new("int *"), ffi.new("int *")
    assert lib.gs_solver_methods(ffi.NULL, i, j) == lib.GS_ERR_NULL
    st, s = _new(p, b, o)
    assert st == lib.GS_OK
    assert lib.gs_solver_methods(s, ffi.NULL, j) == lib.GS_ERR_NULL
    assert lib.gs_solver_methods(s, i, ffi.NULL) == lib.GS_ERR_NULL
    lib.gs_solver_free(s)
    assert lib.gs_backlash_eval(b, ffi.NULL, 3, ffi.NULL, ffi.NULL) == lib.GS_ERR_NULL
    assert (
        lib.gs_lyapunov_batch(p, 1, b, o, ffi.NULL, ffi.NULL, ffi.NULL, ffi.NULL, ffi.NULL, ffi.NULL)
        == lib.GS_ERR_NULL
    )


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("h", NAN),
        ("h", -0.1),
        ("alpha", INF),
        ("f_av", NAN),
        ("f_e", -INF),
        ("omega", 0.0),
        ("omega", -1.0),
        ("omega", NAN),
    ],
)
def test_bad_params(field, value):
    p, b, o = _valid()
    setattr(p, field, value)
    assert _new(p, b, o)[0] == lib.GS_ERR_PARAMS


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("rtol", 0.0),
        ("rtol", NAN),
        ("atol", -1e-9),
        ("atol", INF),
        ("max_steps", 0),
        ("max_step", -1.0),
        ("method", 7),
        ("free_flight", 2),
        ("contact_basis", -1),
    ],
)
def test_bad_options(field, value):
    p, b, o = _valid()
    setattr(o, field, value)
    assert _new(p, b, o)[0] == lib.GS_ERR_OPTIONS


def test_bad_backlash():
    p, b, o = _valid()
    b.model = 99
    assert _new(p, b, o)[0] == lib.GS_ERR_BACKLASH
    b.model, b.a1 = lib.GS_MODEL_LOG, 0.0
    assert _new(p, b, o)[0] == lib.GS_ERR_BACKLASH
    b.model, b.a1 = lib.GS_MODEL_CUBIC, NAN
    assert _new(p, b, o)[0] == lib.GS_ERR_BACKLASH


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("periods", 0),
        ("periods", -5),
        ("transient", -1),
        ("samples_per_period", -1),
        ("x0", NAN),
        ("v0", INF),
        ("poincare_phase", 1.0),
        ("poincare_phase", -0.1),
    ],
)
def test_bad_sim_request(field, value):
    p, b, o = _valid()
    st, s = _new(p, b, o)
    assert st == lib.GS_OK
    req = ffi.new("gs_sim_request_t *")
    lib.gs_sim_request_default(req)
    setattr(req, field, value)
    buf = ffi.new("double[]", 1000)
    out = ffi.new("gs_sim_output_t *", {"t": buf, "x": buf, "v": buf, "poincare": buf})
    assert lib.gs_simulate(s, req, out) == lib.GS_ERR_REQUEST
    lib.gs_solver_free(s)


def test_missing_buffers_and_truncation():
    p, b, o = _valid()
    _, s = _new(p, b, o)
    req = ffi.new("gs_sim_request_t *")
    lib.gs_sim_request_default(req)
    req.periods, req.samples_per_period, req.record_kinks = 20, 4, 1
    buf = ffi.new("double[]", 200)
    out = ffi.new("gs_sim_output_t *", {"t": buf, "x": buf, "v": buf, "poincare": ffi.NULL})
    assert lib.gs_simulate(s, req, out) == lib.GS_ERR_NULL
    kinks = ffi.new("double[]", 1)
    kx = ffi.new("double[]", 1)
    out = ffi.new(
        "gs_sim_output_t *",
        {"t": buf, "x": buf, "v": buf, "poincare": buf, "kink_t": kinks, "kink_x": kx, "kinks_capacity": 1},
    )
    assert lib.gs_simulate(s, req, out) == lib.GS_TRUNCATED
    assert out.n_kinks > 1
    lib.gs_solver_free(s)


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("average", 0),
        ("transient", -1),
        ("eps0", 0.0),
        ("eps0", NAN),
        ("renorm_periods", 0),
        ("method", 5),
        ("x0", INF),
    ],
)
def test_bad_lyap_request(field, value):
    p, b, o = _valid()
    _, s = _new(p, b, o)
    req = ffi.new("gs_lyap_request_t *")
    lib.gs_lyap_request_default(req)
    setattr(req, field, value)
    res = ffi.new("gs_lyap_result_t *")
    assert lib.gs_lyapunov(s, req, res) == lib.GS_ERR_REQUEST
    lib.gs_solver_free(s)


def test_status_messages_are_static_strings():
    for code in range(-9, 3):
        assert len(ffi.string(lib.gs_status_message(code))) > 0
    assert ffi.string(lib.gs_cvode_flag_name(-1)) == b"CV_TOO_MUCH_WORK"
    assert ffi.string(lib.gs_cvode_flag_name(12345)) == b"CV_UNRECOGNIZED_ERR"


def test_handle_reuse_and_parallel_handles():
    p, b, o = _valid()
    _, s1 = _new(p, b, o)
    _, s2 = _new(p, b, o)
    req = ffi.new("gs_sim_request_t *")
    lib.gs_sim_request_default(req)
    req.periods, req.samples_per_period = 5, 0
    pts = [ffi.new("double[]", 10) for _ in range(2)]
    outs = [ffi.new("gs_sim_output_t *", {"poincare": pts[i]}) for i in range(2)]
    assert lib.gs_simulate(s1, req, outs[0]) == lib.GS_OK
    p.omega = 0.5
    assert lib.gs_solver_set_params(s1, p) == lib.GS_OK
    p.omega = NAN
    assert lib.gs_solver_set_params(s1, p) == lib.GS_ERR_PARAMS
    p.omega = 1.05
    assert lib.gs_solver_set_params(s1, p) == lib.GS_OK
    assert lib.gs_simulate(s1, req, outs[1]) == lib.GS_OK
    assert list(pts[0]) == list(pts[1])  # reuse reproduces a fresh run exactly
    assert lib.gs_simulate(s2, req, outs[1]) == lib.GS_OK
    assert list(pts[0]) == list(pts[1])
    lib.gs_solver_free(s1)
    lib.gs_solver_free(s2)


def test_flow_refuses_bad_requests_and_matches_a_simulation():
    p, b, o = _valid()
    st, s = _new(p, b, o)
    assert st == lib.GS_OK
    state, jac = ffi.new("double[2]"), ffi.new("double[4]")
    try:
        assert lib.gs_flow(ffi.NULL, 0.0, 0.0, 1, state, jac, ffi.NULL) == lib.GS_ERR_NULL
        assert lib.gs_flow(s, 0.0, 0.0, 1, ffi.NULL, jac, ffi.NULL) == lib.GS_ERR_NULL
        for x0, periods in ((NAN, 1), (INF, 1), (0.0, 0), (0.0, -3), (0.0, 10**9)):
            assert lib.gs_flow(s, x0, 0.0, periods, state, jac, ffi.NULL) == lib.GS_ERR_REQUEST
        assert lib.gs_flow(s, 0.0, 0.0, 3, state, ffi.NULL, ffi.NULL) == lib.GS_OK
        req = ffi.new("gs_sim_request_t *")
        lib.gs_sim_request_default(req)
        req.transient, req.periods, req.samples_per_period = 0, 3, 0
        poincare = ffi.new("double[6]")
        out = ffi.new("gs_sim_output_t *", {"poincare": poincare})
        assert lib.gs_simulate(s, req, out) == lib.GS_OK
        assert abs(state[0] - out.x_end) < 1e-12 and abs(state[1] - out.v_end) < 1e-12
    finally:
        lib.gs_solver_free(s)
