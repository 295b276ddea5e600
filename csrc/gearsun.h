/*
 * gearsun.h - the public C API of libgearsun.
 *
 * Nonlinear dynamics of a spur gear pair with backlash (dimensionless model)
 *
 *     x'' + 2 h x' + [1 + alpha cos(omega t)] f(x) = F_av + F_e omega^2 cos(omega t)
 *
 * integrated with SUNDIALS CVODE (or ARKODE's explicit Runge-Kutta stepper).
 * The dead-zone backlash is handled exactly, region by region: every kink
 * |x| = 1 is located and the motion restarts in the new region, so nothing
 * steps across the jump of the right-hand side's derivative.  Inside the
 * backlash the motion is evaluated in closed form (free_flight); in contact
 * it is linear with T-periodic coefficients and is evaluated from its
 * fundamental matrix and periodic solution over one period, integrated once
 * per parameter point (contact_basis).  With both options off the integrator
 * runs throughout and root-finds the kinks.
 *
 * Conventions: every symbol is prefixed gs_; every fallible function returns
 * a gs_status (0 ok, < 0 error, > 0 informative) explained by
 * gs_status_message(); callers own all buffers and the library keeps no
 * pointer to them after a call returns.  A solver handle is used by one
 * thread at a time; different handles may run in parallel threads.
 *
 * The block between the GS_CDEF markers is read verbatim by the Python
 * binding generator (cffi), so it holds plain declarations only.
 *
 * Sources (internal.h declares what they share): backlash.c, f(x) and f'(x);
 * integrator.c, the only file that calls SUNDIALS (CVODE or ARKODE, 6.x or
 * 7.x); solver.c, handles, tracks (one integrated trajectory each), regions
 * and the time loop; flight.c, the closed-form segments and their root
 * scanner; contact.c, the contact basis; lyapunov.c and batch.c, the
 * exponents; flow.c, the stroboscopic map with its monodromy matrix (for
 * shooting).  solver.c's time loop hands a dead-zone track to flight.c
 * whenever its segment has a closed form, and contact.c builds its basis by
 * integrating a track of solver.c: the two calls point in opposite
 * directions on purpose.  The time loop is the one place that decides, kink
 * by kink, whether the next stretch is integrated or evaluated, and the
 * basis is one more integration with the same right-hand side; splitting
 * either out would copy the region and restart rules into a second file.
 */
#ifndef GEARSUN_H
#define GEARSUN_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* GS_CDEF_BEGIN */
typedef int gs_status;

enum gs_status_code {
    GS_OK = 0,
    GS_TRUNCATED = 1,          /* a variable-length output did not fit; counts give the size needed */
    GS_ERR_NULL = -1,          /* a required pointer was NULL */
    GS_ERR_PARAMS = -2,        /* a model parameter is NaN, infinite or out of range */
    GS_ERR_BACKLASH = -3,      /* unknown backlash model or bad coefficient */
    GS_ERR_OPTIONS = -4,       /* bad solver option (tolerance, method, step limits) */
    GS_ERR_REQUEST = -5,       /* bad request (counts, initial state, eps0, ...) */
    GS_ERR_MEMORY = -6,        /* allocation failed */
    GS_ERR_SOLVER = -7,        /* CVODE failed; see gs_solver_error() */
    GS_ERR_DIVERGED = -8,      /* the state became non-finite or left the representable range */
    GS_ERR_KINK = -9           /* a kink (|x| = 1, or |a2 x| = 1 for the modified cubic) could not be
                                  located (the motion crosses it faster than the root-finding
                                  resolves), or the time loop stopped progressing */
};

enum gs_model {
    GS_MODEL_DEADZONE = 0,     /* eq. (6): exact, kinks root-located */
    GS_MODEL_CUBIC = 1,        /* eq. (8): a1 x + a2 x^3 */
    GS_MODEL_MODCUBIC = 2,     /* eq. (9): a1 (|a2 x - 1| - |a2 x + 1|) + a3 x^3 */
    GS_MODEL_LOG = 3,          /* eq. (10): (1/a1) ln[(1 + e^{a1(x-1)}) / (1 + e^{-a1(x+1)})] */
    GS_MODEL_LINEAR = 4        /* f(x) = x, for analytic tests */
};

enum gs_method {
    GS_METHOD_ADAMS = 0,       /* Adams-Moulton with fixed-point iteration (default) */
    GS_METHOD_BDF = 1,         /* BDF with Newton iteration and a dense linear solver */
    GS_METHOD_ERK = 2,         /* ARKODE explicit Runge-Kutta, Dormand-Prince 5(4): restarts at full order */
    GS_METHOD_AUTO = 3,        /* ADAMS for the dead zone, ERK for the smooth models; VERNER for their
                                  Lyapunov exponents but the modified cubic's and the zoned log model's
                                  (measured fastest) */
    GS_METHOD_VERNER = 4       /* ARKODE explicit Runge-Kutta, Verner's 7(6) pair: lands on every output */
};

