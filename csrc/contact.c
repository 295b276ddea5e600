/*
 * contact.c - the dead zone's contact phases from a Floquet basis.
 *
 * In contact, z = x - 1 (x > 1) or z = x + 1 (x < -1) obeys on both flanks
 *     z'' + 2h z' + k(t) z = F(t),  k = 1 + alpha cos(omega t) + higher harmonics,
 *                                   F = F_av + F_e omega^2 cos(omega t) + higher harmonics,
 * and the tangent vectors obey its homogeneous part.  The equation is linear
 * with T-periodic coefficients, so its flow over any time is known from two
 * functions on one period: the fundamental matrix Phi(s) (Phi(0) = I) and the
 * T-periodic solution p(s), with Phi(nT + s) = Phi(s) Phi(T)^n.  They are
 * integrated once per parameter point (by the integrator, at a tolerance a
 * hundred times tighter than the trajectory's) and tabulated with their first
 * three derivatives, which the equation gives exactly, for quintic Hermite
 * interpolation (error ~ H^6 |z^(6)| / 46080, below 1e-11 at the node
 * spacing used).  A contact phase then costs a handful of interpolations
 * instead of integrator steps, and its end x = +/-1 is root-located on it like
 * the free flight's.
 */
#include <math.h>
#include <stdlib.h>

#include "internal.h"

/* Node spacing: at most 0.1 time units and 64 intervals per period and harmonic. */
#define GS_BASIS_MAX_H 0.1
#define GS_BASIS_MIN_INTERVALS 64
/* At most this many intervals (144 bytes each while building, 96 kept: at
 * most 9.4 MB a handle); longer periods (omega below about 1e-3) integrate
 * their contact phases instead. */
#define GS_BASIS_MAX_INTERVALS 65536
/* The periodic solution needs I - Phi(T) invertible (no Floquet multiplier 1);
 * closer than this to singular the contact phases are integrated instead. */
#define GS_BASIS_MIN_DET 1e-8

void gs_basis_free(gs_basis_t *b)
{
    free(b->node);
    free(b->zdd);
    b->node = NULL;
    b->zdd = NULL;
    b->n_blocks = 0;
    b->cap = 0;
    b->state = 0;
}

/* Column col (0, 1: Phi e1, Phi e2; 2: p), derivative d, at node i. */
static double *node_at(const gs_basis_t *b, long i, int col)
{
    return b->node + 12 * i + 4 * col;
}

/* The second and third derivatives of z from z, z' and the equation. */
static void derivatives(const gs_params_t *p, double s, int forced, double *z)
{
    double c = cos(p->omega * s), sn = sin(p->omega * s);
    double k = 1.0 + p->alpha * c, dk = -p->alpha * p->omega * sn;
    double F = forced ? p->f_av + p->f_e * p->omega * p->omega * c : 0.0;
    double dF = forced ? -p->f_e * p->omega * p->omega * p->omega * sn : 0.0;
    if (p->n_stiffness > 0 || p->n_error > 0) {
        gs_excitation_extra(p, s, &k, forced ? &F : NULL, &dk, forced ? &dF : NULL);
    }
    z[2] = F - 2.0 * p->h * z[1] - k * z[0];
    z[3] = dF - 2.0 * p->h * z[2] - dk * z[0] - k * z[1];
}

/* Bounds on |k(t)| and |F(t)| from the harmonics' amplitudes. */
static void excitation_bounds(const gs_params_t *p, double *k_max, double *f_max)
{
    double k = 1.0 + fabs(p->alpha), f = fabs(p->f_av) + fabs(p->f_e) * p->omega * p->omega;
    for (int j = 0; j < p->n_stiffness; j++) {
        k += fabs(p->stiffness_amp[j]);
    }
    for (int j = 0; j < p->n_error; j++) {
        double wj = (double)(j + 1) * p->omega;
        f += fabs(p->error_amp[j]) * wj * wj;
    }
    *k_max = k;
    *f_max = f;
}

