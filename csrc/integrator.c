/*
 * integrator.c - the one place that calls the SUNDIALS integrators, so that
 * the package (CVODE or ARKODE's explicit Runge-Kutta stepper) and the
 * SUNDIALS version (6.x or 7.x) are decided here and nowhere else.
 *
 * CVODE (Adams or BDF) is the default.  ERKStep is offered because a
 * multistep method restarts at order 1 after every kink of the dead zone,
 * while a one-step method restarts at full order; with Dormand and Prince's
 * 5(4) pair or Verner's 7(6).
 */
#include <float.h>
#include <math.h>
#include <string.h>

#include <arkode/arkode_erkstep.h>
#include <sundials/sundials_version.h>
#if SUNDIALS_VERSION_MAJOR >= 7
#include <sunadaptcontroller/sunadaptcontroller_soderlind.h>
#endif

#include "internal.h"

/* ARKODE 7.1 replaced the stepper-specific setters and getters with
 * ARKode* ones shared by all steppers (the old names are deprecated). */
#if SUNDIALS_VERSION_MAJOR > 7 || (SUNDIALS_VERSION_MAJOR == 7 && SUNDIALS_VERSION_MINOR >= 1)
#define GS_ARK(name) ARKode##name
#else
#define GS_ARK(name) ERKStep##name
#endif

#define GS_MAX_ERR_TEST_FAILS 30

/* Verner's efficient 7(6) pair (10 stages; J. H. Verner, Numer. Algorithms
 * 53 (2010) 383-396, doi 10.1007/s11075-009-9290-3), the coefficients of
 * SUNDIALS 7's ARKODE_VERNER_10_6_7, which Debian's 6.4 does not have.  On
 * the smooth models at rtol 1e-8 it takes 1.8-2.8 times fewer steps a
 * period than Dormand-Prince 5(4) and a fifth to a third fewer right-hand
 * sides, and lands nearer a tight run (benchmarks/RESULTS.md). */
static const double verner_a[10][10] = {
    {0.0},
    {0.005},
    {-1.076790123456790123456790123456790123457, 1.185679012345679012345679012345679012346},
    {0.04083333333333333333333333333333333333333, 0.0, 0.1225},
    {0.6389139236255726780508121615993336109954, 0.0, -2.455672638223656809662640566430653894211, 2.272258714598084131611828404831320283215},
    {-2.661577375018757131119259297861818119279, 0.0, 10.80451388645613769565396655365532838482, -8.353914657396199411968048547819291691541, 0.8204875949566569791420417341743839209619},
    {6.067741434696770992718360183877276714679, 0.0, -24.71127363591108579734203485290746001803, 20.42751793078889394045773111748346612697, -1.906157978816647150624096784352757010879, 1.006172249242068014790040335899474187268},
    {12.05467007625320299509109452892778311648, 0.0, -49.75478495046898932807257615331444758322, 41.14288863860467663259698416710157354209, -4.461760149974004185641911603484815375051, 2.042334822239174959821717077708608543738, -0.09834843665406107379530801693870224403537},
    {10.13814652288180787641845141981689030769, 0.0, -42.64113603171750214622846006736635730625, 35.76384003992257007135021178023160054034, -4.34802284039290765334037029690824594371, 2.009862268377035895441943593011827554771, 0.348749046033827240595382285305314587914, -0.2714390051048312842371587140910297407572},
    {-45.03007203429867712435322405073769635151, 0.0, 187.3272437654588840752418206154201997384, -154.0288236935018690596728621034510402582, 18.56465306347536233859492332958439136765, -7.141809679295078854925420496823551192821, 1.308808578161378625114762706007696696508, 0.0, 0.0},
};
static const double verner_b[10] = {0.04715561848627222170431765108838175679569, 0.0, 0.0, 0.2575056429843415189596436101037687580986, 0.2621665397741262047713863095764527711129, 0.1521609265673855740323133199165117535523, 0.4939969170032484246907175893227876844296, -0.2943031171403250441557244744092703429139, 0.08131747232495109999734599440136761892478, 0.0};
static const double verner_d[10] = {0.04460860660634117628731817597479197781432, 0.0, 0.0, 0.2671640378571372680509102260943837899738, 0.2201018300177293019979715776650753096323, 0.2188431703143156830983120833512893824578, 0.2289871705411202883378173889763552365362, 0.0, 0.0, 0.02029518466335628222767054793810430358554};
static const double verner_c[10] = {0.0, 0.005, 0.1088888888888888888888888888888888888889, 0.1633333333333333333333333333333333333333, 0.4555, 0.6095094489978381317087004421486024949638, 0.884, 0.925, 1.0, 1.0};

/* The pair as an ARKODE table.  Before SUNDIALS 7, ERKStep takes a table
 * whose last c is 1 (to within a small tolerance) as first-same-as-last
 * without checking that its last row of A is b (SUNDIALS issue 311), and
 * starts the next step from the last stage's f instead of f at the new
 * solution: Verner's pair, which is not so, then takes 2-3 times the steps
 * and lands 100 times further from a tight run.  Its last stage enters only
 * the embedded solution (b[9] = 0), so there its c is set 1e-9 below 1:
 * ERKStep then evaluates f at the step's end, the solution is the pair's
 * own, and the error estimate moves by about 1e-9 of a stage's change in
 * time. */
static ARKodeButcherTable verner_table(void)
{
    ARKodeButcherTable B = ARKodeButcherTable_Alloc(10, SUNTRUE);
    if (B == NULL) {
        return NULL;
    }
    B->q = 7;
    B->p = 6;
    for (int i = 0; i < 10; i++) {
        for (int j = 0; j < i; j++) {
            B->A[i][j] = verner_a[i][j];
        }
        B->b[i] = verner_b[i];
        B->d[i] = verner_d[i];
        B->c[i] = verner_c[i];
    }
#if SUNDIALS_VERSION_MAJOR < 7
    B->c[9] = 1.0 - 1e-9;
#endif
    return B;
}

static int set_erk_table(void *mem, int method)
{
    if (method != GS_METHOD_VERNER) {
        return ERKStepSetTableNum(mem, ARKODE_DORMAND_PRINCE_7_4_5) == ARK_SUCCESS ? 0 : -1;
    }
    ARKodeButcherTable B = verner_table();
    if (B == NULL) {
        return -1;
    }
    int flag = ERKStepSetTable(mem, B); /* (ERKStep keeps a copy) */
    ARKodeButcherTable_Free(B);
    return flag == ARK_SUCCESS ? 0 : -1;
}

