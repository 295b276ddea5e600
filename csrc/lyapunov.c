/*
 * lyapunov.c - Lyapunov exponents of the gear model.
 *
 * Benettin (paper eq. 11): a reference and a perturbed trajectory, each with
 * its own CVODE memory and its own dead-zone region, renormalised along their
 * separation.  Tangent: variational equations integrated with the reference
 * trajectory; f is continuous, so the tangent vectors are continuous across
 * |x| = 1 (the saltation matrix is the identity) and only f'(x) switches.
 * Early stop: once the stroboscopic point repeats with period k the exponents
 * follow from the Floquet multipliers of the k-period monodromy matrix.
 */
#include <float.h>
#include <math.h>
#include <string.h>

#include "internal.h"

#define GS_MAX_ORBIT_PERIOD 64
/* Tangent vectors are renormalised only when they leave this range (or at
 * the end of the transient): each renormalisation is an integrator restart. */
#define GS_TANGENT_LOW 1e-2
#define GS_TANGENT_HIGH 1e2

void gs_lyap_request_default(gs_lyap_request_t *r)
{
    if (r == NULL) {
        return;
    }
    memset(r, 0, sizeof *r);
    r->transient = 200;
    r->average = 300;
    r->eps0 = 1e-5;
    r->renorm_periods = 1;
    r->method = GS_LYAP_BENETTIN;
    r->max_orbit_period = 16;
    r->periodic_tol = 1e-8;
}

static gs_status check_lyap(const gs_lyap_request_t *r)
{
    if (!isfinite(r->x0) || !isfinite(r->v0) || r->transient < 0 || r->average <= 0 ||
        r->transient > 1000000000L || r->average > 1000000000L ||
        !isfinite(r->eps0) || r->eps0 <= 0.0 || r->eps0 > 1.0 || r->renorm_periods <= 0 ||
        (r->method != GS_LYAP_BENETTIN && r->method != GS_LYAP_TANGENT) ||
        (r->early_stop && (r->max_orbit_period <= 0 || r->max_orbit_period > GS_MAX_ORBIT_PERIOD ||
                           !isfinite(r->periodic_tol) || r->periodic_tol <= 0.0))) {
        return GS_ERR_REQUEST;
    }
    return GS_OK;
}

/* The last stroboscopic points, newest at index (count - 1) % size. */
typedef struct {
    double x[GS_MAX_ORBIT_PERIOD + 2], v[GS_MAX_ORBIT_PERIOD + 2];
    long count;
} strobe_history_t;

static void strobe_push(strobe_history_t *h, double x, double v)
{
    long i = h->count % (GS_MAX_ORBIT_PERIOD + 2);
    h->x[i] = x;
    h->v[i] = v;
    h->count++;
}

static int strobe_close(const strobe_history_t *h, long back_a, long back_b, double tol)
{
    const long size = GS_MAX_ORBIT_PERIOD + 2;
    long a = (h->count - 1 - back_a) % size, b = (h->count - 1 - back_b) % size;
    double scale = 1.0 + fabs(h->x[a]) + fabs(h->v[a]);
    return hypot(h->x[a] - h->x[b], h->v[a] - h->v[b]) <= tol * scale;
}

/* Smallest k <= max_k such that the two newest points both repeat k periods
 * back, or 0.  Two matches in a row keep a chance near-return in chaos from
 * passing for an orbit.  Near a period doubling a kT orbit converges slowly
 * and a multiple of k can match first, so a divisor of the match is taken
 * when it repeats within a looser tolerance: the distinct points of a true
 * orbit are far apart, not 1e3 tolerances. */
static long orbit_period(const strobe_history_t *h, long max_k, double tol)
{
    if (h->count < max_k + 2) {
        return 0;
    }
    for (long k = 1; k <= max_k; k++) {
        if (strobe_close(h, 0, k, tol) && strobe_close(h, 1, k + 1, tol)) {
            for (long d = 1; d < k; d++) {
                if (k % d == 0 && strobe_close(h, 0, d, 1e3 * tol)) {
                    return d;
                }
            }
            return k;
        }
    }
    return 0;
}

/* Exponents of the k-period orbit through (x, v) at period index n, on a
 * track the main computation does not use.  *attracting is set when the
 * orbit is stable (largest exponent < 0): only then is it the attractor the
 * trajectory has settled on, rather than a chance near-return in chaos. */
