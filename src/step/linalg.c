/* linalg.c: Gaussian elimination with partial pivoting and Cholesky factorisation (see linalg.h). */
#include "linalg.h"
#include <math.h>
#include <stddef.h>

int linalg_solve(int n, int stride, double *A, double *b, double *x)
{
#define AT(i, j) A[(i)*stride + (j)]
    for (int k = 0; k < n; k++) {
        int piv = k;
        for (int i = k + 1; i < n; i++)
            if (fabs(AT(i, k)) > fabs(AT(piv, k))) piv = i;
        if (!(fabs(AT(piv, k)) > 1e-300)) return -1;
        if (piv != k) {
            for (int j = 0; j < n; j++) {
                double t = AT(k, j);
                AT(k, j) = AT(piv, j);
                AT(piv, j) = t;
            }
            double t = b[k];
            b[k] = b[piv];
            b[piv] = t;
        }
        for (int i = k + 1; i < n; i++) {
            double f = AT(i, k) / AT(k, k);
            for (int j = k; j < n; j++) AT(i, j) -= f * AT(k, j);
            b[i] -= f * b[k];
        }
    }
    for (int i = n - 1; i >= 0; i--) {
        double s = b[i];
        for (int j = i + 1; j < n; j++) s -= AT(i, j) * x[j];
        x[i] = s / AT(i, i);
    }
    return 0;
#undef AT
}

int linalg_solve_spd(int n, int stride, double *A, double *b, double *x)
{
    return linalg_solve_spd_envelope(n, stride, A, b, x, NULL);
}

int linalg_solve_spd_envelope(int n, int stride, double *A, double *b, double *x, const int *first)
{
    if (linalg_cholesky_envelope(n, stride, A, first) != 0) return -1;
    linalg_cholesky_solve_envelope(n, stride, A, b, x, first);
    return 0;
}

/* Row i's first column: first[i], or 0 without an envelope. */
static int row_first(const int *first, int i) { return first ? first[i] : 0; }

int linalg_cholesky_envelope(int n, int stride, double *A, const int *first)
{
    /* A = L L^T, L stored in the lower triangle, a row at a time (the up-looking order: row i from
     * the rows above it, L(i, j) = (A(i, j) - sum_k L(i, k) L(j, k)) / L(j, j), then L(i, i)).
     * L(i, j) = 0 left of row i's envelope, so row i runs from its first column and every sum starts
     * at the later of the two rows' first columns. Each entry is the same sum, in the same order, as
     * in the column-at-a-time order; only the order of the entries differs, and row i reads only
     * entries that are final by then. */
    for (int i = 0; i < n; i++) {
        double *Ai = A + (ptrdiff_t)i * stride;
        const int fi = row_first(first, i);
        for (int j = fi; j < i; j++) {
            const double *Aj = A + (ptrdiff_t)j * stride;
            const int fj = row_first(first, j);
            double s = Ai[j];
            for (int k = fi > fj ? fi : fj; k < j; k++) s -= Ai[k] * Aj[k];
            Ai[j] = s / Aj[j];
        }
        double d = Ai[i];
        for (int k = fi; k < i; k++) d -= Ai[k] * Ai[k];
        if (!(d > 0)) return -1;
        Ai[i] = sqrt(d);
    }
    return 0;
}

void linalg_cholesky_solve_envelope(int n, int stride, const double *L, const double *b, double *x, const int *first)
{
    for (int i = 0; i < n; i++) { /* L y = b */
        const double *Li = L + (ptrdiff_t)i * stride;
        double s = b[i];
        for (int k = row_first(first, i); k < i; k++) s -= Li[k] * x[k];
        x[i] = s / Li[i];
    }
    /* L^T x = y by rows of L, last first: x_i = y_i / L(i, i) is final once the rows below it have
     * been subtracted, and then row i's envelope (columns first[i]..i-1, the only non-zeros of column
     * i of L^T) is subtracted from the entries above, x_k -= L(i, k) x_i. The same products as a
     * column of L read downwards, each x_k's in the order of the rows from the last up (not the
     * first down), and no test of every row below for its envelope. */
    for (int i = n - 1; i >= 0; i--) {
        const double *Li = L + (ptrdiff_t)i * stride;
        const double xi = x[i] / Li[i];
        x[i] = xi;
        for (int k = row_first(first, i); k < i; k++) x[k] -= Li[k] * xi;
    }
}
