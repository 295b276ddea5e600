/*
 * internal.h - structures shared by the library's translation units.
 * Not installed; the public API is gearsun.h.
 */
#ifndef GS_INTERNAL_H
#define GS_INTERNAL_H

#include <math.h>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_types.h>
#include <sundials/sundials_version.h>
#if SUNDIALS_VERSION_MAJOR >= 7
#include <sundials/sundials_adaptcontroller.h>
#endif
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include "gearsun.h"

#define GS_MAX_TANGENT 2
/* A track's state: (x, v), a Benettin partner or the tangent vectors */
#define GS_MAX_DIM (2 + 2 * (GS_MAX_TANGENT + 1))
/* A track's root functions: two per trajectory's kinks or band edges, and x' for extrema */
#define GS_MAX_ROOTS 5
#define GS_TWO_PI 6.283185307179586476925286766559

/* SUNContext_Create's communicator argument: 7.x names "none" */
#if SUNDIALS_VERSION_MAJOR >= 7
#define GS_SUN_COMM_NULL SUN_COMM_NULL
#else
#define GS_SUN_COMM_NULL NULL
#endif

_Static_assert(sizeof(((gs_params_t *)0)->stiffness_amp) == GS_MAX_HARMONICS * sizeof(double),
               "gs_params_t's profile arrays hold GS_MAX_HARMONICS harmonics");

/* The mesh stiffness's and the forcing's harmonics beyond the first
 * (excitation.c), added to k, F, dk/dt, dF/dt where the pointer is not NULL. */
void gs_excitation_extra(const gs_params_t *p, double t, double *k, double *F, double *dk, double *dF);
/* The highest harmonic of either profile with a nonzero amplitude (>= 1). */
int gs_excitation_order(const gs_params_t *p);
gs_status gs_excitation_check(const gs_params_t *p);

/* The rectangular stiffness (gs_params_t.rect): the first switch after t
 * (strictly), and whether k is high over (t, that switch). */
double gs_rect_next_switch(const gs_params_t *p, double t);
int gs_rect_high(const gs_params_t *p, double t);

/* k(t) and F(t); the first harmonic as the paper's model has always computed it. */
static inline void gs_excitation(const gs_params_t *p, double t, double *k, double *F)
{
    double c = cos(p->omega * t);
    *k = 1.0 + p->alpha * c;
    *F = p->f_av + p->f_e * p->omega * p->omega * c;
    if (p->n_stiffness > 0 || p->n_error > 0) {
        gs_excitation_extra(p, t, k, F, NULL, NULL);
    }
    if (p->rect) {
        *k = gs_rect_high(p, t) ? p->rect_high : p->rect_low;
    }
}

struct gs_solver;

/* events.c: the quintic Hermite interpolant of a step's positions */
typedef struct {
    double t0, h;
    int pairs;                       /* (x, v) pairs of the state: x interpolated */
    double c[GS_MAX_DIM / 2][6];     /* x in powers of s = (t - t0) / h */
} gs_quintic_t;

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
#if SUNDIALS_VERSION_MAJOR >= 7
    SUNAdaptController controller; /* ERK tracks: the step-size controller (gs_integ_create) */