static int build(gs_solver_t *s)
{
    gs_basis_t *b = &s->basis;
    const double T = s->period;
    double n_real = ceil(T / GS_BASIS_MAX_H);
    if (!(n_real <= GS_BASIS_MAX_INTERVALS)) {
        return -1;
    }
    long n = (long)n_real;
    /* per period: 64 intervals for each harmonic of the excitation */
    long n_min = GS_BASIS_MIN_INTERVALS * (long)gs_excitation_order(&s->params);
    if (n < n_min) {
        n = n_min;
    }
    long n_blocks = (n + GS_BASIS_BLOCK - 1) / GS_BASIS_BLOCK;
    if (b->cap < n + 1) {
        double *node = realloc(b->node, (size_t)(n + 1) * 12 * sizeof *node);
        if (node == NULL) {
            return -1;
        }
        b->node = node;
        double *zdd = realloc(b->zdd, (size_t)n_blocks * 3 * sizeof *zdd);
        if (zdd == NULL) {
            return -1;
        }
        b->zdd = zdd;
        b->cap = n + 1; /* both arrays hold n + 1 nodes' worth */
    }
    b->n_blocks = n_blocks;
    b->n = n;
    b->H = T / (double)n;
    /* Integrated as the contact state (x = 1 + z) with two tangent vectors:
     * the state from z = 0 gives a particular solution q, the tangent vectors
     * the columns of Phi. */
    double *raw = malloc((size_t)(n + 1) * 6 * sizeof *raw);
    if (raw == NULL) {
        return -1;
    }
    gs_status st = gs_track_linear_contact(s, n, b->H, raw);
    if (st != GS_OK) {
        free(raw);
        return -1;
    }
    const double *end = raw + 6 * n;
    double P[4] = {end[2], end[4], end[3], end[5]};
    double qT[2] = {end[0] - 1.0, end[1]};
    double a = 1.0 - P[0], bb = -P[1], c = -P[2], d = 1.0 - P[3];
    double det = a * d - bb * c;
    if (!(fabs(det) > GS_BASIS_MIN_DET)) {
        free(raw);
        return -1;
    }
    /* p(0) = (I - Phi(T))^-1 q(T) makes p = q + Phi p(0) periodic. */
    double p0[2] = {(d * qT[0] - bb * qT[1]) / det, (-c * qT[0] + a * qT[1]) / det};
    for (long i = 0; i <= n; i++) {
        const double *r = raw + 6 * i;
        double si = (double)i * b->H;
        double *z1 = node_at(b, i, 0), *z2 = node_at(b, i, 1), *zp = node_at(b, i, 2);
        z1[0] = r[2];
        z1[1] = r[3];
        z2[0] = r[4];
        z2[1] = r[5];
        zp[0] = r[0] - 1.0 + p0[0] * r[2] + p0[1] * r[4];
        zp[1] = r[1] + p0[0] * r[3] + p0[1] * r[5];
        derivatives(&s->params, si, 0, z1);
        derivatives(&s->params, si, 0, z2);
        derivatives(&s->params, si, 1, zp);
    }
    for (int i = 0; i < 4; i++) {
        b->phi_T[i] = P[i];
    }
    /* A bound on |z''| per block of intervals (local: over a long period
     * Phi decays by e^{-h T}): between nodes |z''| exceeds its nodes'
     * largest by at most H |z'''| and H^2 / 2 |z''''|; at the contact's
     * frequencies (about 1, H <= 0.1) the second is below a tenth of the
     * first, so twice H max |z'''| on top bounds both (the interpolant's
     * own error, 1e-11, aside). */
    for (long blk = 0; blk < n_blocks; blk++) {
        long i1 = (blk + 1) * GS_BASIS_BLOCK < n ? (blk + 1) * GS_BASIS_BLOCK : n;
        for (int col = 0; col < 3; col++) {
            double m2 = 0.0, m3 = 0.0;
            for (long i = blk * GS_BASIS_BLOCK; i <= i1; i++) {
                const double *z = node_at(b, i, col);
                m2 = fmax(m2, fabs(z[2]));
                m3 = fmax(m3, fabs(z[3]));
            }
            b->zdd[3 * blk + col] = m2 + 2.0 * b->H * m3;
        }
    }
    /* The equation's bound holds over a window where 2h w + k_max w^2 / 2 =
     * 1/2 (the bound at most twice its numerator), within a quarter period
     * (the longest step, so that the basis's bound needs period offsets m
     * and m + 1 only). */
    b->h = s->params.h;
    excitation_bounds(&s->params, &b->k_max, &b->f_max);
    b->window = fmin(1.0 / (2.0 * b->h + sqrt(4.0 * b->h * b->h + b->k_max)), 0.25 * T);
    free(raw);
    return 0;
}

