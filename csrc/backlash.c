/*
 * backlash.c - the backlash characteristics f(x) of paper eqs. (6)-(10)
 * and their derivatives.
 */
#include <math.h>

#include "internal.h"

/* Beyond |z| = GS_FLAT (internal.h), e^-|z| < 4.3e-18: ln(1 + e^z) is z for
 * z > GS_FLAT (the correction is below half an ulp of z: exact), and below
 * 4.3e-18 for z < -GS_FLAT, where the log model's f takes it divided by a1,
 * under the rounding of the right-hand side's other terms (F_av alone has
 * ulps of 3.5e-18); 1 / (1 + e^-z) is 1 (exact) or 0 to 4.3e-18.  A stiff log
 * model evaluates almost every right-hand side there (at a1 = 685,
 * |x -+ 1| > 0.06), without an exp or log1p. */

/* ln(1 + e^z) without overflow for large |z|: e^z is only formed for z <= 0. */
static double softplus(double z)
{
    if (z > GS_FLAT) {
        return z;
    }
    if (z < -GS_FLAT) {
        return 0.0;
    }
    return (z > 0.0 ? z : 0.0) + log1p(exp(-fabs(z)));
}

/* softplus(z) and the sigmoid 1 / (1 + e^-z) from one exponential, again
 * of a non-positive argument: both take e = e^-|z|, so f' costs one division
 * beside f (the sigmoid as 1 / (1 + e) for z >= 0 and e / (1 + e) below);
 * f alone keeps softplus above, which pays no division. */
static double softplus_sigmoid(double z, double *sig)
{
    if (z > GS_FLAT) {
        *sig = 1.0;
        return z;
    }
    if (z < -GS_FLAT) {
        *sig = 0.0;
        return 0.0;
    }
    double e = exp(-fabs(z));
    *sig = z >= 0.0 ? 1.0 / (1.0 + e) : e / (1.0 + e);
    return (z > 0.0 ? z : 0.0) + log1p(e);
}

static double sign(double z)
{
    return (z > 0.0) - (z < 0.0);
}

double gs_backlash_f(const gs_backlash_t *b, double x)
{
    switch (b->model) {
    case GS_MODEL_DEADZONE:
        return x > 1.0 ? x - 1.0 : (x < -1.0 ? x + 1.0 : 0.0);
    case GS_MODEL_CUBIC:
        return b->a1 * x + b->a2 * x * x * x;
    case GS_MODEL_MODCUBIC:
        return b->a1 * (fabs(b->a2 * x - 1.0) - fabs(b->a2 * x + 1.0)) + b->a3 * x * x * x;
    case GS_MODEL_LOG:
        return (softplus(b->a1 * (x - 1.0)) - softplus(-b->a1 * (x + 1.0))) / b->a1;
    default: /* GS_MODEL_LINEAR; the model was validated by gs_backlash_check */
        return x;
    }
}

double gs_backlash_f_df(const gs_backlash_t *b, double x, double *df)
{
    switch (b->model) {
    case GS_MODEL_DEADZONE:
        *df = fabs(x) > 1.0 ? 1.0 : 0.0;
        break;
    case GS_MODEL_CUBIC:
        *df = b->a1 + 3.0 * b->a2 * x * x;
        break;
    case GS_MODEL_MODCUBIC:
        *df = b->a1 * b->a2 * (sign(b->a2 * x - 1.0) - sign(b->a2 * x + 1.0)) + 3.0 * b->a3 * x * x;
        break;
    case GS_MODEL_LOG: {
        double s1, s2;
        double f = softplus_sigmoid(b->a1 * (x - 1.0), &s1);
        f = (f - softplus_sigmoid(-b->a1 * (x + 1.0), &s2)) / b->a1;
        *df = s1 + s2;
        return f;
    }
    default:
        *df = 1.0;
        break;
    }
    return gs_backlash_f(b, x);
}

int gs_has_kinks(const gs_backlash_t *b)
{
    return b->model == GS_MODEL_DEADZONE || (b->model == GS_MODEL_MODCUBIC && b->a2 != 0.0 && b->a1 != 0.0);
}

gs_status gs_backlash_check(const gs_backlash_t *b)
{
    if (b == NULL) {
        return GS_ERR_NULL;
    }
    switch (b->model) {
    case GS_MODEL_DEADZONE:
    case GS_MODEL_LINEAR:
        return GS_OK;
    case GS_MODEL_CUBIC:
        return (isfinite(b->a1) && isfinite(b->a2)) ? GS_OK : GS_ERR_BACKLASH;
    case GS_MODEL_MODCUBIC:
        return (isfinite(b->a1) && isfinite(b->a2) && isfinite(b->a3)) ? GS_OK : GS_ERR_BACKLASH;
    case GS_MODEL_LOG:
        /* Below a1 = 1e-3 the two softplus terms cancel to rounding and f loses x. */
        return (isfinite(b->a1) && b->a1 >= 1e-3) ? GS_OK : GS_ERR_BACKLASH;
    default:
        return GS_ERR_BACKLASH;
    }
}

gs_status gs_backlash_eval(const gs_backlash_t *b, const double *x, size_t n, double *f, double *df)
{
    gs_status st = gs_backlash_check(b);
    if (st != GS_OK) {
        return st;
    }
    if ((x == NULL || f == NULL) && n > 0) {
        return GS_ERR_NULL;
    }
    for (size_t i = 0; i < n; i++) {
        if (df != NULL) {
            f[i] = gs_backlash_f_df(b, x[i], &df[i]);
        } else {
            f[i] = gs_backlash_f(b, x[i]);
        }
    }
    return GS_OK;
}
