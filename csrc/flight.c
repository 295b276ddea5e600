/*
 * flight.c - closed-form segments of the dead-zone trajectory.
 *
 * Inside the backlash (|x| <= 1) f = 0 and the motion obeys the linear
 *     v' + 2 h v = F_av + F_e omega^2 cos(omega t),
 * whose solution, and that of the tangent equations dx' = dv, dv' = -2h dv,
 * is known exactly.  In contact the motion is linear too, and contact.c gives
 * it from a basis computed once per parameter point.  A track in such a
 * segment is advanced by evaluating it: the end of the segment (x reaching a
 * flank) and the extrema v = 0 are located by a bracketing root finder on the
 * closed form, and the next segment (or the integrator, restarted) takes over.
 * Grazing (x touching a flank between two evaluation points) is caught
 * because every extremum of x is located and tested.  The evaluation points
 * lie further apart where a bound on |v'| proves that nothing can hide
 * between them (reach; what it saves is measured in
 * benchmarks/RESULTS.md).
 *
 * A zoned log model (internal.h, gs_flat_edge) uses the same segments
 * outside its bands, where its equation is the dead zone's in double
 * precision: the flight ends at the bands' inner edges |x| = 1 - edge,
 * contact at their outer edges |x| = 1 + edge, and the band is integrated.
 */
#include <math.h>

#include "internal.h"

/* Closed-form evaluation points per forcing period (bounded in time too):
 * in flight v has at most a few zeros per period, in contact it oscillates
 * with about the natural period 2 pi (>= 25 intervals), so an interval holds
 * at most one sign change of v. */
#define GS_FLIGHT_POINTS_PER_PERIOD 64
#define GS_FLIGHT_MAX_DT 0.25
/* Where a bound on |v'| proves that no crossing can hide inside a step (the
 * flight and the contact basis, reach), the step grows past the fixed
 * one: by this fraction of what the bound allows (the margin for rounding),
 * at most GS_SAFE_STEP_MAX fixed steps (a root's bracket, and so its Illinois
 * iterations, stays short; 16 x 1/64 keeps a step within a quarter period). */
#define GS_SAFE_STEP_FRACTION 0.9
#define GS_SAFE_STEP_MAX 16.0
/* A step is halved at most this often to rule out a close pair of extrema
 * (pair_may_hide): 2^-52 of the fixed step is below the time's rounding. */
#define GS_MAX_HALVINGS 52
/* As the integrator's GS_STATE_LIMIT: beyond it the motion has escaped. */
#define GS_CLOSED_STATE_LIMIT 1e100

typedef struct {
    double P, Q, w, phase, sin0, cos0; /* particular-solution coefficients, (j + 1) omega, sin, cos at t0 */
} harmonic_t;

typedef struct {
    double t0, x0, c;           /* c = v0 - v_p(t0) */
    double a_k, P, Q, k, w;     /* F_av / 2h, particular-solution coefficients, 2h, omega */
    double sin0, cos0;
    double dx0[GS_MAX_TANGENT], dv0[GS_MAX_TANGENT];
    double vdot_harmonics;      /* the harmonics' part of a bound on |v'| (flight_vdot_harmonics) */
    int n_tangent;
    int n_extra;                /* the transmission error's higher harmonics */
    harmonic_t extra[GS_MAX_HARMONICS];
} flight_t;

int gs_closed_applies(gs_solver_t *s, const gs_track_t *tr)
{
    if (tr->zoned) {
        /* (gs_zoned checked the closed forms' conditions) */
        return tr->band == 0 && (!tr->partner || tr->band2 == 0);
    }
    if (s->backlash.model != GS_MODEL_DEADZONE) {
        return 0;
    }
    if (tr->region == 0) {
        return s->options.free_flight && s->params.h > 1e-8;
    }
    /* a rectangular stiffness's contact is closed-form piece by piece */
    if (s->params.rect) {
        return s->options.contact_basis && s->params.h > 1e-8; /* (undamped: a resonant piece has no closed form) */
    }
    return s->options.contact_basis && gs_contact_ready(s);
}

