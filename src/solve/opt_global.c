/* opt_global.c: the optimizer's global search (opt_global.h).
 *
 * Strategy: deterministic multistart of SLSQP local runs (opt_local.h). The starts are, in order: the
 * problem's extra starts (for the hand: named patterns of the scene, the previous case's optimum), the
 * corners all-off (y = 0) and all-at-bound (y = 1), then nstarts points of the Sobol sequence in
 * [0, 1]^n (GSL's gsl_qrng_sobol, a low-discrepancy sequence: its first points fill the box evenly, the
 * first being the centre, and the same n always gives the same points, so the same problem gives the
 * same answer bit for bit). skip Sobol points are passed over first (opt_task.c: seed > 1 skips
 * (seed - 1) 2 nstarts points, so another seed is an independent check).
 *   Why not NLopt's global algorithms (tried on the lateral-pinch force optimization, with the same
 *   static evaluation and constraints): ISRES, the one that takes nonlinear constraints, stayed well
 *   short of this multistart's force after several times its evaluations; AGS refused the constraints
 *   (NLOPT_INVALID_ARGS, NLopt 2.7); MLSL-LDS takes bounds only, and wrapping it in AUGLAG turns the
 *   constraints back into penalties.
 * Certificate: after the extra starts and the first nstarts Sobol points the best feasible point is
 *   noted (figure_half); nstarts further Sobol points are then run. converged = 1 when the optimum
 *   moved by less than CERT_REL (1 %) of itself, or by less than cert_abs. Distinct optima: the
 *   feasible end points of all local runs, grouped greedily from the best by max-norm distance in y >
 *   distinct; optima = their number.
 * Stage 2, minimum effort (the paper's "minimum required activation"): from each distinct stage-1
 *   optimum within qtol of the best (at most STAGE2_MAX_RUNS), the least sum y^2 with E <= E_best +
 *   qtol (opt_local.c). Alternatives: the optima within qtol of the best and the stage-2 answers,
 *   grouped by distinct; alternatives = groups - 1.
 * Memory: the end points of every run (up to MAX_ENDS) live in a struct search allocated per call, so the
 * search keeps nothing between calls and two searches do not share anything. */
#include "opt_global.h"
#include "opt_local.h"
#include <gsl/gsl_qrng.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define EFFORT_FRACTION 0.01            /* the stage-1 effort term costs at most this of qtol */
#define STAGE2_MAX_RUNS 4               /* distinct stage-1 optima refined for minimum effort */
#define CERT_REL 0.01                   /* the certificate: doubling the starts moves the optimum < 1 % */
#define LOCAL_MAXEVAL(n) (40 + 8 * (n)) /* SLSQP iterations per local run (each n + 1 evaluations) */
#define MAX_ENDS (OPT_MAX_EXTRA + 2 + 2 * 256)
#define MAX_GROUP (OPT_MAX_OPTIMA + STAGE2_MAX_RUNS + 1)

_Static_assert(OPT_MAX_EXTRA + 2 <= 16, "extra starts and corners");

/* One search's working state: the local runs' evaluation cache and the points it gathers. */
struct search {
    struct opt_core core;
    struct opt_point ends[MAX_ENDS]; /* the feasible end points of the stage-1 runs */
    int nends;
    struct opt_point stage2[STAGE2_MAX_RUNS];
    int nstage2;
    struct opt_point grp[MAX_GROUP]; /* solutions of the best quality, grouped */
};

static double maxnorm(const double *a, const double *b, int n)
{
    double d = 0;
    for (int i = 0; i < n; i++) d = fmax(d, fabs(a[i] - b[i]));
    return d;
}

/* Greedy grouping of points by max-norm distance: keep p unless it lies within d of a kept one. */
static int add_distinct(struct opt_point *set, int *nset, int cap, const struct opt_point *p, int n, double d)
{
    for (int j = 0; j < *nset; j++)
        if (maxnorm(set[j].y, p->y, n) <= d) return 0;
    if (*nset < cap) set[(*nset)++] = *p;
    return 1;
}

static int malformed(const struct opt_problem *P)
{
    return P->n < 1 || P->n > MUS_COUNT || P->nres < 0 || P->nres > OPT_MAX_RES || P->ncons < 0 ||
           P->ncons > OPT_MAX_CONS || P->nstarts < 1 || P->nstarts > 256 || P->nextra < 0 ||
           P->nextra > OPT_MAX_EXTRA || !(P->qtol > 0) || !P->eval;
}

/* Stage 1: the extra starts, the corners and nstarts Sobol points (figure_half noted), then nstarts
 * more. The feasible end points go to S->ends; the best one is returned (ok = 0: none). */
static struct opt_point run_starts(struct search *S, struct opt_local *o1, gsl_qrng *q, struct opt_outcome *out)
{
    const struct opt_problem *P = S->core.P;
    const int n = P->n;
    for (int k = 0; k < P->skip; k++) {
        double dummy[MUS_COUNT];
        gsl_qrng_get(q, dummy);
    }
    struct opt_point best = {0};
    best.obj = HUGE_VAL;
    const int nfirst = P->nextra + 2 + P->nstarts, nall = nfirst + P->nstarts;
    for (int s = 0; s < nall && s < MAX_ENDS; s++) {
        double y0[MUS_COUNT];
        if (s < P->nextra) memcpy(y0, P->extra[s], n * sizeof *y0);
        else if (s < P->nextra + 2)
            for (int i = 0; i < n; i++) y0[i] = s - P->nextra;
        else gsl_qrng_get(q, y0);
        struct opt_point e = opt_core_stage1(&S->core, o1, y0);
        out->starts_run++;
        if (e.ok) {
            S->ends[S->nends++] = e;
            if (e.obj < best.obj) best = e;
        }
        if (s == nfirst - 1) out->figure_half = best.ok ? best.figure : NAN;
    }
    return best;
}

