/* stats.c: sampling and statistics from GSL (stats.h). Nothing here is hand-rolled that GSL does: the
 * sequences, the generator, the normal quantile, sorting, quantiles and both correlations are GSL's; the
 * Sobol-index sums (stats.h gives the estimators) and the tie-averaged ranks are the only arithmetic of
 * our own, GSL having neither. */
#include "stats.h"
#include <gsl/gsl_cdf.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_qrng.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <gsl/gsl_sort.h>
#include <gsl/gsl_statistics.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ---- quasi-random points --------------------------------------------------------------------- */

struct stats_qrng {
    gsl_qrng *q;      /* Sobol; NULL for a Latin hypercube */
    int dim, n, next; /* the hypercube's points, and the next one to hand out */
    double *lhs;      /* [n * dim] */
    gsl_rng *r;
};

/* A Latin hypercube of n points: coordinate i of point j is (perm_i(j) + U) / n. */
static void lhs_fill(struct stats_qrng *s)
{
    size_t *perm = malloc((size_t)s->n * sizeof *perm);
    if (!perm) {
        for (int k = 0; k < s->n * s->dim; k++) s->lhs[k] = gsl_rng_uniform_pos(s->r);
        return;
    }
    for (int i = 0; i < s->dim; i++) {
        for (int j = 0; j < s->n; j++) perm[j] = (size_t)j;
        gsl_ran_shuffle(s->r, perm, (size_t)s->n, sizeof *perm);
        for (int j = 0; j < s->n; j++)
            s->lhs[(size_t)j * s->dim + i] = ((double)perm[j] + gsl_rng_uniform_pos(s->r)) / s->n;
    }
    free(perm);
    s->next = 0;
}

struct stats_qrng *stats_qrng_new(int dim, int n)
{
    if (dim < 1 || dim > STATS_QRNG_MAX_DIM || n < 1) return NULL;
    struct stats_qrng *s = calloc(1, sizeof *s);
    if (!s) return NULL;
    s->dim = dim, s->n = n;
    /* GSL's default error handler aborts (on a failed allocation here): the library never ends its host,
     * so GSL reports to us instead for these calls, and the host's handler is put back */
    gsl_error_handler_t *old = gsl_set_error_handler_off();
    if (dim <= STATS_SOBOL_MAX_DIM) s->q = gsl_qrng_alloc(gsl_qrng_sobol, (unsigned)dim);
    else if ((s->r = gsl_rng_alloc(gsl_rng_mt19937)) && (s->lhs = malloc((size_t)n * (size_t)dim * sizeof *s->lhs))) {
        gsl_rng_set(s->r, 1);
        lhs_fill(s);
    }
    gsl_set_error_handler(old);
    if (!s->q && !s->lhs) {
        stats_qrng_free(s);
        return NULL;
    }
    return s;
}

void stats_qrng_next(struct stats_qrng *s, double *u)
{
    if (s->q) gsl_qrng_get(s->q, u);
    else {
        if (s->next == s->n) lhs_fill(s);
        memcpy(u, s->lhs + (size_t)s->next++ * s->dim, (size_t)s->dim * sizeof *u);
    }
    for (int i = 0; i < s->dim; i++) /* never on the boundary, where a normal's quantile is infinite */
        if (!(u[i] > 0.0)) u[i] = 0x1p-53;
        else if (!(u[i] < 1.0)) u[i] = 1.0 - 0x1p-53;
}

const char *stats_qrng_name(const struct stats_qrng *s) { return s->q ? "sobol" : "latin hypercube"; }

void stats_qrng_free(struct stats_qrng *s)
{
    if (!s) return;
    if (s->q) gsl_qrng_free(s->q);
    if (s->r) gsl_rng_free(s->r);
    free(s->lhs);
    free(s);
}

/* ---- pseudo-random numbers ------------------------------------------------------------------- */

struct stats_rng {
    gsl_rng *r;
};

struct stats_rng *stats_rng_new(uint64_t seed)
{
    struct stats_rng *s = malloc(sizeof *s);
    if (!s) return NULL;
    gsl_error_handler_t *old = gsl_set_error_handler_off(); /* as in stats_qrng_new */
    s->r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_set_error_handler(old);
    if (!s->r) {
        free(s);
        return NULL;
    }
    /* mt19937 takes a 32-bit seed: fold the high half in so that seeds 2^32 apart differ */
    gsl_rng_set(s->r, (unsigned long)((seed ^ (seed >> 32)) & 0xffffffffULL));
    return s;
}

double stats_rng_uniform(struct stats_rng *s) { return gsl_rng_uniform(s->r); }
double stats_rng_uniform_pos(struct stats_rng *s) { return gsl_rng_uniform_pos(s->r); }
double stats_rng_gaussian(struct stats_rng *s) { return gsl_ran_gaussian_ziggurat(s->r, 1.0); }

void stats_rng_free(struct stats_rng *s)
{
    if (!s) return;
    gsl_rng_free(s->r);
    free(s);
}

/* ---- distributions --------------------------------------------------------------------------- */

double stats_normal_quantile(double p) { return gsl_cdf_ugaussian_Pinv(p); }
double stats_normal_cdf(double x) { return gsl_cdf_ugaussian_P(x); }

