/*
 * dopri5.c - a hand-written Dormand-Prince 5(4) integrator of the gear model,
 * the yardstick for what an explicit Runge-Kutta method can cost per point.
 * It is a benchmark's reference, not a code path of gearsun.
 *
 * The largest Lyapunov exponent three ways, each integrated one forcing
 * period at a time (the last step shortened to land on the period's end),
 * renormalised after every period:
 *   yard_lyapunov          the paper's two trajectories (eq. 11), each a
 *                          2-component system with its own steps;
 *   yard_lyapunov_shared   the same two trajectories as one 4-component
 *                          system sharing one step sequence (the least work
 *                          the paper's algorithm allows: what gearsun does);
 *   yard_lyapunov_tangent  the state and one tangent vector of the
 *                          variational equation, the error measured on the
 *                          state alone (as gearsun's tangent method);
 *   yard_lyapunov_kinks,   the shared and the tangent version for the
 *   yard_lyapunov_tangent_kinks  modified cubic with its kinks |a2 x| = 1
 *                          located, as gearsun locates them: f on the
 *                          branch of each trajectory's region, a crossing
 *                          found on the step's dense output (Hairer's
 *                          continuous extension), the step cut there, and
 *                          the integration continued from the kink on the
 *                          new branch with the step size it had (the least
 *                          a one-step method needs: one new f evaluation).
 * Error control as in Hairer, Norsett & Wanner's DOPRI5: the RMS norm of the
 * embedded error against atol + rtol max(|y_old|, |y_new|), PI step control
 * (beta = 0.04, safety 0.9, step ratio in [0.2, 10]); the step size is carried
 * from one period to the next (a one-step method needs no restart).  The
 * log model's softplus and sigmoid skip exp and log1p where they equal their
 * limits to below 4.3e-18 (|z| > 40), as gearsun's do.
 *
 *   cc -O2 -shared -fPIC -o libdopri5.so dopri5.c -lm
 */
#include <math.h>

typedef struct {
    int model;            /* 1 cubic, 2 modified cubic, 3 log, 4 linear (gearsun's numbering) */
    double a1, a2, a3;
    double h, alpha, f_av, f_e, omega;
} yard_model_t;

#define FLAT 40.0

static double softplus(double z)
{
    if (z > FLAT) return z;
    if (z < -FLAT) return 0.0;
    return (z > 0.0 ? z : 0.0) + log1p(exp(-fabs(z)));
}

static double sigmoid(double z)
{
    if (z > FLAT) return 1.0;
    if (z < -FLAT) return 0.0;
    if (z >= 0.0) return 1.0 / (1.0 + exp(-z));
    double e = exp(z);
    return e / (1.0 + e);
}

/* The modified cubic's region: -1 for a2 x < -1, 0 for |a2 x| <= 1, +1 above. */
static int region_of(const yard_model_t *m, double x)
{
    double u = m->a2 * x;
    return u > 1.0 ? 1 : (u < -1.0 ? -1 : 0);
}

/* The modified cubic on the branch of region r, continued smoothly past its
 * kinks (|u - 1| - |u + 1| is -2, -2u or 2 there). */
static double modcubic_branch(const yard_model_t *m, double x, int r)
{
    return m->a1 * (r == 0 ? -2.0 * m->a2 * x : -2.0 * r) + m->a3 * x * x * x;
}

static double modcubic_branch_df(const yard_model_t *m, double x, int r)
{
    return (r == 0 ? -2.0 * m->a1 * m->a2 : 0.0) + 3.0 * m->a3 * x * x;
}

static double backlash(const yard_model_t *m, double x)
{
    switch (m->model) {
    case 1: return m->a1 * x + m->a2 * x * x * x;
    case 2: return m->a1 * (fabs(m->a2 * x - 1.0) - fabs(m->a2 * x + 1.0)) + m->a3 * x * x * x;
    case 3: return (softplus(m->a1 * (x - 1.0)) - softplus(-m->a1 * (x + 1.0))) / m->a1;
    default: return x;
    }
}

static double backlash_df(const yard_model_t *m, double x)
{
    switch (m->model) {
    case 1: return m->a1 + 3.0 * m->a2 * x * x;
    case 2: {
        double u = m->a2 * x;
        return m->a1 * m->a2 * ((u > 1.0) - (u < 1.0) - (u > -1.0) + (u < -1.0)) + 3.0 * m->a3 * x * x;
    }
    case 3: return sigmoid(m->a1 * (x - 1.0)) + sigmoid(-m->a1 * (x + 1.0));
    default: return 1.0;
    }
}

/* The right-hand side of n components: one trajectory (n = 2), two
 * trajectories (n = 4, kind 0) or a trajectory and its tangent (n = 4, kind 1). */
