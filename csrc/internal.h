/*
 * internal.h - structures shared by the library's translation units.
 * Not installed; the public API is gearsun.h.
 */
#ifndef GS_INTERNAL_H
#define GS_INTERNAL_H

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_types.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include "gearsun.h"

#define GS_MAX_TANGENT 2

struct gs_solver;

/* One integrated trajectory: the reference state (x, v) followed by up to
 * GS_MAX_TANGENT tangent vectors (dx, dv).  Each track owns its CVODE memory
 * and its own dead-zone region, so a restart of one trajectory never touches
 * another (the Benettin method runs two tracks side by side). */
typedef struct {
    void *mem;
    N_Vector y;
    SUNMatrix A;
    SUNLinearSolver LS;
    SUNNonlinearSolver NLS;
    const struct gs_solver *owner;
    int n_tangent;
    int region;          /* -1: x < -1, 0: |x| <= 1, +1: x > 1 (dead zone only) */
    int want_extrema;
    int n_roots;         /* root functions currently registered */
    int extremum_root;   /* index of the x' root, or -1 */
    double t;            /* time of the state held in y */
    int ready;           /* CVodeInit done */
    int escaped;         /* the right-hand side saw a state beyond GS_STATE_LIMIT */
    int erk;             /* ARKODE ERKStep instead of CVODE */
    int exact_outputs;   /* ERK: step exactly to each output time */
    gs_stats_t stats;    /* accumulated over restarts */
} gs_track_t;

struct gs_solver {
    SUNContext ctx;
    gs_params_t params;
    gs_backlash_t backlash;
    gs_options_t options;
    double period;       /* 2 pi / omega */
    gs_track_t track[3];  /* 0: reference, 1: Benettin partner, 2: with tangent vectors */
    int last_flag;
    double fail_time;
};

/* Event callback: invoked at every located extremum of x in [record_from, ...). */
typedef struct {
    double record_from;
    double *ext_t, *ext_x, *ext_v;
    int *ext_is_max;
    long ext_cap, n_ext;
    double *kink_t, *kink_x;
    long kink_cap, n_kinks;
} gs_recorder_t;

/* integrator.c: CVODE or ARKODE, SUNDIALS 6 or 7 */
int gs_integ_create(gs_track_t *tr, SUNContext ctx, const gs_options_t *o, CVRhsFn rhs, double t0);
void gs_integ_free(gs_track_t *tr);
int gs_integ_reinit(gs_track_t *tr, CVRhsFn rhs, double t);
int gs_integ_root_init(gs_track_t *tr, int n_roots, CVRootFn g);
int gs_integ_evolve(gs_track_t *tr, double tout, double *tret);
int gs_integ_root_info(gs_track_t *tr, int *found);
void gs_integ_counters(const gs_track_t *tr, long *steps, long *rhs_evals);

/* flight.c: the dead zone's free flight in closed form */
int gs_flight_applies(const struct gs_solver *s, const gs_track_t *tr);
gs_status gs_flight_advance(struct gs_solver *s, gs_track_t *tr, double tout, gs_recorder_t *rec,
                            int *exited);
void gs_record_extremum(gs_recorder_t *rec, double t, double x, double v, int is_max);
void gs_record_kink(gs_recorder_t *rec, double t, double x);

double gs_backlash_f(const gs_backlash_t *b, double x);
double gs_backlash_df(const gs_backlash_t *b, double x);

int gs_region_at(const struct gs_solver *s, double t, double x, double v);

gs_status gs_track_start(struct gs_solver *s, gs_track_t *tr, int n_tangent, int want_extrema,
                         double t0, const double *y0);
gs_status gs_track_advance(struct gs_solver *s, gs_track_t *tr, double tout, gs_recorder_t *rec);
gs_status gs_track_restart(struct gs_solver *s, gs_track_t *tr);
void gs_stats_add(gs_stats_t *acc, const gs_stats_t *add);
void gs_track_collect_stats(gs_track_t *tr, gs_stats_t *out);

#endif