int gs_contact_ready(gs_solver_t *s)
{
    if (s->params.rect) {
        /* the Hermite basis assumes smooth coefficients: a rectangular
         * stiffness's contact phases are integrated, stopping at its switches */
        return 0;
    }
    if (s->basis.state == 0) {
        s->basis.state = build(s) == 0 ? 1 : -1;
    }
    return s->basis.state == 1;
}

/* Phi(s) and p(s) (value and derivative of each column) by quintic Hermite
 * interpolation: out[col][0] = z, out[col][1] = z'. */
static void basis_eval(const gs_basis_t *b, double s, double out[3][2])
{
    long i = (long)(s / b->H);
    if (i < 0) {
        i = 0;
    } else if (i >= b->n) {
        i = b->n - 1;
    }
    double H = b->H, u = (s - (double)i * H) / H;
    double u2 = u * u, u3 = u2 * u, u4 = u3 * u, u5 = u4 * u;
    double h0 = 1.0 - 10.0 * u3 + 15.0 * u4 - 6.0 * u5;
    double h1 = (u - 6.0 * u3 + 8.0 * u4 - 3.0 * u5) * H;
    double h2 = 0.5 * (u2 - 3.0 * u3 + 3.0 * u4 - u5) * H * H;
    double h3 = 10.0 * u3 - 15.0 * u4 + 6.0 * u5;
    double h4 = (-4.0 * u3 + 7.0 * u4 - 3.0 * u5) * H;
    double h5 = 0.5 * (u3 - 2.0 * u4 + u5) * H * H;
    for (int col = 0; col < 3; col++) {
        const double *l = node_at(b, i, col), *r = node_at(b, i + 1, col);
        out[col][0] = h0 * l[0] + h1 * l[1] + h2 * l[2] + h3 * r[0] + h4 * r[1] + h5 * r[2];
        out[col][1] = h0 * l[1] + h1 * l[2] + h2 * l[3] + h3 * r[1] + h4 * r[2] + h5 * r[3];
    }
}

static void mul_phi_T(const gs_basis_t *b, const double in[2], double out[2])
{
    double u = b->phi_T[0] * in[0] + b->phi_T[1] * in[1];
    double w = b->phi_T[2] * in[0] + b->phi_T[3] * in[1];
    out[0] = u;
    out[1] = w;
}

/* Coefficients Phi(T)^m c for period offset m, from the two cached ones;
 * the scan moves forward by less than a period, so the cache follows it. */
static const double (*coefficients(gs_contact_t *c, long m))[2]
{
    if (m < c->m) {
        /* Not reached by the forward scan; recomputed from the start. */
        c->m = 0;
        for (int j = 0; j < c->n_vec; j++) {
            c->cm[0][j][0] = c->c[j][0];
            c->cm[0][j][1] = c->c[j][1];
            mul_phi_T(c->b, c->cm[0][j], c->cm[1][j]);
        }
    }
    while (m > c->m + 1) {
        for (int j = 0; j < c->n_vec; j++) {
            c->cm[0][j][0] = c->cm[1][j][0];
            c->cm[0][j][1] = c->cm[1][j][1];
            mul_phi_T(c->b, c->cm[0][j], c->cm[1][j]);
        }
        c->m++;
    }
    return c->cm[m - c->m];
}

static void contact_eval(gs_segment_t *seg, double t, double *x, double *v, sunrealtype *y)
{
    gs_contact_t *c = seg->data;
    double nf = floor(t / c->T);
    double s = t - nf * c->T;
    if (s < 0.0) {
        s = 0.0;
    }
    double e[3][2];
    basis_eval(c->b, s, e);
    const double (*cm)[2] = coefficients(c, (long)nf - c->n0);
    *x = c->r + e[2][0] + e[0][0] * cm[0][0] + e[1][0] * cm[0][1];
    *v = e[2][1] + e[0][1] * cm[0][0] + e[1][1] * cm[0][1];
    if (y != NULL) {
        y[0] = *x;
        y[1] = *v;
        for (int j = 1; j < c->n_vec; j++) {
            y[2 * j] = e[0][0] * cm[j][0] + e[1][0] * cm[j][1];
            y[2 * j + 1] = e[0][1] * cm[j][0] + e[1][1] * cm[j][1];
        }
    }
}

