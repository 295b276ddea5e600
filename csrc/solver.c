/*
 * solver.c - the CVODE driver: handles, regions, root-finding on |x| = 1,
 * restarts at kinks, sampled output, stroboscopic points and extrema.
 */
#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include <sundials/sundials_context.h>
#include <sundials/sundials_logger.h>
#include <sundials/sundials_version.h>

#include "internal.h"

#define GS_VERSION "0.1.0"
/* A state this large means the motion has escaped (e.g. a negative-stiffness
 * polynomial with a huge forcing); stop instead of overflowing. */
#define GS_STATE_LIMIT 1e100
/* Root returns at one instant before giving up: guards a pathological
 * grazing contact that CVODE keeps reporting without progress. */
#define GS_MAX_STALLED_ROOTS 16
/* The forcing frequency's range: every time in a run (up to 2e9 periods of
 * 2 pi / omega) and every count derived from the period stays finite and
 * representable, and the smallest period still spans many steps. */
#define GS_MIN_OMEGA 1e-6
/* A relative tolerance is a small number (1e300 "accepts" any garbage) above
 * rounding (below it the steps shrink to nothing). */
#define GS_MIN_RTOL 1e-14
#define GS_MAX_RTOL 1e-2
#define GS_MAX_OMEGA 1e6
/* How far x may sit from the boundary at a located kink, and from its region
 * anywhere (the band is 2 wide): beyond it the kink was not resolved. */
#define GS_REGION_TOL 1e-3

const char *gs_version(void)
{
    return GS_VERSION;
}

int gs_sundials_version_major(void)
{
    return SUNDIALS_VERSION_MAJOR;
}

const char *gs_status_message(gs_status status)
{
    switch (status) {
    case GS_OK: return "success";
    case GS_TRUNCATED: return "output buffer too small; the counts give the size needed";
    case GS_ERR_NULL: return "a required pointer is NULL";
    case GS_ERR_PARAMS: return "invalid model parameter (NaN, infinite, h < 0 or omega outside [1e-6, 1e6])";
    case GS_ERR_BACKLASH: return "invalid backlash model or coefficient";
    case GS_ERR_OPTIONS: return "invalid solver option (rtol must be in [1e-14, 1e-2], atol positive and finite)";
    case GS_ERR_REQUEST: return "invalid request (counts, initial state or Lyapunov settings)";
    case GS_ERR_MEMORY: return "out of memory";
    case GS_ERR_SOLVER: return "the CVODE integrator failed";
    case GS_ERR_DIVERGED: return "the solution diverged (state non-finite or beyond 1e100)";
    case GS_ERR_KINK:
        return "the backlash region could not be kept: a kink (|x| = 1, or |a2 x| = 1 for the modified "
               "cubic) was not located (the motion crosses it faster than the root-finding resolves) "
               "or time stopped advancing";
    default: return "unknown status";
    }
}

/* Our own table: CVodeGetReturnFlagName returns memory SUNDIALS mallocs. */
const char *gs_cvode_flag_name(int flag)
{
    switch (flag) {
    case CV_SUCCESS: return "CV_SUCCESS";
    case CV_TSTOP_RETURN: return "CV_TSTOP_RETURN";
    case CV_ROOT_RETURN: return "CV_ROOT_RETURN";
    case CV_WARNING: return "CV_WARNING";
    case CV_TOO_MUCH_WORK: return "CV_TOO_MUCH_WORK";
    case CV_TOO_MUCH_ACC: return "CV_TOO_MUCH_ACC";
    case CV_ERR_FAILURE: return "CV_ERR_FAILURE";
    case CV_CONV_FAILURE: return "CV_CONV_FAILURE";
    case CV_LINIT_FAIL: return "CV_LINIT_FAIL";
    case CV_LSETUP_FAIL: return "CV_LSETUP_FAIL";
    case CV_LSOLVE_FAIL: return "CV_LSOLVE_FAIL";
    case CV_RHSFUNC_FAIL: return "CV_RHSFUNC_FAIL";
    case CV_FIRST_RHSFUNC_ERR: return "CV_FIRST_RHSFUNC_ERR";
    case CV_REPTD_RHSFUNC_ERR: return "CV_REPTD_RHSFUNC_ERR";
    case CV_UNREC_RHSFUNC_ERR: return "CV_UNREC_RHSFUNC_ERR";
    case CV_RTFUNC_FAIL: return "CV_RTFUNC_FAIL";
    case CV_NLS_INIT_FAIL: return "CV_NLS_INIT_FAIL";
    case CV_NLS_SETUP_FAIL: return "CV_NLS_SETUP_FAIL";
    case CV_NLS_FAIL: return "CV_NLS_FAIL";
    case CV_MEM_FAIL: return "CV_MEM_FAIL";
    case CV_MEM_NULL: return "CV_MEM_NULL";
    case CV_ILL_INPUT: return "CV_ILL_INPUT";
    case CV_NO_MALLOC: return "CV_NO_MALLOC";
    case CV_BAD_T: return "CV_BAD_T";
    case CV_TOO_CLOSE: return "CV_TOO_CLOSE";
    case CV_VECTOROP_ERR: return "CV_VECTOROP_ERR";
    default: return "CV_UNRECOGNIZED_ERR";
    }
}

void gs_options_default(gs_options_t *o)
{
    if (o == NULL) {
        return;
    }
    o->rtol = 1e-9;
    o->atol = 1e-11;
    o->max_step = 0.0;
    o->max_steps = 100000;
    o->method = GS_METHOD_ADAMS;
    o->free_flight = 1;
    o->contact_basis = 1;
}