enum gs_lyap_method {
    GS_LYAP_BENETTIN = 0,      /* two trajectories, renormalised (paper eq. 11) */
    GS_LYAP_TANGENT = 1        /* variational equations along the reference trajectory */
};

typedef struct {
    int model;                 /* enum gs_model */
    double a1, a2, a3;         /* coefficients; unused ones are ignored */
} gs_backlash_t;

enum { GS_MAX_HARMONICS = 32 }; /* the profiles' array sizes below (cffi reads them as literals) */

typedef struct {
    double h;                  /* damping ratio */
    double alpha;              /* relative amplitude of the mesh stiffness variation */
    double f_av;               /* mean dimensionless load */
    double f_e;                /* dimensionless transmission error amplitude */
    double omega;              /* dimensionless mesh frequency, in [1e-6, 1e6] */
    /* Higher harmonics of the mesh stiffness and of the transmission error,
     * added to alpha's and f_e's first one (zero-initialised: none):
     *   k(t) = 1 + alpha cos(w t) + sum_{j < n_stiffness} stiffness_amp[j] cos((j + 1) w t + stiffness_phase[j]),
     *   F(t) = f_av + f_e w^2 cos(w t)
     *        + sum_{j < n_error} error_amp[j] ((j + 1) w)^2 cos((j + 1) w t + error_phase[j]).
     * k must stay positive where the dead zone's contact basis is used. */
    int n_stiffness;           /* in [0, GS_MAX_HARMONICS] */
    double stiffness_amp[32], stiffness_phase[32];
    int n_error;               /* in [0, GS_MAX_HARMONICS] */
    double error_amp[32], error_phase[32];
    /* A rectangular mesh stiffness instead of 1 + alpha cos + harmonics (rect = 1):
     * k = rect_high while (w t - rect_phase) mod 2 pi < rect_width, rect_low otherwise.
     * The switches are exact stops: no integrator step carries its history across one. */
    int rect;                  /* 0 or 1 */
    double rect_high, rect_low; /* > 0 */
    double rect_phase;         /* rad */
    double rect_width;         /* rad, in (0, 2 pi) */
} gs_params_t;

typedef struct {
    double rtol;               /* relative tolerance (> 0) */
    double atol;               /* absolute tolerance (> 0) */
    double max_step;           /* largest step, 0 for no limit */
    long max_steps;            /* most internal steps between two outputs (> 0) */
    int method;                /* enum gs_method */
    int free_flight;           /* dead zone: the motion inside |x| <= 1 in closed form (default 1) */
    int contact_basis;         /* dead zone: contact phases from a precomputed Floquet basis (default 1) */
    /* With both on, the log model with a1 >= 500 is evaluated so too where
     * a1 |x -/+ 1| > 40 (there its f and f' are the dead zone's in double
     * precision) and integrated only inside the bands between: every track
     * of one trajectory (its tangent vectors with it); the Benettin pair stays
     * one integrated system. */
} gs_options_t;

typedef struct {
    long steps;                /* integrator steps along the trajectories (not those building the contact basis) */
    long rhs_evals;            /* right-hand-side evaluations */
    long kinks;                /* region changes: |x| = 1 (dead zone), |a2 x| = 1 (modified cubic) */
    long reinits;              /* integrator restarts */
    long closed_steps;         /* dead zone: steps of the closed forms (flight) and of the contact basis */
    long switches;             /* rectangular stiffness: switches stopped at */
} gs_stats_t;

typedef struct {
    double x0, v0;             /* initial state at t = 0 */
    long transient;            /* forcing periods integrated before recording (>= 0) */
    long periods;              /* forcing periods recorded (> 0) */
    long samples_per_period;   /* uniform samples per period (>= 0; 0 for none) */
    double poincare_phase;     /* stroboscopic points at t = (transient + n + phase) T, phase in [0, 1) */
    int record_extrema;        /* locate local extrema of x as roots of x' = 0 */
    int record_kinks;          /* record the kink times in the window */
} gs_sim_request_t;

typedef struct {
    /* samples: (periods * samples_per_period + 1) each, caller-allocated (may be NULL when samples_per_period = 0) */
    double *t, *x, *v;
    /* stroboscopic points: periods pairs (x, v), caller-allocated */
    double *poincare;
    /* extrema in the window: up to extrema_capacity */
    double *extrema_t, *extrema_x, *extrema_v;
    int *extrema_is_max;
    long extrema_capacity;
    long n_extrema;            /* out: number found (may exceed the capacity: GS_TRUNCATED) */
    /* kinks in the window: up to kinks_capacity (record_kinks) */
    double *kink_t, *kink_x;
    long kinks_capacity;
    long n_kinks;              /* out: number in the window, recorded or not (may exceed the capacity when
                                  recorded: GS_TRUNCATED); stats.kinks counts the transient's too */
    double x_end, v_end;       /* out: state at the end of the window */
    gs_stats_t stats;          /* out */
} gs_sim_output_t;

