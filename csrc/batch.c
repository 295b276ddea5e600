/*
 * batch.c - many parameter points in one call, with one reused handle, so a
 * sweep pays for CVODE's memory once per chunk and Python is not in the loop.
 */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <time.h>

#include "internal.h"

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

gs_status gs_lyapunov_batch(const gs_params_t *params, size_t n, const gs_backlash_t *backlash,
                            const gs_options_t *options, const gs_lyap_request_t *request,
                            double *lambda1, double *lambda2, gs_status *status,
                            long *periods_done, double *seconds)
{
    if ((n > 0 && (params == NULL || lambda1 == NULL || lambda2 == NULL || status == NULL)) ||
        request == NULL) {
        return GS_ERR_NULL;
    }
    if (n == 0) {
        return GS_OK;
    }
    gs_solver_t *s = NULL;
    /* Any valid point creates the handle; invalid ones are reported per point. */
    gs_status st = gs_solver_new(&params[0], backlash, options, &s);
    if (st == GS_ERR_PARAMS) {
        gs_params_t ok = params[0];
        ok.h = 0.0;
        ok.alpha = ok.f_av = ok.f_e = 0.0;
        ok.n_stiffness = ok.n_error = ok.rect = 0;
        ok.omega = 1.0;
        st = gs_solver_new(&ok, backlash, options, &s);
    }
    if (st != GS_OK) {
        return st;
    }
    for (size_t i = 0; i < n; i++) {
        double t0 = now_seconds();
        gs_lyap_result_t res = {0};
        st = gs_solver_set_params(s, &params[i]);
        if (st == GS_OK) {
            st = gs_lyapunov(s, request, &res);
        }
        status[i] = st;
        lambda1[i] = st == GS_OK ? res.lambda1 : NAN;
        lambda2[i] = st == GS_OK ? res.lambda2 : NAN;
        if (periods_done != NULL) {
            periods_done[i] = res.periods_done;
        }
        if (seconds != NULL) {
            seconds[i] = now_seconds() - t0;
        }
    }
    gs_solver_free(s);
    return GS_OK;
}
