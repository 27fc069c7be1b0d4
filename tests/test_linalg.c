/* test_linalg.c: the dense solves against a system solved by hand, against each other on random
 * symmetric positive definite systems, the envelope Cholesky against the dense one, its row order against the
 * column order bit for bit, the envelope solve against GSL's dense Cholesky on random systems of the
 * implicit step's own structure, and their refusals (singular, not positive definite). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "linalg.h"
#include <gsl/gsl_linalg.h>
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
 * diagonally dominant; the envelope solve (index rows start at column 4: the block arrow, which
 * linalg.c factors by its blocks) must give the dense answer, and its residual must vanish. The same
 * matrix with one thumb-index entry (row 6, column 2: a contact between the digits) is solved on the
 * general envelope (index rows from column 2) and must give the dense answer too; a wrong envelope
 * that cuts that entry must not, on either path (index rows from column 4: the block arrow's; from
 * column 3: the general envelope's), so the test can fail. */
static int solve_and_check(const double A0[11][11], const double *b0, const int *first, double *x)
{
    enum { N = 11 };
    double A[N][N], b[N];
    memcpy(A, A0, sizeof A), memcpy(b, b0, sizeof b);
    return linalg_solve_spd_envelope(N, N, &A[0][0], b, x, first);
}

static void test_envelope_matches_dense(void **state)
{
    (void)state;
    enum { N = 11 };
    unsigned long long s = 777;
    const int arrow[N] = {0, 0, 0, 0, 4, 4, 4, 4, 0, 0, 0}, coupled[N] = {0, 0, 0, 0, 2, 2, 2, 2, 0, 0, 0};
    const int cut[N] = {0, 0, 0, 0, 3, 3, 3, 3, 0, 0, 0};
    for (int trial = 0; trial < 50; trial++) {
        double A0[N][N], Aw[N][N], A1[N][N], b0[N], b1[N], x1[N], x2[N], xw[N], xa[N], xc[N], xg[N];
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
            A0[i][i] = r + 1.3; /* diagonally dominant with a positive diagonal, also with the coupling below */
            b0[i] = 0.1 * (i + 1) - 0.3;
        }
        memcpy(Aw, A0, sizeof A0);
        Aw[6][2] = Aw[2][6] = 0.3;
        memcpy(A1, A0, sizeof A0), memcpy(b1, b0, sizeof b0);
        assert_int_equal(linalg_solve_spd(N, N, &A1[0][0], b1, x1), 0);
        assert_int_equal(solve_and_check(A0, b0, arrow, x2), 0);
        memcpy(A1, Aw, sizeof Aw), memcpy(b1, b0, sizeof b0);
        assert_int_equal(linalg_solve_spd(N, N, &A1[0][0], b1, xw), 0);
        assert_int_equal(solve_and_check(Aw, b0, coupled, xg), 0);
        assert_int_equal(solve_and_check(Aw, b0, arrow, xa), 0);
        assert_int_equal(solve_and_check(Aw, b0, cut, xc), 0);
        double worst_arrow = 0, worst_cut = 0;
        for (int i = 0; i < N; i++) {
            double r = -b0[i];
            for (int j = 0; j < N; j++) r += A0[i][j] * x2[j];
            assert_true(fabs(r) < 1e-12);
            assert_true(fabs(x1[i] - x2[i]) < 1e-12);
            assert_true(fabs(xw[i] - xg[i]) < 1e-12);
            worst_arrow = fmax(worst_arrow, fabs(xa[i] - xw[i]));
            worst_cut = fmax(worst_cut, fabs(xc[i] - xw[i]));
        }
        assert_true(worst_arrow > 1e-6 && worst_cut > 1e-6);
    }
}

static double uniform(unsigned long long *s)
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(*s >> 11) / 9007199254740992.0 - 0.5;
}

/* The implicit step's matrix: H (the thumb's DoFs 0-3 and the index's 4-7 coupled within each digit
 * only, the object's 8-10 on the diagonal) + dt K on the diagonal + per contact J^T C J, J 3 x 11 on
 * one digit's columns and the object's, C = diag(k) + D (3 x 3, symmetric positive semi-definite);
 * a locked DoF's row and column cleared to an identity row; in every fourth system one contact is
 * between the digits (J on both digits' columns, none of the object's), so that the index's rows reach
 * the thumb's columns and the general envelope is used instead of the block arrow. Solved by
 * linalg_solve_spd_envelope on the envelope the step uses and by GSL's dense Cholesky (gsl_linalg_cholesky_decomp1, _solve): the two
 * differ by round-off only, bounded by the perturbation bound |dx| / |x| <= c n eps / rcond (rcond:
 * GSL's estimate of the reciprocal 1-norm condition number), c = 20 for the two factorisations'
 * different orders of summation. */
