/* test_stats.c: the statistics module (src/stats.h) against hand calculations and analytic answers:
 * quantiles, ranks and correlations of small vectors worked out by hand; the quasi-random sequences' first
 * points and the balance of the designs; first-order and total Sobol indices of the Ishigami function against its analytic values; the
 * band of a linear function of one uniform registry row against its analytic quantiles. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "estimates.h"
#include "stats.h"

static void test_quantiles_by_hand(void **state)
{
    (void)state;
    double v[] = {4, 1, 3, 2};
    /* definition 7: h = (n - 1) p; sorted 1 2 3 4: p 0.25 -> h 0.75 -> 1.75; p 0.5 -> 2.5; p 0.95 -> h 2.85 -> 3.85 */
    assert_true(fabs(stats_quantile(v, 4, 0.25) - 1.75) < 1e-12);
    assert_true(fabs(stats_quantile(v, 4, 0.5) - 2.5) < 1e-12);
    assert_true(fabs(stats_quantile(v, 4, 0.95) - 3.85) < 1e-12);
    assert_true(fabs(stats_quantile(v, 4, 0.0) - 1) < 1e-12 && fabs(stats_quantile(v, 4, 1.0) - 4) < 1e-12);
    assert_true(v[0] == 4 && v[1] == 1); /* unsorted input left as it was */
    assert_true(isnan(stats_quantile(v, 0, 0.5)));
    assert_true(fabs(stats_mean(v, 4) - 2.5) < 1e-12);
    assert_true(fabs(stats_sd(v, 4) - sqrt(5.0 / 3.0)) < 1e-12); /* squares 2.25 .25 .25 2.25 over 3 */
}

static void test_ranks_and_correlations_by_hand(void **state)
{
    (void)state;
    double v[] = {3, 1, 2, 2}, r[4];
    assert_int_equal(stats_ranks(v, 4, r), 0);
    assert_true(r[0] == 4 && r[1] == 1 && r[2] == 2.5 && r[3] == 2.5);
    /* x 1 2 3 4, y 2 4 5 4: sxy 3.5, sxx 5, syy 4.75 -> r = 3.5 / sqrt(23.75) */
    double x[] = {1, 2, 3, 4}, y[] = {2, 4, 5, 4};
    assert_true(fabs(stats_pearson(x, y, 4) - 3.5 / sqrt(23.75)) < 1e-12);
    /* ranks of y: 1, 2.5, 4, 2.5 (deviations -1.5 0 1.5 0) against x's (-1.5 -.5 .5 1.5): sxy 3, syy 4.5 */
    assert_true(fabs(stats_spearman(x, y, 4) - 3.0 / sqrt(5 * 4.5)) < 1e-12);
    double z[] = {1, 8, 27, 64}; /* monotone, not linear: rho 1, r below 1 */
    assert_true(fabs(stats_spearman(x, z, 4) - 1) < 1e-12);
    assert_true(stats_pearson(x, z, 4) < 0.99);
    double c[] = {5, 5, 5, 5};
    assert_true(isnan(stats_spearman(x, c, 4)) && isnan(stats_pearson(x, c, 4)));
}

static void test_sequences(void **state)
{
    (void)state;
    struct stats_qrng *q = stats_qrng_new(3, 256);
    assert_non_null(q);
    assert_string_equal(stats_qrng_name(q), "sobol");
    double u[3];
    stats_qrng_next(q, u); /* no origin: (1/2, 1/2, 1/2), then (3/4, 1/4, 3/4), (1/4, 3/4, 1/4) (Bratley & Fox 1988) */
    assert_true(u[0] == 0.5 && u[1] == 0.5 && u[2] == 0.5);
    stats_qrng_next(q, u);
    assert_true(u[0] == 0.75 && u[1] == 0.25 && u[2] == 0.75);
    stats_qrng_next(q, u);
    assert_true(u[0] == 0.25 && u[1] == 0.75 && u[2] == 0.25);
    stats_qrng_free(q);
    assert_null(stats_qrng_new(0, 10));
    assert_null(stats_qrng_new(STATS_QRNG_MAX_DIM + 1, 10));
    /* the generator: the same stream for a seed, another for another seed */
    struct stats_rng *a = stats_rng_new(7), *b = stats_rng_new(7), *c = stats_rng_new(8);
    double xa = stats_rng_uniform(a), xb = stats_rng_uniform(b), xc = stats_rng_uniform(c);
    assert_true(xa == xb && xa != xc && xa >= 0 && xa < 1);
    stats_rng_free(a), stats_rng_free(b), stats_rng_free(c);
}