void gs_sim_request_default(gs_sim_request_t *r)
{
    if (r == NULL) {
        return;
    }
    memset(r, 0, sizeof *r);
    r->periods = 1;
    r->samples_per_period = 64;
}

gs_status gs_params_check(const gs_params_t *p)
{
    if (p == NULL) {
        return GS_ERR_NULL;
    }
    if (!isfinite(p->h) || !isfinite(p->alpha) || !isfinite(p->f_av) || !isfinite(p->f_e) ||
        !(p->omega >= GS_MIN_OMEGA && p->omega <= GS_MAX_OMEGA) || p->h < 0.0) {
        return GS_ERR_PARAMS;
    }
    return gs_excitation_check(p);
}

gs_status gs_options_check(const gs_options_t *o)
{
    if (o == NULL) {
        return GS_ERR_NULL;
    }
    if (!(o->rtol >= GS_MIN_RTOL && o->rtol <= GS_MAX_RTOL) || !isfinite(o->atol) || o->atol <= 0.0 ||
        !isfinite(o->max_step) || o->max_step < 0.0 || o->max_steps <= 0 ||
        (o->free_flight != 0 && o->free_flight != 1) ||
        (o->contact_basis != 0 && o->contact_basis != 1) ||
        (o->method != GS_METHOD_ADAMS && o->method != GS_METHOD_BDF && o->method != GS_METHOD_ERK &&
         o->method != GS_METHOD_AUTO && o->method != GS_METHOD_VERNER)) {
        return GS_ERR_OPTIONS;
    }
    return GS_OK;
}

int gs_region_at(const gs_solver_t *s, double t, double x, double v)
{
    /* Exactly on a boundary the motion enters the side its velocity points
     * to, or with v = 0 the side its acceleration points to (f is continuous
     * there, so either branch gives it).  A wrong choice would be permanent: the integrator
     * does not report a root at its starting point. */
    const gs_backlash_t *b = &s->backlash;
    double u = gs_kink_u(b, x);
    if (u == 1.0 || u == -1.0) {
        const gs_params_t *p = &s->params;
        double k, F;
        gs_excitation(p, t, &k, &F);
        double a = F - 2.0 * p->h * v - k * gs_backlash_f(b, x); /* f is continuous at the kink */
        double dir = gs_kink_u(b, v != 0.0 ? v : a);
        if (u == 1.0) {
            return dir > 0.0 ? 1 : 0;
        }
        return dir < 0.0 ? -1 : 0;
    }
    return u > 1.0 ? 1 : (u < -1.0 ? -1 : 0);
}

/* The widest bands (a1 = GS_FLAT / edge) a zoned log model has: with wider
 * ones the integrated bands cost about what the whole integration does
 * (measured at a1 = 200 and 400 against 685 and 6980, RESULTS.md). */
#define GS_ZONED_MAX_EDGE 0.08

int gs_zoned(gs_solver_t *s)
{
    /* Free flight and contact both in closed form, as for the dead zone (its
     * options switch these off too). */
    return s->backlash.model == GS_MODEL_LOG && s->backlash.a1 >= GS_FLAT / GS_ZONED_MAX_EDGE &&
           s->options.free_flight &&
           s->options.contact_basis && s->params.h > 1e-8 && (s->params.rect || gs_contact_ready(s));
}

/* The integrator "auto" stands for in the Lyapunov exponents' tracks
 * (measured fastest, benchmarks/RESULTS.md); every other track of an "auto"
 * solver is Adams for the dead zone and Dormand-Prince for the others.  The
 * dead zone's integrator builds only its contact basis (or runs between
 * kinks, where Adams is cheaper).  The smooth models integrated throughout
 * take no restart but the renormalisations, where a one-step method keeps
 * its step: Verner's 7(6) pair, 1.8-2.8 times fewer steps than
 * Dormand-Prince 5(4) for a fifth to a third fewer right-hand sides.  Only there: the
 * exponents land on every output (a period's end), while trajectories,
 * extrema and flows are read from ARKODE's interpolant between steps, which
 * is far less accurate between Verner's longer ones (integrator.c; a
 * kink's state inside a step is taken from a step of the pair landed
 * there).  The modified cubic restarts at every kink and still takes 1.3-1.6
 * times less time on the pair (benchmarks/RESULTS.md); the zoned log model,
 * integrated a few steps at a time across its bands, takes 1.2-1.4 times
 * more, and keeps Dormand-Prince's cheaper steps.  (The log model whose
 * zoning gs_zoned declines after all, h <= 1e-8 or no contact basis, keeps
 * Dormand-Prince.) */
static int auto_method(const gs_solver_t *s)
{
    const gs_backlash_t *b = &s->backlash;
    if (b->model == GS_MODEL_DEADZONE) {
        return GS_METHOD_ADAMS;
    }
    int zoned = b->model == GS_MODEL_LOG && b->a1 >= GS_FLAT / GS_ZONED_MAX_EDGE && s->options.free_flight &&
                s->options.contact_basis;
    return zoned ? GS_METHOD_ERK : GS_METHOD_VERNER;
}

/* A zoned trajectory's region and band from its state: a closed-form
 * region where x lies strictly inside it, or on its edge moving inward; the
 * band otherwise (the integrator leaves it through either edge: an edge at
 * its start is no root). */
static void zone_of(const gs_solver_t *s, double x, double v, int *region, int *band)
{
    double ax = fabs(x), edge = gs_flat_edge(&s->backlash);
    double inner = 1.0 - edge, outer = 1.0 + edge, out = x >= 0.0 ? v : -v;
    int side = x >= 0.0 ? 1 : -1;
    *band = 0;
    if (ax < inner || (ax == inner && out < 0.0)) {
        *region = 0;
    } else if (ax > outer || (ax == outer && out > 0.0)) {
        *region = side;
    } else {
        *region = side;
        *band = side;
    }
}

