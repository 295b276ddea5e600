/*
 * flow.c - the stroboscopic map and its monodromy matrix, the one primitive
 * the continuation of periodic orbits needs from the core: Newton on
 * P^k(z) - z takes its Jacobian from the tangent columns integrated here
 * along the orbit, not from differences of perturbed runs.
 */
#include <math.h>
#include <string.h>

#include "internal.h"

/* Same bound as a simulation window's. */
#define GS_MAX_FLOW_PERIODS 1000000L

gs_status gs_flow(gs_solver_t *s, double x0, double v0, long periods, double *state, double *jacobian,
                  gs_stats_t *stats)
{
    if (s == NULL || state == NULL) {
        return GS_ERR_NULL;
    }
    if (!isfinite(x0) || !isfinite(v0) || periods <= 0 || periods > GS_MAX_FLOW_PERIODS) {
        return GS_ERR_REQUEST;
    }
    /* The track the exponents' early stop integrates its monodromy on (with
     * the same two tangent columns); the last one builds the contact basis. */
    gs_track_t *tr = &s->track[1];
    double y0[6] = {x0, v0, 1.0, 0.0, 0.0, 1.0};
    gs_stats_t acc;
    memset(&acc, 0, sizeof acc);
    gs_status st = gs_track_start(s, tr, s->options.method, 2, 0, 0, 0.0, y0);
    /* Newton differences this flow in the parameters: steps kept unchanged
     * while they may be keep the flow smooth in them (integrator.c). */
    if (st == GS_OK && gs_integ_step_control(tr, 1) != 0) {
        st = GS_ERR_SOLVER;
    }
    /* Period by period, so that max_steps bounds one period's work, as it
     * does between any two outputs, not the whole window's (a long transient
     * at a low omega would exceed it).  The integrator's steps run on across
     * the intermediate outputs (interpolated there, not landed on); the end
     * of the window is landed on, not interpolated inside a step. */
    for (long n = 1; st == GS_OK && n <= periods; n++) {
        tr->exact_outputs = n == periods;
        st = gs_track_advance(s, tr, (double)n * s->period, NULL);
    }
    gs_track_collect_stats(tr, &acc);
    if (stats != NULL) {
        *stats = acc;
    }
    if (st != GS_OK) {
        return st;
    }
    const sunrealtype *y = N_VGetArrayPointer(tr->y);
    state[0] = y[0];
    state[1] = y[1];
    if (jacobian != NULL) {
        /* columns d/dx0 = (y[2], y[3]) and d/dv0 = (y[4], y[5]) */
        jacobian[0] = y[2];
        jacobian[1] = y[4];
        jacobian[2] = y[3];
        jacobian[3] = y[5];
    }
    return GS_OK;
}