/* The designs' points: in (0, 1), each coordinate stratified (no interval [k/n, (k+1)/n) holds two of the first
 * n - 1 points of Sobol's sequence, n = 2^m: they are j/n, j = 1..n-1; every interval holds exactly one of the
 * hypercube's n, by construction), and no two coordinates moving
 * together: the largest |r| over all pairs below 0.3 at n = 256 (independent draws give about 0.2 over the
 * 500-1000 pairs here; GSL's Sobol dimensions 10 and 35 give 0.76, which is why the hypercube takes over past
 * 32). */
static void test_designs_are_balanced(void **state)
{
    (void)state;
    const int n = 256, dims[] = {32, 45};
    for (int t = 0; t < 2; t++) {
        int d = dims[t];
        struct stats_qrng *q = stats_qrng_new(d, n);
        assert_non_null(q);
        assert_string_equal(stats_qrng_name(q), t == 0 ? "sobol" : "latin hypercube");
        double *u = malloc((size_t)n * d * sizeof *u), *a = malloc(n * sizeof *a), *b = malloc(n * sizeof *b);
        for (int j = 0; j < n; j++) stats_qrng_next(q, u + (size_t)j * d);
        stats_qrng_free(q);
        for (int i = 0; i < d; i++) {
            int *seen = calloc(n, sizeof *seen);
            int m = t == 0 ? n - 1 : n;
            for (int j = 0; j < n; j++) {
                double x = u[(size_t)j * d + i];
                assert_true(x > 0 && x < 1);
                if (j < m) seen[(int)(x * n)]++;
            }
            for (int k = 0; k < n; k++)
                if (seen[k] > 1 || (t == 1 && seen[k] != 1))
                    fail_msg("%d dims, coordinate %d: stratum %d holds %d points", d, i, k, seen[k]);
            free(seen);
        }
        double worst = 0;
        for (int i = 0; i < d; i++)
            for (int k = i + 1; k < d; k++) {
                for (int j = 0; j < n; j++) a[j] = u[(size_t)j * d + i], b[j] = u[(size_t)j * d + k];
                double r = fabs(stats_pearson(a, b, n));
                worst = r > worst ? r : worst;
            }
        if (worst >= 0.3) fail_msg("%d dims: two coordinates correlate with |r| = %.2f", d, worst);
        free(u), free(a), free(b);
    }
}

/* The Ishigami function (Ishigami & Homma 1990), x_i uniform on [-pi, pi]: f = sin x1 + a sin^2 x2 +
 * b x3^4 sin x1. Analytic (Sobol' & Levitan 1999): V = a^2/8 + b pi^4/5 + b^2 pi^8/18 + 1/2,
 * V1 = (1 + b pi^4/5)^2 / 2, V2 = a^2/8, V3 = 0, V13 = b^2 pi^8 (1/18 - 1/50). */
static double ishigami(const double *x) { return sin(x[0]) + 7 * pow(sin(x[1]), 2) + 0.1 * pow(x[2], 4) * sin(x[0]); }