#if SUNDIALS_VERSION_MAJOR < 7
/* Failures are reported through gs_status; SUNDIALS must not print to stderr. */
static void silent_cvode(int code, const char *module, const char *function, char *msg, void *data)
{
    (void)code;
    (void)module;
    (void)function;
    (void)msg;
    (void)data;
}

static void silent_arkode(int code, const char *module, const char *function, char *msg, void *data)
{
    silent_cvode(code, module, function, msg, data);
}
#endif

/* The serial vector's operations for our short vectors (2-6 components).
 * ERKStep calls a linear combination for every stage, the solution and the
 * error estimate, and per step a few copies, two weighted norms and the
 * error weights' four elementwise operations; on Debian's SUNDIALS build
 * their generic loops cost more than the model's right-hand sides.  Each
 * replacement takes the same cases in the same order and does the same
 * operations in the same order as its N_V*_Serial (the linear combination:
 * each component c[0] x[0] + c[1] x[1] + ... summed left to right), so the
 * results are the same to the bit; only the loops are the short vectors'.
 * A linear combination of one or two terms is the short scale or linear
 * sum, as the serial version's shortcuts are; one of more than
 * GS_SHORT_TERMS terms, or whose output is also a later term, goes to the
 * serial version itself. */
#define GS_SHORT_TERMS 16
#define GS_SHORT_LENGTH 8

/* The short loops below are instantiated for 2, 4 and 6 components, which
 * the compiler unrolls (and pairs the components of). */
#if defined(__GNUC__)
#define GS_ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define GS_ALWAYS_INLINE inline
#endif
#define GS_SHORT_SWITCH(n, call)                                                                     \
    switch (n) {                                                                                     \
    case 2:                                                                                          \
        call(2);                                                                                     \
        break;                                                                                       \
    case 4:                                                                                          \
        call(4);                                                                                     \
        break;                                                                                       \
    case 6:                                                                                          \
        call(6);                                                                                     \
        break;                                                                                       \
    default:                                                                                         \
        call(n);                                                                                     \
    }

static GS_ALWAYS_INLINE void scale(sunindextype n, sunrealtype c, const sunrealtype *xd, sunrealtype *zd,
                                   int in_place)
{
    if (in_place) {
        for (sunindextype i = 0; i < n; i++) {
            zd[i] *= c;
        }
    } else if (c == 1.0) {
        for (sunindextype i = 0; i < n; i++) {
            zd[i] = xd[i];
        }
    } else if (c == -1.0) {
        for (sunindextype i = 0; i < n; i++) {
            zd[i] = -xd[i];
        }
    } else {
        for (sunindextype i = 0; i < n; i++) {
            zd[i] = c * xd[i];
        }
    }
}

static void short_scale(sunrealtype c, N_Vector x, N_Vector z)
{
    const sunrealtype *xd = NV_DATA_S(x);
    sunrealtype *zd = NV_DATA_S(z);
    const int in_place = z == x;
#define GS_SCALE(n) scale(n, c, xd, zd, in_place)
    GS_SHORT_SWITCH(NV_LENGTH_S(x), GS_SCALE)
#undef GS_SCALE
}

/* N_VLinearSum_Serial's cases, in its order: which of them applies changes
 * the rounding (c (x + y) is not c x + c y). */
static void short_linear_sum(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y, N_Vector z)
{
    const sunindextype n = NV_LENGTH_S(x);
    const sunrealtype *xd = NV_DATA_S(x), *yd = NV_DATA_S(y);
    sunrealtype *zd = NV_DATA_S(z);
    if ((b == 1.0 && z == y) || (a == 1.0 && z == x)) {
        /* axpy into the vector with the coefficient 1 */
        const int into_y = b == 1.0 && z == y;
        const sunrealtype c = into_y ? a : b, *u = into_y ? xd : yd;
        if (c == 1.0) {
            for (sunindextype i = 0; i < n; i++) {
                zd[i] += u[i];
            }
        } else if (c == -1.0) {
            for (sunindextype i = 0; i < n; i++) {
                zd[i] -= u[i];
            }
        } else {
            for (sunindextype i = 0; i < n; i++) {
                zd[i] += c * u[i];
            }
        }
    } else if (a == 1.0 && b == 1.0) {
        for (sunindextype i = 0; i < n; i++) {
            zd[i] = xd[i] + yd[i];
        }
    } else if ((a == 1.0 && b == -1.0) || (a == -1.0 && b == 1.0)) {
        const sunrealtype *p = a == 1.0 ? xd : yd, *m = a == 1.0 ? yd : xd;
        for (sunindextype i = 0; i < n; i++) {
            zd[i] = p[i] - m[i];
        }
    } else if (a == 1.0 || b == 1.0) {
        const sunrealtype c = a == 1.0 ? b : a, *u = a == 1.0 ? yd : xd, *w = a == 1.0 ? xd : yd;
        for (sunindextype i = 0; i < n; i++) {
            zd[i] = (c * u[i]) + w[i];
        }
    } else if (a == -1.0 || b == -1.0) {
        const sunrealtype c = a == -1.0 ? b : a, *u = a == -1.0 ? yd : xd, *w = a == -1.0 ? xd : yd;
        for (sunindextype i = 0; i < n; i++) {
            zd[i] = (c * u[i]) - w[i];
        }
    } else if (a == b) {
        for (sunindextype i = 0; i < n; i++) {
            zd[i] = a * (xd[i] + yd[i]);
        }
    } else if (a == -b) {
        for (sunindextype i = 0; i < n; i++) {
            zd[i] = a * (xd[i] - yd[i]);
        }
    } else {
        for (sunindextype i = 0; i < n; i++) {
            zd[i] = (a * xd[i]) + (b * yd[i]);
        }
    }
}

/* z = c[0] X[0] + c[1] X[1] + ...: the sums are kept in registers across
 * the terms, each still summed left to right. */
