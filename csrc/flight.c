/*
 * flight.c - the dead zone's free flight in closed form.
 *
 * Inside the backlash (|x| <= 1) f = 0 and the motion obeys the linear
 *     v' + 2 h v = F_av + F_e omega^2 cos(omega t),
 * whose solution, and that of the tangent equations dx' = dv, dv' = -2h dv,
 * is known exactly.  A track in the free-flight region is advanced by
 * evaluating it, the exit |x| = 1 and the extrema v = 0 are located by a
 * bracketing root finder on the closed form, and CVODE resumes (restarted)
 * at the exit.  Integrator steps are then spent on the contact phases only.
 * Grazing exits (x touching 1 between two evaluation points) are caught
 * because every extremum of x in the flight is located and tested.
 */
#include <math.h>

#include "internal.h"

/* Closed-form evaluation points per forcing period (bounded in time too):
 * v has at most a few zeros per period, so one sign change per interval. */
#define GS_FLIGHT_POINTS_PER_PERIOD 64
#define GS_FLIGHT_MAX_DT 0.25

typedef struct {
    double t0, x0, c;           /* c = v0 - v_p(t0) */
    double a_k, P, Q, k, w;     /* F_av / 2h, particular-solution coefficients, 2h, omega */
    double sin0, cos0;
    double dx0[GS_MAX_TANGENT], dv0[GS_MAX_TANGENT];
    int n_tangent;
} flight_t;

int gs_flight_applies(const gs_solver_t *s, const gs_track_t *tr)
{
    return s->options.free_flight && s->backlash.model == GS_MODEL_DEADZONE && tr->region == 0 &&
           s->params.h > 1e-8;
}

static double v_particular(const flight_t *f, double t)
{
    return f->a_k + f->P * cos(f->w * t) + f->Q * sin(f->w * t);
}

static void flight_init(flight_t *f, const gs_solver_t *s, const gs_track_t *tr)
{
    const gs_params_t *p = &s->params;
    const sunrealtype *y = N_VGetArrayPointer(tr->y);
    double b = p->f_e * p->omega * p->omega;
    f->k = 2.0 * p->h;
    f->w = p->omega;
    double d = f->w * f->w + f->k * f->k;
    f->P = f->k * b / d;
    f->Q = f->w * b / d;
    f->a_k = p->f_av / f->k;
    f->t0 = tr->t;
    f->x0 = y[0];
    f->c = y[1] - v_particular(f, f->t0);
    f->sin0 = sin(f->w * f->t0);
    f->cos0 = cos(f->w * f->t0);
    f->n_tangent = tr->n_tangent;
    for (int j = 0; j < tr->n_tangent; j++) {
        f->dx0[j] = y[2 + 2 * j];
        f->dv0[j] = y[3 + 2 * j];
    }
}

/* x and v at t (and the tangent vectors into y when y != NULL). */
static void flight_eval(const flight_t *f, double t, double *x, double *v, sunrealtype *y)
{
    double tau = t - f->t0;
    double e = exp(-f->k * tau);
    double g = -expm1(-f->k * tau) / f->k; /* integral of e^{-k s} over [0, tau] */
    double st = sin(f->w * t), ct = cos(f->w * t);
    *v = f->a_k + f->P * ct + f->Q * st + f->c * e;
    *x = f->x0 + f->a_k * tau + (f->P * (st - f->sin0) - f->Q * (ct - f->cos0)) / f->w + f->c * g;
    if (y != NULL) {
        y[0] = *x;
        y[1] = *v;
        for (int j = 0; j < f->n_tangent; j++) {
            y[2 + 2 * j] = f->dx0[j] + f->dv0[j] * g;
            y[3 + 2 * j] = f->dv0[j] * e;
        }
    }
}

/* Value whose root is sought: x - level (what = 0) or v (what = 1). */
static double flight_g(const flight_t *f, double t, int what, double level)
{
    double x, v;
    flight_eval(f, t, &x, &v, NULL);
    return what == 0 ? x - level : v;
}

/* Root in [a, b] with g(a), g(b) of opposite signs (Illinois false position),
 * to a few ulps of t; returns the end on g(b)'s side so that the state there
 * has crossed. */
