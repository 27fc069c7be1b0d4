/* linalg.h: the one dense linear solve the core needs (statics' Newton steps, the implicit step). */
#ifndef HANDSIM_LINALG_H
#define HANDSIM_LINALG_H

/* Solve A x = b for the n x n matrix A stored row-major with row stride `stride` (A and b are
 * overwritten), by Gaussian elimination with partial pivoting. Returns 0, or -1 when A is singular. */
int linalg_solve(int n, int stride, double *A, double *b, double *x);

/* Same for a symmetric positive definite A, by Cholesky factorisation (half the work, no pivoting).
 * Only the lower triangle of A is read. Returns -1 when A is not positive definite. */
int linalg_solve_spd(int n, int stride, double *A, double *b, double *x);

/* Same, for an A whose row i of the lower triangle is zero left of column first[i] (its envelope;
 * NULL: the whole row). The factor fills in only inside the envelope, so the work left of it is
 * skipped: the implicit step's thumb and index couple only through the object. That shape (n from 8
 * to 11, rows 4..7 starting at column 4 or later: the block arrow of two 4 x 4 blocks and the rows
 * after them) is factored and solved by its blocks, written out (linalg.c); the products and their
 * order are the envelope loops', less exact zeros. */
int linalg_solve_spd_envelope(int n, int stride, double *A, double *b, double *x, const int *first);
/* Its two halves: A's Cholesky factor L in place (lower triangle, inside the envelope; -1 when A is not
 * positive definite), and x from L and b, so that one factor can serve several right-hand sides. */
int linalg_cholesky_envelope(int n, int stride, double *A, const int *first);
void linalg_cholesky_solve_envelope(int n, int stride, const double *L, const double *b, double *x, const int *first);

#endif