typedef struct {
    const yard_model_t *m;
    int n, tangent, n_norm; /* n_norm: the leading components the error is measured on */
    int kinks;              /* the modified cubic on branches, its kinks located */
    int region[2];          /* kinks: the region of x = y[0] and (two trajectories) of y[2] */
} yard_system_t;

static double f_of(const yard_system_t *s, double x, int which)
{
    return s->kinks ? modcubic_branch(s->m, x, s->region[which]) : backlash(s->m, x);
}

static void rhs(const yard_system_t *s, double t, const double *y, double *dy)
{
    const yard_model_t *m = s->m;
    double c = cos(m->omega * t);
    double force = m->f_av + m->f_e * m->omega * m->omega * c, k = 1.0 + m->alpha * c;
    dy[0] = y[1];
    dy[1] = force - 2.0 * m->h * y[1] - k * f_of(s, y[0], 0);
    if (s->n == 4) {
        dy[2] = y[3];
        if (s->tangent) {
            double df = s->kinks ? modcubic_branch_df(m, y[0], s->region[0]) : backlash_df(m, y[0]);
            dy[3] = -2.0 * m->h * y[3] - k * df * y[2];
        } else {
            dy[3] = force - 2.0 * m->h * y[3] - k * f_of(s, y[2], 1);
        }
    }
}

/* The regions of the system's trajectories at y (after a renormalisation). */
static void locate(yard_system_t *s, const double *y)
{
    if (s->kinks) {
        s->region[0] = region_of(s->m, y[0]);
        s->region[1] = s->tangent ? 0 : region_of(s->m, y[2]);
    }
}

/* Hairer's continuous extension of DOPRI5 at theta in [0, 1] of the step,
 * component i, from its five coefficients r[5 * i ...]. */
static double dense(const double *r, int i, double theta)
{
    const double *c = r + 5 * i, u = 1.0 - theta;
    return c[0] + theta * (c[1] + u * (c[2] + theta * (c[3] + u * c[4])));
}

/* Whether a trajectory's region at the step's end yn differs from its start's. */
static int crossed(const yard_system_t *s, const double *yn)
{
    return region_of(s->m, yn[0]) != s->region[0] || (!s->tangent && region_of(s->m, yn[2]) != s->region[1]);
}

/* The first kink crossed in a step whose end regions differ from the start's,
 * by the Illinois method on the dense output: the fraction of the step, and
 * which trajectory (0 or 1) in *which; 2 when none. */
static double first_kink(const yard_system_t *s, const double *r, const double *yn, int *which)
{
    double best = 2.0;
    *which = -1;
    for (int j = 0; j < (s->tangent ? 1 : 2); j++) {
        int i = 2 * j, r0 = s->region[j], r1 = region_of(s->m, yn[i]);
        if (r1 == r0) {
            continue;
        }
        /* from |u| <= 1 the boundary on the side it left by; from outside, its own */
        double b = r0 == 0 ? (double)r1 : (double)r0;
        double lo = 0.0, hi = 1.0, glo = s->m->a2 * dense(r, i, 0.0) - b, ghi = s->m->a2 * yn[i] - b;
        int side = 0;
        for (int it = 0; it < 60 && hi - lo > 1e-13; it++) {
            double th = (lo * ghi - hi * glo) / (ghi - glo);
            if (!(th > lo && th < hi)) {
                th = 0.5 * (lo + hi);
            }
            double g = s->m->a2 * dense(r, i, th) - b;
            if ((g > 0.0) == (glo > 0.0)) {
                lo = th;
                glo = g;
                if (side == -1) ghi *= 0.5;
                side = -1;
            } else {
                hi = th;
                ghi = g;
                if (side == 1) glo *= 0.5;
                side = 1;
            }
        }
        if (hi < best) {
            best = hi; /* the kink's far side: the new region holds there */
            *which = j;
        }
    }
    return best;
}

typedef struct {
    double h;             /* next step */
    double err_old;       /* previous accepted error norm (PI control) */
    long accepted, rejected;
} yard_stepper_t;