static double bracket_root(const flight_t *f, double a, double b, double ga, double gb, int what,
                           double level)
{
    int side = 0;
    for (int it = 0; it < 200 && fabs(b - a) > 4.0 * 2.2e-16 * fmax(fabs(a), fabs(b)); it++) {
        double c = (a * gb - b * ga) / (gb - ga);
        if (!(c > a && c < b)) {
            c = 0.5 * (a + b);
        }
        double gc = flight_g(f, c, what, level);
        if (gc == 0.0) {
            return c;
        }
        if ((gc > 0.0) == (gb > 0.0)) {
            b = c;
            gb = gc;
            if (side == -1) {
                ga *= 0.5;
            }
            side = -1;
        } else {
            a = c;
            ga = gc;
            if (side == 1) {
                gb *= 0.5;
            }
            side = 1;
        }
    }
    return b;
}

/* Earliest exit from |x| <= 1 in (a, b] given x, v at both ends; returns 1 and
 * *t_exit, *level when there is one.  An extremum of x in the interval is
 * located first: the exit can only be before it, or (if it stays inside) after. */
static int find_exit(const flight_t *f, double a, double xa, double va, double b, double xb, double vb,
                     gs_recorder_t *rec, int want_extrema, double *t_exit, double *level)
{
    double t_lo = a, x_lo = xa;
    if ((va > 0.0 && vb < 0.0) || (va < 0.0 && vb > 0.0)) {
        double te = bracket_root(f, a, b, va, vb, 1, 0.0);
        double xe, ve;
        flight_eval(f, te, &xe, &ve, NULL);
        double lev = xe > 0.0 ? 1.0 : -1.0;
        if (fabs(xe) > 1.0 && (x_lo - lev) * (xe - lev) < 0.0) {
            *t_exit = bracket_root(f, a, te, xa - lev, xe - lev, 0, lev);
            *level = lev;
            return 1;
        }
        if (want_extrema && rec != NULL) {
            gs_record_extremum(rec, te, xe, ve, va > 0.0);
        }
        t_lo = te;
        x_lo = xe;
    }
    for (int i = 0; i < 2; i++) {
        double lev = i == 0 ? 1.0 : -1.0;
        /* x landing exactly on the flank at b is an exit when it moves on
         * outwards (otherwise it only touches); a start exactly on the flank
         * is the entry into the flight, not an exit. */
        int onto = xb == lev && x_lo != lev && (lev > 0.0 ? vb > 0.0 : vb < 0.0);
        if ((x_lo - lev) * (xb - lev) < 0.0 || onto) {
            *t_exit = bracket_root(f, t_lo, b, x_lo - lev, xb - lev, 0, lev);
            *level = lev;
            return 1;
        }
    }
    return 0;
}

gs_status gs_flight_advance(gs_solver_t *s, gs_track_t *tr, double tout, gs_recorder_t *rec, int *exited)
{
    flight_t f;
    flight_init(&f, s, tr);
    sunrealtype *y = N_VGetArrayPointer(tr->y);
    double dt = fmin(s->period / GS_FLIGHT_POINTS_PER_PERIOD, GS_FLIGHT_MAX_DT);
    double a = tr->t, xa = y[0], va = y[1];
    *exited = 0;
    while (a < tout) {
        double b = fmin(a + dt, tout);
        double xb, vb;
        flight_eval(&f, b, &xb, &vb, NULL);
        double t_exit, level;
        if (find_exit(&f, a, xa, va, b, xb, vb, rec, tr->want_extrema, &t_exit, &level)) {
            double x, v;
            flight_eval(&f, t_exit, &x, &v, y);
            tr->t = t_exit;
            tr->region = level > 0.0 ? 1 : -1;
            tr->stats.kinks++;
            if (rec != NULL) {
                gs_record_kink(rec, t_exit, x);
            }
            *exited = 1;
            return GS_OK;
        }
        a = b;
        xa = xb;
        va = vb;
    }
    double x, v;
    flight_eval(&f, tout, &x, &v, y);
    tr->t = tout;
    return GS_OK;
}
