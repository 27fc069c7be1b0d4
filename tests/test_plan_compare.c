/* test_plan_compare.c: how handsim plan compares two interventions (src/app/plan_compare.c).
 *  - the 95% Wilson score interval against the published values of Newcombe (1998, Statistics in
 *    Medicine 17:857-872, Table II, method 3: 81/263, 15/148, 0/20, 1/29), and against the interval's
 *    definition solved here as a quadratic: the p with (phat - p)^2 = z^2 p (1 - p) / n;
 *  - a constructed paired comparison with a known count of wins, ties and losses: its probability
 *    (wins + ties / 2) / n, its interval, and the verdict (decisive only when the interval excludes
 *    1/2), either way round, with failed draws left out and the tie tolerance honoured;
 *  - ranks from decisive wins only: a chain, an unrelated intervention, a circle. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "plan.h"
#include <math.h>

static const double z = 1.959963984540054; /* the standard normal's 97.5% quantile */

/* The Wilson bounds as the roots of (1 + z^2/n) p^2 - (2 phat + z^2/n) p + phat^2 = 0: the definition,
 * by another route than plan_wilson's centre and half-width. */
static void wilson_roots(double k, int n, double *lo, double *hi)
{
    const double ph = k / n, a = 1 + z * z / n, b = -(2 * ph + z * z / n), c = ph * ph;
    const double d = sqrt(b * b - 4 * a * c);
    *lo = (-b - d) / (2 * a);
    *hi = (-b + d) / (2 * a);
}

static void test_wilson_published_and_by_hand(void **state)
{
    (void)state;
    static const struct {
        double k;
        int n;
        double lo, hi;
    } newcombe[] = {
        {81, 263, 0.2553, 0.3662}, {15, 148, 0.0624, 0.1605}, {0, 20, 0.0000, 0.1611}, {1, 29, 0.0061, 0.1718}};
    for (int i = 0; i < 4; i++) {
        double lo, hi;
        plan_wilson(newcombe[i].k, newcombe[i].n, &lo, &hi);
        assert_float_equal(lo, newcombe[i].lo, 0.00005 + 1e-12); /* the paper gives four decimals */
        assert_float_equal(hi, newcombe[i].hi, 0.00005 + 1e-12);
    }
    /* 8 wins of 10: phat 0.8; the quadratic's roots 0.49016 and 0.94332 (not decisive: 1/2 inside) */
    static const struct {
        double k;
        int n;
    } own[] = {{8, 10}, {2.5, 5}, {40, 64}, {39, 64}, {3, 7}};
    for (int i = 0; i < 5; i++) {
        double lo, hi, rlo, rhi;
        plan_wilson(own[i].k, own[i].n, &lo, &hi);
        wilson_roots(own[i].k, own[i].n, &rlo, &rhi);
        assert_float_equal(lo, rlo, 1e-12);
        assert_float_equal(hi, rhi, 1e-12);
    }
    double lo, hi;
    plan_wilson(8, 10, &lo, &hi);
    assert_float_equal(lo, 0.49016, 1e-5);
    assert_float_equal(hi, 0.94332, 1e-5);
    /* every win: the lower bound is n / (n + z^2), the upper 1 (the roots of a p^2 - (2 + z^2/n) p + 1) */
    plan_wilson(5, 5, &lo, &hi);
    assert_float_equal(lo, 5 / (5 + z * z), 1e-12); /* 0.5655: 5 of 5 is decisive */
    assert_float_equal(hi, 1.0, 0);
    plan_wilson(3, 3, &lo, &hi);
    assert_float_equal(lo, 3 / (3 + z * z), 1e-12); /* 0.4385: 3 of 3 is not */
    /* 40 of 64 is the fewest wins that exclude 1/2 at the plan's default draws, 39 is not */
    plan_wilson(40, 64, &lo, &hi);
    assert_true(lo > 0.5);
    plan_wilson(39, 64, &lo, &hi);
    assert_true(lo < 0.5);
    plan_wilson(0, 0, &lo, &hi);
    assert_true(isnan(lo) && isnan(hi));
}