static GS_ALWAYS_INLINE void combine(sunindextype n, int nvec, const sunrealtype *c, N_Vector *X, N_Vector z)
{
    sunrealtype acc[GS_SHORT_LENGTH];
    sunrealtype *zd = NV_DATA_S(z);
    if (X[0] == z) {
        for (sunindextype j = 0; j < n; j++) {
            acc[j] = c[0] == 1.0 ? zd[j] : zd[j] * c[0];
        }
    } else {
        const sunrealtype *x0 = NV_DATA_S(X[0]);
        for (sunindextype j = 0; j < n; j++) {
            acc[j] = c[0] * x0[j];
        }
    }
    for (int i = 1; i < nvec; i++) {
        const sunrealtype ci = c[i], *xi = NV_DATA_S(X[i]);
        for (sunindextype j = 0; j < n; j++) {
            acc[j] += ci * xi[j];
        }
    }
    for (sunindextype j = 0; j < n; j++) {
        zd[j] = acc[j];
    }
}

static int short_linear_combination(int nvec, sunrealtype *c, N_Vector *X, N_Vector z)
{
    /* (the serial version's own shortcuts for one and two terms) */
    if (nvec == 1) {
        short_scale(c[0], X[0], z);
        return 0;
    }
    if (nvec == 2) {
        short_linear_sum(c[0], X[0], c[1], X[1], z);
        return 0;
    }
    if (nvec > GS_SHORT_TERMS) {
        return N_VLinearCombination_Serial(nvec, c, X, z);
    }
    for (int i = 1; i < nvec; i++) {
        if (X[i] == z) { /* the serial loop reads the output as it updates it */
            return N_VLinearCombination_Serial(nvec, c, X, z);
        }
    }
#define GS_COMBINE(n) combine(n, nvec, c, X, z)
    GS_SHORT_SWITCH(NV_LENGTH_S(z), GS_COMBINE)
#undef GS_COMBINE
    return 0;
}

static sunrealtype short_wsqrsum(N_Vector x, N_Vector w)
{
    const sunindextype n = NV_LENGTH_S(x);
    const sunrealtype *xd = NV_DATA_S(x), *wd = NV_DATA_S(w);
    sunrealtype sum = 0.0;
    for (sunindextype i = 0; i < n; i++) {
        sunrealtype p = xd[i] * wd[i];
        sum += p * p;
    }
    return sum;
}

static sunrealtype short_wrms_norm(N_Vector x, N_Vector w)
{
    sunrealtype mean = short_wsqrsum(x, w) / (sunrealtype)NV_LENGTH_S(x);
    return mean <= 0.0 ? 0.0 : sqrt(mean);
}

static void short_abs(N_Vector x, N_Vector z)
{
    const sunindextype n = NV_LENGTH_S(x);
    const sunrealtype *xd = NV_DATA_S(x);
    sunrealtype *zd = NV_DATA_S(z);
    for (sunindextype i = 0; i < n; i++) {
        zd[i] = fabs(xd[i]);
    }
}

static void short_add_const(N_Vector x, sunrealtype b, N_Vector z)
{
    const sunindextype n = NV_LENGTH_S(x);
    const sunrealtype *xd = NV_DATA_S(x);
    sunrealtype *zd = NV_DATA_S(z);
    for (sunindextype i = 0; i < n; i++) {
        zd[i] = xd[i] + b;
    }
}

static void short_inv(N_Vector x, N_Vector z)
{
    const sunindextype n = NV_LENGTH_S(x);
    const sunrealtype *xd = NV_DATA_S(x);
    sunrealtype *zd = NV_DATA_S(z);
    for (sunindextype i = 0; i < n; i++) {
        zd[i] = 1.0 / xd[i];
    }
}

void gs_integ_short_vector(N_Vector y)
{
    /* clones (the integrators' work vectors) copy the operation table */
    struct _generic_N_Vector_Ops *ops = y->ops;
    if (NV_LENGTH_S(y) > GS_SHORT_LENGTH || ops->nvlinearcombination != N_VLinearCombination_Serial) {
        return;
    }
    ops->nvlinearcombination = short_linear_combination;
    ops->nvscale = short_scale;
    ops->nvlinearsum = short_linear_sum;
    ops->nvwrmsnorm = short_wrms_norm;
    ops->nvwsqrsumlocal = short_wsqrsum;
    ops->nvabs = short_abs;
    ops->nvaddconst = short_add_const;
    ops->nvinv = short_inv;
}

/* Test support (gearsun.h): each short-vector operation against SUNDIALS'
 * serial one on the same inputs, compared to the bit. */
static int same_bits(N_Vector u, N_Vector v)
{
    return memcmp(NV_DATA_S(u), NV_DATA_S(v), (size_t)NV_LENGTH_S(u) * sizeof(sunrealtype)) == 0;
}

static void load(N_Vector v, const double *data)
{
    for (sunindextype i = 0; i < NV_LENGTH_S(v); i++) {
        NV_DATA_S(v)[i] = data[i];
    }
}

