/* opt_global.h: the optimizer's global search (docs/model.md, "Finding activations: the optimizer"), on
 * any smooth bounded problem (opt_task.c builds one from the hand; tests use analytic ones): minimise
 * sum_j res_j(y)^2 over y in [0, 1]^n subject to cons_k(y) <= 0, by a deterministic multistart of local
 * runs (opt_local.h), a convergence certificate, the distinct local optima, a minimum-effort stage and
 * the alternatives of the same quality. The method is described in opt_global.c. Reentrant: all the
 * search's state lives in the call (and in eval's ctx, which is the caller's), so two searches may run
 * at once in two threads. */
#ifndef HANDSIM_OPT_GLOBAL_H
#define HANDSIM_OPT_GLOBAL_H

#include "error.h"
#include "hand.h"

#define OPT_MAX_EXTRA 8 /* extra starts a problem (or a task) may name */
#define OPT_MAX_RES 8
#define OPT_MAX_CONS 36
#define OPT_MAX_STATE 8
#define OPT_MAX_OPTIMA 64 /* distinct local optima kept */
#define OPT_FEAS_TOL 1e-6 /* a constraint (rad or N) counts as met below this */

/* eval writes the residuals, the constraints and a "figure" (the quantity the certificate compares,
 * e.g. a force) and returns 1, or 0 when the point cannot be evaluated (a failed static solve).
 * probe = 1 marks the finite-difference neighbours of the last probe = 0 point. */
struct opt_problem {
    int n, nres, ncons;
    int (*eval)(void *ctx, const double *y, int probe, double *res, double *cons, double *figure,
                double state[OPT_MAX_STATE]); /* state: kept with the point (the posture) */
    void *ctx;
    double qtol;     /* objective tolerance of "the same quality" and of stage 2 */
    double cert_abs; /* certificate: figures closer than this also agree */
    int nstarts;     /* Sobol starts in the first half */
    int skip;        /* Sobol points skipped before the first */
    int nextra;      /* starts tried first (y, n each) */
    const double (*extra)[MUS_COUNT];
    int stage2;      /* 1: minimise sum y^2 within qtol of the best objective */
    int no_effort;   /* 1: no effort term in stage 1 (the objective alone) */
    double distinct; /* max-norm distance in y that makes two optima distinct */
};
struct opt_point {
    double y[MUS_COUNT];
    double obj; /* sum res^2 */
    double figure;
    double worst_cons; /* max_k cons_k (<= 0: feasible) */
    double state[OPT_MAX_STATE];
    int ok;
};
struct opt_outcome {
    struct opt_point best;                /* stage 1: the least objective among feasible points */
    struct opt_point chosen;              /* after stage 2: least sum y^2 within qtol of best.obj */
    struct opt_point rep[OPT_MAX_OPTIMA]; /* distinct local optima (rep[0..optima-1]), best first */
    int optima;
    double figure_half; /* best.figure over the first half of the starts */
    int converged;
    int alternatives;          /* distinct solutions within qtol of the best, beyond chosen */
    double alternative_spread; /* in y */
    int evaluations, starts_run;
};
/* HS_OK, or HS_ENUMERIC when no start reached a feasible evaluated point. */
int opt_global(const struct opt_problem *P, struct opt_outcome *out, struct hs_error *err);

#endif