typedef struct {
    double x0, v0;             /* initial state */
    long transient;            /* periods before averaging (>= 0) */
    long average;              /* periods averaged (> 0) */
    double eps0;               /* initial separation (benettin) (> 0) */
    long renorm_periods;       /* renormalise every so many periods (> 0) */
    int method;                /* enum gs_lyap_method */
    int spectrum;              /* both exponents (tangent method with re-orthonormalisation) */
    int early_stop;            /* stop on a periodic attractor, exponent from its Floquet multipliers */
    long max_orbit_period;     /* longest period k (in forcing periods) looked for when early_stop */
    double periodic_tol;       /* stroboscopic points closer than this count as repeating */
} gs_lyap_request_t;

typedef struct {
    double lambda1;            /* largest exponent */
    double lambda2;            /* second exponent (spectrum or early stop), else NaN */
    double *running;           /* caller buffer: running estimate per renormalisation, or NULL */
    long running_capacity;
    long n_running;            /* out: entries written */
    long periods_done;         /* out: forcing periods integrated (after the transient included) */
    long orbit_period;         /* out: k when stopped early on a kT-periodic orbit, else 0 */
    gs_stats_t stats;          /* out: both trajectories together */
} gs_lyap_result_t;

typedef struct gs_solver gs_solver_t;

const char *gs_version(void);
int gs_sundials_version_major(void);
const char *gs_status_message(gs_status status);
const char *gs_cvode_flag_name(int flag);

void gs_options_default(gs_options_t *options);
void gs_sim_request_default(gs_sim_request_t *request);
void gs_lyap_request_default(gs_lyap_request_t *request);

gs_status gs_params_check(const gs_params_t *params);
gs_status gs_backlash_check(const gs_backlash_t *backlash);
gs_status gs_options_check(const gs_options_t *options);

/* f(x) and f'(x) at n points; df may be NULL. */
gs_status gs_backlash_eval(const gs_backlash_t *backlash, const double *x, size_t n,
                           double *f, double *df);

gs_status gs_solver_new(const gs_params_t *params, const gs_backlash_t *backlash,
                        const gs_options_t *options, gs_solver_t **out);
/* Frees a handle made by gs_solver_new; NULL, or a handle freed already, is
 * ignored (a second free of one handle is detected, not a double free). */
void gs_solver_free(gs_solver_t *solver);
/* New parameters for an existing handle: its CVODE memory is reused. */
gs_status gs_solver_set_params(gs_solver_t *solver, const gs_params_t *params);
/* The CVODE flag and the time of the last GS_ERR_SOLVER / GS_ERR_DIVERGED. */
gs_status gs_solver_error(const gs_solver_t *solver, int *flag, double *t);
/* The integrators a handle runs, GS_METHOD_AUTO resolved (gs_method values):
 * *method for trajectories, extrema and flows, *exponent_method for the
 * Lyapunov exponents (these differ only where "auto" chose Verner's pair). */
gs_status gs_solver_methods(const gs_solver_t *solver, int *method, int *exponent_method);

gs_status gs_simulate(gs_solver_t *solver, const gs_sim_request_t *request,
                      gs_sim_output_t *output);

gs_status gs_lyapunov(gs_solver_t *solver, const gs_lyap_request_t *request,
                      gs_lyap_result_t *result);

/* Largest exponent (and second, NaN unless spectrum / early stop) at n parameter
 * points with one reused handle.  Per-point statuses in status[]; the call
 * itself fails only for bad shared arguments.  periods_done and seconds may be NULL. */
gs_status gs_lyapunov_batch(const gs_params_t *params, size_t n, const gs_backlash_t *backlash,
                            const gs_options_t *options, const gs_lyap_request_t *request,
                            double *lambda1, double *lambda2, gs_status *status,
                            long *periods_done, double *seconds);

/* The stroboscopic map P^k and its Jacobian, for shooting: the state at
 * t = periods * T from (x0, v0) at t = 0 into state[2] (x, v), and the
 * monodromy matrix d(x, v)(kT) / d(x0, v0) row-major into jacobian[4] (may be
 * NULL).  The tangent columns are integrated with the state (for the dead
 * zone through its closed forms and contact basis; f is continuous, so no
 * saltation term enters at the kinks).  stats may be NULL. */
gs_status gs_flow(gs_solver_t *solver, double x0, double v0, long periods, double *state,
                  double *jacobian, gs_stats_t *stats);
/* Test support: the short-vector operations libgearsun gives its state
 * vectors (a linear combination, scale, linear sum, weighted norms, abs,
 * add-constant, inverse) against SUNDIALS' serial ones on the same inputs:
 * n components (1-8), nvec (3-16) vectors X row by row (X[0], X[1], X[2]
 * serve as x, y and the weights), coefficients c[nvec], a and b.  *mismatch
 * gets a bit set for each operation whose result differs in any bit (0: all
 * agree). */
gs_status gs_vector_check(int n, int nvec, const double *X, const double *c, double a, double b,
                          int *mismatch);
/* GS_CDEF_END */

#ifdef __cplusplus
}
#endif

#endif /* GEARSUN_H */