/* ---- descriptive statistics ------------------------------------------------------------------ */

void stats_sort(double *v, int n)
{
    if (n > 1) gsl_sort(v, 1, (size_t)n);
}

double stats_quantile_sorted(const double *s, int n, double p)
{
    if (n < 1) return NAN;
    return gsl_stats_quantile_from_sorted_data(s, 1, (size_t)n, p);
}

double stats_quantile(const double *v, int n, double p)
{
    if (n < 1) return NAN;
    double *s = malloc((size_t)n * sizeof *s);
    if (!s) return NAN;
    memcpy(s, v, (size_t)n * sizeof *s);
    stats_sort(s, n);
    double q = stats_quantile_sorted(s, n, p);
    free(s);
    return q;
}

double stats_mean(const double *v, int n) { return n < 1 ? NAN : gsl_stats_mean(v, 1, (size_t)n); }
double stats_sd(const double *v, int n) { return n < 2 ? NAN : gsl_stats_sd(v, 1, (size_t)n); }

/* Does v spread beyond the rounding of printed results (relative 1e-10 of its magnitude)? */
static int spreads(const double *v, int n)
{
    double lo = v[0], hi = v[0];
    for (int i = 1; i < n; i++) lo = v[i] < lo ? v[i] : lo, hi = v[i] > hi ? v[i] : hi;
    return hi - lo > 1e-10 * (1.0 + fabs(lo) + fabs(hi));
}

double stats_pearson(const double *x, const double *y, int n)
{
    if (n < 3 || !spreads(x, n) || !spreads(y, n)) return NAN;
    return gsl_stats_correlation(x, 1, y, 1, (size_t)n);
}

double stats_spearman(const double *x, const double *y, int n)
{
    if (n < 3 || !spreads(x, n) || !spreads(y, n)) return NAN;
    double *work = malloc(2 * (size_t)n * sizeof *work);
    if (!work) return NAN;
    double rho = gsl_stats_spearman(x, 1, y, 1, (size_t)n, work);
    free(work);
    return rho;
}

int stats_ranks(const double *v, int n, double *rank)
{
    if (n < 1) return 0;
    size_t *idx = malloc((size_t)n * sizeof *idx);
    if (!idx) return -1;
    gsl_sort_index(idx, v, 1, (size_t)n);
    /* a run of equal values k..m-1 shares the mean of ranks k+1..m */
    for (int k = 0; k < n;) {
        int m = k + 1;
        while (m < n && v[idx[m]] == v[idx[k]]) m++;
        double r = 0.5 * (double)(k + 1 + m);
        for (int j = k; j < m; j++) rank[idx[j]] = r;
        k = m;
    }
    free(idx);
    return 0;
}

void stats_ranks_competition(const double *v, int n, int higher_is_better, int *rank)
{
    for (int i = 0; i < n; i++) {
        int better = 0;
        if (!isfinite(v[i])) {
            for (int j = 0; j < n; j++) better += isfinite(v[j]) != 0;
        } else {
            for (int j = 0; j < n; j++)
                if (isfinite(v[j]) && (higher_is_better ? v[j] > v[i] : v[j] < v[i])) better++;
        }
        rank[i] = better + 1;
    }
}

double stats_quantile_finite(const double *v, int n, double p)
{
    double *s = malloc((size_t)(n > 0 ? n : 1) * sizeof *s);
    if (!s) return NAN;
    int m = 0;
    for (int i = 0; i < n; i++)
        if (isfinite(v[i])) s[m++] = v[i];
    double q = stats_quantile(s, m, p);
    free(s);
    return q;
}

double stats_spearman_finite(const double *x, const double *y, int n)
{
    double *a = malloc((size_t)(n > 0 ? n : 1) * 2 * sizeof *a);
    if (!a) return NAN;
    double *xs = a, *ys = a + n;
    int m = 0;
    for (int i = 0; i < n; i++)
        if (isfinite(x[i]) && isfinite(y[i])) xs[m] = x[i], ys[m] = y[i], m++;
    double rho = stats_spearman(xs, ys, m);
    free(a);
    return rho;
}

/* ---- Sobol indices --------------------------------------------------------------------------- */

int stats_sobol_indices(const double *fA, const double *fB, const double *fAB, int n, int d, double *S, double *ST)
{
    if (n < 2) return -1;
    double *all = malloc(2 * (size_t)n * sizeof *all);
    if (!all) return -1;
    memcpy(all, fA, (size_t)n * sizeof *all);
    memcpy(all + n, fB, (size_t)n * sizeof *all);
    double V = gsl_stats_variance(all, 1, 2 * (size_t)n);
    free(all);
    for (int i = 0; i < d; i++) {
        const double *fi = fAB + (size_t)i * (size_t)n;
        double vi = 0, vti = 0;
        for (int j = 0; j < n; j++) {
            vi += fB[j] * (fi[j] - fA[j]);
            vti += (fA[j] - fi[j]) * (fA[j] - fi[j]);
        }
        if (S) S[i] = V > 0 ? vi / n / V : NAN;
        if (ST) ST[i] = V > 0 ? vti / (2.0 * n) / V : NAN;
    }
    return 0;
}