void gs_track_locate(gs_solver_t *s, gs_track_t *tr, int partner_only)
{
    const sunrealtype *y = N_VGetArrayPointer(tr->y);
    if (tr->kinks) {
        if (!partner_only) {
            tr->region = gs_region_at(s, tr->t, y[0], y[1]);
        }
        if (tr->partner) {
            tr->region2 = gs_region_at(s, tr->t, y[2], y[3]);
        }
    } else if (tr->zoned) {
        if (!partner_only) {
            zone_of(s, y[0], y[1], &tr->region, &tr->band);
        }
        if (tr->partner) {
            zone_of(s, y[2], y[3], &tr->region2, &tr->band2);
        }
    }
}

/* A zoned trajectory's two root functions: the edges it can leave its band
 * through, or (integrated beside a partner in a band) enter one through
 * from its flight or contact. */
static void zone_roots(double x, int region, int band, double edge, sunrealtype *g)
{
    if (band != 0) {
        g[0] = x - band * (1.0 - edge);
        g[1] = x - band * (1.0 + edge);
    } else if (region == 0) {
        g[0] = x - (1.0 - edge);
        g[1] = x + (1.0 - edge);
    } else {
        g[0] = x - region * (1.0 + edge);
        g[1] = 1.0; /* contact has one edge */
    }
}

/* The region and band after the roots f0, f1 (crossing directions, 0: none)
 * of zone_roots; 1 if they changed.  An edge crossed the other way is one
 * the start lay a rounding beyond: nothing changes. */
static int zone_after_roots(int *region, int *band, int f0, int f1)
{
    if (*band != 0) {
        const int side = *band;
        if (f1 * side > 0) { /* out through the outer edge, into contact */
            *region = side;
            *band = 0;
            return 1;
        }
        if (f0 * side < 0) { /* in through the inner edge, into the flight */
            *region = 0;
            *band = 0;
            return 1;
        }
        return 0;
    }
    if (*region == 0) {
        if (f0 > 0 || f1 < 0) {
            *band = *region = f0 > 0 ? 1 : -1;
            return 1;
        }
        return 0;
    }
    if (f0 * *region < 0) {
        *band = *region;
        return 1;
    }
    return 0;
}

static int rhs(sunrealtype t, N_Vector yv, N_Vector ydotv, void *user_data)
{
    gs_track_t *tr = user_data;
    const gs_solver_t *s = tr->owner;
    const gs_params_t *p = &s->params;
    /* (the integrators' vectors are serial: their data without a call) */
    const sunrealtype *y = NV_DATA_S(yv);
    sunrealtype *yd = NV_DATA_S(ydotv);
    double x = y[0], v = y[1];
    if (!(fabs(x) < GS_STATE_LIMIT && fabs(v) < GS_STATE_LIMIT)) {
        tr->escaped = 1;
        return -1; /* CVODE gives up on the step; the failure is reported as divergence */
    }
    double k, F;
    gs_excitation(p, t, &k, &F);
    if (p->rect) {
        k = tr->stiff_high ? p->rect_high : p->rect_low; /* the held side, as the region is for kinks */
    }
    double f, df;
    if (tr->kinks) {
        /* The stored region, never the sign of x: inside a step CVODE may
         * probe x just across a boundary it has not yet located. */
        f = gs_backlash_f_region(&s->backlash, x, tr->region);
        df = tr->n_tangent > 0 ? gs_backlash_df_region(&s->backlash, x, tr->region) : 0.0;
    } else if (tr->n_tangent > 0) {
        f = gs_backlash_f_df(&s->backlash, x, &df);
    } else {
        f = gs_backlash_f(&s->backlash, x);
        df = 0.0;
    }
    yd[0] = v;
    yd[1] = F - 2.0 * p->h * v - k * f;
    if (tr->partner) {
        double xp = y[2], vp = y[3];
        double fp = tr->kinks ? gs_backlash_f_region(&s->backlash, xp, tr->region2)
                              : gs_backlash_f(&s->backlash, xp);
        yd[2] = vp;
        yd[3] = F - 2.0 * p->h * vp - k * fp;
    }
    for (int j = 0; j < tr->n_tangent; j++) {
        double dx = y[2 + 2 * j], dv = y[3 + 2 * j];
        yd[2 + 2 * j] = dv;
        yd[3 + 2 * j] = -2.0 * p->h * dv - k * df * dx;
    }
    return 0;
}

static int roots(sunrealtype t, N_Vector yv, sunrealtype *g, void *user_data)
{
    (void)t;
    const gs_track_t *tr = user_data;
    const sunrealtype *y = NV_DATA_S(yv);
    int i = 0;
    if (tr->kinks) {
        double u = gs_kink_u(&tr->owner->backlash, y[0]);
        g[i++] = u - 1.0;
        g[i++] = u + 1.0;
        if (tr->partner) {
            double up = gs_kink_u(&tr->owner->backlash, y[2]);
            g[i++] = up - 1.0;
            g[i++] = up + 1.0;
        }
    }
    if (tr->zoned) {
        double edge = gs_flat_edge(&tr->owner->backlash);
        zone_roots(y[0], tr->region, tr->band, edge, g + i);
        i += 2;
        if (tr->partner) {
            zone_roots(y[2], tr->region2, tr->band2, edge, g + i);
            i += 2;
        }
    }
    if (tr->want_extrema) {
        g[i] = y[1];
    }
    return 0;
}