#endif
    const struct gs_solver *owner;
    int n_tangent;
    int partner;         /* smooth models: y[2..3] is a second trajectory (Benettin in one integrator) */
    int kinks;           /* the model's kinks are root-located and region holds the branch (gs_has_kinks) */
    int region2;         /* the partner trajectory's region (partner and kinks) */
    int region;          /* -1: u < -1, 0: |u| <= 1, +1: u > 1, u = gs_kink_u(x) (models with kinks);
                            zoned: the closed-form region (0 flight, +-1 contact) when band is 0 */
    int zoned;           /* the log model in the dead zone's closed forms outside its bands (gs_zoned) */
    int band;            /* zoned: 0 outside the bands, +-1 in the band around x = +-1 (integrated) */
    int band2;           /* zoned: the partner trajectory's band (its region in region2) */
    int stiff_high;      /* rectangular stiffness: the side held until the next switch (as region for kinks) */
    int want_extrema;
    int n_roots;         /* root functions currently registered */
    int extremum_root;   /* index of the x' root, or -1 */
    double t;            /* time of the state held in y */
    int ready;           /* CVodeInit done */
    int escaped;         /* the right-hand side saw a state beyond GS_STATE_LIMIT */
    int erk;             /* ARKODE ERKStep instead of CVODE */
    int method;          /* the integrator it runs (enum gs_method, never GS_METHOD_AUTO) */
    int exact_outputs;   /* ERK: step exactly to each output time */
    gs_stats_t stats;    /* accumulated over restarts */
    /* ERK tracks whose root functions read positions only (the exponents'):
     * the roots are sought here between ARKODE's steps (integrator.c) */
    int own_roots;
    int ark_roots;       /* root functions registered with ARKODE */
    CVRhsFn rhs_fn;
    CVRootFn root_fn;
    N_Vector work, work2;
    int pending;         /* own_roots: a root inside the last step returned, the rest of the step unsearched */
    double p_tlo, p_t1;  /* ... from the root returned to the step's end */
    double p_t0;         /* ... which started at p_t0 from p_y0, its first stage p_f0 */
    double p_y0[GS_MAX_DIM], p_f0[GS_MAX_DIM];
    double p_y1[GS_MAX_DIM];
    sunrealtype p_glo[GS_MAX_ROOTS], p_ghi[GS_MAX_ROOTS];
    double p_tmid;       /* ... an extremum inside it where root functions have the other sign, or -inf */
    sunrealtype p_gmid[GS_MAX_ROOTS]; /* ... the root functions there */
    gs_quintic_t p_q;
    int found[GS_MAX_ROOTS];
} gs_track_t;

/* The dead zone's contact flow over one forcing period (contact.c): with
 * z = x -/+ 1 both flanks obey z'' + 2h z' + k(t) z = F(t), linear with
 * T-periodic coefficients, so z = p(t) + Phi(t) c with the fundamental matrix
 * Phi (Phi(0) = I, Phi(t + T) = Phi(t) Phi(T)) and the T-periodic solution p.
 * Both are tabulated on [0, T] with their derivatives for quintic Hermite
 * interpolation. */
typedef struct {
    int state;           /* 0: not built for the current parameters, 1: built, -1: unavailable */
    long n;              /* intervals on [0, T] */
    double H;            /* T / n */
    double *node;        /* (n + 1) nodes x 3 columns (Phi e1, Phi e2, p) x 4 derivatives 0..3 of z */
    long cap;            /* nodes allocated */
    double phi_T[4];     /* Phi(T), row-major */
    double *zdd;         /* per block of GS_BASIS_BLOCK intervals, a bound on |z''| of each column */
    long n_blocks;
    double h, k_max, f_max; /* damping, bounds on |k(t)| and |F(t)| (contact's step bounds) */
    double window;       /* the span of those bounds, a step's longest reach */
} gs_basis_t;
#define GS_BASIS_BLOCK 16

#define GS_TRACK_BASIS 3
#define GS_N_TRACKS 4

struct gs_solver {
    SUNContext ctx;
    gs_params_t params;
    gs_backlash_t backlash;
    gs_options_t options;
    /* the Lyapunov exponents' tracks' integrator: options.method, except
     * where "auto" chose Verner's pair for them (auto_method, solver.c) */
    int exponent_method;
    double period;       /* 2 pi / omega */
    /* 0: reference, 1: Benettin partner, 2: with tangent vectors, 3: builds the basis */
    gs_track_t track[GS_N_TRACKS];
    gs_basis_t basis;
    int last_flag;
    double fail_time;
};

/* A stretch of a dead-zone trajectory known in closed form (the free flight,
 * or a contact phase from the basis) until x reaches one of its levels. */
typedef struct gs_segment {
    /* x and v at t, and the whole state (tangent vectors too) into y when y != NULL */
    void (*eval)(struct gs_segment *seg, double t, double *x, double *v, sunrealtype *y);
    void *data;
    int n_levels;
    double level[2];     /* boundaries x = level that end the segment */
    int next_region[2];  /* region entered through each level */
    int next_band[2];    /* zoned tracks: the band entered through each level (0 for the dead zone) */
    int out_sign[2];     /* sign of v leaving through each level */
    /* A bound on |v'| over [t, t + *window] from the state x, v at t
     * (flight.c, reach), or NULL: none, the segment is sampled at the fixed step */
    double (*vdot_bound)(const struct gs_segment *seg, double t, double x, double v, double *window);
} gs_segment_t;