gs_status gs_vector_check(int n, int nvec, const double *X, const double *c, double a, double b, int *mismatch)
{
    if (X == NULL || c == NULL || mismatch == NULL) {
        return GS_ERR_NULL;
    }
    if (n < 1 || n > GS_SHORT_LENGTH || nvec < 3 || nvec > GS_SHORT_TERMS) {
        return GS_ERR_REQUEST;
    }
    SUNContext ctx;
    if (SUNContext_Create(GS_SUN_COMM_NULL, &ctx) != 0) {
        return GS_ERR_MEMORY;
    }
    N_Vector V[GS_SHORT_TERMS + 2] = {NULL};
    gs_status st = GS_OK;
    for (int i = 0; i < nvec + 2; i++) {
        V[i] = N_VNew_Serial(n, ctx);
        if (V[i] == NULL) {
            st = GS_ERR_MEMORY;
            goto done;
        }
        if (i < nvec) {
            load(V[i], X + (size_t)i * (size_t)n);
        }
    }
    N_Vector x = V[0], y = V[1], w = V[2], z1 = V[nvec], z2 = V[nvec + 1];
    int bad = 0, bit = 0;
    /* the linear combination: into another vector, in place of its first
     * term, and of one and two terms (the serial version's shortcuts) */
    for (int terms = 1; terms <= 3; terms++) {
        int m = terms == 3 ? nvec : terms;
        short_linear_combination(m, (sunrealtype *)c, V, z1);
        N_VLinearCombination_Serial(m, (sunrealtype *)c, V, z2);
        bad |= !same_bits(z1, z2) << bit++;
    }
    N_Vector Z1[GS_SHORT_TERMS], Z2[GS_SHORT_TERMS];
    for (int i = 0; i < nvec; i++) {
        Z1[i] = i ? V[i] : z1;
        Z2[i] = i ? V[i] : z2;
    }
    load(z1, X);
    load(z2, X);
    short_linear_combination(nvec, (sunrealtype *)c, Z1, z1);
    N_VLinearCombination_Serial(nvec, (sunrealtype *)c, Z2, z2);
    bad |= !same_bits(z1, z2) << bit++;
    /* the scale, into another vector and in place */
    short_scale(a, x, z1);
    N_VScale_Serial(a, x, z2);
    bad |= !same_bits(z1, z2) << bit++;
    load(z1, X);
    load(z2, X);
    short_scale(a, z1, z1);
    N_VScale_Serial(a, z2, z2);
    bad |= !same_bits(z1, z2) << bit++;
    /* the linear sum, into another vector and into either operand */
    short_linear_sum(a, x, b, y, z1);
    N_VLinearSum_Serial(a, x, b, y, z2);
    bad |= !same_bits(z1, z2) << bit++;
    load(z1, X); /* z = x */
    load(z2, X);
    short_linear_sum(a, z1, b, y, z1);
    N_VLinearSum_Serial(a, z2, b, y, z2);
    bad |= !same_bits(z1, z2) << bit++;
    load(z1, X + n); /* z = y */
    load(z2, X + n);
    short_linear_sum(a, x, b, z1, z1);
    N_VLinearSum_Serial(a, x, b, z2, z2);
    bad |= !same_bits(z1, z2) << bit++;
    /* the norms and the error weights' elementwise operations */
    sunrealtype r1[2] = {short_wrms_norm(x, w), short_wsqrsum(x, w)};
    sunrealtype r2[2] = {N_VWrmsNorm_Serial(x, w), N_VWSqrSumLocal_Serial(x, w)};
    for (int k = 0; k < 2; k++) {
        bad |= (memcmp(&r1[k], &r2[k], sizeof r1[k]) != 0) << bit++;
    }
    short_abs(x, z1);
    N_VAbs_Serial(x, z2);
    bad |= !same_bits(z1, z2) << bit++;
    short_add_const(x, b, z1);
    N_VAddConst_Serial(x, b, z2);
    bad |= !same_bits(z1, z2) << bit++;
    short_inv(x, z1);
    N_VInv_Serial(x, z2);
    bad |= !same_bits(z1, z2) << bit++;
    *mismatch = bad;
done:
    for (int i = 0; i < nvec + 2; i++) {
        if (V[i] != NULL) {
            N_VDestroy(V[i]);
        }
    }
    SUNContext_Free(&ctx);
    return st;
}

/* SUNDIALS 7 changed ERKStep's step-size control: an I controller on the
 * order p + 1 with no error bias, where 6.x has a PI controller (0.8, 0.31)
 * on the embedding's order p and an error bias of 1.2.  With 7's defaults
 * 28-55 % of the step attempts are rejected here (4-48 % with 6.x's
 * control) and the attempts per period change by -2 to +38 %
 * (benchmarks/RESULTS.md).  6.x's controller is restored, so both builds
 * take the same steps; the safety factor and the kept-step band are set at
 * each start (gs_integ_step_control).  The growth limit (25) is the same in
 * both. */
static int set_erk_control(gs_track_t *tr, SUNContext ctx)
{
#if SUNDIALS_VERSION_MAJOR >= 7
    tr->controller = SUNAdaptController_PI(ctx);
    if (tr->controller == NULL ||
        SUNAdaptController_SetParams_PI(tr->controller, 0.8, -0.31) != SUN_SUCCESS ||
        GS_ARK(SetAdaptController)(tr->mem, tr->controller) != ARK_SUCCESS ||
        GS_ARK(SetAdaptivityAdjustment)(tr->mem, -1) != ARK_SUCCESS ||
        GS_ARK(SetErrorBias)(tr->mem, 1.2) != ARK_SUCCESS) {
        return -1;
    }
#else
    (void)tr;
    (void)ctx;
#endif
    return 0;
}

/* An ERK track's safety factor and kept-step band.  By default Hairer's
 * safety factor 0.9 and a new step size at every step: about 10 % fewer step
 * attempts a period on the smooth models than ERKStep's 0.99 with steps kept
 * while the controller would grow them by at most 1.5x (the same exponents
 * within the tolerance; the safety factor 0.9 alone took more attempts).
 * With keep_steps, ERKStep's own 0.99 and band, for the continuation's
 * flows: Newton differences the flow in the parameters, and a step sequence
 * that changes at every step with them puts noise of the tolerance's size
 * into the difference (a stiff log model's fold curve no longer
 * continues), while kept steps change with the parameters far less often.
 * Set at every start, so a track's steps never depend on what it ran
 * before.  CVODE tracks are left as they are. */
int gs_integ_step_control(gs_track_t *tr, int keep_steps)
{
    if (!tr->erk) {
        return 0;
    }
    if (GS_ARK(SetSafetyFactor)(tr->mem, keep_steps ? 0.99 : 0.9) != ARK_SUCCESS ||
        GS_ARK(SetFixedStepBounds)(tr->mem, 1.0, keep_steps ? 1.5 : 1.0) != ARK_SUCCESS) {
        return -1;
    }
    return 0;
}

