/* test_padseries.c: two pads in series (padseries.h) against their composition found independently:
 * the split of the depth that makes both pads carry the same force, solved by GSL's Brent root-finder
 * on each pad's own law (pad_force, not the closed form), and in closed form for identical pads (each
 * takes half the depth). Pads: the seed paper's Table 4 rows for the thumb distal pad (TDP) and the
 * index distal and middle pads (IDP, IMP), converted to SI by hand as in test_pad.c. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>
#include <math.h>

#include "padseries.h"

#define CM 0.01 /* m per cm */

static struct pad_params pad(double a_l, double b_l_per_cm, double a_u, double b_u_per_cm)
{
    struct pad_params p = {a_l, 100 * b_l_per_cm, a_u, 100 * b_u_per_cm, {0.1, 0.01, 1e-4}};
    return p;
}
static struct pad_params tdp(void) { return pad(0.0599, 8.395, 0.0218, 8.803); }
static struct pad_params idp(void) { return pad(0.0503, 15.029, 0.0094, 17.330); }
static struct pad_params imp(void) { return pad(0.0689, 12.217, 0.0134, 14.480); }

static void assert_close(double got, double want, double rel, const char *what)
{
    if (!(fabs(got - want) <= rel * fabs(want)))
        fail_msg("%s: got %.12g, want %.12g (rel tol %g)", what, got, want, rel);
}

/* The residual of the split x = d_A: pad A's force at x minus pad B's at d - x, on one branch (rate
 * +1 cm/s: g = 1, the loading branch; -1 cm/s: the unloading one). */
struct split_problem {
    const struct pad_params *a, *b;
    double depth_m, rate_m_per_s;
};
static double split_residual(double x, void *arg)
{
    const struct split_problem *sp = arg;
    return pad_force(sp->a, x, sp->rate_m_per_s).force_N - pad_force(sp->b, sp->depth_m - x, sp->rate_m_per_s).force_N;
}

/* The force both pads carry at total depth d, and A's share, by Brent on [0, d]. */
static double brent_force(const struct pad_params *a, const struct pad_params *b, double d, double rate, double *x_out)
{
    struct split_problem sp = {a, b, d, rate};
    gsl_function f = {split_residual, &sp};
    gsl_root_fsolver *s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    gsl_root_fsolver_set(s, &f, 0, d); /* residual < 0 at 0 (A carries nothing), > 0 at d */
    double x = 0;
    for (int it = 0; it < 200; it++) {
        gsl_root_fsolver_iterate(s);
        x = gsl_root_fsolver_root(s);
        if (gsl_root_test_interval(gsl_root_fsolver_x_lower(s), gsl_root_fsolver_x_upper(s), 1e-15, 0) == GSL_SUCCESS)
            break;
    }
    gsl_root_fsolver_free(s);
    *x_out = x;
    /* a pad at its end of the interval may carry anything up to its a (its step at first contact): the
     * force is that of the pad that took the larger share (both agree when both are compressed) */
    return x > 0.5 * d ? pad_force(a, x, rate).force_N : pad_force(b, d - x, rate).force_N;
}

static void check_against_brent(const struct pad_params *a, const struct pad_params *b, const char *name)
{
    const double depths_cm[] = {0.005, 0.03, 0.1, 0.25, 0.4, 0.6, 0.8};
    for (size_t i = 0; i < sizeof depths_cm / sizeof *depths_cm; i++) {
        double d = depths_cm[i] * CM, x;
        for (int branch = 0; branch < 2; branch++) {
            double rate = branch ? -CM : CM; /* g(+-1 cm/s) = +-1 */
            double want = brent_force(a, b, d, rate, &x);
            struct series_branch s = branch ? pad_series_branch(a->a_u_N, a->b_u_per_m, b->a_u_N, b->b_u_per_m, d)
                                            : pad_series_branch(a->a_l_N, a->b_l_per_m, b->a_l_N, b->b_l_per_m, d);
            assert_close(s.force_N, want, 1e-9, name);
            if (!(fabs(s.depth_a_m - x) <= 1e-12))
                fail_msg("%s d = %g cm: share %.15g, Brent %.15g", name, depths_cm[i], s.depth_a_m, x);
            /* the composite law at that rate is the series of the branches */
            struct pad_split sp = pad_series_split(a, b, d, NULL);
            struct pad_eval e = pad_force_split(a, &sp, rate);
            if (sp.f2_N > 0) assert_close(e.force_N, want, 1e-9, "composite law on a branch");
        }
    }
}