/* Error weights of an explicit track, in one pass over the vector (ARKODE's
 * own, arkEwtSetSS, makes four vector operations of it every step).  The
 * states' weights are 1 / (rtol |y| + atol), computed so, operation by
 * operation, as arkEwtSetSS computes them.  A track with tangent vectors
 * weighs its state alone: a tangent vector's scale is arbitrary (it is
 * renormalised only when it has grown or shrunk a hundredfold) and its
 * equation is the state's linearised along the same solution, so the steps
 * the state needs serve it as well; weighing it too shortened every step
 * near |x| = 1, where f' changes fastest.  There the state's weights are
 * scaled so that the WRMS norm over the whole vector equals the norm over
 * the state alone (every kink of f' is root-located, so none lies inside a
 * step).  Explicit steps only: the implicit methods' nonlinear iterations
 * test their convergence in the same norm, and the tangent vectors must
 * converge too. */
static int state_weights(N_Vector yv, N_Vector wv, void *user_data)
{
    const gs_track_t *tr = user_data;
    const gs_options_t *o = &tr->owner->options;
    const sunrealtype *y = NV_DATA_S(yv);
    sunrealtype *w = NV_DATA_S(wv);
    const int n_state = 2 + 2 * tr->partner;
    const double scale = tr->n_tangent > 0 ? sqrt(1.0 + (double)tr->n_tangent) : 1.0;
    for (int i = 0; i < n_state; i++) {
        double d = o->rtol * fabs(y[i]) + o->atol;
        if (d <= 0.0) {
            return -1; /* as arkEwtSetSS: a weight must be positive */
        }
        w[i] = scale / d;
    }
    for (int i = n_state; i < n_state + 2 * tr->n_tangent; i++) {
        w[i] = 0.0;
    }
    return 0;
}

static void track_destroy(gs_track_t *tr)
{
    gs_integ_free(tr);
    if (tr->LS != NULL) {
        SUNLinSolFree(tr->LS);
    }
    if (tr->A != NULL) {
        SUNMatDestroy(tr->A);
    }
    if (tr->NLS != NULL) {
        SUNNonlinSolFree(tr->NLS);
    }
    if (tr->y != NULL) {
        N_VDestroy(tr->y);
    }
    memset(tr, 0, sizeof *tr);
}

static gs_status track_create(gs_solver_t *s, gs_track_t *tr, int method, int n_tangent, int partner, double t0)
{
    gs_options_t o = s->options;
    o.method = method;
    int dim = 2 + 2 * (n_tangent + partner);
    memset(tr, 0, sizeof *tr);
    tr->owner = s;
    tr->n_tangent = n_tangent;
    tr->partner = partner;
    tr->extremum_root = -1;
    tr->y = N_VNew_Serial(dim, s->ctx);
    if (tr->y == NULL) {
        goto fail;
    }
    N_VConst(0.0, tr->y);
    /* One fused linear combination per stage instead of a scale and a sum per term. */
    N_VEnableFusedOps_Serial(tr->y, SUNTRUE);
    gs_integ_short_vector(tr->y);
    if (gs_integ_create(tr, s->ctx, &o, rhs, t0) != 0) {
        goto fail;
    }
    if (tr->erk && gs_integ_weights(tr, state_weights) != 0) {
        goto fail;
    }
    tr->ready = 1;
    return GS_OK;
fail:
    track_destroy(tr);
    return GS_ERR_MEMORY;
}

static void track_fold_counters(gs_track_t *tr)
{
    long nst, nfe;
    gs_integ_counters(tr, &nst, &nfe);
    tr->stats.steps += nst;
    tr->stats.rhs_evals += nfe;
}

void gs_stats_add(gs_stats_t *acc, const gs_stats_t *add)
{
    acc->steps += add->steps;
    acc->rhs_evals += add->rhs_evals;
    acc->kinks += add->kinks;
    acc->reinits += add->reinits;
    acc->closed_steps += add->closed_steps;
    acc->switches += add->switches;
}

void gs_track_collect_stats(gs_track_t *tr, gs_stats_t *out)
{
    /* Counters reset at every CVodeReInit; fold the running ones in first. */
    long nst, nfe;
    gs_integ_counters(tr, &nst, &nfe);
    gs_stats_t cur = tr->stats;
    cur.steps += nst;
    cur.rhs_evals += nfe;
    gs_stats_add(out, &cur);
}

gs_status gs_track_start(gs_solver_t *s, gs_track_t *tr, int method, int n_tangent, int partner,
                         int want_extrema, double t0, const double *y0)
{
    /* (a track shared by two computations, as the reference trajectory is
     * by simulate and the exponents, is made again when they differ) */
    if (tr->ready && (tr->n_tangent != n_tangent || tr->partner != partner || tr->method != method)) {
        track_destroy(tr);
    }
    if (!tr->ready) {
        gs_status st = track_create(s, tr, method, n_tangent, partner, t0);
        if (st != GS_OK) {
            return st;
        }
    }
    sunrealtype *y = N_VGetArrayPointer(tr->y);
    for (int i = 0; i < 2 + 2 * (n_tangent + partner); i++) {
        y[i] = y0[i];
    }
    tr->kinks = gs_has_kinks(&s->backlash);
    tr->zoned = gs_zoned(s);
    tr->region = tr->region2 = tr->band = tr->band2 = 0;
    tr->t = t0;
    gs_track_locate(s, tr, 0);
    tr->stiff_high = s->params.rect ? gs_rect_high(&s->params, t0) : 0;
    tr->escaped = 0;
    tr->exact_outputs = tr->own_roots = 0;
    memset(&tr->stats, 0, sizeof tr->stats);
    if (gs_integ_reinit(tr, rhs, t0) != CV_SUCCESS || gs_integ_step_control(tr, 0) != 0) {
        return GS_ERR_SOLVER;
    }
    tr->want_extrema = want_extrema;
    int n_kink_roots = (tr->kinks || tr->zoned) ? (partner ? 4 : 2) : 0;
    int n_roots = n_kink_roots + (want_extrema ? 1 : 0);
    tr->extremum_root = want_extrema ? n_kink_roots : -1;
    if (n_roots != tr->n_roots) {
        if (gs_integ_root_init(tr, n_roots, n_roots > 0 ? roots : NULL) != CV_SUCCESS) {
            return GS_ERR_SOLVER;
        }
        tr->n_roots = n_roots;
    }
    return GS_OK;
}

