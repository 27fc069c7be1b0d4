/* opt_lsq.c: bounded least squares (opt_lsq.h).
 *
 * The same local method as the activation search, NLOPT_LD_SLSQP, here with bounds only: it takes the
 * box natively and its quasi-Newton model handles the strong correlations of an exponential law's
 * scale and rate. The variables are scaled to u in [0, 1]^n (x = lo + u (hi - lo)) so that one step
 * and one tolerance fit every parameter. Gradient 2 J^T res with J by central differences of step
 * LSQ_FD_STEP_U in u (one-sided at a bound): differencing the residuals, not S, keeps the gradient
 * accurate down to a perfect fit. Starts: the caller's x (a good guess from the data), then nstarts
 * points of the Sobol sequence in the box (deterministic, so a fit is reproducible bit for bit). */
#include "opt_lsq.h"
#include "opt_local.h"
#include <gsl/gsl_qrng.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define LSQ_FD_STEP_U 1e-7
#define LSQ_PENALTY 1e30 /* S the search sees where the residuals cannot be evaluated */

struct lsq_core {
    const struct opt_lsq *P;
    double *res, *res1; /* [nres] */
    int evaluations;
    double best_ssr;
    double best_u[OPT_LSQ_MAX_N];
};

static void lsq_x(const struct opt_lsq *P, const double *u, double *x)
{
    for (int i = 0; i < P->n; i++) x[i] = P->lo[i] + fmin(fmax(u[i], 0), 1) * (P->hi[i] - P->lo[i]);
}

/* S at u into *ssr and the residuals into res; 0 when u cannot be evaluated. */
static int lsq_eval(struct lsq_core *c, const double *u, double *res, double *ssr)
{
    double x[OPT_LSQ_MAX_N];
    lsq_x(c->P, u, x);
    c->evaluations++;
    if (!c->P->residuals(c->P->ctx, x, res)) return 0;
    double s = 0;
    for (int j = 0; j < c->P->nres; j++) s += res[j] * res[j];
    *ssr = s;
    return isfinite(s);
}

static double lsq_f(unsigned un, const double *u, double *grad, void *data)
{
    struct lsq_core *c = data;
    const int n = (int)un, m = c->P->nres;
    double s;
    if (!lsq_eval(c, u, c->res, &s)) {
        if (grad) memset(grad, 0, n * sizeof *grad);
        return LSQ_PENALTY;
    }
    if (s < c->best_ssr) {
        c->best_ssr = s;
        for (int i = 0; i < n; i++) c->best_u[i] = fmin(fmax(u[i], 0), 1);
    }
    if (!grad) return s;
    double *rp = c->res1, *rm = c->res1 + m;
    for (int i = 0; i < n; i++) {
        double up[OPT_LSQ_MAX_N], um[OPT_LSQ_MAX_N], sp, sm;
        memcpy(up, u, n * sizeof *u);
        memcpy(um, u, n * sizeof *u);
        up[i] = fmin(u[i] + LSQ_FD_STEP_U, 1);
        um[i] = fmax(u[i] - LSQ_FD_STEP_U, 0);
        /* J_ji = (res_j(up) - res_j(um)) / (up - um), with res(u) itself at a bound */
        int okp = up[i] == u[i] ? (memcpy(rp, c->res, m * sizeof *rp), 1) : lsq_eval(c, up, rp, &sp);
        int okm = um[i] == u[i] ? (memcpy(rm, c->res, m * sizeof *rm), 1) : lsq_eval(c, um, rm, &sm);
        grad[i] = 0;
        if (!okp || !okm) continue; /* a neighbour that cannot be evaluated: no slope known */
        for (int j = 0; j < m; j++) grad[i] += 2 * c->res[j] * (rp[j] - rm[j]);
        grad[i] /= up[i] - um[i];
    }
    return s;
}

/* The local runs from u0 and nstarts Sobol points; each run's own best S into end_ssr, the best over
 * all runs kept in c. */