int gs_integ_create(gs_track_t *tr, SUNContext ctx, const gs_options_t *o, CVRhsFn rhs, double t0)
{
    int dim = (int)N_VGetLength(tr->y);
    tr->method = o->method;
    tr->erk = o->method == GS_METHOD_ERK || o->method == GS_METHOD_VERNER;
    tr->rhs_fn = rhs;
    if (tr->erk) {
        tr->mem = ERKStepCreate(rhs, t0, tr->y, ctx);
        tr->work = N_VClone(tr->y);
        tr->work2 = N_VClone(tr->y);
        if (tr->mem == NULL || tr->work == NULL || tr->work2 == NULL) {
            return -1;
        }
#if SUNDIALS_VERSION_MAJOR < 7
        if (ERKStepSetErrHandlerFn(tr->mem, silent_arkode, NULL) != ARK_SUCCESS) {
            return -1;
        }
#endif
        if (set_erk_table(tr->mem, o->method) != 0 ||
            GS_ARK(SStolerances)(tr->mem, o->rtol, o->atol) != ARK_SUCCESS ||
            GS_ARK(SetUserData)(tr->mem, tr) != ARK_SUCCESS ||
            GS_ARK(SetMaxNumSteps)(tr->mem, o->max_steps) != ARK_SUCCESS ||
            /* A margin over ARKODE's default of 7 error-test failures in one
             * step, for steps that must shrink by much at once (a steep f,
             * as the log model's near |x| = 1 at large a1). */
            GS_ARK(SetMaxErrTestFails)(tr->mem, GS_MAX_ERR_TEST_FAILS) != ARK_SUCCESS) {
            return -1;
        }
        if (o->max_step > 0.0 && GS_ARK(SetMaxStep)(tr->mem, o->max_step) != ARK_SUCCESS) {
            return -1;
        }
        return set_erk_control(tr, ctx);
    }
    tr->mem = CVodeCreate(o->method == GS_METHOD_BDF ? CV_BDF : CV_ADAMS, ctx);
    if (tr->mem == NULL) {
        return -1;
    }
#if SUNDIALS_VERSION_MAJOR < 7
    if (CVodeSetErrHandlerFn(tr->mem, silent_cvode, NULL) != CV_SUCCESS) {
        return -1;
    }
#endif
    if (CVodeInit(tr->mem, rhs, t0, tr->y) != CV_SUCCESS ||
        CVodeSStolerances(tr->mem, o->rtol, o->atol) != CV_SUCCESS ||
        CVodeSetUserData(tr->mem, tr) != CV_SUCCESS ||
        CVodeSetMaxNumSteps(tr->mem, o->max_steps) != CV_SUCCESS ||
        CVodeSetNoInactiveRootWarn(tr->mem) != CV_SUCCESS) {
        return -1;
    }
    if (o->max_step > 0.0 && CVodeSetMaxStep(tr->mem, o->max_step) != CV_SUCCESS) {
        return -1;
    }
    if (o->method == GS_METHOD_BDF) {
        tr->A = SUNDenseMatrix(dim, dim, ctx);
        if (tr->A == NULL) {
            return -1;
        }
        tr->LS = SUNLinSol_Dense(tr->y, tr->A, ctx);
        if (tr->LS == NULL || CVodeSetLinearSolver(tr->mem, tr->LS, tr->A) != CV_SUCCESS) {
            return -1;
        }
    } else {
        tr->NLS = SUNNonlinSol_FixedPoint(tr->y, 0, ctx);
        if (tr->NLS == NULL || CVodeSetNonlinearSolver(tr->mem, tr->NLS) != CV_SUCCESS) {
            return -1;
        }
    }
    return 0;
}

void gs_integ_free(gs_track_t *tr)
{
    if (tr->mem == NULL) {
        return;
    }
    if (tr->erk) {
#if SUNDIALS_VERSION_MAJOR > 7 || (SUNDIALS_VERSION_MAJOR == 7 && SUNDIALS_VERSION_MINOR >= 1)
        ARKodeFree(&tr->mem);
#else
        ERKStepFree(&tr->mem);
#endif
    } else {
        CVodeFree(&tr->mem);
    }
    tr->mem = NULL;
    if (tr->work != NULL) {
        N_VDestroy(tr->work);
        tr->work = NULL;
    }
    if (tr->work2 != NULL) {
        N_VDestroy(tr->work2);
        tr->work2 = NULL;
    }
#if SUNDIALS_VERSION_MAJOR >= 7
    /* ARKODE does not own a controller it was given. */
    if (tr->controller != NULL) {
        SUNAdaptController_Destroy(tr->controller);
        tr->controller = NULL;
    }
#endif
}

int gs_integ_reinit(gs_track_t *tr, CVRhsFn rhs, double t)
{
    if (tr->erk) {
        /* A new trajectory: nothing of the handle's previous use may leak into
         * it (a reused handle would otherwise start from the last point's step
         * size, and the result would depend on the order of the points). */
        tr->pending = 0;
        int flag = ERKStepReInit(tr->mem, rhs, t, tr->y);
        if (flag == ARK_SUCCESS) {
            flag = GS_ARK(SetInitStep)(tr->mem, 0.0);
        }
        return flag;
    }
    return CVodeReInit(tr->mem, t, tr->y);
}

int gs_integ_restart(gs_track_t *tr, double t)
{
    if (tr->erk) {
        /* The same trajectory after a kink or a renormalisation: a one-step
         * method needs no start-up, so the reset keeps the step size, the
         * controller's history and the counters, and drops only the stale
         * first stage. */
        tr->pending = 0;
        return GS_ARK(Reset)(tr->mem, t, tr->y);
    }
    return CVodeReInit(tr->mem, t, tr->y);
}

int gs_integ_tolerances(gs_track_t *tr, double rtol, double atol)
{
    if (tr->erk) {
        return GS_ARK(SStolerances)(tr->mem, rtol, atol);
    }
    return CVodeSStolerances(tr->mem, rtol, atol);
}

int gs_integ_weights(gs_track_t *tr, CVEwtFn efun)
{
    if (tr->erk) {
        return GS_ARK(WFtolerances)(tr->mem, efun);
    }
    return CVodeWFtolerances(tr->mem, efun);
}

int gs_integ_root_init(gs_track_t *tr, int n_roots, CVRootFn g)
{
    if (tr->erk) {
        /* registered with ARKODE when the track evolves, unless it seeks its
         * roots itself (sync_roots) */
        tr->root_fn = g;
        return ARK_SUCCESS;
    }
    return CVodeRootInit(tr->mem, n_roots, g);
}

/* Whether an ERK track seeks its roots itself, between ARKODE's steps: the
 * exponents' tracks, which land on every output and whose root functions
 * (kinks, band edges) read positions only.  ARKODE's root finding checks
 * every step in a general way (its Illinois iterations each evaluate its
 * interpolant of the whole state, about 8 a root) and was a sixth to a fifth
 * of such a track's instructions (benchmarks/RESULTS.md); here a step's end
 * is compared with its start, and only a step where a root function changes
 * sign is searched, on a quintic in x alone, the state then taken once from
 * ARKODE's interpolant. */