static gs_status floquet(gs_solver_t *s, gs_track_t *tr, long n, double x, double v, long k,
                         gs_lyap_result_t *res, int *attracting)
{
    const double T = s->period;
    double y0[6] = {x, v, 1.0, 0.0, 0.0, 1.0};
    gs_status st = gs_track_start(s, tr, s->options.method, 2, 0, 0, (double)n * T, y0);
    tr->exact_outputs = tr->own_roots = 1;
    if (st == GS_OK) {
        st = gs_track_advance(s, tr, (double)(n + k) * T, NULL);
    }
    gs_track_collect_stats(tr, &res->stats);
    if (st != GS_OK) {
        return st;
    }
    const sunrealtype *y = N_VGetArrayPointer(tr->y);
    double m11 = y[2], m21 = y[3], m12 = y[4], m22 = y[5];
    double trace = m11 + m22, det = m11 * m22 - m12 * m21;
    double disc = trace * trace - 4.0 * det;
    double big;
    if (disc < 0.0) {
        big = sqrt(fabs(det)); /* complex pair: both of modulus sqrt(det) */
    } else {
        double root = sqrt(disc);
        big = 0.5 * fabs(trace) + 0.5 * root;
    }
    double small = fabs(det) / big; /* the product of the multipliers is det */
    *attracting = big < 1.0;
    if (*attracting) {
        res->lambda1 = log(big) / ((double)k * T);
        res->lambda2 = log(small) / ((double)k * T);
        res->orbit_period = k;
    }
    return GS_OK;
}

static void push_running(gs_lyap_result_t *res, double value)
{
    if (res->running != NULL && res->n_running < res->running_capacity) {
        res->running[res->n_running++] = value;
    }
}

static int outside(double r)
{
    return !(r >= GS_TANGENT_LOW && r <= GS_TANGENT_HIGH);
}