gs_status gs_track_restart(gs_solver_t *s, gs_track_t *tr)
{
    if (s->params.rect) {
        tr->stiff_high = gs_rect_high(&s->params, tr->t);
    }
    if (gs_closed_applies(s, tr)) {
        /* No integrator runs in a closed-form segment; it restarts when the
         * segment ends (the one place that decides, for kinks and renormalisations). */
        return GS_OK;
    }
    if (!tr->erk) {
        track_fold_counters(tr); /* CVodeReInit zeroes the counters; ARKODE's reset keeps them */
    }
    tr->stats.reinits++;
    int flag = gs_integ_restart(tr, tr->t);
    if (flag != CV_SUCCESS) {
        s->last_flag = flag;
        s->fail_time = tr->t;
        return GS_ERR_SOLVER;
    }
    return GS_OK;
}

/* The invariant of a model with kinks: the stored region agrees with u(x) (to
 * GS_REGION_TOL, the accuracy a located kink leaves).  A violated one means a
 * kink was missed or misplaced, and every later step would integrate the
 * wrong equation: the run stops instead. */
static int zone_holds(double x, int region, int band, double edge)
{
    double ax = fabs(x);
    int side = x >= 0.0 ? 1 : -1;
    if (band != 0) {
        return band == side && ax >= 1.0 - edge - GS_REGION_TOL && ax <= 1.0 + edge + GS_REGION_TOL;
    }
    return region == 0 ? ax <= 1.0 - edge + GS_REGION_TOL : region == side && ax >= 1.0 + edge - GS_REGION_TOL;
}

static int region_holds(double u, int region)
{
    return region == 0  ? fabs(u) <= 1.0 + GS_REGION_TOL
           : region > 0 ? u >= 1.0 - GS_REGION_TOL
                        : u <= -1.0 + GS_REGION_TOL;
}

gs_status gs_region_check(gs_solver_t *s, const gs_track_t *tr)
{
    if (tr->zoned) {
        /* as for kinks: each trajectory lies in its region or band (to GS_REGION_TOL) */
        const sunrealtype *y = N_VGetArrayPointer(tr->y);
        double edge = gs_flat_edge(&s->backlash);
        if (zone_holds(y[0], tr->region, tr->band, edge) &&
            (!tr->partner || zone_holds(y[2], tr->region2, tr->band2, edge))) {
            return GS_OK;
        }
        s->last_flag = 0;
        s->fail_time = tr->t;
        return GS_ERR_KINK;
    }
    if (!tr->kinks) {
        return GS_OK;
    }
    const sunrealtype *y = N_VGetArrayPointer(tr->y);
    if (region_holds(gs_kink_u(&s->backlash, y[0]), tr->region) &&
        (!tr->partner || region_holds(gs_kink_u(&s->backlash, y[2]), tr->region2))) {
        return GS_OK;
    }
    s->last_flag = 0;
    s->fail_time = tr->t;
    return GS_ERR_KINK;
}

/* A root of u -/+ 1 changes the region by the crossing direction CVODE
 * reports (u sits on the boundary at the root, so its sign cannot tell). */
static int region_after(int root, int direction)
{
    if (root == 0) {
        return direction > 0 ? 1 : 0;
    }
    return direction > 0 ? 0 : -1;
}

void gs_record_extremum(gs_recorder_t *rec, double t, double x, double v, int is_max)
{
    if (t < rec->record_from) {
        return;
    }
    if (rec->n_ext < rec->ext_cap) {
        rec->ext_t[rec->n_ext] = t;
        rec->ext_x[rec->n_ext] = x;
        rec->ext_v[rec->n_ext] = v;
        rec->ext_is_max[rec->n_ext] = is_max;
    }
    rec->n_ext++;
}

void gs_record_kink(gs_recorder_t *rec, double t, double x)
{
    if (t < rec->record_from) {
        return;
    }
    if (rec->n_kinks < rec->kink_cap) {
        rec->kink_t[rec->n_kinks] = t;
        rec->kink_x[rec->n_kinks] = x;
    }
    rec->n_kinks++;
}