static int own_roots(const gs_track_t *tr)
{
    return tr->own_roots && tr->exact_outputs && !tr->want_extrema && tr->n_roots > 0;
}

static int sync_roots(gs_track_t *tr, int own)
{
    int want = own ? 0 : tr->n_roots;
    if (tr->ark_roots == want) {
        return ARK_SUCCESS;
    }
    /* ARKODE keeps the inactive-root warning switch in its root memory,
     * which only exists once root functions are registered. */
    int flag = GS_ARK(RootInit)(tr->mem, want, want > 0 ? tr->root_fn : NULL);
    if (flag == ARK_SUCCESS && want > 0) {
        flag = GS_ARK(SetNoInactiveRootWarn)(tr->mem);
    }
    if (flag == ARK_SUCCESS) {
        tr->ark_roots = want;
    }
    return flag;
}

/* ARKODE's root tolerance and its displacement off a zero (arkRootCheck1,
 * arkRootCheck3): 100 roundoffs of |t| + |h|. */
static double root_tol(double t, double h)
{
    return (fabs(t) + fabs(h)) * 100.0 * DBL_EPSILON;
}

static int crosses(sunrealtype lo, sunrealtype hi)
{
    /* a function zero where the interval starts is inactive over it, as in ARKODE */
    return lo != 0.0 && (hi == 0.0 || (lo > 0.0) != (hi > 0.0));
}

typedef struct {
    gs_track_t *tr;
    int i;
} root_probe_t;

/* Root function i on the pending step's quintic. */
static double probe(void *ctx, double t)
{
    const root_probe_t *p = ctx;
    gs_track_t *tr = p->tr;
    sunrealtype g[GS_MAX_ROOTS];
    gs_quintic_positions(&tr->p_q, t, NV_DATA_S(tr->work));
    tr->root_fn(t, tr->work, g, tr);
    return g[p->i];
}

/* The state at t inside the pending step by one step of Verner's pair
 * from the step's start, into tr->y: ARKODE's Hermite interpolant misses
 * the pair's solution between its long steps by about 1e-7 (integrator.c's
 * gs_integ_evolve), and a kink's state read from it moved the modified
 * cubic's Benettin exponent, whose separation is 1e-5, by 2e-4 at rtol
 * 1e-8.  The step's first stage is the one the quintic used; the last
 * enters only the embedded solution (verner_b[9] = 0). */
static int verner_state(gs_track_t *tr, double t)
{
    const int dim = (int)NV_LENGTH_S(tr->y);
    const double h = t - tr->p_t0;
    double k[9][GS_MAX_DIM];
    sunrealtype *w = NV_DATA_S(tr->work), *f = NV_DATA_S(tr->work2), *y = NV_DATA_S(tr->y);
    memcpy(k[0], tr->p_f0, (size_t)dim * sizeof *k[0]);
    for (int i = 1; i <= 9; i++) {
        const double *a = i < 9 ? verner_a[i] : verner_b;
        sunrealtype *out = i < 9 ? w : y;
        for (int c = 0; c < dim; c++) {
            double sum = 0.0;
            for (int j = 0; j < i; j++) {
                sum += a[j] * k[j][c];
            }
            out[c] = tr->p_y0[c] + h * sum;
        }
        if (i == 9) {
            break;
        }
        if (tr->rhs_fn(tr->p_t0 + verner_c[i] * h, tr->work, tr->work2, tr) != 0) {
            return -1;
        }
        memcpy(k[i], f, (size_t)dim * sizeof *f);
    }
    tr->stats.rhs_evals += 8;
    return 0;
}

/* The state at t in the pending step into y (from ARKODE's interpolant, or
 * for Verner's pair from a step landed there), the root functions there
 * into g. */
static int ark_state(gs_track_t *tr, double t, sunrealtype *g)
{
    if (tr->method == GS_METHOD_VERNER ? verner_state(tr, t) != 0
                                       : GS_ARK(GetDky)(tr->mem, t, 0, tr->y) != ARK_SUCCESS) {
        return -1;
    }
    return tr->root_fn(t, tr->y, g, tr);
}

/* Root function i on ARKODE's interpolant. */
static double probe_ark(void *ctx, double t)
{
    const root_probe_t *p = ctx;
    sunrealtype g[GS_MAX_ROOTS];
    if (ark_state(p->tr, t, g) != 0) {
        return NAN;
    }
    return g[p->i];
}

/* Whether a root function has changed sign since the interval's start,
 * strictly: a state exactly on an edge would start the next interval with
 * that function zero, inactive, and a prompt return across the edge (a
 * short excursion beyond it) would go unseen. */
static int flipped(const gs_track_t *tr, const sunrealtype *g)
{
    for (int i = 0; i < tr->n_roots; i++) {
        if (crosses(tr->p_glo[i], g[i]) && g[i] != 0.0) {
            return 1;
        }
    }
    return 0;
}

typedef struct {
    const gs_quintic_t *q;
    int j;
} slope_probe_t;

static double slope_probe(void *ctx, double t)
{
    const slope_probe_t *p = ctx;
    return gs_quintic_slope(p->q, p->j, t);
}

/* Whether a trajectory's velocity (the state's and a Benettin partner's,
 * the positions the root functions read) changes sign over the step. */
static int turns(const gs_track_t *tr, const double *y0, const double *y1)
{
    for (int j = 0; j <= tr->partner; j++) {
        if (y0[2 * j + 1] * y1[2 * j + 1] < 0.0) {
            return 1;
        }
    }
    return 0;
}

/* Whether a root function has the sign at g opposite to the one it has at
 * both ends of the step (neither zero). */
static int beyond(const gs_track_t *tr, const sunrealtype *g)
{
    for (int i = 0; i < tr->n_roots; i++) {
        const sunrealtype lo = tr->p_glo[i];
        if (lo != 0.0 && g[i] != 0.0 && (lo > 0.0) == (tr->p_ghi[i] > 0.0) && (lo > 0.0) != (g[i] > 0.0)) {
            return 1;
        }
    }
    return 0;
}

/* A pair of roots inside the step just fitted that its ends do not show:
 * a root function of the same sign at both ends and the other at an
 * extremum of a trajectory between them, which crosses an edge and turns
 * back (at a grazing maximum 0.0016 past the modified cubic's kink,
 * omega 1.4, F_e 0.1, inside one of Verner's steps: both kinks were lost).
 * The edges are levels of a position, so two roots of one function need an
 * extremum between them; an extremum lies where the velocity changes sign,
 * and the quintic gives its time and the positions there.  Sets p_tmid and
 * p_gmid at the earliest such extremum and returns 1, or returns 0. */
