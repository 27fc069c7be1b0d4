/* stats.h: the project's sampling and statistics, all from GSL (the one module besides the optimizer that
 * includes it: Makefile, OWN_gsl). Quasi-random points (Sobol, a Latin hypercube beyond 32 dimensions), a seeded
 * pseudo-random generator, quantiles, correlations (Pearson, Spearman), ranks, the normal distribution's
 * quantile function, and first-order and total Sobol indices from the A, B, AB_i design.
 *
 * Sobol indices (Saltelli et al. 2010, Comput Phys Commun 181:259, Table 2, estimators (b) and (f)): with
 * N base points in matrices A and B (independent halves of one quasi-random set of 2d dimensions) and AB_i =
 * A with column i taken from B,
 *   V_i  = 1/N sum_j f(B)_j (f(AB_i)_j - f(A)_j)            first order (Saltelli 2010)
 *   VT_i = 1/(2N) sum_j (f(A)_j - f(AB_i)_j)^2             total (Jansen 1999)
 *   S_i = V_i / V, ST_i = VT_i / V, V the variance of f over A and B together.
 * Cost: N (d + 2) evaluations. */
#ifndef HANDSIM_STATS_H
#define HANDSIM_STATS_H

#include <stdint.h>

/* ---- quasi-random points in (0, 1)^dim ------------------------------------------------------- */
/* Sobol's sequence (gsl_qrng_sobol) up to 32 dimensions; beyond, a Latin hypercube (each coordinate a
 * random permutation of n strata with a uniform point in each, GSL's generator and gsl_ran_shuffle, seed 1).
 * Why not Sobol to its 40 or Halton beyond, as GSL offers: measured at n = 256, GSL's Sobol dimensions 34-39
 * each follow an earlier one with |r| = 0.74-0.76 (dimensions 10 and 35, 23 and 37, 25 and 34, 26 and 39; still
 * 0.75 at n = 1024), and Halton's neighbouring high dimensions (primes 191 and 193) with |r| = 0.96, so two rows
 * drawn there would move together. Up to 32 dimensions Sobol's worst pair is |r| = 0.18 at n = 256, what
 * independent draws give by chance over that many pairs (tests/test_stats.c checks both designs). */
#define STATS_SOBOL_MAX_DIM 32
#define STATS_QRNG_MAX_DIM 4096

struct stats_qrng;
/* Points for a design of n points (the Latin hypercube needs n; Sobol's sequence goes on regardless). NULL
 * when dim is out of 1..STATS_QRNG_MAX_DIM, n < 1, or out of memory. */
struct stats_qrng *stats_qrng_new(int dim, int n);
/* The next point into u[dim]. GSL's Sobol sequence leaves out the origin: it starts at (1/2, ..., 1/2), then
 * (3/4, 1/4, 3/4, ...), so in one dimension its first N = 2^m points are j/N (j = 1..N-1) and 3/(2N) (in
 * Gray-code order). A Latin
 * hypercube past its n points starts another. Every coordinate lies in (0, 1). */
void stats_qrng_next(struct stats_qrng *q, double *u);
const char *stats_qrng_name(const struct stats_qrng *q); /* "sobol" or "latin hypercube" */
void stats_qrng_free(struct stats_qrng *q);              /* accepts NULL */

/* ---- pseudo-random numbers ------------------------------------------------------------------- */
/* GSL's Mersenne twister (gsl_rng_mt19937) from a seed: the same stream on every machine for a seed.
 * (Seed 0 is GSL's default seed, 4357.) */
struct stats_rng;
struct stats_rng *stats_rng_new(uint64_t seed);    /* NULL when out of memory */
double stats_rng_uniform(struct stats_rng *r);     /* [0, 1) */
double stats_rng_uniform_pos(struct stats_rng *r); /* (0, 1) */
double stats_rng_gaussian(struct stats_rng *r);    /* standard normal (GSL's ziggurat) */
void stats_rng_free(struct stats_rng *r);          /* accepts NULL */

/* ---- distributions --------------------------------------------------------------------------- */
double stats_normal_quantile(double p); /* Phi^-1(p), 0 < p < 1 */
double stats_normal_cdf(double x);      /* Phi(x) */

/* ---- descriptive statistics ------------------------------------------------------------------ */
void stats_sort(double *v, int n); /* ascending, in place */
/* Quantile p (0..1) of sorted s[0..n) by linear interpolation between order statistics (Hyndman and Fan
 * 1996, definition 7, as R's and NumPy's default): s[h] at h = (n - 1) p. NAN when n < 1. */
double stats_quantile_sorted(const double *s, int n, double p);
/* The same of unsorted v (copied; v unchanged). NAN when n < 1 or out of memory. */
double stats_quantile(const double *v, int n, double p);
double stats_mean(const double *v, int n);
double stats_sd(const double *v, int n); /* sample (n - 1); NAN when n < 2 */
/* Pearson's r and Spearman's rho (Pearson's r of the ranks, ties given their mean rank) of x and y over n
 * pairs. NAN when n < 3 or either side has no spread (a relative spread below 1e-10: the rounding of
 * printed results). */
double stats_pearson(const double *x, const double *y, int n);
double stats_spearman(const double *x, const double *y, int n);
/* Ranks 1..n of v[0..n) into rank[n], ties their mean rank. 0, or -1 when out of memory. */
int stats_ranks(const double *v, int n, double *rank);
/* Competition ranks ("1224") of v[0..n) into rank[n]: 1 the best (the highest when higher_is_better, else
 * the lowest), equal values sharing the best rank of their group, every non-finite value ranked after every
 * number (together, at one more than the count of numbers). */
void stats_ranks_competition(const double *v, int n, int higher_is_better, int *rank);
/* stats_quantile and stats_spearman over the finite entries only (for x and y: the pairs where both are):
 * the draws of a study whose run failed are NaN and left out. NAN when too few are left or out of memory. */
double stats_quantile_finite(const double *v, int n, double p);
double stats_spearman_finite(const double *x, const double *y, int n);

/* ---- Sobol indices --------------------------------------------------------------------------- */
/* fA[n], fB[n]: f at the rows of A and B; fAB[i * n + j]: f at row j of AB_i, i < d. S[d] and ST[d]
 * (either may be NULL) receive the first-order and total indices (above). NAN where V is 0. 0, or -1 when
 * n < 2. */
int stats_sobol_indices(const double *fA, const double *fB, const double *fAB, int n, int d, double *S, double *ST);

#endif
