/* test_linalg.c: the dense solves against a system solved by hand, against each other on random
 * symmetric positive definite systems, the envelope Cholesky against the dense one, its row order against the
 * column order bit for bit, and their refusals (singular, not positive definite). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "linalg.h"
#include <math.h>
#include <string.h>

static void test_hand_system(void **state)
{
    (void)state;
    /* Cramer's rule by hand: det = 18; x1 = det([1 1 0; 2 3 1; 3 1 2]) / 18 = (1*5 - 1*1 + 0)/18 = 4/18;
     * x2 = det([4 1 0; 1 2 1; 0 3 2]) / 18 = (4*(4-3) - 1*(2-0) + 0)/18 = 2/18;
     * x3 = det([4 1 1; 1 3 2; 0 1 3]) / 18 = (4*(9-2) - 1*(3-0) + 1*(1-0))/18 = 26/18. */
    const double want[3] = {4.0 / 18, 2.0 / 18, 26.0 / 18};
    for (int spd = 0; spd < 2; spd++) {
        double A[3][3] = {{4, 1, 0}, {1, 3, 1}, {0, 1, 2}}, b[3] = {1, 2, 3}, x[3];
        int r = spd ? linalg_solve_spd(3, 3, &A[0][0], b, x) : linalg_solve(3, 3, &A[0][0], b, x);
        assert_int_equal(r, 0);
        for (int i = 0; i < 3; i++) assert_true(fabs(x[i] - want[i]) < 1e-14);
    }
}

static void test_random_spd_agree(void **state)
{
    (void)state;
    unsigned long long s = 12345;
    for (int trial = 0; trial < 50; trial++) {
        enum { N = 11 };
        double B[N][N], A1[N][N], A2[N][N], b1[N], b2[N], x1[N], x2[N], A0[N][N], b0[N];
        for (int i = 0; i < N; i++)
            for (int j = 0; j < N; j++) {
                s = s * 6364136223846793005ULL + 1442695040888963407ULL;
                B[i][j] = (double)(s >> 11) / 9007199254740992.0 - 0.5;
            }
        for (int i = 0; i < N; i++) { /* A = B B^T + I is symmetric positive definite */
            for (int j = 0; j < N; j++) {
                double v = i == j ? 1 : 0;
                for (int k = 0; k < N; k++) v += B[i][k] * B[j][k];
                A0[i][j] = v;
            }
            b0[i] = B[i][0];
        }
        memcpy(A1, A0, sizeof A0), memcpy(A2, A0, sizeof A0), memcpy(b1, b0, sizeof b0), memcpy(b2, b0, sizeof b0);
        assert_int_equal(linalg_solve(N, N, &A1[0][0], b1, x1), 0);
        assert_int_equal(linalg_solve_spd(N, N, &A2[0][0], b2, x2), 0);
        for (int i = 0; i < N; i++) {
            double r = -b0[i];
            for (int j = 0; j < N; j++) r += A0[i][j] * x2[j];
            assert_true(fabs(r) < 1e-12); /* residual of the Cholesky answer */
            assert_true(fabs(x1[i] - x2[i]) < 1e-10);
        }
    }
}

/* The implicit step's shape: rows 0-3 (thumb) and 4-7 (index) meet only through rows 8-10 (the
 * object). Zeroing the thumb-index block of a random SPD matrix keeps it SPD when it is made
 * diagonally dominant; the envelope solve (index rows start at column 4) must give the dense
 * answer, and its residual must vanish. A wrong envelope (index rows claimed to start at column 6,
 * cutting real entries) must not: the test can fail. */