/* Integrate y from t0 to t1 (the last step shortened to land on t1). */
static int integrate(yard_system_t *s, yard_stepper_t *st, double t0, double t1, double *y,
                     double rtol, double atol)
{
    static const double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
    static const double a21 = 1.0 / 5;
    static const double a31 = 3.0 / 40, a32 = 9.0 / 40;
    static const double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
    static const double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561,
                        a54 = -212.0 / 729;
    static const double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176,
                        a65 = -5103.0 / 18656;
    static const double a71 = 35.0 / 384, a73 = 500.0 / 1113, a74 = 125.0 / 192, a75 = -2187.0 / 6784,
                        a76 = 11.0 / 84;
    static const double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920, e5 = -17253.0 / 339200,
                        e6 = 22.0 / 525, e7 = -1.0 / 40;
    static const double d1 = -12715105075.0 / 11282082432.0, d3 = 87487479700.0 / 32700410799.0,
                        d4 = -10690763975.0 / 1880347072.0, d5 = 701980252875.0 / 199316789632.0,
                        d6 = -1453857185.0 / 822651844.0, d7 = 69997945.0 / 29380423.0;
    const double beta = 0.04, expo = 0.2 - beta * 0.75, safety = 0.9;
    const int n = s->n;
    double t = t0, k1[4], k2[4], k3[4], k4[4], k5[4], k6[4], k7[4], yt[4], yn[4];
    rhs(s, t, y, k1);
    while (t < t1) {
        double h = st->h;
        int last = 0;
        if (t + h >= t1) {
            h = t1 - t;
            last = 1;
        }
        for (int i = 0; i < n; i++) yt[i] = y[i] + h * a21 * k1[i];
        rhs(s, t + c2 * h, yt, k2);
        for (int i = 0; i < n; i++) yt[i] = y[i] + h * (a31 * k1[i] + a32 * k2[i]);
        rhs(s, t + c3 * h, yt, k3);
        for (int i = 0; i < n; i++) yt[i] = y[i] + h * (a41 * k1[i] + a42 * k2[i] + a43 * k3[i]);
        rhs(s, t + c4 * h, yt, k4);
        for (int i = 0; i < n; i++)
            yt[i] = y[i] + h * (a51 * k1[i] + a52 * k2[i] + a53 * k3[i] + a54 * k4[i]);
        rhs(s, t + c5 * h, yt, k5);
        for (int i = 0; i < n; i++)
            yt[i] = y[i] + h * (a61 * k1[i] + a62 * k2[i] + a63 * k3[i] + a64 * k4[i] + a65 * k5[i]);
        rhs(s, t + h, yt, k6);
        for (int i = 0; i < n; i++)
            yn[i] = y[i] + h * (a71 * k1[i] + a73 * k3[i] + a74 * k4[i] + a75 * k5[i] + a76 * k6[i]);
        rhs(s, t + h, yn, k7);
        double err = 0.0;
        for (int i = 0; i < s->n_norm; i++) {
            double e = h * (e1 * k1[i] + e3 * k3[i] + e4 * k4[i] + e5 * k5[i] + e6 * k6[i] + e7 * k7[i]);
            double sk = atol + rtol * fmax(fabs(y[i]), fabs(yn[i]));
            err += (e / sk) * (e / sk);
        }
        err = sqrt(err / s->n_norm);
        if (!isfinite(err)) {
            return -1;
        }
        double fac;
        if (err <= 1.0) {
            double e = fmax(err, 1e-10);
            fac = safety * pow(e, -expo) * pow(st->err_old, beta);
            fac = fmin(10.0, fmax(0.2, fac));
            st->err_old = fmax(err, 1e-4);
            st->accepted++;
            int which = -1;
            double theta = 2.0, r[20];
            /* the dense output only for a step that crossed a kink */
            if (s->kinks && crossed(s, yn)) {
                for (int i = 0; i < n; i++) {
                    double dy = yn[i] - y[i], bspl = h * k1[i] - dy;
                    r[5 * i] = y[i];
                    r[5 * i + 1] = dy;
                    r[5 * i + 2] = bspl;
                    r[5 * i + 3] = dy - h * k7[i] - bspl;
                    r[5 * i + 4] = h * (d1 * k1[i] + d3 * k3[i] + d4 * k4[i] + d5 * k5[i] + d6 * k6[i] + d7 * k7[i]);
                }
                theta = first_kink(s, r, yn, &which);
            }
            if (which >= 0) {
                /* cut at the kink, continue on the new branch */
                for (int i = 0; i < n; i++) {
                    y[i] = dense(r, i, theta);
                }
                t += theta * h;
                s->region[which] = region_of(s->m, y[2 * which]);
                rhs(s, t, y, k1);
                st->h = h * fac;
                continue;
            }
            t = last ? t1 : t + h;
            for (int i = 0; i < n; i++) {
                y[i] = yn[i];
                k1[i] = k7[i];
            }
            /* A shortened last step says nothing about the next one's size. */
            if (!last) {
                st->h = h * fac;
            }
        } else {
            fac = fmax(0.2, safety * pow(err, -expo));
            st->rejected++;
            st->h = h * fac;
        }
        if (st->h < 1e-14 * fabs(t1)) {
            return -1;
        }
    }
    return 0;
}

/* The largest Lyapunov exponent by the paper's algorithm, the trajectories
 * apart; steps counts both trajectories' accepted steps, rejected their
 * rejected ones. */
