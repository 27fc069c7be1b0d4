/* test_opt_search.c: the optimizer's search (opt_global.h: opt_problem, opt_global) on analytic problems
 * whose answers are known in closed form, apart from the hand model: a global minimum hidden behind a
 * broad local trap, a constraint that puts it out of bounds, two known optima, and redundant flexors
 * whose least-effort answer is the Lagrange solution. The searches on the model are in test_optimize.c. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "optimize.h"
#include <math.h>
#include <string.h>

/* A trap and a hidden global minimum on [0, 1]^2: E = phi(y) with
 *   phi = 1.01 - 0.5 exp(-|y - a|^2 / (2 0.2^2)) - exp(-|y - g|^2 / (2 0.06^2)),
 * a = (0.45, 0.55) a broad basin around the centre (phi ~ 0.51 at its bottom), g = (0.85, 0.12) a
 * narrow one (phi ~ 0.0035, the global minimum). Residual sqrt(phi) (phi > 0 everywhere). The
 * optional constraint y_1 <= 0.7 puts the global basin out of bounds. */
struct trap {
    int constrained;
    int calls;
};

static double trap_phi(const double *y)
{
    double da = pow(y[0] - 0.45, 2) + pow(y[1] - 0.55, 2), dg = pow(y[0] - 0.85, 2) + pow(y[1] - 0.12, 2);
    return 1.01 - 0.5 * exp(-da / (2 * 0.2 * 0.2)) - exp(-dg / (2 * 0.06 * 0.06));
}

static int trap_eval(void *ctx, const double *y, int probe, double *res, double *cons, double *figure,
                     double state[OPT_MAX_STATE])
{
    (void)probe;
    (void)state;
    struct trap *t = ctx;
    t->calls++;
    res[0] = sqrt(trap_phi(y));
    if (t->constrained) cons[0] = y[0] - 0.7;
    *figure = res[0] * res[0];
    return 1;
}

static struct opt_problem trap_problem(struct trap *t, int nstarts)
{
    struct opt_problem P = {.n = 2,
                            .nres = 1,
                            .ncons = t->constrained,
                            .eval = trap_eval,
                            .ctx = t,
                            .qtol = 1e-6,
                            .cert_abs = 1e-6,
                            .nstarts = nstarts,
                            .stage2 = 1,
                            .distinct = 0.05};
    return P;
}

/* From the default 8 starts the search finds the narrow global basin, and the certificate holds;
 * a local search from the centre and the corners alone stays in the trap (so the trap is real),
 * and when doubling the starts escapes it the certificate says so. */
static void test_global_behind_local_trap(void **state)
{
    (void)state;
    struct trap tr = {0, 0};
    struct opt_problem P = trap_problem(&tr, 8);
    static struct opt_outcome o;
    struct hs_error err = {0};
    assert_int_equal(opt_global(&P, &o, &err), HS_OK);
    double g[2] = {0.85, 0.12};
    assert_true(o.best.obj < 0.01);
    assert_true(o.best.obj <= trap_phi(g) + 1e-6);
    assert_float_equal(o.best.y[0], 0.85, 0.01);
    assert_float_equal(o.best.y[1], 0.12, 0.01);
    assert_true(o.converged);
    assert_true(o.optima >= 2); /* the trap was found too */
    assert_true(o.evaluations > 0 && tr.calls == o.evaluations);
    /* One Sobol start (the centre) and the corners: the first half stays in the trap. The second
     * half's point, (0.75, 0.25), reaches the global basin, and the certificate must then say
     * "not converged": the optimum moved from ~0.51 to ~0.003. */
    struct trap tr1 = {0, 0};
    struct opt_problem P1 = trap_problem(&tr1, 1);
    P1.nextra = 0;
    static struct opt_outcome o1;
    assert_int_equal(opt_global(&P1, &o1, &err), HS_OK);
    assert_true(o1.figure_half > 0.4);
    assert_true(o1.best.figure < 0.01);
    assert_false(o1.converged);
    assert_int_equal(o1.starts_run, 2 + 2 * 1);
}

/* With the constraint y_1 <= 0.7 the global basin is infeasible: the answer honours the
 * constraint (never "a lower objective" across it) and is the best feasible point, no better than
 * the constrained minimum by a fine grid by hand. */
static void test_constraint_is_a_constraint(void **state)
{
    (void)state;
    struct trap tr = {1, 0};
    struct opt_problem P = trap_problem(&tr, 8);
    static struct opt_outcome o;
    struct hs_error err = {0};
    assert_int_equal(opt_global(&P, &o, &err), HS_OK);
    assert_true(o.best.y[0] <= 0.7 + 1e-6);
    assert_true(o.chosen.y[0] <= 0.7 + 1e-6);
    double grid = HUGE_VAL;
    for (int i = 0; i <= 700; i++)
        for (int j = 0; j <= 1000; j += 2) {
            double y[2] = {i / 1000.0, j / 1000.0};
            grid = fmin(grid, trap_phi(y));
        }
    assert_true(grid > 0.01);               /* the global minimum is beyond the constraint */
    assert_true(o.best.obj <= grid + 1e-4); /* and the best feasible point was found */
    assert_true(o.best.obj >= grid - 1e-3);
}