static int hidden_pair(gs_track_t *tr, const double *y0, const double *y1)
{
    const gs_quintic_t *q = &tr->p_q;
    const double ttol = root_tol(q->t0 + q->h, q->h);
    sunrealtype g[GS_MAX_ROOTS];
    tr->p_tmid = -INFINITY;
    for (int j = 0; j <= tr->partner; j++) {
        const double v0 = y0[2 * j + 1], v1 = y1[2 * j + 1];
        if (!(v0 * v1 < 0.0)) {
            continue;
        }
        slope_probe_t p = {q, j};
        double tm = gs_illinois(slope_probe, &p, q->t0, q->t0 + q->h, v0, v1, 0.0, ttol);
        if (tr->p_tmid > -INFINITY && tm >= tr->p_tmid) {
            continue;
        }
        gs_quintic_positions(q, tm, NV_DATA_S(tr->work));
        tr->root_fn(tm, tr->work, g, tr);
        if (beyond(tr, g) && ark_state(tr, tm, g) == 0 && beyond(tr, g)) {
            /* (confirmed on the track's own state, which then brackets the
             * first root) */
            tr->p_tmid = tm;
            memcpy(tr->p_gmid, g, (size_t)tr->n_roots * sizeof *g);
        }
        memcpy(NV_DATA_S(tr->y), tr->p_y1, (size_t)NV_LENGTH_S(tr->y) * sizeof *tr->p_y1);
    }
    return tr->p_tmid > -INFINITY;
}

/* The first root in the rest of the pending step, (p_tlo, p_t1]: 1 with
 * the state there in y, its time in *tret and the crossings in found; 0
 * when there is none. */
static int own_search(gs_track_t *tr, double *tret)
{
    const int n = tr->n_roots;
    const double ttol = root_tol(tr->p_t1, tr->p_q.h);
    double t_star = INFINITY, slope = 0.0, th_star = tr->p_t1, gh_star = 0.0;
    int i_star = -1;
    for (int i = 0; i < n; i++) {
        /* the first of a hidden pair is bracketed by the extremum */
        double th = tr->p_t1, gh = tr->p_ghi[i];
        if (!crosses(tr->p_glo[i], gh) && tr->p_tmid > tr->p_tlo && crosses(tr->p_glo[i], tr->p_gmid[i])) {
            th = tr->p_tmid;
            gh = tr->p_gmid[i];
        }
        if (!crosses(tr->p_glo[i], gh)) {
            continue;
        }
        root_probe_t p = {tr, i};
        double ti = gh == 0.0 ? th : gs_illinois(probe, &p, tr->p_tlo, th, tr->p_glo[i], gh, 0.0, ttol);
        if (ti < t_star) {
            t_star = ti;
            i_star = i;
            th_star = th;
            gh_star = gh;
            slope = (gh - tr->p_glo[i]) / (th - tr->p_tlo);
        }
    }
    if (!(t_star <= tr->p_t1)) {
        return 0;
    }
    /* The state from ARKODE's interpolant (or Verner's landed step), on the
     * far side of a root there (as ARKODE's own root finding leaves it): the
     * quintic's root lies within the two interpolants' difference of it, so
     * a point a little further on is tried when it falls short, and if that
     * falls short too, the root is bracketed on that state itself, up to the
     * step's end or the hidden pair's extremum, where it is known past. */
    sunrealtype g[GS_MAX_ROOTS];
    root_probe_t p = {tr, i_star};
    if (ark_state(tr, t_star, g) != 0) {
        return -1;
    }
    if (!flipped(tr, g)) {
        t_star = fmin(th_star, t_star + 2.0 * fabs(g[i_star] / slope) + ttol);
        if (ark_state(tr, t_star, g) != 0) {
            return -1;
        }
        if (!flipped(tr, g)) {
            t_star = gs_illinois(probe_ark, &p, t_star, th_star, g[i_star], gh_star, 0.0, ttol);
            if (ark_state(tr, t_star, g) != 0) {
                return -1;
            }
        }
    }
    /* (a crossing so slow that the interpolant stays on the edge to
     * rounding over the tolerance: on, doubling, to the step's end) */
    for (int k = 0; !flipped(tr, g) && t_star < th_star; k++) {
        t_star = k < 60 ? fmin(th_star, t_star + ldexp(ttol, k)) : th_star;
        if (ark_state(tr, t_star, g) != 0) {
            return -1;
        }
    }
    for (int i = 0; i < n; i++) {
        tr->found[i] = crosses(tr->p_glo[i], g[i]) ? (tr->p_glo[i] < 0.0 ? 1 : -1) : 0;
        tr->p_glo[i] = g[i];
    }
    tr->p_tlo = t_star;
    *tret = t_star;
    return 1;
}

/* ARK_NORMAL's contract with the roots sought here: steps to tout (landed
 * on), returning ARK_ROOT_RETURN at each root on the way. */
