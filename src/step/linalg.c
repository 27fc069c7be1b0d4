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

/* The implicit step's shape, the block arrow: rows 4..7 are zero in columns 0..3 (the thumb's four
 * DoFs and the index's couple only through the rows after the eighth, the object's), n from 8 to 11. */
static int arrow_shape(int n, const int *first)
{
    return first && n >= 8 && n <= 11 && first[4] >= 4 && first[5] >= 4 && first[6] >= 4 && first[7] >= 4;
}

/* A 4 x 4 diagonal block's factor in place (a: its first entry), L(i, j) = (A(i, j) - sum_k<j L(i, k)
 * L(j, k)) / L(j, j), L(i, i) = sqrt(A(i, i) - sum_k<i L(i, k)^2), written out: the loops' counters and
 * bounds cost more than these few products. -1 when a pivot is not positive. */
static int cholesky_block4(double *a, int stride)
{
    double *r0 = a, *r1 = a + stride, *r2 = a + 2 * stride, *r3 = a + 3 * stride;
    if (!(r0[0] > 0)) return -1;
    r0[0] = sqrt(r0[0]);
    r1[0] /= r0[0], r2[0] /= r0[0], r3[0] /= r0[0];
    const double d1 = r1[1] - r1[0] * r1[0];
    if (!(d1 > 0)) return -1;
    r1[1] = sqrt(d1);
    r2[1] = (r2[1] - r2[0] * r1[0]) / r1[1];
    r3[1] = (r3[1] - r3[0] * r1[0]) / r1[1];
    const double d2 = r2[2] - r2[0] * r2[0] - r2[1] * r2[1];
    if (!(d2 > 0)) return -1;
    r2[2] = sqrt(d2);
    r3[2] = (r3[2] - r3[0] * r2[0] - r3[1] * r2[1]) / r2[2];
    const double d3 = r3[3] - r3[0] * r3[0] - r3[1] * r3[1] - r3[2] * r3[2];
    if (!(d3 > 0)) return -1;
    r3[3] = sqrt(d3);
    return 0;
}

/* x (4 entries, in place) = L^-1 x for a factored 4 x 4 block l (its first entry) */
static void forward_block4(const double *l, int stride, double *x)
{
    const double *r1 = l + stride, *r2 = l + 2 * stride, *r3 = l + 3 * stride;
    x[0] /= l[0];
    x[1] = (x[1] - r1[0] * x[0]) / r1[1];
    x[2] = (x[2] - r2[0] * x[0] - r2[1] * x[1]) / r2[2];
    x[3] = (x[3] - r3[0] * x[0] - r3[1] * x[1] - r3[2] * x[2]) / r3[3];
}

/* The block arrow's factor: each digit's block, then each of the last rows i (8 <= i < n) against the
 * two blocks (L(i, 0..3) = L_T^-1 A(i, 0..3), the same for 4..7: forward substitutions) and against the
 * last rows above it. Every entry is the up-looking order's sum (the same products), taken in another
 * order; the thumb-index block stays zero. */
static int cholesky_arrow(int n, int stride, double *A)
{
    if (cholesky_block4(A, stride) != 0 || cholesky_block4(A + 4 * (ptrdiff_t)stride + 4, stride) != 0) return -1;
    for (int i = 8; i < n; i++) {
        double *Ai = A + (ptrdiff_t)i * stride;
        forward_block4(A, stride, Ai);
        forward_block4(A + 4 * (ptrdiff_t)stride + 4, stride, Ai + 4);
        for (int j = 8; j < i; j++) {
            const double *Aj = A + (ptrdiff_t)j * stride;
            double s = Ai[j];
            for (int k = 0; k < j; k++) s -= Ai[k] * Aj[k];
            Ai[j] = s / Aj[j];
        }
        double d = Ai[i];
        for (int k = 0; k < i; k++) d -= Ai[k] * Ai[k];
        if (!(d > 0)) return -1;
        Ai[i] = sqrt(d);
    }
    return 0;
}

int linalg_cholesky_envelope(int n, int stride, double *A, const int *first)
{
    if (arrow_shape(n, first)) return cholesky_arrow(n, stride, A);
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

/* x (4 entries, in place) = L^-T x for a factored 4 x 4 block l: by rows, last first, as the envelope's
 * back substitution takes them */
static void backward_block4(const double *l, int stride, double *x)
{
    const double *r1 = l + stride, *r2 = l + 2 * stride, *r3 = l + 3 * stride;
    x[3] /= r3[3];
    x[0] -= r3[0] * x[3], x[1] -= r3[1] * x[3], x[2] -= r3[2] * x[3];
    x[2] /= r2[2];
    x[0] -= r2[0] * x[2], x[1] -= r2[1] * x[2];
    x[1] /= r1[1];
    x[0] -= r1[0] * x[1];
    x[0] /= l[0];
}

/* The two substitutions on the block arrow's factor: the digits' blocks written out, the last rows as
 * dense rows (the products and their order those of the envelope's loops, less exact zeros). */
static void solve_arrow(int n, int stride, const double *L, const double *b, double *x)
{
    const double *L4 = L + 4 * (ptrdiff_t)stride + 4;
    for (int i = 0; i < n; i++) x[i] = b[i];
    forward_block4(L, stride, x);
    forward_block4(L4, stride, x + 4);
    for (int i = 8; i < n; i++) {
        const double *Li = L + (ptrdiff_t)i * stride;
        double s = x[i];
        for (int k = 0; k < i; k++) s -= Li[k] * x[k];
        x[i] = s / Li[i];
    }
    for (int i = n - 1; i >= 8; i--) {
        const double *Li = L + (ptrdiff_t)i * stride;
        const double xi = x[i] / Li[i];
        x[i] = xi;
        for (int k = 0; k < i; k++) x[k] -= Li[k] * xi;
    }
    backward_block4(L4, stride, x + 4);
    backward_block4(L, stride, x);
}

void linalg_cholesky_solve_envelope(int n, int stride, const double *L, const double *b, double *x, const int *first)
{
    if (arrow_shape(n, first)) {
        solve_arrow(n, stride, L, b, x);
        return;
    }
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