gs_status gs_track_advance(gs_solver_t *s, gs_track_t *tr, double tout, gs_recorder_t *rec)
{
    int stalled = 0;
    /* max_steps bounds the work between two outputs, integrator steps and
     * closed-form segments together: alternating phases (impacts) would
     * otherwise restart the integrator's own count at every kink. */
    long budget = s->options.max_steps;
    if (!(tout >= tr->t) || !isfinite(tout)) {
        s->last_flag = 0;
        s->fail_time = tr->t;
        return GS_ERR_KINK; /* a time loop that cannot move forward */
    }
    while (tr->t != tout) {
        if (s->params.rect && tr->stiff_high != gs_rect_high(&s->params, tr->t)) {
            /* a switch at the previous output (not a stop of its own: the
             * output was): the integrator restarts on the new side */
            tr->stats.switches++;
            gs_status st = gs_track_restart(s, tr);
            if (st != GS_OK) {
                return st;
            }
        }
        if (gs_closed_applies(s, tr)) {
            int exited = 0;
            double t_before = tr->t;
            gs_status st = gs_closed_advance(s, tr, tout, rec, &exited);
            if (st == GS_OK) {
                st = gs_region_check(s, tr);
            }
            if (st != GS_OK) {
                return st;
            }
            if (!exited) {
                break;
            }
            /* Kinks without progress, or more segments than the step limit
             * allows between two outputs: the same guard the integrator has. */
            stalled = tr->t == t_before ? stalled + 1 : 0;
            if (stalled > GS_MAX_STALLED_ROOTS || --budget < 0) {
                s->last_flag = stalled > GS_MAX_STALLED_ROOTS ? 0 : CV_TOO_MUCH_WORK;
                s->fail_time = tr->t;
                return stalled > GS_MAX_STALLED_ROOTS ? GS_ERR_KINK : GS_ERR_SOLVER;
            }
            /* When an integrated phase begins, CVODE resumes from the exit with no history. */
            st = gs_track_restart(s, tr);
            if (st != GS_OK) {
                return st;
            }
            continue;
        }
        double tret;
        long steps_before, steps_after, evals;
        /* A rectangular stiffness's switch is an exact stop: reached (the
         * right-hand side extended past it on the held side, as past a kink),
         * the side changes and the integrator restarts there. */
        double target = tout;
        if (s->params.rect) {
            double ts = gs_rect_next_switch(&s->params, tr->t);
            if (ts < tout) {
                target = ts;
            }
        }
        gs_integ_counters(tr, &steps_before, &evals);
        int flag = gs_integ_evolve(tr, target, &tret);
        gs_integ_counters(tr, &steps_after, &evals);
        budget -= steps_after - steps_before;
        if (budget < 0 && flag == CV_ROOT_RETURN) {
            s->last_flag = CV_TOO_MUCH_WORK;
            s->fail_time = tret;
            return GS_ERR_SOLVER;
        }
        stalled = (tret == tr->t) ? stalled + 1 : 0;
        tr->t = tret;
        if (target < tout && (flag == CV_SUCCESS || flag == CV_TOO_CLOSE)) {
            tr->t = target;
            tr->stats.switches++;
            gs_status st = gs_track_restart(s, tr);
            if (st != GS_OK) {
                return st;
            }
            continue;
        }
        if (flag == CV_SUCCESS) {
            tr->t = tout;
            break;
        }
        if (flag == CV_TOO_CLOSE) {
            /* tout lies within roundoff of a restart time: the state there is the answer. */
            tr->t = tout;
            break;
        }
        if (flag != CV_ROOT_RETURN || stalled > GS_MAX_STALLED_ROOTS) {
            s->last_flag = flag == CV_ROOT_RETURN ? CV_TOO_CLOSE : flag;
            s->fail_time = tret;
            if (tr->escaped) {
                return GS_ERR_DIVERGED;
            }
            return GS_ERR_SOLVER;
        }
        int found[GS_MAX_ROOTS] = {0};
        if (gs_integ_root_info(tr, found) != CV_SUCCESS) {
            return GS_ERR_SOLVER;
        }
        const sunrealtype *y = N_VGetArrayPointer(tr->y);
        if (tr->extremum_root >= 0 && found[tr->extremum_root] != 0 && rec != NULL) {
            gs_record_extremum(rec, tret, y[0], y[1], found[tr->extremum_root] < 0);
        }
        if (tr->zoned) {
            /* A band left (into the flight or contact, where the closed forms
             * take over once no trajectory of the track is in a band), or
             * entered by a Benettin partner: the root functions change with
             * the zones, so the integrator restarts (an ERK reset keeps its step). */
            int changed = zone_after_roots(&tr->region, &tr->band, found[0], found[1]);
            if (tr->partner && zone_after_roots(&tr->region2, &tr->band2, found[2], found[3])) {
                changed = 1;
            }
            if (!changed) {
                continue;
            }
            gs_status st = gs_region_check(s, tr);
            if (st == GS_OK) {
                st = gs_track_restart(s, tr);
            }
            if (st != GS_OK) {
                return st;
            }
            continue;
        }
        if (!tr->kinks) {
            continue;
        }
        if ((found[0] != 0 && found[1] != 0) || (tr->partner && found[2] != 0 && found[3] != 0)) {
            /* Both flanks at one instant: the whole band crossed inside the root tolerance. */
            s->last_flag = 0;
            s->fail_time = tret;
            return GS_ERR_KINK;
        }
        int region = tr->region, region2 = tr->region2;
        for (int i = 0; i < 2; i++) {
            if (found[i] != 0) {
                region = region_after(i, found[i]);
            }
            if (tr->partner && found[2 + i] != 0) {
                region2 = region_after(i, found[2 + i]);
            }
        }
        if (region == tr->region && region2 == tr->region2) {
            continue;
        }
        if (region != tr->region) {
            tr->stats.kinks++;
        }
        tr->region = region;
        tr->region2 = region2;
        gs_status inv = gs_region_check(s, tr);
        if (inv != GS_OK) {
            return inv;
        }
        if (rec != NULL) {
            gs_record_kink(rec, tret, y[0]);
        }
        /* The right-hand side's derivative jumps at the kink; a multistep
         * method must not carry its history across it (into a closed-form
         * segment the restart waits for the segment's end). */
        gs_status st = gs_track_restart(s, tr);
        if (st != GS_OK) {
            return st;
        }
    }
    return GS_OK;
}

/* The live handles, so that gs_solver_free of a handle already freed (or of
 * a pointer that never was one) is recognised and ignored rather than freed
 * twice.  A short list under a lock: handles are made once per sweep chunk
 * or shooting run, not per point, and few are alive at once. */