static void test_step_structure_against_gsl(void **state)
{
    (void)state;
    enum { N = 11 };
    unsigned long long s = 4242;
    double worst = 0;
    for (int trial = 0; trial < 200; trial++) {
        double A[N][N] = {{0}}, L[N][N], b[N], x[N], bb[N];
        const int between = trial % 4 == 1;
        int first[N] = {0, 0, 0, 0, 4, 4, 4, 4, 0, 0, 0};
        if (between) first[4] = first[5] = first[6] = first[7] = 0;
        for (int d = 0; d < 2; d++) /* each digit's block of H: B B^T + 0.01 I */
            for (int i = 4 * d; i < 4 * d + 4; i++)
                for (int j = 4 * d; j <= i; j++) {
                    double v = 0;
                    for (int k = 0; k < 4; k++) v += (0.3 * i + uniform(&s)) * (0.2 * j + uniform(&s));
                    A[i][j] = A[j][i] = 1e-4 * (v + (i == j ? 0.01 + fabs(v) + 1 : 0));
                }
        for (int i = 8; i < N; i++) A[i][i] = 0.9 + 0.1 * uniform(&s);
        for (int i = 0; i < N; i++) A[i][i] += 1e-3 * (0.5 + uniform(&s)); /* dt K */
        for (int c = 0; c < 4; c++) {                                      /* contacts */
            const int digit = c % 2;
            double J[3][N] = {{0}}, C[3][3], R[3][3];
            const int both = between && c == 3;
            for (int r = 0; r < 3; r++) {
                for (int j = both ? 0 : 4 * digit; j < 4 * digit + 4; j++) J[r][j] = 0.05 * uniform(&s);
                for (int j = 8; j < N && !both; j++) J[r][j] = uniform(&s);
                for (int q = 0; q < 3; q++) R[r][q] = uniform(&s);
            }
            for (int r = 0; r < 3; r++) /* C = 1e-3 (R R^T + diag(k)): rank-three, semi-definite or more */
                for (int q = 0; q < 3; q++)
                    C[r][q] = 1e-3 * (R[r][0] * R[q][0] + R[r][1] * R[q][1] + R[r][2] * R[q][2] +
                                      (r == q ? 50 * (0.5 + uniform(&s)) : 0));
            for (int i = 0; i < N; i++)
                for (int j = 0; j < N; j++)
                    for (int r = 0; r < 3; r++)
                        for (int q = 0; q < 3; q++) A[i][j] += J[r][i] * C[r][q] * J[q][j];
        }
        const int locked = trial % 3 == 0 ? trial % 8 : -1;
        for (int i = 0; i < N; i++) b[i] = uniform(&s);
        if (locked >= 0) {
            for (int j = 0; j < N; j++) A[locked][j] = A[j][locked] = 0;
            A[locked][locked] = 1, b[locked] = 0;
        }
        for (int i = 4; i < 8; i++) /* the structure the envelope claims: no thumb-index coupling */
            for (int j = 0; j < first[i]; j++) assert_true(A[i][j] == 0);
        if (between) assert_true(A[6][locked == 1 ? 2 : 1] != 0); /* the coupling the general envelope holds */
        memcpy(L, A, sizeof A), memcpy(bb, b, sizeof b);
        assert_int_equal(linalg_solve_spd_envelope(N, N, &L[0][0], bb, x, first), 0);
        double G[N][N], gx[N], rcond;
        memcpy(G, A, sizeof A);
        gsl_matrix_view gm = gsl_matrix_view_array(&G[0][0], N, N);
        gsl_vector_view gb = gsl_vector_view_array(b, N), gv = gsl_vector_view_array(gx, N);
        gsl_vector *work = gsl_vector_alloc(3 * N);
        assert_int_equal(gsl_linalg_cholesky_decomp1(&gm.matrix), 0);
        assert_int_equal(gsl_linalg_cholesky_rcond(&gm.matrix, &rcond, work), 0);
        assert_int_equal(gsl_linalg_cholesky_solve(&gm.matrix, &gb.vector, &gv.vector), 0);
        gsl_vector_free(work);
        double dx = 0, xm = 0;
        for (int i = 0; i < N; i++) dx = fmax(dx, fabs(x[i] - gx[i])), xm = fmax(xm, fabs(gx[i]));
        const double bound = 20 * N * 2.220446049250313e-16 / rcond;
        if (!(dx <= bound * xm)) fail_msg("trial %d: |dx| / |x| = %.3g, bound %.3g", trial, dx / xm, bound);
        if (dx / xm / bound > worst) worst = dx / xm / bound;
    }
    print_message("envelope against GSL: worst difference %.3g of the bound\n", worst);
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
        cmocka_unit_test(test_step_structure_against_gsl),
        cmocka_unit_test(test_refusals),
    };
    return cmocka_run_group_tests_name("linalg", tests, NULL, NULL);
}