static void test_envelope_matches_dense(void **state)
{
    (void)state;
    enum { N = 11 };
    unsigned long long s = 777;
    const int first[N] = {0, 0, 0, 0, 4, 4, 4, 4, 0, 0, 0}, wrong[N] = {0, 0, 0, 0, 6, 6, 6, 6, 0, 0, 0};
    for (int trial = 0; trial < 50; trial++) {
        double A0[N][N], A1[N][N], A2[N][N], A3[N][N], b0[N], b1[N], b2[N], b3[N], x1[N], x2[N], x3[N];
        for (int i = 0; i < N; i++)
            for (int j = 0; j <= i; j++) {
                s = s * 6364136223846793005ULL + 1442695040888963407ULL;
                double v = (double)(s >> 11) / 9007199254740992.0 - 0.5;
                if (i >= 4 && i < 8 && j < 4) v = 0; /* no thumb-index coupling */
                A0[i][j] = A0[j][i] = v;
            }
        for (int i = 0; i < N; i++) {
            double r = 0;
            for (int j = 0; j < N; j++) r += fabs(A0[i][j]);
            A0[i][i] = r + 1; /* diagonally dominant with a positive diagonal: SPD */
            b0[i] = 0.1 * (i + 1) - 0.3;
        }
        memcpy(A1, A0, sizeof A0), memcpy(A2, A0, sizeof A0), memcpy(A3, A0, sizeof A0);
        memcpy(b1, b0, sizeof b0), memcpy(b2, b0, sizeof b0), memcpy(b3, b0, sizeof b0);
        assert_int_equal(linalg_solve_spd(N, N, &A1[0][0], b1, x1), 0);
        assert_int_equal(linalg_solve_spd_envelope(N, N, &A2[0][0], b2, x2, first), 0);
        assert_int_equal(linalg_solve_spd_envelope(N, N, &A3[0][0], b3, x3, wrong), 0);
        double worst_wrong = 0;
        for (int i = 0; i < N; i++) {
            double r = -b0[i];
            for (int j = 0; j < N; j++) r += A0[i][j] * x2[j];
            assert_true(fabs(r) < 1e-12);
            assert_true(fabs(x1[i] - x2[i]) < 1e-12);
            worst_wrong = fmax(worst_wrong, fabs(x3[i] - x1[i]));
        }
        assert_true(worst_wrong > 1e-6);
    }
}

static void test_refusals(void **state)
{
    (void)state;
    double S[2][2] = {{1, 2}, {2, 4}}, b[2] = {1, 1}, x[2];
    assert_int_equal(linalg_solve(2, 2, &S[0][0], b, x), -1); /* singular */
    double I[2][2] = {{1, 2}, {2, 1}}, c[2] = {1, 1};         /* symmetric, eigenvalues 3 and -1 */
    assert_int_equal(linalg_solve_spd(2, 2, &I[0][0], c, x), -1);
}

/* The factor is made a row at a time (up-looking); the column-at-a-time order it replaced makes every
 * entry of L from the same sum in the same order, so the two factors must agree bit for bit (the
 * implicit step's figures and the references rest on that): the column order written out here, on the
 * step's envelope, against linalg_cholesky_envelope. */
static void column_order_cholesky(int n, double A[11][11], const int *first)
{
    for (int j = 0; j < n; j++) {
        double d = A[j][j];
        for (int k = first[j]; k < j; k++) d -= A[j][k] * A[j][k];
        d = sqrt(d);
        A[j][j] = d;
        for (int i = j + 1; i < n; i++) {
            if (j < first[i]) continue;
            double s = A[i][j];
            for (int k = first[i] > first[j] ? first[i] : first[j]; k < j; k++) s -= A[i][k] * A[j][k];
            A[i][j] = s / d;
        }
    }
}

static void test_row_order_is_column_order(void **state)
{
    (void)state;
    enum { N = 11 };
    const int first[N] = {0, 0, 0, 0, 4, 4, 4, 4, 0, 0, 0};
    double A[N][N] = {{0}}, B[N][N];
    for (int i = 0; i < N; i++) {
        for (int j = first[i]; j < i; j++) A[i][j] = A[j][i] = 0.2 * sin(0.7 + 1.3 * i + 2.9 * j);
        A[i][i] = 2.5 + 0.1 * i;
    }
    memcpy(B, A, sizeof B);
    assert_int_equal(linalg_cholesky_envelope(N, N, &A[0][0], first), 0);
    column_order_cholesky(N, B, first);
    int summed = 0; /* entries made from a sum of two terms or more: where an order could show */
    for (int i = 0; i < N; i++)
        for (int j = first[i]; j <= i; j++) {
            assert_memory_equal(&A[i][j], &B[i][j], sizeof A[i][j]);
            summed += j - first[i] >= 2 && A[i][j] != 0;
        }
    assert_true(summed > 20);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hand_system),
        cmocka_unit_test(test_random_spd_agree),
        cmocka_unit_test(test_envelope_matches_dense),
        cmocka_unit_test(test_row_order_is_column_order),
        cmocka_unit_test(test_refusals),
    };
    return cmocka_run_group_tests_name("linalg", tests, NULL, NULL);
}