static pthread_mutex_t live_lock = PTHREAD_MUTEX_INITIALIZER;
static gs_solver_t **live;
static size_t n_live, live_capacity;

static int live_add(gs_solver_t *s)
{
    int ok = 1;
    pthread_mutex_lock(&live_lock);
    if (n_live == live_capacity) {
        size_t cap = live_capacity ? 2 * live_capacity : 16;
        gs_solver_t **grown = realloc(live, cap * sizeof *grown);
        if (grown == NULL) {
            ok = 0;
        } else {
            live = grown;
            live_capacity = cap;
        }
    }
    if (ok) {
        live[n_live++] = s;
    }
    pthread_mutex_unlock(&live_lock);
    return ok;
}

/* 1 if s was live (and is no longer), 0 if it was not a live handle. */
static int live_remove(const gs_solver_t *s)
{
    int found = 0;
    pthread_mutex_lock(&live_lock);
    for (size_t i = n_live; i-- > 0;) {
        if (live[i] == s) {
            live[i] = live[--n_live];
            found = 1;
            break;
        }
    }
    pthread_mutex_unlock(&live_lock);
    return found;
}

gs_status gs_solver_new(const gs_params_t *params, const gs_backlash_t *backlash,
                        const gs_options_t *options, gs_solver_t **out)
{
    if (out == NULL) {
        return GS_ERR_NULL;
    }
    *out = NULL;
    gs_status st = gs_params_check(params);
    if (st == GS_OK) {
        st = gs_backlash_check(backlash);
    }
    if (st == GS_OK) {
        st = gs_options_check(options);
    }
    if (st != GS_OK) {
        return st;
    }
    gs_solver_t *s = calloc(1, sizeof *s);
    if (s == NULL) {
        return GS_ERR_MEMORY;
    }
    if (SUNContext_Create(GS_SUN_COMM_NULL, &s->ctx) != 0) {
        free(s);
        return GS_ERR_MEMORY;
    }
#if SUNDIALS_VERSION_MAJOR >= 7
    /* Failures are reported through gs_status; nothing is printed to stderr.
     * SUNDIALS 7 also logs its warnings (e.g. "t + h = t on the next step",
     * seen once in a full reproduction) to stdout, where a command's JSON goes:
     * they are sent nowhere (6.x's silent error handlers drop them too). */
    SUNContext_ClearErrHandlers(s->ctx);
    SUNLogger logger = NULL;
    if (SUNContext_GetLogger(s->ctx, &logger) == SUN_SUCCESS && logger != NULL) {
        (void)SUNLogger_SetWarningFilename(logger, "/dev/null");
    }
#endif
    s->params = *params;
    s->backlash = *backlash;
    s->options = *options;
    s->exponent_method = s->options.method;
    if (s->options.method == GS_METHOD_AUTO) {
        s->exponent_method = auto_method(s);
        s->options.method = s->exponent_method == GS_METHOD_VERNER ? GS_METHOD_ERK : s->exponent_method;
    }
    s->period = GS_TWO_PI / params->omega;
    if (!live_add(s)) {
        SUNContext_Free(&s->ctx);
        free(s);
        return GS_ERR_MEMORY;
    }
    *out = s;
    return GS_OK;
}

void gs_solver_free(gs_solver_t *s)
{
    if (s == NULL || !live_remove(s)) {
        return; /* NULL, freed already, or never a handle: nothing to free */
    }
    for (int i = GS_N_TRACKS - 1; i >= 0; i--) {
        track_destroy(&s->track[i]);
    }
    gs_basis_free(&s->basis);
    SUNContext_Free(&s->ctx);
    free(s);
}

gs_status gs_solver_set_params(gs_solver_t *s, const gs_params_t *params)
{
    if (s == NULL) {
        return GS_ERR_NULL;
    }
    gs_status st = gs_params_check(params);
    if (st != GS_OK) {
        return st;
    }
    s->params = *params;
    s->period = GS_TWO_PI / params->omega;
    s->basis.state = 0; /* rebuilt for the new parameters when first needed */
    return GS_OK;
}

/* The basis is a hundred times more accurate than the trajectories it serves:
 * its errors are made once per period, theirs at every step. */
#define GS_BASIS_RTOL_FACTOR 1e-2
#define GS_BASIS_MIN_RTOL 1e-13

gs_status gs_track_linear_contact(gs_solver_t *s, long n, double H, double *out)
{
    gs_track_t *tr = &s->track[GS_TRACK_BASIS];
    const double y0[6] = {1.0, 0.0, 1.0, 0.0, 0.0, 1.0};
    gs_options_t o = s->options;
    if (!tr->ready) {
        gs_status st = track_create(s, tr, s->options.method, 2, 0, 0.0);
        if (st != GS_OK) {
            return st;
        }
    }
    sunrealtype *y = N_VGetArrayPointer(tr->y);
    for (int i = 0; i < 6; i++) {
        y[i] = y0[i];
    }
    /* Region +1 throughout, with no root functions: the equation stays linear. */
    tr->kinks = 1;
    tr->region = 1;
    tr->t = 0.0;
    tr->escaped = 0;
    tr->exact_outputs = 1;
    double rtol = fmax(o.rtol * GS_BASIS_RTOL_FACTOR, GS_BASIS_MIN_RTOL);
    /* (a zoned log model's basis is integrated by ERK: with its steps kept as
     * the continuation's flows keep theirs, whose contact phases it serves) */
    if (gs_integ_reinit(tr, rhs, 0.0) != CV_SUCCESS || gs_integ_step_control(tr, 1) != 0 ||
        gs_integ_tolerances(tr, rtol, fmax(o.atol * GS_BASIS_RTOL_FACTOR, rtol * 1e-2)) != CV_SUCCESS) {
        return GS_ERR_SOLVER;
    }
    for (int k = 0; k < 6; k++) {
        out[k] = y[k];
    }
    for (long i = 1; i <= n; i++) {
        double tout = (double)i * H, tret;
        if (gs_integ_evolve(tr, tout, &tret) != CV_SUCCESS) {
            return GS_ERR_SOLVER;
        }
        tr->t = tout;
        for (int k = 0; k < 6; k++) {
            out[6 * i + k] = y[k];
        }
    }
    return GS_OK;
}