static void test_sobol_indices_of_ishigami(void **state)
{
    (void)state;
    const double a = 7, b = 0.1, pi = 3.14159265358979323846;
    const double V = a * a / 8 + b * pow(pi, 4) / 5 + b * b * pow(pi, 8) / 18 + 0.5;
    const double V1 = 0.5 * pow(1 + b * pow(pi, 4) / 5, 2), V2 = a * a / 8,
                 V13 = b * b * pow(pi, 8) * (1.0 / 18 - 1.0 / 50);
    const double S[3] = {V1 / V, V2 / V, 0}, ST[3] = {(V1 + V13) / V, V2 / V, V13 / V};
    assert_true(fabs(S[0] - 0.3139) < 1e-3 && fabs(S[1] - 0.4424) < 1e-3); /* the values usually quoted */
    const int N = 8192, d = 3;
    double *fA = malloc(N * sizeof *fA), *fB = malloc(N * sizeof *fB), *fAB = malloc((size_t)N * d * sizeof *fAB);
    assert_non_null(fA), assert_non_null(fB), assert_non_null(fAB);
    struct stats_qrng *q = stats_qrng_new(2 * d, N);
    for (int j = 0; j < N; j++) {
        double u[6], xa[3], xb[3], xab[3];
        stats_qrng_next(q, u);
        for (int i = 0; i < d; i++) xa[i] = -pi + 2 * pi * u[i], xb[i] = -pi + 2 * pi * u[d + i];
        fA[j] = ishigami(xa), fB[j] = ishigami(xb);
        for (int i = 0; i < d; i++) {
            memcpy(xab, xa, sizeof xab);
            xab[i] = xb[i];
            fAB[(size_t)i * N + j] = ishigami(xab);
        }
    }
    stats_qrng_free(q);
    double s[3], st[3];
    assert_int_equal(stats_sobol_indices(fA, fB, fAB, N, d, s, st), 0);
    /* tolerance: the quasi-Monte Carlo error of these estimators at N = 8192 is about 0.005 (Saltelli et al.
     * 2010, Fig. 2, for this function); 0.02 leaves room, and is far below the gaps between the indices */
    for (int i = 0; i < d; i++) {
        if (fabs(s[i] - S[i]) > 0.02 || fabs(st[i] - ST[i]) > 0.02)
            fail_msg("x%d: S %.4f (analytic %.4f), ST %.4f (analytic %.4f)", i + 1, s[i], S[i], st[i], ST[i]);
    }
    assert_int_equal(stats_sobol_indices(fA, fB, fAB, 1, d, s, st), -1);
    free(fA), free(fB), free(fAB);
}

/* The band of y = c0 + c1 x, x one uniform registry row on [lo, hi], over N draws of the 1-D sequence,
 * against the analytic quantiles c0 + c1 (lo + p (hi - lo)). Error bound: the first N points (N = 2^m) are
 * j/N for j = 1..N-1 and 3/(2N): their empirical distribution is within 1/N of the uniform's everywhere (star discrepancy <= 1/N), and interpolating between order statistics adds at
 * most one spacing, 1/N; so each quantile lies within 2/N of the range, |c1| (hi - lo) 2 / N. (An iid sample
 * of 256 would be off by 0.014 of the range at p = 0.05 in one sd: the bound is the sequence's, not luck's.) */
static void test_band_of_a_linear_function(void **state)
{
    (void)state;
    struct est_row row;
    memset(&row, 0, sizeof row);
    row.dist = EST_UNIFORM, row.a = 0.5, row.b = 1.5, row.nominal = 1;
    const double c0 = 2.0, c1 = 57.9;
    for (int N = 64; N <= 256; N *= 4) {
        double *y = malloc(N * sizeof *y);
        struct stats_qrng *q = stats_qrng_new(1, N);
        for (int j = 0; j < N; j++) {
            double u;
            stats_qrng_next(q, &u);
            y[j] = c0 + c1 * est_value_at(&row, u).num;
        }
        stats_qrng_free(q);
        const double bound = fabs(c1) * (row.b - row.a) * 2.0 / N;
        const double ps[] = {0.05, 0.5, 0.95};
        for (int k = 0; k < 3; k++) {
            double want = c0 + c1 * (row.a + ps[k] * (row.b - row.a)), got = stats_quantile(y, N, ps[k]);
            if (fabs(got - want) > bound)
                fail_msg("N %d, p %.2f: %.5f, analytic %.5f, bound %.5f", N, ps[k], got, want, bound);
        }
        free(y);
    }
}