static double v_particular(const flight_t *f, double t)
{
    double v = f->a_k + f->P * cos(f->w * t) + f->Q * sin(f->w * t);
    for (int j = 0; j < f->n_extra; j++) {
        const harmonic_t *e = &f->extra[j];
        double th = e->w * t + e->phase;
        v += e->P * cos(th); /* term by term, as the first harmonic's */
        v += e->Q * sin(th);
    }
    return v;
}

static void flight_init(flight_t *f, const gs_solver_t *s, const gs_member_t *tr)
{
    const gs_params_t *p = &s->params;
    const sunrealtype *y = tr->y;
    double b = p->f_e * p->omega * p->omega;
    f->k = 2.0 * p->h;
    f->w = p->omega;
    double d = f->w * f->w + f->k * f->k;
    f->P = f->k * b / d;
    f->Q = f->w * b / d;
    f->a_k = p->f_av / f->k;
    /* v' + k v = b cos(w t + phase) has the particular solution
     * (k b cos + w b sin) / (w^2 + k^2), harmonic by harmonic */
    f->n_extra = p->n_error;
    for (int j = 0; j < p->n_error; j++) {
        harmonic_t *e = &f->extra[j];
        e->w = (double)(j + 1) * p->omega;
        e->phase = p->error_phase[j];
        double be = p->error_amp[j] * e->w * e->w, de = e->w * e->w + f->k * f->k;
        e->P = f->k * be / de;
        e->Q = e->w * be / de;
        e->sin0 = sin(e->w * tr->t + e->phase);
        e->cos0 = cos(e->w * tr->t + e->phase);
    }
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
static void flight_eval(gs_segment_t *seg, double t, double *x, double *v, sunrealtype *y)
{
    const flight_t *f = seg->data;
    double tau = t - f->t0;
    double e = exp(-f->k * tau);
    double g = -expm1(-f->k * tau) / f->k; /* integral of e^{-k s} over [0, tau] */
    double st = sin(f->w * t), ct = cos(f->w * t);
    double vv = f->a_k + f->P * ct + f->Q * st;
    double xx = f->x0 + f->a_k * tau + (f->P * (st - f->sin0) - f->Q * (ct - f->cos0)) / f->w;
    for (int j = 0; j < f->n_extra; j++) {
        const harmonic_t *h = &f->extra[j];
        double th = h->w * t + h->phase, sj = sin(th), cj = cos(th);
        vv += h->P * cj; /* term by term, as the first harmonic's */
        vv += h->Q * sj;
        xx += (h->P * (sj - h->sin0) - h->Q * (cj - h->cos0)) / h->w;
    }
    *v = vv + f->c * e;
    *x = xx + f->c * g;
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
typedef struct {
    gs_segment_t *seg;
    int what;
    double level;
} seg_probe_t;

static double seg_g(void *ctx, double t)
{
    const seg_probe_t *p = ctx;
    double x, v;
    p->seg->eval(p->seg, t, &x, &v, NULL);
    return p->what == 0 ? x - p->level : v;
}

/* Root in [a, b] with g(a), g(b) of opposite signs, to a few ulps of t; the
 * end on g(b)'s side, so that the state there has crossed. */
static double bracket_root(gs_segment_t *seg, double a, double b, double ga, double gb, int what,
                           double level)
{
    seg_probe_t p = {seg, what, level};
    return gs_illinois(seg_g, &p, a, b, ga, gb, 4.0 * 2.2e-16, 0.0);
}

/* A crossing of a flank slower than this (in the dead zone's units, where
 * the backlash is 1 and speeds are of order omega) is a touch. */
#define GS_TOUCH_SPEED 1e-9
/* ... and so is one whose excursion past the flank, v^2 / 2|x''| with x''
 * turning it back, is at most this deep.  The force beyond the flank is at
 * most k times the depth, over the excursion's 2 sqrt(2 depth / |x''|): a
 * velocity change below 1e-16 for any |x''| above 1e-6, far inside any
 * tolerance; and an integrated phase started on the flank (its root
 * function zero there, so inactive until it moves away) missed the exit of
 * such an excursion, a few ulps deep, within its first step. */
#define GS_TOUCH_DEPTH 1e-12

/* Whether reaching the level x at t with velocity v, out of the segment's
 * region along out_sign, is a grazing touch. */
static int touches(const gs_solver_t *s, const gs_track_t *tr, double t, double x, double v, double out_sign)
{
    const double v_out = v * out_sign;
    if (v_out <= GS_TOUCH_SPEED) {
        return 1;
    }
    const gs_params_t *p = &s->params;
    double k, F;
    gs_excitation(p, t, &k, &F);
    if (p->rect) {
        k = tr->stiff_high ? p->rect_high : p->rect_low;
    }
    const double a_out = (F - 2.0 * p->h * v - k * gs_backlash_f(&s->backlash, x)) * out_sign;
    return a_out < 0.0 && v_out * v_out <= -2.0 * a_out * GS_TOUCH_DEPTH;
}

/* Earliest end of the segment in (a, b] given x, v at both ends; returns 1
 * and the index of the level reached in *which and its time in *t_exit when
 * there is one.  An extremum of x in the interval is located first: the
 * segment can only end before it, or (if it stays) after. */
static int find_exit(gs_segment_t *seg, double a, double xa, double va, double b, double xb, double vb,
                     gs_recorder_t *rec, int want_extrema, double *t_exit, int *which)
{
    double t_lo = a, x_lo = xa;
    if ((va > 0.0 && vb < 0.0) || (va < 0.0 && vb > 0.0)) {
        double te = bracket_root(seg, a, b, va, vb, 1, 0.0);
        double xe, ve;
        seg->eval(seg, te, &xe, &ve, NULL);
        for (int i = 0; i < seg->n_levels; i++) {
            double lev = seg->level[i];
            if ((x_lo - lev) * (xe - lev) < 0.0) {
                *t_exit = bracket_root(seg, a, te, xa - lev, xe - lev, 0, lev);
                *which = i;
                return 1;
            }
        }
        if (want_extrema && rec != NULL) {
            gs_record_extremum(rec, te, xe, ve, va > 0.0);
        }
        t_lo = te;
        x_lo = xe;
        for (int i = 0; i < seg->n_levels; i++) {
            if (xa == seg->level[i] && (xe - xa) * seg->out_sign[i] >= 0.0) {
                /* Entered exactly on the flank, and the extremum right after
                 * is not inside: the excursion past the flank is rounding, so
                 * the extremum counts as on it (below, the segment then ends
                 * there if x goes on outside, and goes on if x comes back). */
                x_lo = xa;
            }
        }
    }
    for (int i = 0; i < seg->n_levels; i++) {
        double lev = seg->level[i];
        /* x landing exactly on the flank at b ends the segment when it moves
         * on across (otherwise it only touches); a start exactly on the flank
         * is the entry into the segment, not its end. */
        int onto = xb == lev && x_lo != lev && vb * seg->out_sign[i] > 0.0;
        if (x_lo == lev && (xb - lev) * seg->out_sign[i] > 0.0) {
            /* Entered exactly on the flank and already back out at b: a
             * grazing touch, whose excursion into this region is below
             * rounding, so the segment ends where it began (without this
             * the segment's closed form would run on outside its region). */
            *t_exit = t_lo;
            *which = i;
            return 1;
        }
        if ((x_lo - lev) * (xb - lev) < 0.0 || onto) {
            *t_exit = bracket_root(seg, t_lo, b, x_lo - lev, xb - lev, 0, lev);
            *which = i;
            return 1;
        }
    }
    return 0;
}

/* Contact under a rectangular stiffness: between two switches k is constant
 * and z = x - r obeys z'' + 2h z' + k z = F(t), solved in closed form: the
 * particular solution harmonic by harmonic, the homogeneous part (and the
 * tangent vectors) through exp(A tau), A = [[0, 1], [-k, -2h]]. */
typedef struct {
    double t0, r, k, h, zp0;   /* piece start, flank, stiffness, damping, F_av / k */
    int n_vec, n_h;
    double c[1 + GS_MAX_TANGENT][2]; /* homogeneous parts at t0 (the state's, the tangents) */
    double w[GS_MAX_HARMONICS + 1], phase[GS_MAX_HARMONICS + 1], C[GS_MAX_HARMONICS + 1],
        S[GS_MAX_HARMONICS + 1];
} piece_t;

/* exp(A tau) = e^{-h tau} [cos(b tau) I + sin(b tau) / b (A + h I)], b^2 = k - h^2
 * (cosh and sinh when overdamped). */
static void piece_exp(const piece_t *q, double tau, double E[4])
{
    double d = q->k - q->h * q->h, e = exp(-q->h * tau), c, sn;
    if (d > 0.0) {
        double b = sqrt(d);
        c = cos(b * tau);
        sn = sin(b * tau) / b;
    } else if (d < 0.0) {
        double b = sqrt(-d);
        c = cosh(b * tau);
        sn = sinh(b * tau) / b;
    } else {
        c = 1.0;
        sn = tau;
    }
    E[0] = e * (c + sn * q->h);
    E[1] = e * sn;
    E[2] = -e * sn * q->k;
    E[3] = e * (c - sn * q->h);
}

static void piece_particular(const piece_t *q, double t, double *z, double *dz)
{
    double zz = q->zp0, dd = 0.0;
    for (int m = 0; m < q->n_h; m++) {
        double th = q->w[m] * t + q->phase[m], cs = cos(th), sn = sin(th);
        zz += q->C[m] * cs + q->S[m] * sn;
        dd += q->w[m] * (q->S[m] * cs - q->C[m] * sn);
    }
    *z = zz;
    *dz = dd;
}

static void piece_eval(gs_segment_t *seg, double t, double *x, double *v, sunrealtype *y)
{
    const piece_t *q = seg->data;
    double E[4], z, dz;
    piece_exp(q, t - q->t0, E);
    piece_particular(q, t, &z, &dz);
    *x = q->r + z + E[0] * q->c[0][0] + E[1] * q->c[0][1];
    *v = dz + E[2] * q->c[0][0] + E[3] * q->c[0][1];
    if (y != NULL) {
        y[0] = *x;
        y[1] = *v;
        for (int j = 1; j < q->n_vec; j++) {
            y[2 * j] = E[0] * q->c[j][0] + E[1] * q->c[j][1];
            y[2 * j + 1] = E[2] * q->c[j][0] + E[3] * q->c[j][1];
        }
    }
}

static void piece_segment(const gs_solver_t *s, const gs_member_t *tr, gs_segment_t *seg, piece_t *q)
{
    const gs_params_t *p = &s->params;
    const sunrealtype *y = tr->y;
    q->t0 = tr->t;
    q->r = (double)tr->region;
    q->k = tr->stiff_high ? p->rect_high : p->rect_low;
    q->h = p->h;
    q->zp0 = p->f_av / q->k;
    /* the forcing's harmonics: f_e's first, then the error's (b cos(w t + phase) each) */
    q->n_h = 0;
    for (int m = -1; m < p->n_error; m++) {
        double amp = m < 0 ? p->f_e : p->error_amp[m];
        double w = (double)(m < 0 ? 1 : m + 1) * p->omega;
        double b = amp * w * w, re = q->k - w * w, im = 2.0 * q->h * w, dd = re * re + im * im;
        q->w[q->n_h] = w;
        q->phase[q->n_h] = m < 0 ? 0.0 : p->error_phase[m];
        q->C[q->n_h] = b * re / dd;
        q->S[q->n_h] = b * im / dd;
        q->n_h++;
    }
    double z, dz;
    piece_particular(q, q->t0, &z, &dz);
    q->n_vec = 1 + tr->n_tangent;
    q->c[0][0] = y[0] - q->r - z;
    q->c[0][1] = y[1] - dz;
    for (int j = 1; j < q->n_vec; j++) {
        q->c[j][0] = y[2 * j];
        q->c[j][1] = y[2 * j + 1];
    }
    seg->eval = piece_eval;
    seg->data = q;
    seg->vdot_bound = NULL; /* sampled at the fixed step */
    gs_contact_levels(seg, q->r, tr->zoned, gs_flat_edge(&s->backlash));
}

/* The particular solution's part of a bound on |v'| over the flight: its
 * derivative is, harmonic by harmonic, at most w (|P| + |Q|). */
static double flight_vdot_harmonics(const flight_t *f)
{
    double m = f->w * (fabs(f->P) + fabs(f->Q));
    for (int j = 0; j < f->n_extra; j++) {
        m += f->extra[j].w * (fabs(f->extra[j].P) + fabs(f->extra[j].Q));
    }
    return m;
}

/* A bound on |v'| from t on: the harmonics' part plus the decaying part's
 * -k c e^{-k (t - t0)}, at most k |c| e^{-k (t - t0)} from t on (k = 2h > 0
 * where the flight is closed-form); local, since a long flight's decayed
 * part would otherwise hold the bound (and pair_may_hide's steps) at the
 * size of its start. */
static double flight_vdot_bound(const gs_segment_t *seg, double t, double x, double v, double *window)
{
    (void)x; /* from the closed form's coefficients, valid for all later times */
    (void)v;
    const flight_t *f = seg->data;
    *window = INFINITY;
    return f->vdot_harmonics + f->k * fabs(f->c) * exp(-f->k * fmax(t - f->t0, 0.0));
}

static void flight_segment(const gs_solver_t *s, const gs_member_t *tr, gs_segment_t *seg, flight_t *f)
{
    flight_init(f, s, tr);
    f->vdot_harmonics = flight_vdot_harmonics(f);
    seg->eval = flight_eval;
    seg->data = f;
    seg->vdot_bound = flight_vdot_bound;
    seg->n_levels = 2;
    /* the dead zone's flanks, or a zoned track's bands' inner edges */
    double edge = tr->zoned ? 1.0 - gs_flat_edge(&s->backlash) : 1.0;
    seg->level[0] = edge;
    seg->level[1] = -edge;
    seg->next_region[0] = 1;
    seg->next_region[1] = -1;
    seg->next_band[0] = tr->zoned ? 1 : 0;
    seg->next_band[1] = tr->zoned ? -1 : 0;
    seg->out_sign[0] = 1;
    seg->out_sign[1] = -1;
}

/* The segment a member starts in: the flight, a rectangular stiffness's
 * piece, or the contact basis's phase (its data kept beside it). */
typedef struct {
    gs_segment_t seg;
    flight_t f;
    gs_contact_t c;
    piece_t q;
} closed_t;

static gs_member_t member_of(const gs_track_t *tr, int j)
{
    gs_member_t m = {tr->t, N_VGetArrayPointer(tr->y) + 2 * j, j ? 0 : tr->n_tangent,
                     j ? tr->region2 : tr->region, tr->zoned, tr->stiff_high};
    return m;
}

static void closed_begin(gs_solver_t *s, const gs_member_t *m, closed_t *k)
{
    if (m->region == 0) {
        flight_segment(s, m, &k->seg, &k->f);
    } else if (s->params.rect) {
        piece_segment(s, m, &k->seg, &k->q);
    } else {
        gs_contact_segment(s, m, &k->seg, &k->c);
    }
}

/* The closed forms' evaluation step: the excitation's harmonic m makes v
 * oscillate m times faster. */
static double closed_dt(const gs_solver_t *s)
{
    return fmin(s->period / (GS_FLIGHT_POINTS_PER_PERIOD * gs_excitation_order(&s->params)), GS_FLIGHT_MAX_DT);
}

/* What a bound M on |v'| over [a, a + *window] (0 where the segment has
 * none) proves past a, where x = xa, v = va, within the window: within
 * *d_sign = |va| / M v keeps its sign, so x is monotone and crosses each
 * level at most once (and no extremum lies inside); within *d_level, where
 * |va| d + M d^2 / 2 is the distance to the nearest level, x cannot reach a
 * level at all. */
static double reach(const gs_segment_t *seg, double a, double xa, double va, double *d_sign,
                    double *d_level, double *window)
{
    *d_sign = *d_level = *window = 0.0;
    const double M = seg->vdot_bound != NULL ? seg->vdot_bound(seg, a, xa, va, window) : 0.0;
    if (!(M > 0.0)) {
        return 0.0;
    }
    double av = fabs(va), dist = INFINITY;
    for (int i = 0; i < seg->n_levels; i++) {
        dist = fmin(dist, fabs(xa - seg->level[i]));
    }
    *d_sign = av / M;
    *d_level = 2.0 * dist / (av + sqrt(av * av + 2.0 * M * dist));
    return M;
}

/* Whether v, of one sign at both ends of [a, b] (va, vb), may change sign
 * twice inside (a close pair of extrema, which the ends do not show): only
 * where it has the time to reach zero and come back, |va| + |vb| <= M (b - a),
 * and where such a pair could matter: between two zeros of v at most d =
 * b - a apart x moves by at most M d^2 / 4, so a pair (and a flank touched
 * between them) at most GS_TOUCH_DEPTH deep is a touch.  Without that floor
 * a step starting just past an extremum (va a rounding away from zero, so
 * |va| + |vb| about |x''| d <= M d at any d) was halved to an ulp, and the
 * next one too: a flow on the dead zone's grazing curve crawled for hours. */
static int pair_may_hide(double M, double a, double va, double b, double vb)
{
    const double d = b - a;
    return M > 0.0 && va * vb > 0.0 && fabs(va) + fabs(vb) <= M * d && 0.25 * M * d * d > GS_TOUCH_DEPTH;
}

/* Advances a track in closed form: one member, or a zoned Benettin pair
 * (a log model's two trajectories in one integrator, y = (x, v, x', v'))
 * while both lie outside the bands, each in its own segment over the same
 * evaluation points, until the first of them reaches a band, where the pair
 * is integrated again (so that in the bands the two share the integrator's
 * steps and their errors).  A pair records no extrema or kinks (the
 * exponents need none), and a grazing touch of a band's edge is taken for
 * an entry, the band's integration sorting it out. */
gs_status gs_closed_advance(gs_solver_t *s, gs_track_t *tr, double tout, gs_recorder_t *rec, int *exited)
{
    const int n = tr->partner ? 2 : 1;
    int *const region[2] = {&tr->region, &tr->region2};
    int *const band[2] = {&tr->band, &tr->band2};
    closed_t k[2];
    /* a rectangular stiffness's contact: one closed-form piece per switch
     * interval (a single flight does not depend on the stiffness; a pair's
     * members restart together at every switch, whatever their segments) */
    double t_switch = INFINITY;
    if (s->params.rect && (n == 2 || tr->region != 0)) {
        tr->stiff_high = gs_rect_high(&s->params, tr->t);
        t_switch = gs_rect_next_switch(&s->params, tr->t);
    }
    for (int j = 0; j < n; j++) {
        gs_member_t m = member_of(tr, j);
        closed_begin(s, &m, &k[j]);
    }
    sunrealtype *y = N_VGetArrayPointer(tr->y);
    const double dt = closed_dt(s);
    double a = tr->t, xa[2], va[2];
    for (int j = 0; j < n; j++) {
        xa[j] = y[2 * j];
        va[j] = y[2 * j + 1];
    }
    *exited = 0;
    const int extrema = n == 1 && tr->want_extrema && rec != NULL;
    while (a < tout) {
        /* the fixed step, longer where the bound proves that nothing can hide
         * (with extrema to record, only that v keeps its sign) */
        double step = GS_SAFE_STEP_MAX * dt, M[2], d_sign[2], d_level[2];
        for (int j = 0; j < n; j++) {
            double window;
            M[j] = reach(&k[j].seg, a, xa[j], va[j], &d_sign[j], &d_level[j], &window);
            double d = extrema ? d_sign[j] : fmax(d_sign[j], d_level[j]);
            step = fmin(step, fmax(dt, fmin(GS_SAFE_STEP_FRACTION * d, window)));
        }
        double b = fmin(fmin(a + step, tout), t_switch);
        if (!(b > a)) {
            s->last_flag = 0; /* dt lost against a: no progress is possible */
            s->fail_time = a;
            return GS_ERR_KINK;
        }
        double xb[2], vb[2];
        for (int halving = 0;; halving++) {
            for (int j = 0; j < n; j++) {
                k[j].seg.eval(&k[j].seg, b, &xb[j], &vb[j], NULL);
                if (!(fabs(xb[j]) < GS_CLOSED_STATE_LIMIT && fabs(vb[j]) < GS_CLOSED_STATE_LIMIT)) {
                    /* Only a contact phase can grow (a parametrically unstable one). */
                    s->last_flag = 0;
                    s->fail_time = b;
                    return GS_ERR_DIVERGED;
                }
            }
            tr->stats.closed_steps += n;
            /* Even the fixed step can hold a close pair of extrema (v dipping
             * across zero and back) and a crossing between them: where the
             * bound leaves room for one, and it matters (extrema to record, or
             * a level within reach), the step is halved until the bound rules
             * it out or v's sign shows it.  (With no sign change in (a, b)
             * the halving ends after log2(M dt / |va|) halvings.) */
            int hidden = 0;
            for (int j = 0; j < n; j++) {
                hidden |= pair_may_hide(M[j], a, va[j], b, vb[j]) &&
                          (extrema || b - a > GS_SAFE_STEP_FRACTION * d_level[j]);
            }
            if (!hidden || halving == GS_MAX_HALVINGS) {
                break;
            }
            b = a + 0.5 * (b - a);
        }
        /* the first exit of any member (a single track's extrema recorded on the way) */
        double t_exit = INFINITY;
        int who = -1, which = 0;
        for (int j = 0; j < n; j++) {
            double t_j;
            int w_j;
            if (find_exit(&k[j].seg, a, xa[j], va[j], b, xb[j], vb[j], n == 1 ? rec : NULL,
                          n == 1 && tr->want_extrema, &t_j, &w_j) &&
                t_j < t_exit) {
                t_exit = t_j;
                who = j;
                which = w_j;
            }
        }
        if (who >= 0) {
            double x = 0.0, v = 0.0;
            for (int j = 0; j < n; j++) {
                double xj, vj;
                k[j].seg.eval(&k[j].seg, t_exit, &xj, &vj, y + 2 * j);
                if (j == who) {
                    x = xj;
                    v = vj;
                }
            }
            const gs_segment_t *seg = &k[who].seg;
            int from = *region[who];
            *region[who] = seg->next_region[which];
            *band[who] = seg->next_band[which];
            if (n == 1 && t_exit > a && touches(s, tr, t_exit, seg->level[which], v, seg->out_sign[which]) &&
                !gs_closed_applies(s, tr)) {
                /* Reached the flank at an extremum, crossing at most at
                 * GS_TOUCH_SPEED or at most GS_TOUCH_DEPTH deep: a grazing
                 * touch, whose excursion no integrator resolves.  An
                 * integrated phase cannot start there: its root function is zero on the flank, CVODE
                 * deactivates such a root until it moves away, and would
                 * take the motion's leaving for its start.  This segment
                 * goes on from the flank instead. */
                tr->region = from;
                tr->band = 0;
                a = t_exit;
                xa[0] = seg->level[which];
                va[0] = v;
                continue;
            }
            tr->t = t_exit;
            if (!tr->zoned) { /* a band's edge is not a kink of the model */
                tr->stats.kinks++;
                if (rec != NULL) {
                    gs_record_kink(rec, t_exit, x);
                }
            }
            *exited = 1;
            return GS_OK;
        }
        if (b == t_switch && b < tout) {
            /* the stiffness switches: the state (tangents too) is continuous
             * there, and the next pieces start from it */
            for (int j = 0; j < n; j++) {
                k[j].seg.eval(&k[j].seg, b, &xb[j], &vb[j], y + 2 * j);
            }
            tr->t = b;
            tr->stats.switches++;
            tr->stiff_high = gs_rect_high(&s->params, b);
            t_switch = gs_rect_next_switch(&s->params, b);
            for (int j = 0; j < n; j++) {
                gs_member_t m = member_of(tr, j);
                closed_begin(s, &m, &k[j]);
            }
        }
        a = b;
        for (int j = 0; j < n; j++) {
            xa[j] = xb[j];
            va[j] = vb[j];
        }
    }
    for (int j = 0; j < n; j++) {
        double x, v;
        k[j].seg.eval(&k[j].seg, tout, &x, &v, y + 2 * j);
    }
    tr->t = tout;
    return GS_OK;
}