/* The log model with a1 > GS_FLAT: where a1 |x -/+ 1| > GS_FLAT its f and
 * f' are the dead zone's in double precision (backlash.c evaluates them so:
 * f = 0 or x -/+ 1 to an ulp, f' = 0 or 1 exactly), so the integrator would
 * solve the dead zone's equations there: the tracks of such a model use the
 * dead zone's closed forms outside the bands |x -/+ 1| <= gs_flat_edge(b)
 * and integrate the log model inside them (gs_zoned). */
#define GS_FLAT 40.0
static inline double gs_flat_edge(const gs_backlash_t *b)
{
    return GS_FLAT / b->a1;
}

/* What a closed-form segment starts from: one trajectory's state at t (its
 * tangent vectors after it in y), its region, and the stiffness's side. */
typedef struct {
    double t;
    sunrealtype *y;
    int n_tangent, region, zoned, stiff_high;
} gs_member_t;

/* A contact segment on flank r (+1 or -1): it ends where x comes back to r,
 * into the free flight (the dead zone), or to the band's outer edge
 * r (1 + edge), into the band (a zoned track). */
static inline void gs_contact_levels(gs_segment_t *seg, double r, int zoned, double edge)
{
    seg->n_levels = 1;
    seg->level[0] = zoned ? r * (1.0 + edge) : r;
    seg->next_region[0] = zoned ? (int)r : 0;
    seg->next_band[0] = zoned ? (int)r : 0;
    seg->out_sign[0] = r > 0.0 ? -1 : 1;
}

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
int gs_integ_step_control(gs_track_t *tr, int keep_steps);
int gs_integ_restart(gs_track_t *tr, double t);
int gs_integ_tolerances(gs_track_t *tr, double rtol, double atol);
/* Error weights from a function of the state (CVEwtFn and ARKEwtFn agree) */
int gs_integ_weights(gs_track_t *tr, CVEwtFn efun);
void gs_integ_short_vector(N_Vector y);
int gs_integ_root_init(gs_track_t *tr, int n_roots, CVRootFn g);
int gs_integ_evolve(gs_track_t *tr, double tout, double *tret);
int gs_integ_root_info(gs_track_t *tr, int *found);
void gs_integ_counters(const gs_track_t *tr, long *steps, long *rhs_evals);

/* events.c: Illinois false position for a root of g in [a, b], g(a) and
 * g(b) of opposite signs, until b - a is within rel |a or b| or tol; returns
 * the end on g(b)'s side (so that the state there has crossed), or a point
 * where g is zero */
typedef double (*gs_scalar_fn)(void *ctx, double t);
double gs_illinois(gs_scalar_fn g, void *ctx, double a, double b, double ga, double gb, double rel, double tol);
void gs_quintic_fit(gs_quintic_t *q, int pairs, double t0, double t1, const double *y0, const double *f0,
                    const double *y1, const double *f1);
/* the positions y[0], y[2], ... at t (the velocities are left as they are) */
void gs_quintic_positions(const gs_quintic_t *q, double t, double *y);
/* the derivative of position j (y[2 j]) at t */
double gs_quintic_slope(const gs_quintic_t *q, int j, double t);

/* flight.c: closed-form segments of the dead zone (the free flight, and the
 * contact phases of contact.c); advance returns at tout or at the segment's end */
int gs_closed_applies(struct gs_solver *s, const gs_track_t *tr);
gs_status gs_closed_advance(struct gs_solver *s, gs_track_t *tr, double tout, gs_recorder_t *rec,
                            int *exited);

/* contact.c: the contact flow from the Floquet basis.  A contact phase
 * starting at t0 = n0 T + s0 in state Y0 (tangent vectors D0) continues as
 *     Y(t) = p(s) + Phi(s) Phi(T)^m c,   c = Phi(s0)^-1 (Y0 - p(s0)),
 * for t = (n0 + m) T + s; tangent vectors likewise without p. */