gs_status gs_solver_error(const gs_solver_t *s, int *flag, double *t)
{
    if (s == NULL || flag == NULL || t == NULL) {
        return GS_ERR_NULL;
    }
    *flag = s->last_flag;
    *t = s->fail_time;
    return GS_OK;
}

gs_status gs_solver_methods(const gs_solver_t *s, int *method, int *exponent_method)
{
    if (s == NULL || method == NULL || exponent_method == NULL) {
        return GS_ERR_NULL;
    }
    *method = s->options.method;
    *exponent_method = s->exponent_method;
    return GS_OK;
}

/* Counts are bounded so that products of them stay far from overflow. */
#define GS_MAX_PERIODS 1000000000L
#define GS_MAX_SAMPLES_PER_PERIOD 1000000L

static gs_status check_sim(const gs_sim_request_t *r, const gs_sim_output_t *o)
{
    if (!isfinite(r->x0) || !isfinite(r->v0) || r->transient < 0 || r->periods <= 0 ||
        r->transient > GS_MAX_PERIODS || r->periods > GS_MAX_PERIODS ||
        r->samples_per_period < 0 || r->samples_per_period > GS_MAX_SAMPLES_PER_PERIOD ||
        !isfinite(r->poincare_phase) || r->poincare_phase < 0.0 || r->poincare_phase >= 1.0 ||
        o->extrema_capacity < 0 || o->kinks_capacity < 0) {
        return GS_ERR_REQUEST;
    }
    if ((double)r->periods * (double)r->samples_per_period > (double)(LONG_MAX / 4)) {
        return GS_ERR_REQUEST;
    }
    if ((r->samples_per_period > 0 && (o->t == NULL || o->x == NULL || o->v == NULL)) ||
        o->poincare == NULL ||
        (r->record_extrema && o->extrema_capacity > 0 &&
         (o->extrema_t == NULL || o->extrema_x == NULL || o->extrema_v == NULL ||
          o->extrema_is_max == NULL)) ||
        (r->record_kinks && o->kinks_capacity > 0 && (o->kink_t == NULL || o->kink_x == NULL))) {
        return GS_ERR_NULL;
    }
    return GS_OK;
}

gs_status gs_simulate(gs_solver_t *s, const gs_sim_request_t *r, gs_sim_output_t *o)
{
    if (s == NULL || r == NULL || o == NULL) {
        return GS_ERR_NULL;
    }
    gs_status st = check_sim(r, o);
    if (st != GS_OK) {
        return st;
    }
    const double T = s->period;
    const long spp = r->samples_per_period;
    const long n_samples = spp > 0 ? r->periods * spp + 1 : 0;
    const double dt = spp > 0 ? T / (double)spp : 0.0;
    gs_track_t *tr = &s->track[0];
    double y0[2] = {r->x0, r->v0};
    memset(&o->stats, 0, sizeof o->stats);
    o->n_extrema = 0;
    o->n_kinks = 0;
    st = gs_track_start(s, tr, s->options.method, 0, 0, r->record_extrema, 0.0, y0);
    if (st != GS_OK) {
        return st;
    }
    gs_recorder_t rec = {
        .record_from = (double)r->transient * T,
        .ext_t = o->extrema_t, .ext_x = o->extrema_x, .ext_v = o->extrema_v,
        .ext_is_max = o->extrema_is_max,
        .ext_cap = r->record_extrema ? o->extrema_capacity : 0,
        .kink_t = o->kink_t, .kink_x = o->kink_x,
        .kink_cap = r->record_kinks ? o->kinks_capacity : 0,
    };
    st = gs_track_advance(s, tr, rec.record_from, &rec);
    long i = 0, j = 0;
    while (st == GS_OK && (i < n_samples || j < r->periods)) {
        double ts = i < n_samples ? (double)(r->transient * spp + i) * dt : INFINITY;
        double tp = j < r->periods ? ((double)(r->transient + j) + r->poincare_phase) * T : INFINITY;
        double next = ts < tp ? ts : tp;
        st = gs_track_advance(s, tr, next, &rec);
        if (st != GS_OK) {
            break;
        }
        const sunrealtype *y = N_VGetArrayPointer(tr->y);
        if (ts == next) {
            o->t[i] = ts;
            o->x[i] = y[0];
            o->v[i] = y[1];
            i++;
        }
        if (tp == next) {
            o->poincare[2 * j] = y[0];
            o->poincare[2 * j + 1] = y[1];
            j++;
        }
    }
    if (st == GS_OK && n_samples == 0) {
        st = gs_track_advance(s, tr, (double)(r->transient + r->periods) * T, &rec);
    }
    gs_track_collect_stats(tr, &o->stats);
    if (st != GS_OK) {
        return st;
    }
    const sunrealtype *y = N_VGetArrayPointer(tr->y);
    o->x_end = y[0];
    o->v_end = y[1];
    o->n_extrema = r->record_extrema ? rec.n_ext : 0;
    o->n_kinks = rec.n_kinks;
    if (o->n_extrema > o->extrema_capacity || (r->record_kinks && o->n_kinks > o->kinks_capacity)) {
        return GS_TRUNCATED;
    }
    return GS_OK;
}