/* The distinct local optima into out->rep, best first (selection order: least objective first). */
static void group_optima(struct search *S, struct opt_outcome *out)
{
    const struct opt_problem *P = S->core.P;
    for (int pass = 0; pass < S->nends; pass++) {
        int k = -1;
        for (int j = 0; j < S->nends; j++)
            if (S->ends[j].ok && (k < 0 || S->ends[j].obj < S->ends[k].obj)) k = j;
        if (k < 0) break;
        add_distinct(out->rep, &out->optima, OPT_MAX_OPTIMA, &S->ends[k], P->n, P->distinct);
        S->ends[k].ok = 0;
    }
}

/* Stage 2: least sum y^2 within qtol of the best, from each distinct optimum of that quality (without
 * stage 2: the least-effort optimum of that quality). out->chosen gets the answer. */
static int least_effort(struct search *S, struct opt_outcome *out, struct hs_error *err)
{
    const struct opt_problem *P = S->core.P;
    const int n = P->n;
    const double limit = out->best.obj + P->qtol;
    struct opt_point chosen = out->best;
    if (P->stage2) {
        struct opt_local *o2 = opt_core_solver(&S->core, 2, LOCAL_MAXEVAL(n));
        if (!o2) return hs_fail(err, HS_EINTERNAL, "", 0, "nlopt", "optimization: cannot create the optimizer");
        for (int j = 0; j < out->optima && S->nstage2 < STAGE2_MAX_RUNS; j++) {
            const struct opt_point *r = &out->rep[j];
            if (r->obj > limit) continue;
            struct opt_point e = opt_core_stage2(&S->core, o2, r, limit);
            S->stage2[S->nstage2++] = e;
            if (opt_sumsq(e.y, n) < opt_sumsq(chosen.y, n)) chosen = e;
        }
        opt_local_free(o2);
    } else {
        for (int j = 0; j < out->optima; j++)
            if (out->rep[j].obj <= limit && opt_sumsq(out->rep[j].y, n) < opt_sumsq(chosen.y, n)) chosen = out->rep[j];
    }
    out->chosen = chosen;
    return HS_OK;
}

/* Alternatives: distinct solutions of the best quality, beyond the chosen one, and their spread. */
static void alternatives(struct search *S, struct opt_outcome *out)
{
    const struct opt_problem *P = S->core.P;
    const int n = P->n;
    int ngrp = 0;
    S->grp[ngrp++] = out->chosen;
    for (int k = 0; k < out->optima + S->nstage2; k++) {
        const struct opt_point *p = k < out->optima ? &out->rep[k] : &S->stage2[k - out->optima];
        if (p->obj > out->best.obj + P->qtol) continue;
        add_distinct(S->grp, &ngrp, MAX_GROUP, p, n, P->distinct);
    }
    out->alternatives = ngrp - 1;
    for (int a = 0; a < ngrp; a++)
        for (int b = a + 1; b < ngrp; b++)
            out->alternative_spread = fmax(out->alternative_spread, maxnorm(S->grp[a].y, S->grp[b].y, n));
}

int opt_global(const struct opt_problem *P, struct opt_outcome *out, struct hs_error *err)
{
    memset(out, 0, sizeof *out);
    if (malformed(P))
        return hs_fail(err, HS_EINPUT, "", 0, "problem", "optimization: malformed problem (n = %d)", P->n);
    const int n = P->n;
    struct search *S = calloc(1, sizeof *S); /* large (every run's end point): the heap, not the stack */
    struct opt_local *o1 = NULL;
    gsl_qrng *q = NULL;
    if (S) {
        S->core.P = P;
        S->core.w_effort = P->no_effort ? 0 : EFFORT_FRACTION * P->qtol / n;
        o1 = opt_core_solver(&S->core, 1, LOCAL_MAXEVAL(n));
        q = gsl_qrng_alloc(gsl_qrng_sobol, (unsigned)n);
    }
    if (!S || !o1 || !q) {
        opt_local_free(o1);
        if (q) gsl_qrng_free(q);
        free(S);
        return hs_fail(err, HS_EINTERNAL, "", 0, "nlopt", "optimization: cannot create the optimizer");
    }
    struct opt_point best = run_starts(S, o1, q, out);
    opt_local_free(o1);
    gsl_qrng_free(q);
    int rc = HS_OK;
    if (!best.ok) {
        rc = hs_fail(err, HS_ENUMERIC, "", 0, "optimization",
                     "optimization: none of %d starts reached a feasible activation pattern (every constraint "
                     "met and a converged static posture)",
                     out->starts_run);
    } else {
        out->best = best;
        double f = best.figure, h = out->figure_half;
        out->converged = isfinite(h) && fabs(f - h) <= CERT_REL * fabs(h) + P->cert_abs;
        group_optima(S, out);
        rc = least_effort(S, out, err);
        if (!rc) alternatives(S, out);
    }
    out->evaluations = S->core.evaluations;
    free(S);
    return rc;
}