/* The plan's statistics (stats_quantile_finite, stats_ranks_competition, stats_spearman_finite) by hand. */
static void test_finite_quantiles_ranks_by_hand(void **state)
{
    (void)state;
    /* type 7: position p (n - 1) in the sorted values */
    const double a[5] = {5, 1, 4, 2, 3}; /* sorted 1 2 3 4 5 */
    assert_float_equal(stats_quantile_finite(a, 5, 0.5), 3.0, 1e-12);
    assert_float_equal(stats_quantile_finite(a, 5, 0.05), 1.2, 1e-12);  /* 1 + 0.2 (2 - 1) */
    assert_float_equal(stats_quantile_finite(a, 5, 0.95), 4.8, 1e-12);  /* 4 + 0.8 (5 - 4) */
    const double b[5] = {10, 0, 5, NAN, 5};                             /* NaN skipped: sorted 0 5 5 10 */
    assert_float_equal(stats_quantile_finite(b, 5, 0.5), 5.0, 1e-12);   /* position 1.5 */
    assert_float_equal(stats_quantile_finite(b, 5, 0.05), 0.75, 1e-12); /* position 0.15: 0 + 0.15 x 5 */
    assert_float_equal(stats_quantile_finite(b, 5, 0.95), 9.25, 1e-12); /* position 2.85: 5 + 0.85 x 5 */
    const double none[2] = {NAN, NAN};
    assert_true(isnan(stats_quantile_finite(none, 2, 0.5)));

    /* competition ranks, a results table by hand: medians of four interventions in a force task and an error task */
    const double force_N[4] = {3.0, 5.5, 3.0, NAN}, error_deg2[4] = {120, 40, 40, 300};
    int r[4];
    stats_ranks_competition(force_N, 4, 1, r); /* 5.5 first, the two 3.0 share 2, NaN last */
    assert_int_equal(r[0], 2), assert_int_equal(r[1], 1), assert_int_equal(r[2], 2), assert_int_equal(r[3], 4);
    stats_ranks_competition(error_deg2, 4, 0, r); /* lower is better: 40, 40 share 1; 120 is 3; 300 is 4 */
    assert_int_equal(r[0], 3), assert_int_equal(r[1], 1), assert_int_equal(r[2], 1), assert_int_equal(r[3], 4);
    /* overall: mean of the two ranks, lower better: (2+3)/2 = 2.5, (1+1)/2 = 1, (2+1)/2 = 1.5, (4+4)/2 = 4 */
    const double mean_rank[4] = {2.5, 1.0, 1.5, 4.0};
    stats_ranks_competition(mean_rank, 4, 0, r);
    assert_int_equal(r[0], 3), assert_int_equal(r[1], 1), assert_int_equal(r[2], 2), assert_int_equal(r[3], 4);

    /* Spearman: 1 - 6 sum d^2 / (n (n^2 - 1)) without ties; y a permutation with sum d^2 = 4 */
    const double x[5] = {1, 2, 3, 4, 5}, y[5] = {1, 3, 2, 5, 4}, up[5] = {2, 4, 6, 8, 100}, flat[5] = {7, 7, 7, 7, 7};
    assert_float_equal(stats_spearman_finite(x, y, 5), 1 - 6.0 * 4 / (5 * 24), 1e-12);
    assert_float_equal(stats_spearman_finite(x, up, 5), 1.0, 1e-12); /* monotone, not linear: still 1 */
    const double down[5] = {9, 7, 5, 3, 1};
    assert_float_equal(stats_spearman_finite(x, down, 5), -1.0, 1e-12);
    assert_true(isnan(stats_spearman_finite(x, flat, 5))); /* no spread */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_quantiles_by_hand),
        cmocka_unit_test(test_ranks_and_correlations_by_hand),
        cmocka_unit_test(test_sequences),
        cmocka_unit_test(test_designs_are_balanced),
        cmocka_unit_test(test_sobol_indices_of_ishigami),
        cmocka_unit_test(test_band_of_a_linear_function),
        cmocka_unit_test(test_finite_quantiles_ranks_by_hand),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