static void test_paired_comparison_known_counts(void **state)
{
    (void)state;
    /* ten draws of a force (higher is better): A better in 7, equal in 2 (one within the tolerance
     * 0.01), worse in 1, and two draws where one of them failed (left out) */
    const double a[12] = {5, 6, 7, 5, 6, 4, 5, 3, 2.0, 3.004, NAN, 4};
    const double b[12] = {4, 5, 6, 4, 5, 3, 4, 4, 2.0, 3.000, 1, NAN};
    struct plan_pair r;
    plan_compare(a, b, 12, 1, 0.01, &r);
    assert_int_equal(r.n, 10);
    assert_int_equal(r.a_better, 7);
    assert_int_equal(r.equal, 2);
    assert_int_equal(r.b_better, 1);
    assert_float_equal(r.p, (7 + 1.0) / 10, 1e-15); /* a tie counts half */
    double lo, hi;
    wilson_roots(8, 10, &lo, &hi);
    assert_float_equal(r.lo, lo, 1e-12);
    assert_float_equal(r.hi, hi, 1e-12);
    assert_int_equal(r.verdict, 0); /* [0.49, 0.94] holds 1/2: no clear difference */
    /* the same figures as errors (lower is better): B is now better in 7, and P(A beats B) is 0.2 */
    plan_compare(a, b, 12, 0, 0.01, &r);
    assert_int_equal(r.a_better, 1), assert_int_equal(r.b_better, 7), assert_int_equal(r.equal, 2);
    assert_float_equal(r.p, 0.2, 1e-15);
    assert_float_equal(r.lo, 1 - hi, 1e-12); /* the interval mirrored */
    assert_int_equal(r.verdict, 0);
    /* 20 draws, A better in every one: p = 1, lower bound 20 / (20 + z^2) = 0.839, decisive */
    double x[20], y[20];
    for (int v = 0; v < 20; v++) x[v] = 10 + v, y[v] = 9.5 + v;
    plan_compare(x, y, 20, 1, 0.01, &r);
    assert_float_equal(r.p, 1.0, 0);
    assert_float_equal(r.lo, 20 / (20 + z * z), 1e-12);
    assert_int_equal(r.verdict, 1);
    plan_compare(y, x, 20, 1, 0.01, &r);
    assert_int_equal(r.verdict, -1);
    /* the same figures in every draw: p = 1/2 exactly, never decisive however many draws */
    plan_compare(x, x, 20, 1, 0.01, &r);
    assert_int_equal(r.equal, 20);
    assert_float_equal(r.p, 0.5, 0);
    assert_int_equal(r.verdict, 0);
    /* no draw ran for both */
    const double f[2] = {NAN, 1}, g[2] = {1, NAN};
    plan_compare(f, g, 2, 1, 0, &r);
    assert_int_equal(r.n, 0);
    assert_int_equal(r.verdict, 0);
}

static void test_ranks_from_decisive_wins(void **state)
{
    (void)state;
    /* 0 beats 1, 1 beats 2 (so 0 is above 2 through the chain); 3 is clearly different from none */
    int beats[16] = {0};
    beats[0 * 4 + 1] = 1, beats[1 * 4 + 2] = 1;
    int r[4];
    plan_rank_decisive(beats, 4, r);
    assert_int_equal(r[0], 1), assert_int_equal(r[1], 2), assert_int_equal(r[2], 3), assert_int_equal(r[3], 1);
    /* two equal winners over a third: 1, 1, 3 */
    int two[9] = {0, 0, 1, 0, 0, 1, 0, 0, 0};
    int q[3];
    plan_rank_decisive(two, 3, q);
    assert_int_equal(q[0], 1), assert_int_equal(q[1], 1), assert_int_equal(q[2], 3);
    /* a circle 0 > 1 > 2 > 0: each has the other two above it */
    int circle[9] = {0, 1, 0, 0, 0, 1, 1, 0, 0};
    plan_rank_decisive(circle, 3, q);
    assert_int_equal(q[0], 3), assert_int_equal(q[1], 3), assert_int_equal(q[2], 3);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_wilson_published_and_by_hand),
        cmocka_unit_test(test_paired_comparison_known_counts),
        cmocka_unit_test(test_ranks_from_decisive_wins),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
