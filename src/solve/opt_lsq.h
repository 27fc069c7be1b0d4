/* opt_lsq.h: bounded nonlinear least squares, for fitting a law to data (fitpassive.c), on the
 * optimizer's local method (opt_local.h: NLopt's SLSQP). */
#ifndef HANDSIM_OPT_LSQ_H
#define HANDSIM_OPT_LSQ_H

#include "error.h"

/* Bounded nonlinear least squares, for fitting a law to data (fitpassive.c): minimise
 * S(x) = sum_j res_j(x)^2 over lo <= x <= hi (every bound finite, lo < hi), n <= OPT_LSQ_MAX_N
 * variables, any number of residuals. residuals writes res[0..nres-1] and returns 1, or 0 when x
 * cannot be evaluated (the search then sees a penalty there). Local runs start from x (in) and
 * from nstarts Sobol points of the box; the least S found is returned in x (out). Reentrant: all
 * state lives in the call. Method and tolerances: opt_lsq.c. */
#define OPT_LSQ_MAX_N 16
struct opt_lsq {
    int n, nres;
    const double *lo, *hi; /* [n] bounds */
    int (*residuals)(void *ctx, const double *x, double *res);
    void *ctx;
    int nstarts; /* Sobol starts besides x (0..256) */
    int maxeval; /* objective evaluations per local run; 0: 200 + 40 n */
};
struct opt_lsq_result {
    double ssr;       /* S at the returned x */
    int evaluations;  /* calls of residuals, finite-difference probes included */
    int starts_run;   /* local runs (1 + nstarts) */
    int starts_agree; /* local runs that ended within 1e-6 relative of the best S */
};
/* HS_OK; HS_EINPUT for a malformed problem; HS_ENUMERIC when no start could be evaluated. */
int opt_least_squares(const struct opt_lsq *P, double *x, struct opt_lsq_result *r, struct hs_error *err);

#endif