static void test_series_matches_brent(void **state)
{
    (void)state;
    struct pad_params t = tdp(), i = idp(), m = imp();
    check_against_brent(&t, &i, "TDP-IDP");
    check_against_brent(&i, &t, "IDP-TDP");
    check_against_brent(&t, &m, "TDP-IMP");
}

/* Identical pads: each takes half the depth, and the force is one pad's at d/2 (b_c = b/2, a_c = a). */
static void test_identical_pads_halve(void **state)
{
    (void)state;
    struct pad_params p = idp();
    for (double d_cm = 0.01; d_cm < 1.0; d_cm += 0.07) {
        double d = d_cm * CM, share;
        struct pad_split sp = pad_series_split(&p, &p, d, &share);
        assert_close(share, 0.5 * d, 1e-12, "share");
        assert_close(pad_force_split(&p, &sp, CM).force_N, 0.0503 * exp(15.029 * 0.5 * d_cm), 1e-12, "loading");
        assert_close(pad_force_split(&p, &sp, -CM).force_N, 0.0094 * exp(17.330 * 0.5 * d_cm), 1e-12, "unloading");
    }
}

/* Softer than either pad alone at the same depth (compliances add), continuous across the depth d*
 * where the second pad starts to compress, and its slopes are the derivatives of its forces. */
static void test_softer_continuous_slopes(void **state)
{
    (void)state;
    struct pad_params a = tdp(), b = idp();
    /* loading: a_B = 0.0503 < a_A = 0.0599, so IDP compresses alone up to d* = ln(0.0599/0.0503)/15.029 cm */
    double d_star = log(0.0599 / 0.0503) / 1502.9;
    struct series_branch lo = pad_series_branch(a.a_l_N, a.b_l_per_m, b.a_l_N, b.b_l_per_m, d_star * (1 - 1e-9));
    struct series_branch hi = pad_series_branch(a.a_l_N, a.b_l_per_m, b.a_l_N, b.b_l_per_m, d_star * (1 + 1e-9));
    assert_close(hi.force_N, lo.force_N, 1e-8, "continuity at d*");
    assert_close(lo.force_N, 0.0599, 1e-8, "the second pad joins at its own a");
    for (double d_cm = 0.02; d_cm < 0.9; d_cm += 0.1) {
        double d = d_cm * CM, h = 1e-7 * CM;
        struct pad_split sp = pad_series_split(&a, &b, d, NULL);
        double fa = pad_force(&a, d, 0).force_N, fb = pad_force(&b, d, 0).force_N;
        if (!(sp.f1_N < fa && sp.f1_N < fb))
            fail_msg("d = %g cm: series %g not below %g and %g", d_cm, sp.f1_N, fa, fb);
        struct pad_split p1 = pad_series_split(&a, &b, d + h, NULL), p0 = pad_series_split(&a, &b, d - h, NULL);
        assert_close(sp.df1_dd_N_per_m, (p1.f1_N - p0.f1_N) / (2 * h), 1e-5, "df1/dd");
        if (sp.f2_N > 0) assert_close(sp.df2_dd_N_per_m, (p1.f2_N - p0.f2_N) / (2 * h), 1e-5, "df2/dd");
    }
    struct pad_split z = pad_series_split(&a, &b, 0, NULL);
    assert_true(z.f1_N == 0 && z.f2_N == 0);
    z = pad_series_split(&a, &b, NAN, NULL);
    assert_true(isnan(z.f1_N));
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_series_matches_brent),
        cmocka_unit_test(test_identical_pads_halve),
        cmocka_unit_test(test_softer_continuous_slopes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