static void lsq_runs(struct lsq_core *c, struct opt_local *o, gsl_qrng *q, const double *u0, double *end_ssr,
                     struct opt_lsq_result *r)
{
    const struct opt_lsq *P = c->P;
    const int n = P->n;
    for (int s = 0; s <= P->nstarts; s++) {
        double u[OPT_LSQ_MAX_N];
        if (s == 0) memcpy(u, u0, n * sizeof *u);
        else gsl_qrng_get(q, u);
        double before = c->best_ssr;
        c->best_ssr = HUGE_VAL; /* this run's own best, then merged */
        double keep_u[OPT_LSQ_MAX_N];
        memcpy(keep_u, c->best_u, sizeof keep_u);
        opt_local_run(o, u);
        end_ssr[s] = c->best_ssr;
        if (before <= c->best_ssr) {
            c->best_ssr = before;
            memcpy(c->best_u, keep_u, sizeof keep_u);
        }
        r->starts_run++;
    }
}

int opt_least_squares(const struct opt_lsq *P, double *x, struct opt_lsq_result *r, struct hs_error *err)
{
    memset(r, 0, sizeof *r);
    const int n = P->n;
    int ok = n >= 1 && n <= OPT_LSQ_MAX_N && P->nres >= 1 && P->residuals && P->lo && P->hi && P->nstarts >= 0 &&
             P->nstarts <= 256 && P->maxeval >= 0;
    for (int i = 0; ok && i < n; i++) ok = isfinite(P->lo[i]) && isfinite(P->hi[i]) && P->lo[i] < P->hi[i];
    if (!ok) return hs_fail(err, HS_EINPUT, "", 0, "problem", "least squares: malformed problem (n = %d)", n);
    struct lsq_core c = {.P = P, .best_ssr = HUGE_VAL};
    double lo[OPT_LSQ_MAX_N], hi[OPT_LSQ_MAX_N], u0[OPT_LSQ_MAX_N];
    for (int i = 0; i < n; i++) {
        lo[i] = 0, hi[i] = 1;
        u0[i] = fmin(fmax((x[i] - P->lo[i]) / (P->hi[i] - P->lo[i]), 0), 1);
    }
    struct opt_local_spec spec = {.n = n,
                                  .lo = lo,
                                  .hi = hi,
                                  .f = lsq_f,
                                  .f_data = &c,
                                  .ftol_rel = 1e-12,
                                  .xtol_abs = 1e-10,
                                  .maxeval = P->maxeval ? P->maxeval : 200 + 40 * n};
    c.res = malloc(3 * (size_t)P->nres * sizeof *c.res);
    struct opt_local *o = opt_local_create(&spec);
    gsl_qrng *q = P->nstarts > 0 ? gsl_qrng_alloc(gsl_qrng_sobol, (unsigned)n) : NULL;
    if (!c.res || !o || (P->nstarts > 0 && !q)) {
        free(c.res);
        opt_local_free(o);
        if (q) gsl_qrng_free(q);
        return hs_fail(err, HS_EINTERNAL, "", 0, "nlopt", "least squares: cannot create the optimizer");
    }
    c.res1 = c.res + P->nres;
    double end_ssr[257];
    lsq_runs(&c, o, q, u0, end_ssr, r);
    opt_local_free(o);
    if (q) gsl_qrng_free(q);
    free(c.res);
    r->evaluations = c.evaluations;
    if (!isfinite(c.best_ssr))
        return hs_fail(err, HS_ENUMERIC, "", 0, "least squares",
                       "least squares: the residuals could not be evaluated from any of %d starts", r->starts_run);
    for (int s = 0; s < r->starts_run; s++) r->starts_agree += end_ssr[s] <= c.best_ssr * (1 + 1e-6) + 1e-300;
    lsq_x(P, c.best_u, x);
    r->ssr = c.best_ssr;
    return HS_OK;
}
