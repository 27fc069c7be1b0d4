/* opt_local.h: the optimizer's local solve (docs/model.md, "Finding activations: the optimizer"): NLopt's
 * SLSQP behind a small handle (opt_local.c is the one file that includes <nlopt.h>), and the local runs
 * of the activation search on an opt_problem (opt_global.h): the evaluation of a point with its
 * forward-difference Jacobians, the stage-1 objective (the residuals' squares and the effort term), the
 * stage-2 objective (the effort alone, the quality as a constraint) and the switch-off of idle muscles.
 * Everything a run changes lives in the caller's struct opt_core, so searches in several threads do
 * not meet. Internal to the optimizer (opt_global.c, opt_lsq.c). */
#ifndef HANDSIM_OPT_LOCAL_H
#define HANDSIM_OPT_LOCAL_H

#include "opt_global.h"

/* ---- SLSQP (NLopt's NLOPT_LD_SLSQP) on a box, with or without inequality constraints ---- */
typedef double (*opt_local_fn)(unsigned n, const double *x, double *grad, void *data);
typedef void (*opt_local_cons_fn)(unsigned m, double *out, unsigned n, const double *x, double *grad, void *data);
struct opt_local_spec {
    int n;                 /* variables */
    const double *lo, *hi; /* [n] bounds */
    opt_local_fn f;        /* the objective to minimise (NLopt's signature) */
    void *f_data;
    int m;                  /* inequality constraints c(x) <= 0 (0: none) */
    opt_local_cons_fn cons; /* all m at once (NLopt's mconstraint) */
    void *cons_data;
    const double *cons_tol;              /* [m] */
    double ftol_abs, ftol_rel, xtol_abs; /* stopping tolerances; 0: not used */
    int maxeval;                         /* objective evaluations per run */
};
struct opt_local;                                                   /* one configured solver, run from many starts */
struct opt_local *opt_local_create(const struct opt_local_spec *s); /* NULL: out of memory */
void opt_local_free(struct opt_local *o);                           /* NULL: nothing */
/* One run from x (in), its end point in x (out). The callers keep their own best point, seen in their
 * callbacks, so NLopt's return code and final value are not needed. */
void opt_local_run(struct opt_local *o, double *x);

/* ---- the local runs of the activation search ---- */
struct opt_core {
    const struct opt_problem *P;
    int evaluations;
    /* the last point evaluated with its Jacobians (NLopt asks for the objective and the
     * constraints at the same y one after the other) */
    double y[MUS_COUNT];
    int valid, has_jac;
    struct opt_point pt;
    double res[OPT_MAX_RES], cons[OPT_MAX_CONS];
    double Jr[OPT_MAX_RES][MUS_COUNT], Jc[OPT_MAX_CONS][MUS_COUNT];
    /* the current local run */
    int stage;                 /* 1: quality; 2: minimum effort */
    double w_effort;           /* stage-1 effort weight per unit y^2 */
    double limit_sqrt;         /* stage 2: sqrt(E_best + qtol) */
    struct opt_point run_best; /* stage 1: least objective + effort; stage 2: least sum y^2 */
    double run_best_val;
};

double opt_sumsq(const double *y, int n);
int opt_feasible(const struct opt_point *p); /* evaluated, and every constraint <= OPT_FEAS_TOL */
/* A solver for stage 1 or 2 of c's problem (c must outlive it); NULL: out of memory. */
struct opt_local *opt_core_solver(struct opt_core *c, int stage, int maxeval);
/* One stage-1 run from y0: its best feasible point, or ok = 0. */
struct opt_point opt_core_stage1(struct opt_core *c, struct opt_local *o, const double *y0);
/* One stage-2 run from the stage-1 optimum r: the least sum y^2 with objective <= limit_obj (and every
 * constraint met), idle muscles then switched off; never worse in effort than r. */
struct opt_point opt_core_stage2(struct opt_core *c, struct opt_local *o, const struct opt_point *r, double limit_obj);

#endif
