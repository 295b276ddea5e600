/*
 * excitation.c - the mesh stiffness k(t) and the forcing F(t) beyond their
 * first harmonic.
 *
 * The paper's model has k = 1 + alpha cos(w t) and F = F_av + F_e w^2
 * cos(w t); a real gear's stiffness and transmission error carry higher
 * harmonics (gs_params_t's stiffness_* and error_* arrays).  The first
 * harmonic is evaluated where it always was (inline in internal.h), and the
 * higher ones are added here only when present, in the same order of
 * operations, so that a profile holding only the first harmonic gives the
 * paper's model's numbers bit for bit and the paper's model pays nothing.
 */
#include <math.h>

#include "internal.h"

void gs_excitation_extra(const gs_params_t *p, double t, double *k, double *F, double *dk, double *dF)
{
    for (int j = 0; j < p->n_stiffness; j++) {
        double w = (double)(j + 1) * p->omega, th = w * t + p->stiffness_phase[j];
        if (k != NULL) {
            *k += p->stiffness_amp[j] * cos(th);
        }
        if (dk != NULL) {
            *dk -= p->stiffness_amp[j] * w * sin(th);
        }
    }
    for (int j = 0; j < p->n_error; j++) {
        double w = (double)(j + 1) * p->omega, th = w * t + p->error_phase[j];
        if (F != NULL) {
            *F += p->error_amp[j] * w * w * cos(th);
        }
        if (dF != NULL) {
            *dF -= p->error_amp[j] * w * w * w * sin(th);
        }
    }
}

int gs_excitation_order(const gs_params_t *p)
{
    int m = 1;
    for (int j = 0; j < p->n_stiffness; j++) {
        if (p->stiffness_amp[j] != 0.0 && j + 1 > m) {
            m = j + 1;
        }
    }
    for (int j = 0; j < p->n_error; j++) {
        if (p->error_amp[j] != 0.0 && j + 1 > m) {
            m = j + 1;
        }
    }
    return m;
}

gs_status gs_excitation_check(const gs_params_t *p)
{
    if (!(p->n_stiffness >= 0 && p->n_stiffness <= GS_MAX_HARMONICS && p->n_error >= 0 &&
          p->n_error <= GS_MAX_HARMONICS)) {
        return GS_ERR_PARAMS;
    }
    for (int j = 0; j < p->n_stiffness; j++) {
        if (!isfinite(p->stiffness_amp[j]) || !isfinite(p->stiffness_phase[j])) {
            return GS_ERR_PARAMS;
        }
    }
    for (int j = 0; j < p->n_error; j++) {
        if (!isfinite(p->error_amp[j]) || !isfinite(p->error_phase[j])) {
            return GS_ERR_PARAMS;
        }
    }
    if (p->rect != 0 && (p->rect != 1 || !(p->rect_high > 0.0) || !(p->rect_low > 0.0) ||
                         !isfinite(p->rect_high) || !isfinite(p->rect_low) || !isfinite(p->rect_phase) ||
                         !(p->rect_width > 0.0 && p->rect_width < GS_TWO_PI))) {
        return GS_ERR_PARAMS;
    }
    return GS_OK;
}

/* The switches are at w t = rect_phase (to high) and rect_phase + rect_width
 * (to low), modulo 2 pi. */
double gs_rect_next_switch(const gs_params_t *p, double t)
{
    double m = floor((p->omega * t - p->rect_phase) / GS_TWO_PI);
    double best = INFINITY;
    /* m from a rounded phase may be one off: every candidate near it is tried */
    for (int dm = -1; dm <= 1; dm++) {
        double base = p->rect_phase + (m + dm) * GS_TWO_PI;
        double cand[2] = {base / p->omega, (base + p->rect_width) / p->omega};
        for (int i = 0; i < 2; i++) {
            if (cand[i] > t && cand[i] < best) {
                best = cand[i];
            }
        }
    }
    return best;
}

int gs_rect_high(const gs_params_t *p, double t)
{
    /* the side over (t, next switch), read at its midpoint: at a switch time
     * itself the phase alone would be on either side by rounding */
    double next = gs_rect_next_switch(p, t);
    double mid = isfinite(next) ? 0.5 * (t + next) : t;
    double th = fmod(p->omega * mid - p->rect_phase, GS_TWO_PI);
    if (th < 0.0) {
        th += GS_TWO_PI;
    }
    return th < p->rect_width;
}