static int own_evolve(gs_track_t *tr, double tout, double *tret)
{
    sunrealtype *y = NV_DATA_S(tr->y);
    const int dim = (int)NV_LENGTH_S(tr->y), n = tr->n_roots;
    double t = tr->t;
    GS_ARK(SetStopTime)(tr->mem, tout);
    if (tr->pending) {
        int found = own_search(tr, tret);
        if (found != 0) {
            return found > 0 ? ARK_ROOT_RETURN : ARK_VECTOROP_ERR;
        }
        tr->pending = 0;
        memcpy(y, tr->p_y1, (size_t)dim * sizeof *y);
        memcpy(tr->p_glo, tr->p_ghi, (size_t)n * sizeof *tr->p_glo);
        t = tr->p_t1;
        if (t >= tout) {
            *tret = t;
            return ARK_SUCCESS;
        }
    } else {
        tr->root_fn(t, tr->y, tr->p_glo, tr);
    }
    for (long steps = 0;; steps++) {
        if (steps >= tr->owner->options.max_steps) {
            *tret = t;
            return ARK_TOO_MUCH_WORK;
        }
        double t0 = t, y0[GS_MAX_DIM], f0[GS_MAX_DIM];
        memcpy(y0, y, (size_t)dim * sizeof *y);
        int flag = GS_ARK(Evolve)(tr->mem, tout, tr->y, &t, ARK_ONE_STEP);
        if (flag < 0) {
            *tret = t;
            return flag;
        }
        tr->root_fn(t, tr->y, tr->p_ghi, tr);
        int any = 0, zero = 0, turn = turns(tr, y0, y);
        for (int i = 0; i < n; i++) {
            any |= crosses(tr->p_glo[i], tr->p_ghi[i]);
            zero |= tr->p_glo[i] == 0.0;
        }
        tr->p_tmid = -INFINITY;
        if (any || zero || turn) {
            /* x'' at both ends for the quintic (the step's own are ARKODE's) */
            sunrealtype *w = NV_DATA_S(tr->work), *f = NV_DATA_S(tr->work2);
            memcpy(w, y0, (size_t)dim * sizeof *y);
            if (tr->rhs_fn(t0, tr->work, tr->work2, tr) != 0) {
                *tret = t0;
                return ARK_RHSFUNC_FAIL;
            }
            memcpy(f0, f, (size_t)dim * sizeof *f);
            if (tr->rhs_fn(t, tr->y, tr->work2, tr) != 0) {
                *tret = t;
                return ARK_RHSFUNC_FAIL;
            }
            tr->stats.rhs_evals += 2;
            gs_quintic_fit(&tr->p_q, dim / 2, t0, t, y0, f0, y, f);
            tr->p_t0 = t0;
            memcpy(tr->p_y0, y0, (size_t)dim * sizeof *y0);
            memcpy(tr->p_f0, f0, (size_t)dim * sizeof *f0);
            /* the velocities the root functions do not read: finite, from the step's end */
            memcpy(w, y, (size_t)dim * sizeof *y);
            memcpy(tr->p_y1, y, (size_t)dim * sizeof *y);
            if (zero) {
                /* As ARKODE's arkRootCheck1: a function zero where the step
                 * starts (a state left exactly on an edge) takes its sign a
                 * rounding-sized way into the step, so that a prompt return
                 * across the edge is seen; still zero, it stays inactive. */
                sunrealtype gp[GS_MAX_ROOTS];
                double tp = t0 + root_tol(t0, t - t0);
                gs_quintic_positions(&tr->p_q, tp, w);
                tr->root_fn(tp, tr->work, gp, tr);
                any = 0;
                for (int i = 0; i < n; i++) {
                    if (tr->p_glo[i] == 0.0) {
                        tr->p_glo[i] = gp[i];
                    }
                    any |= crosses(tr->p_glo[i], tr->p_ghi[i]);
                }
            }
            if (turn) {
                any |= hidden_pair(tr, y0, y);
            }
        }
        if (any) {
            tr->p_tlo = t0;
            tr->p_t1 = t;
            tr->pending = 1;
            int found = own_search(tr, tret);
            if (found != 0) {
                return found > 0 ? ARK_ROOT_RETURN : ARK_VECTOROP_ERR;
            }
            tr->pending = 0; /* (a sign change the search cannot place: a NaN) */
            memcpy(y, tr->p_y1, (size_t)dim * sizeof *y);
        }
        memcpy(tr->p_glo, tr->p_ghi, (size_t)n * sizeof *tr->p_glo);
        if (flag == ARK_TSTOP_RETURN || t >= tout) {
            *tret = t;
            return ARK_SUCCESS;
        }
    }
}

int gs_integ_evolve(gs_track_t *tr, double tout, double *tret)
{
    sunrealtype t = tr->t;
    int flag;
    if (tr->erk) {
        int own = own_roots(tr);
        flag = sync_roots(tr, own);
        if (flag != ARK_SUCCESS) {
            *tret = t;
            return flag;
        }
        if (own) {
            return own_evolve(tr, tout, tret);
        }
        /* Land on tout instead of interpolating: the Lyapunov renormalisations
         * and restarts then start from a step end, not a Hermite interpolant. */
        /* (a rectangular stiffness's switches are outputs the integrator
         * restarts from: every output of such a track is landed on) */
        /* (Verner's steps are 2-3 times Dormand-Prince's, and ARKODE's Hermite
         * interpolant, of degree 5 at most, misses its 7th-order solution
         * between them by far: the cubic's outputs at rtol 1e-8 land 1.3e-7 to
         * 3.1e-7 from a tight run, against Dormand-Prince's 1.6e-9 to 5.1e-9; a
         * Verner track lands on every output) */
        if (tr->exact_outputs || tr->owner->params.rect || tr->method == GS_METHOD_VERNER) {
            GS_ARK(SetStopTime)(tr->mem, tout);
        }
        flag = GS_ARK(Evolve)(tr->mem, tout, tr->y, &t, ARK_NORMAL);
        if (flag == ARK_TSTOP_RETURN) {
            flag = ARK_SUCCESS;
        }
    } else {
        flag = CVode(tr->mem, tout, tr->y, &t, CV_NORMAL);
    }
    *tret = t;
    return flag; /* CV_ and ARK_ codes agree for every flag handled by the caller */
}

int gs_integ_root_info(gs_track_t *tr, int *found)
{
    if (tr->erk && own_roots(tr)) {
        memcpy(found, tr->found, (size_t)tr->n_roots * sizeof *found);
        return ARK_SUCCESS;
    }
    if (tr->erk) {
        return GS_ARK(GetRootInfo)(tr->mem, found);
    }
    return CVodeGetRootInfo(tr->mem, found);
}

void gs_integ_counters(const gs_track_t *tr, long *steps, long *rhs_evals)
{
    *steps = 0;
    *rhs_evals = 0;
    if (tr->mem == NULL) {
        return;
    }
    if (tr->erk) {
        GS_ARK(GetNumSteps)(tr->mem, steps);
#if SUNDIALS_VERSION_MAJOR > 7 || (SUNDIALS_VERSION_MAJOR == 7 && SUNDIALS_VERSION_MINOR >= 2)
        ARKodeGetNumRhsEvals(tr->mem, 0, rhs_evals);
#else
        ERKStepGetNumRhsEvals(tr->mem, rhs_evals);
#endif
    } else {
        CVodeGetNumSteps(tr->mem, steps);
        CVodeGetNumRhsEvals(tr->mem, rhs_evals);
    }
}