/* A bound on |v'| = |z''| over [t, t + w] from the state at t, z_t = x - r
 * and v_t = z'(t), by the equation itself: there |z'| <= |v_t| + M w and
 * |z| <= |z_t| + |v_t| w + M w^2 / 2 for M the largest |z''| in the window,
 * so z'' = F - 2h z' - k z gives M <= (F_max + 2h |v_t| + k_max (|z_t| +
 * |v_t| w)) / (1 - 2h w - k_max w^2 / 2).  It is the tighter of the two near
 * resonance, where p is far larger than z and Phi c cancels most of it,
 * which the basis's bound below does not see. */
static double equation_bound(const gs_contact_t *c, double x, double v)
{
    const gs_basis_t *b = c->b;
    const double w = b->window, av = fabs(v);
    return (b->f_max + 2.0 * b->h * av + b->k_max * (fabs(x - c->r) + av * w)) /
           (1.0 - 2.0 * b->h * w - 0.5 * b->k_max * w * w);
}

/* ... and from the basis, |z''| = |p'' + Phi'' c_m| at most the blocks'
 * bounds over the window, in period offset m and (past the period's end)
 * m + 1, whose coefficients the cache holds once asked for m + 1: tight
 * where the equation's is not, at a low forcing frequency (z'' of order
 * omega^2 z). */
static double basis_bound(gs_contact_t *c, double t)
{
    const gs_basis_t *b = c->b;
    double nf = floor(t / c->T);
    long m = (long)nf - c->n0;
    coefficients(c, m + 1);
    double s = fmax(t - nf * c->T, 0.0);
    long first = (long)(s / b->H) / GS_BASIS_BLOCK;
    long last = (long)((s + b->window) / b->H) / GS_BASIS_BLOCK + 1; /* one more: rounding of s / H */
    if (first >= b->n_blocks) {
        first = b->n_blocks - 1; /* s within rounding of T */
    }
    if (last >= 2 * b->n_blocks) {
        last = 2 * b->n_blocks - 1;
    }
    double M = 0.0;
    for (long blk = first; blk <= last; blk++) {
        int k = blk >= b->n_blocks; /* past the period's end: offset m + 1 */
        const double *zm = b->zdd + 3 * (k ? blk - b->n_blocks : blk);
        M = fmax(M, zm[2] + zm[0] * fabs(c->cm[k][0][0]) + zm[1] * fabs(c->cm[k][0][1]));
    }
    return M;
}

static double contact_vdot_bound(const gs_segment_t *seg, double t, double x, double v, double *window)
{
    gs_contact_t *c = seg->data;
    *window = c->b->window;
    return fmin(equation_bound(c, x, v), basis_bound(c, t));
}

void gs_contact_segment(gs_solver_t *s, const gs_member_t *m, gs_segment_t *seg, gs_contact_t *c)
{
    const sunrealtype *y = m->y;
    c->b = &s->basis;
    c->T = s->period;
    c->r = (double)m->region;
    double nf = floor(m->t / c->T);
    double s0 = m->t - nf * c->T;
    if (s0 < 0.0) {
        s0 = 0.0;
    }
    c->n0 = (long)nf;
    c->n_vec = 1 + m->n_tangent;
    double e[3][2];
    basis_eval(c->b, s0, e);
    /* Phi(s0)^-1 by its adjugate: det Phi = exp(-2 h s0) (Liouville), far from 0. */
    double det = e[0][0] * e[1][1] - e[1][0] * e[0][1];
    for (int j = 0; j < c->n_vec; j++) {
        double z = y[2 * j], w = y[2 * j + 1];
        if (j == 0) {
            z -= c->r + e[2][0];
            w -= e[2][1];
        }
        c->c[j][0] = (e[1][1] * z - e[1][0] * w) / det;
        c->c[j][1] = (-e[0][1] * z + e[0][0] * w) / det;
    }
    c->m = 1; /* below any offset: the first lookup fills the cache from c */
    coefficients(c, 0);
    seg->eval = contact_eval;
    seg->data = c;
    seg->vdot_bound = c->b->h >= 0.0 ? contact_vdot_bound : NULL;
    gs_contact_levels(seg, c->r, m->zoned, gs_flat_edge(&s->backlash));
}