double yard_lyapunov(int model, double a1, double a2, double a3, double h, double alpha, double f_av,
                     double f_e, double omega, long transient, long average, double eps0, double rtol,
                     double atol, long *steps, long *rejected)
{
    yard_model_t m = {model, a1, a2, a3, h, alpha, f_av, f_e, omega};
    yard_system_t one = {&m, 2, 0, 2, 0, {0, 0}};
    const double T = 6.283185307179586476925286766559 / omega;
    const double e = eps0 / sqrt(2.0);
    double y[2] = {0.0, 0.0}, z[2] = {e, e};
    yard_stepper_t sy = {T / 100.0, 1e-4, 0, 0}, sz = sy;
    double acc = 0.0;
    for (long n = 1; n <= transient + average; n++) {
        if (integrate(&one, &sy, (n - 1) * T, n * T, y, rtol, atol) != 0 ||
            integrate(&one, &sz, (n - 1) * T, n * T, z, rtol, atol) != 0) {
            return NAN;
        }
        double dx = z[0] - y[0], dv = z[1] - y[1], d = hypot(dx, dv);
        if (n > transient) {
            acc += log(d / eps0);
        }
        z[0] = y[0] + eps0 * dx / d;
        z[1] = y[1] + eps0 * dv / d;
    }
    *steps = sy.accepted + sz.accepted;
    *rejected = sy.rejected + sz.rejected;
    return acc / ((double)average * T);
}

/* One 4-component system, y = (x, v) and (x, v) + d, one step sequence;
 * tangent: d evolves by the variational equation, and the error is measured
 * on the state.  Renormalised to eps after every period. */
/* Not inlined, and the entry callgrind's --toggle-collect names
 * (benchmarks/count_instructions.py): its two callers reach it by a tail jump. */
__attribute__((noinline)) static double shared_or_tangent(int tangent, int kinks, int model, double a1, double a2, double a3, double h,
                                double alpha, double f_av, double f_e, double omega, long transient,
                                long average, double eps0, double rtol, double atol, long *steps,
                                long *rejected)
{
    yard_model_t m = {model, a1, a2, a3, h, alpha, f_av, f_e, omega};
    yard_system_t sys = {&m, 4, tangent, tangent ? 2 : 4, kinks && model == 2, {0, 0}};
    const double T = 6.283185307179586476925286766559 / omega;
    const double eps = tangent ? 1.0 : eps0, e = eps / sqrt(2.0);
    /* from rest, the second trajectory at (e, e) (the separate version's
     * start), or the tangent vector (e, e) */
    double y[4] = {0.0, 0.0, e, e};
    yard_stepper_t st = {T / 100.0, 1e-4, 0, 0};
    double acc = 0.0;
    locate(&sys, y);
    for (long n = 1; n <= transient + average; n++) {
        if (integrate(&sys, &st, (n - 1) * T, n * T, y, rtol, atol) != 0) {
            return NAN;
        }
        double dx = tangent ? y[2] : y[2] - y[0], dv = tangent ? y[3] : y[3] - y[1], d = hypot(dx, dv);
        if (n > transient) {
            acc += log(d / eps);
        }
        y[2] = (tangent ? 0.0 : y[0]) + eps * dx / d;
        y[3] = (tangent ? 0.0 : y[1]) + eps * dv / d;
        locate(&sys, y);
    }
    *steps = st.accepted;
    *rejected = st.rejected;
    return acc / ((double)average * T);
}

double yard_lyapunov_shared(int model, double a1, double a2, double a3, double h, double alpha, double f_av,
                            double f_e, double omega, long transient, long average, double eps0, double rtol,
                            double atol, long *steps, long *rejected)
{
    return shared_or_tangent(0, 0, model, a1, a2, a3, h, alpha, f_av, f_e, omega, transient, average, eps0, rtol,
                             atol, steps, rejected);
}

double yard_lyapunov_tangent(int model, double a1, double a2, double a3, double h, double alpha, double f_av,
                             double f_e, double omega, long transient, long average, double eps0, double rtol,
                             double atol, long *steps, long *rejected)
{
    return shared_or_tangent(1, 0, model, a1, a2, a3, h, alpha, f_av, f_e, omega, transient, average, eps0, rtol,
                             atol, steps, rejected);
}

double yard_lyapunov_kinks(int model, double a1, double a2, double a3, double h, double alpha, double f_av,
                           double f_e, double omega, long transient, long average, double eps0, double rtol,
                           double atol, long *steps, long *rejected)
{
    return shared_or_tangent(0, 1, model, a1, a2, a3, h, alpha, f_av, f_e, omega, transient, average, eps0, rtol,
                             atol, steps, rejected);
}

double yard_lyapunov_tangent_kinks(int model, double a1, double a2, double a3, double h, double alpha,
                                   double f_av, double f_e, double omega, long transient, long average,
                                   double eps0, double rtol, double atol, long *steps, long *rejected)
{
    return shared_or_tangent(1, 1, model, a1, a2, a3, h, alpha, f_av, f_e, omega, transient, average, eps0, rtol,
                             atol, steps, rejected);
}
