/*
 * events.c - locating where a function of the state changes sign: the
 * bracketing root finder of the closed forms and of an explicit track's
 * events, and the quintic Hermite interpolant of a step's positions that the
 * latter searches.
 */
#include <math.h>

#include "internal.h"

double gs_illinois(gs_scalar_fn g, void *ctx, double a, double b, double ga, double gb, double rel, double tol)
{
    int side = 0;
    for (int it = 0; it < 200 && fabs(b - a) > fmax(rel * fmax(fabs(a), fabs(b)), tol); it++) {
        double c = (a * gb - b * ga) / (gb - ga);
        if (!(c > a && c < b)) {
            c = 0.5 * (a + b);
        }
        double gc = g(ctx, c);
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

/* Every position of the state (x, and a partner's x or a tangent vector's
 * dx) has the next component for its derivative, so x, x' and x'' at both
 * ends of a step (x'' from the right-hand side) fix a quintic: in
 * s = (t - t0) / h, c0 + c1 s + ... + c5 s^5 with c0, c1, c2 from the start
 * and c3, c4, c5 from what is left at the end. */
void gs_quintic_fit(gs_quintic_t *q, int pairs, double t0, double t1, const double *y0, const double *f0,
                    const double *y1, const double *f1)
{
    const double h = t1 - t0, h2 = h * h;
    q->t0 = t0;
    q->h = h;
    q->pairs = pairs;
    for (int j = 0; j < pairs; j++) {
        const int i = 2 * j;
        double *c = q->c[j];
        c[0] = y0[i];
        c[1] = h * y0[i + 1];
        c[2] = 0.5 * h2 * f0[i + 1];
        double D = y1[i] - c[0] - c[1] - c[2];
        double E = h * (y1[i + 1] - y0[i + 1]) - h2 * f0[i + 1];
        double F = h2 * (f1[i + 1] - f0[i + 1]);
        c[3] = 10.0 * D - 4.0 * E + 0.5 * F;
        c[4] = -15.0 * D + 7.0 * E - F;
        c[5] = 6.0 * D - 3.0 * E + 0.5 * F;
    }
}

void gs_quintic_positions(const gs_quintic_t *q, double t, double *y)
{
    const double s = (t - q->t0) / q->h;
    for (int j = 0; j < q->pairs; j++) {
        const double *c = q->c[j];
        y[2 * j] = c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5]))));
    }
}

double gs_quintic_slope(const gs_quintic_t *q, int j, double t)
{
    const double s = (t - q->t0) / q->h;
    const double *c = q->c[j];
    return (c[1] + s * (2.0 * c[2] + s * (3.0 * c[3] + s * (4.0 * c[4] + s * 5.0 * c[5])))) / q->h;
}