typedef struct {
    const gs_basis_t *b;
    double T, r;                          /* period; the flank, +1 or -1 */
    long n0;                              /* period index of the start */
    long m;                               /* cm holds Phi(T)^m c and Phi(T)^(m+1) c */
    int n_vec;                            /* 1 + number of tangent vectors */
    double c[1 + GS_MAX_TANGENT][2];
    double cm[2][1 + GS_MAX_TANGENT][2];
} gs_contact_t;
int gs_contact_ready(struct gs_solver *s);
void gs_contact_segment(struct gs_solver *s, const gs_member_t *m, gs_segment_t *seg, gs_contact_t *c);
void gs_basis_free(gs_basis_t *b);

/* solver.c: the contact equation (region +1) with two tangent vectors from
 * t = 0, y(0) = (1, 0, 1, 0, 0, 1), sampled at t = i H, i = 0..n, into out[6 (n + 1)] */
gs_status gs_track_linear_contact(struct gs_solver *s, long n, double H, double *out);
void gs_record_extremum(gs_recorder_t *rec, double t, double x, double v, int is_max);
void gs_record_kink(gs_recorder_t *rec, double t, double x);

double gs_backlash_f(const gs_backlash_t *b, double x);
/* f and, in *df, f' (the log model's from the same exponentials as its f). */
double gs_backlash_f_df(const gs_backlash_t *b, double x, double *df);
/* Models whose f' jumps at |u| = 1, u = gs_kink_u(x): the dead zone (u = x)
 * and the modified cubic (u = a2 x).  Their kinks are root-located and f is
 * evaluated on the stored region's branch, extended past it, so no step
 * straddles a kink. */
int gs_has_kinks(const gs_backlash_t *b);
static inline double gs_kink_u(const gs_backlash_t *b, double x)
{
    return b->model == GS_MODEL_MODCUBIC ? b->a2 * x : x;
}

/* The branch of region -1 (u < -1), 0 (|u| <= 1) or +1 (u > 1); inline, as
 * gs_kink_u, for the right-hand side and the root functions call them at
 * every evaluation. */
static inline double gs_backlash_f_region(const gs_backlash_t *b, double x, int region)
{
    if (b->model == GS_MODEL_MODCUBIC) {
        double lin = region == 0 ? -2.0 * b->a1 * b->a2 * x : -2.0 * b->a1 * (double)region;
        return lin + b->a3 * x * x * x;
    }
    return region == 0 ? 0.0 : x - (double)region;
}

static inline double gs_backlash_df_region(const gs_backlash_t *b, double x, int region)
{
    if (b->model == GS_MODEL_MODCUBIC) {
        return (region == 0 ? -2.0 * b->a1 * b->a2 : 0.0) + 3.0 * b->a3 * x * x;
    }
    return region == 0 ? 0.0 : 1.0;
}

int gs_region_at(const struct gs_solver *s, double t, double x, double v);
/* Whether this solver's tracks are zoned (the log model outside its bands in
 * the dead zone's closed forms), and a track's region and band from its state. */
int gs_zoned(struct gs_solver *s);
void gs_track_locate(struct gs_solver *s, gs_track_t *tr, int partner_only);
gs_status gs_region_check(struct gs_solver *s, const gs_track_t *tr);

/* method: the integrator (enum gs_method, resolved); partner: a second
 * trajectory in y[2..3] instead of tangent vectors (n_tangent = 0, smooth models) */
gs_status gs_track_start(struct gs_solver *s, gs_track_t *tr, int method, int n_tangent, int partner,
                         int want_extrema, double t0, const double *y0);
gs_status gs_track_advance(struct gs_solver *s, gs_track_t *tr, double tout, gs_recorder_t *rec);
gs_status gs_track_restart(struct gs_solver *s, gs_track_t *tr);
void gs_stats_add(gs_stats_t *acc, const gs_stats_t *add);
void gs_track_collect_stats(gs_track_t *tr, gs_stats_t *out);

#endif