gs_status gs_lyapunov(gs_solver_t *s, const gs_lyap_request_t *r, gs_lyap_result_t *res)
{
    if (s == NULL || r == NULL || res == NULL) {
        return GS_ERR_NULL;
    }
    gs_status st = check_lyap(r);
    if (st != GS_OK) {
        return st;
    }
    if (res->running_capacity < 0 || (res->running_capacity > 0 && res->running == NULL)) {
        return GS_ERR_NULL;
    }
    res->lambda1 = NAN;
    res->lambda2 = NAN;
    res->n_running = 0;
    res->periods_done = 0;
    res->orbit_period = 0;
    memset(&res->stats, 0, sizeof res->stats);

    const double T = s->period;
    const long N = r->transient + r->average;
    const int tangent = r->method == GS_LYAP_TANGENT;
    /* A smooth model's two Benettin trajectories share one integrator, so
     * they share its steps and a renormalisation costs one restart (the
     * modified cubic's kinks are root-located for each of the two); the dead
     * zone's keep their own, for their closed-form segments.  A zoned log
     * model's pair is one track too, in closed form while both trajectories
     * are outside the bands: apart, the two would be integrated through
     * their bands with errors of their own, whose difference (1e-9 at rtol
     * 1e-9) is a tenth of their distance eps0. */
    const int paired = !tangent && s->backlash.model != GS_MODEL_DEADZONE;
    gs_track_t *ref = tangent ? &s->track[2] : &s->track[0];
    gs_track_t *pert = (tangent || paired) ? NULL : &s->track[1];
    const double e = r->eps0 / sqrt(2.0);
    double y_ref[6] = {r->x0, r->v0, 1.0, 0.0, 0.0, 1.0};
    double y_pert[2] = {r->x0 + e, r->v0 + e};
    /* The largest exponent needs one tangent vector, the spectrum two. */
    const int n_tangent = tangent ? (r->spectrum ? 2 : 1) : 0;
    if (n_tangent == 1) {
        y_ref[3] = 0.0; /* (x, v, dx, dv) = (x0, v0, 1, 0) */
    }
    if (paired) {
        y_ref[2] = y_pert[0];
        y_ref[3] = y_pert[1];
    }
    st = gs_track_start(s, ref, s->exponent_method, n_tangent, paired, 0, 0.0, y_ref);
    if (st == GS_OK && pert != NULL) {
        st = gs_track_start(s, pert, s->exponent_method, 0, 0, 0, 0.0, y_pert);
    }
    ref->exact_outputs = ref->own_roots = 1;
    if (pert != NULL) {
        pert->exact_outputs = pert->own_roots = 1;
    }
    double acc1 = 0.0, acc2 = 0.0;
    strobe_history_t hist;
    hist.count = 0;
    long n;
    for (n = 1; st == GS_OK && n <= N; n++) {
        const double t = (double)n * T;
        st = gs_track_advance(s, ref, t, NULL);
        if (st == GS_OK && pert != NULL) {
            st = gs_track_advance(s, pert, t, NULL);
        }
        if (st != GS_OK) {
            break;
        }
        res->periods_done = n;
        sunrealtype *y = N_VGetArrayPointer(ref->y);
        if (r->early_stop) {
            strobe_push(&hist, y[0], y[1]);
            long k = orbit_period(&hist, r->max_orbit_period, r->periodic_tol);
            if (k > 0) {
                int attracting = 0;
                st = floquet(s, tangent ? &s->track[1] : &s->track[2], n, y[0], y[1], k, res,
                             &attracting);
                if (st != GS_OK || attracting) {
                    res->periods_done = n + k;
                    break;
                }
            }
        }
        const int in_window = n > r->transient;
        const int boundary = n == r->transient || n == N ||
                             (n - (in_window ? r->transient : 0)) % r->renorm_periods == 0;
        if (!boundary) {
            continue;
        }
        const double elapsed = (double)(n - r->transient) * T;
        if (tangent) {
            /* Gram-Schmidt of the tangent matrix W = Q R (one column without spectrum). */
            double r11 = hypot(y[2], y[3]);
            double q1x = y[2] / r11, q1v = y[3] / r11;
            double proj = 0.0, w2x = 0.0, w2v = 1.0, r22 = 1.0;
            if (n_tangent == 2) {
                proj = q1x * y[4] + q1v * y[5];
                w2x = y[4] - proj * q1x;
                w2v = y[5] - proj * q1v;
                r22 = hypot(w2x, w2v);
            }
            if (!(r11 > 0.0 && r22 > 0.0 && isfinite(r11) && isfinite(r22))) {
                st = GS_ERR_DIVERGED;
                s->fail_time = t;
                break;
            }
            if (in_window) {
                push_running(res, (acc1 + log(r11)) / elapsed);
            }
            if (n == N) {
                res->lambda1 = (acc1 + log(r11)) / elapsed;
                if (r->spectrum) {
                    res->lambda2 = (acc2 + log(r22)) / elapsed;
                }
                break;
            }
            if (n == r->transient || outside(r11) || outside(r22) || outside(fabs(proj) + 1.0)) {
                if (in_window) {
                    acc1 += log(r11);
                    acc2 += log(r22);
                }
                y[2] = q1x;
                y[3] = q1v;
                if (n_tangent == 2) {
                    y[4] = w2x / r22;
                    y[5] = w2v / r22;
                }
                st = gs_track_restart(s, ref);
            }
        } else {
            sunrealtype *yp = paired ? y + 2 : N_VGetArrayPointer(pert->y);
            double dx = yp[0] - y[0], dv = yp[1] - y[1];
            double d = hypot(dx, dv);
            if (!(d > 0.0)) {
                d = DBL_MIN; /* trajectories merged exactly: as contracting as representable */
            }
            if (in_window) {
                acc1 += log(d / r->eps0);
                push_running(res, acc1 / elapsed);
                if (n == N) {
                    res->lambda1 = acc1 / elapsed;
                    break;
                }
            }
            yp[0] = y[0] + r->eps0 * dx / d;
            yp[1] = y[1] + r->eps0 * dv / d;
            if (paired) {
                gs_track_locate(s, ref, 1);
                st = gs_track_restart(s, ref);
            } else {
                gs_track_locate(s, pert, 0);
                st = gs_track_restart(s, pert);
            }
        }
    }
    gs_track_collect_stats(ref, &res->stats);
    if (pert != NULL) {
        gs_track_collect_stats(pert, &res->stats);
    }
    return st;
}