/* Two known optima on [0, 1]^2: E(y) = r0^2 + r1^2 + r2^2 with
 *   r0 = 4 (y0 - 0.2)(y0 - 0.8),  r1 = y1 - 0.5,  r2 = sqrt(c) s(t),  s(t) = 3t^2 - 2t^3,
 *   t = (y0 - 0.2) / 0.6 clamped to [0, 1],  c = 0.01.
 * s' = 0 at t = 0 and 1, so the minima sit exactly at A = (0.2, 0.5), E = 0 (the global one), and
 * B = (0.8, 0.5), E = c (a local one: there d2E/dy0^2 = 2 (4 x 0.6)^2 - 12 c / 0.36 = 11.2 > 0), with
 * a ridge of E = 0.1296 + c/4 between them at y0 = 0.5. The figure is E itself. */
static int two_minima_eval(void *ctx, const double *y, int probe, double *res, double *cons, double *figure,
                           double state[OPT_MAX_STATE])
{
    (void)ctx;
    (void)probe;
    (void)cons;
    (void)state;
    const double c = 0.01;
    double t = fmin(1, fmax(0, (y[0] - 0.2) / 0.6));
    res[0] = 4 * (y[0] - 0.2) * (y[0] - 0.8);
    res[1] = y[1] - 0.5;
    res[2] = sqrt(c) * (3 * t * t - 2 * t * t * t);
    *figure = res[0] * res[0] + res[1] * res[1] + res[2] * res[2];
    return 1;
}

/* The search must report both optima, and only them: two distinct ones, the global first, each at
 * its known place with its known objective; the spread of their figures is c; B is not "of the same
 * quality" (c is far above qtol), so there is no alternative. */
static void test_two_known_optima(void **state)
{
    (void)state;
    struct opt_problem P = {.n = 2,
                            .nres = 3,
                            .ncons = 0,
                            .eval = two_minima_eval,
                            .ctx = NULL,
                            .qtol = 1e-6,
                            .cert_abs = 1e-6,
                            .nstarts = 8,
                            .stage2 = 1,
                            .distinct = 0.05};
    static struct opt_outcome o;
    struct hs_error err = {0};
    assert_int_equal(opt_global(&P, &o, &err), HS_OK);
    assert_int_equal(o.optima, 2);
    assert_float_equal(o.rep[0].y[0], 0.2, 2e-3);
    assert_float_equal(o.rep[0].y[1], 0.5, 2e-3);
    assert_true(o.rep[0].obj < 1e-8);
    assert_float_equal(o.rep[1].y[0], 0.8, 2e-3);
    assert_float_equal(o.rep[1].y[1], 0.5, 2e-3);
    assert_float_equal(o.rep[1].obj, 0.01, 1e-6);
    assert_float_equal(o.rep[1].figure - o.rep[0].figure, 0.01, 1e-6);
    assert_float_equal(o.best.y[0], 0.2, 2e-3);
    assert_int_equal(o.alternatives, 0);
    assert_true(o.converged);
}

/* Two redundant flexors of one joint, moment arms r_1 = 1.0 cm and r_2 = 1.5 cm, strengths
 * F_1 = 100 N and F_2 = 120 N, hold a moment M = 1.2 N m: residual k . y - M with k_i = r_i F_i.
 * Every y on the line k . y = M is optimal in stage 1; the least sum of squared activations is,
 * in closed form (Lagrange), y_i = M k_i / (k_1^2 + k_2^2) = (0.28302, 0.50943). */
struct flexors {
    double k[2], M;
};

static int flexors_eval(void *ctx, const double *y, int probe, double *res, double *cons, double *figure,
                        double state[OPT_MAX_STATE])
{
    (void)probe;
    (void)cons;
    (void)state;
    const struct flexors *f = ctx;
    res[0] = f->k[0] * y[0] + f->k[1] * y[1] - f->M;
    *figure = res[0] * res[0];
    return 1;
}

static void test_redundant_flexors_min_effort(void **state)
{
    (void)state;
    struct flexors f = {{0.010 * 100, 0.015 * 120}, 1.2};
    struct opt_problem P = {.n = 2,
                            .nres = 1,
                            .ncons = 0,
                            .eval = flexors_eval,
                            .ctx = &f,
                            .qtol = 1e-12,
                            .cert_abs = 1e-12,
                            .nstarts = 4,
                            .stage2 = 1,
                            .distinct = 0.05};
    static struct opt_outcome o;
    struct hs_error err = {0};
    assert_int_equal(opt_global(&P, &o, &err), HS_OK);
    double kk = f.k[0] * f.k[0] + f.k[1] * f.k[1];
    assert_float_equal(o.chosen.y[0], f.M * f.k[0] / kk, 1e-4);
    assert_float_equal(o.chosen.y[1], f.M * f.k[1] / kk, 1e-4);
    assert_true(o.chosen.obj <= 1e-12 + 1e-15);
    double e1 = o.best.y[0] * o.best.y[0] + o.best.y[1] * o.best.y[1];
    double e2 = o.chosen.y[0] * o.chosen.y[0] + o.chosen.y[1] * o.chosen.y[1];
    assert_true(e2 <= e1 + 1e-12);
    assert_true(o.alternatives >= 1); /* the line of stage-1 optima: other solutions of that quality */
    /* without stage 2 the answer is just one point of the line, not the least-effort one */
    P.stage2 = 0;
    assert_int_equal(opt_global(&P, &o, &err), HS_OK);
    assert_true(o.chosen.y[0] * o.chosen.y[0] + o.chosen.y[1] * o.chosen.y[1] >= e2 - 1e-9);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_global_behind_local_trap),
        cmocka_unit_test(test_two_known_optima),
        cmocka_unit_test(test_constraint_is_a_constraint),
        cmocka_unit_test(test_redundant_flexors_min_effort),
    };
    return cmocka_run_group_tests_name("opt_search", tests, NULL, NULL);
}
