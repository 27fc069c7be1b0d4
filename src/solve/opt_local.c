/* opt_local.c: the optimizer's local solve (opt_local.h). The only NLopt user.
 *
 * Method: NLOPT_LD_SLSQP, with the objective as a sum of squared residuals (angles in deg or force in
 * N) whose gradient takes the Gauss-Newton form dE/dy = 2 sum_j res_j dres_j/dy, and the constraints
 * with their own gradients; both Jacobians by forward differences of step FD_STEP_Y (n probes, each a
 * warm static solve for the hand), stepping inwards at an upper bound. Differencing the residuals
 * instead of E keeps the gradient accurate right down to E = 0. SLSQP was chosen because, alone among
 * NLopt's gradient methods, it takes nonlinear inequality constraints directly; BOBYQA stalled short
 * of the optimum with 15 muscles, and MMA and CCSA needed several times the evaluations. A tiny effort
 * term w sum y^2 (w = EFFORT_FRACTION quality_tol / n, set by opt_global.c) keeps the 15-muscle
 * minimum isolated so the quasi-Newton model does not drift along a valley of equal E.
 *
 * Stage 2 (minimum effort): SLSQP minimises sum_i y_i^2 subject to sqrt(E(y)) <= sqrt(E_limit) and
 * every constraint of the problem. The quality constraint is on sqrt(E), the RMS-like error, because E
 * itself is flat at a reachable target. Every feasible point visited is a candidate, so the answer is
 * never worse in effort than the stage-1 optimum it starts from. */
#include "opt_local.h"
#include <math.h>
#include <nlopt.h>
#include <stdlib.h>
#include <string.h>

#define PENALTY 1e6    /* objective the search sees at a point it cannot evaluate */
#define FD_STEP_Y 1e-4 /* forward-difference step in scaled activation */

/* ---- SLSQP behind a handle ---- */

struct opt_local {
    nlopt_opt o;
};

struct opt_local *opt_local_create(const struct opt_local_spec *s)
{
    struct opt_local *h = malloc(sizeof *h);
    if (!h) return NULL;
    h->o = nlopt_create(NLOPT_LD_SLSQP, (unsigned)s->n);
    if (!h->o) {
        free(h);
        return NULL;
    }
    nlopt_set_lower_bounds(h->o, s->lo);
    nlopt_set_upper_bounds(h->o, s->hi);
    if (s->xtol_abs > 0) nlopt_set_xtol_abs1(h->o, s->xtol_abs);
    nlopt_set_maxeval(h->o, s->maxeval);
    nlopt_set_min_objective(h->o, s->f, s->f_data);
    if (s->ftol_abs > 0) nlopt_set_ftol_abs(h->o, s->ftol_abs);
    if (s->ftol_rel > 0) nlopt_set_ftol_rel(h->o, s->ftol_rel);
    if (s->m > 0) nlopt_add_inequality_mconstraint(h->o, (unsigned)s->m, s->cons, s->cons_data, s->cons_tol);
    return h;
}

void opt_local_free(struct opt_local *o)
{
    if (!o) return;
    nlopt_destroy(o->o);
    free(o);
}

void opt_local_run(struct opt_local *o, double *x)
{
    double f;
    nlopt_optimize(o->o, x, &f);
}

/* ---- the activation search's local runs ---- */

double opt_sumsq(const double *y, int n)
{
    double s = 0;
    for (int i = 0; i < n; i++) s += y[i] * y[i];
    return s;
}

int opt_feasible(const struct opt_point *p) { return p->ok && p->worst_cons <= OPT_FEAS_TOL; }

/* The Jacobians of the residuals and constraints at c->y by forward differences, stepping inwards at
 * an upper bound (and outwards when the inward neighbour cannot be evaluated); a column whose
 * neighbours both fail is zero. */
static void core_jacobians(struct opt_core *c)
{
    const struct opt_problem *P = c->P;
    const int n = P->n;
    const double *y = c->y;
    for (int i = 0; i < n; i++) {
        double res1[OPT_MAX_RES], cons1[OPT_MAX_CONS], fig1, st1[OPT_MAX_STATE];
        int ok1 = 0;
        double h = 0;
        for (int side = 0; side < 2 && !ok1 && c->pt.ok; side++) {
            h = (y[i] + FD_STEP_Y <= 1) == (side == 0) ? FD_STEP_Y : -FD_STEP_Y;
            double yp[MUS_COUNT];
            memcpy(yp, y, n * sizeof *y);
            yp[i] += h;
            if (yp[i] < 0 || yp[i] > 1) continue;
            ok1 = P->eval(P->ctx, yp, 1, res1, cons1, &fig1, st1);
            c->evaluations++;
        }
        for (int j = 0; j < P->nres; j++) c->Jr[j][i] = ok1 ? (res1[j] - c->res[j]) / h : 0;
        for (int k = 0; k < P->ncons; k++) c->Jc[k][i] = ok1 ? (cons1[k] - c->cons[k]) / h : 0;
    }
    c->has_jac = 1;
}

/* Evaluate the problem at y (clamped into the box) into c->pt; with jac, the Jacobians too. The last
 * point is cached: NLopt asks for the objective and the constraints at the same y in turn. */
static void core_eval(struct opt_core *c, const double *y_in, int jac)
{
    const struct opt_problem *P = c->P;
    const int n = P->n;
    double y[MUS_COUNT];
    for (int i = 0; i < n; i++) y[i] = fmin(fmax(y_in[i], 0), 1);
    if (c->valid && memcmp(y, c->y, n * sizeof *y) == 0 && (c->has_jac || !jac)) return;
    memcpy(c->y, y, n * sizeof *y);
    struct opt_point *p = &c->pt;
    memset(p, 0, sizeof *p);
    memcpy(p->y, y, n * sizeof *y);
    for (int k = 0; k < P->ncons; k++) c->cons[k] = 0;
    p->ok = P->eval(P->ctx, y, 0, c->res, c->cons, &p->figure, p->state);
    c->evaluations++;
    p->obj = 0;
    for (int j = 0; j < P->nres; j++) p->obj += c->res[j] * c->res[j];
    p->worst_cons = -HUGE_VAL;
    for (int k = 0; k < P->ncons; k++) p->worst_cons = fmax(p->worst_cons, c->cons[k]);
    if (P->ncons == 0) p->worst_cons = 0;
    p->ok = p->ok && isfinite(p->obj) && isfinite(p->worst_cons);
    c->valid = 1;
    c->has_jac = 0;
    if (jac) core_jacobians(c);
}

/* Stage 1: f = E + w sum y^2, gradient 2 J^T res + 2 w y; PENALTY where y cannot be evaluated. */
static double stage1_f(unsigned un, const double *y, double *grad, void *data)
{
    struct opt_core *c = data;
    const int n = (int)un;
    core_eval(c, y, grad != NULL);
    const struct opt_point *p = &c->pt;
    double f = p->ok ? p->obj + c->w_effort * opt_sumsq(p->y, n) : PENALTY;
    if (grad)
        for (int i = 0; i < n; i++) {
            double g = 0;
            for (int j = 0; j < c->P->nres && p->ok; j++) g += 2 * c->res[j] * c->Jr[j][i];
            grad[i] = g + 2 * c->w_effort * p->y[i];
        }
    if (opt_feasible(p) && f < c->run_best_val) {
        c->run_best_val = f;
        c->run_best = *p;
    }
    return f;
}

/* The problem's constraints (stage 1), or [sqrt(E) - limit, constraints] (stage 2). Where the
 * point cannot be evaluated every constraint reads 1 (violated). */
static void cons_f(unsigned m, double *out, unsigned un, const double *y, double *grad, void *data)
{
    struct opt_core *c = data;
    const int n = (int)un, off = c->stage == 2;
    core_eval(c, y, grad != NULL);
    const struct opt_point *p = &c->pt;
    if (off) {
        double rms = sqrt(p->obj);
        out[0] = p->ok ? rms - c->limit_sqrt : 1;
        if (grad)
            for (int i = 0; i < n; i++) {
                double g = 0; /* d sqrt(E)/dy = J^T res / |res|; 0 at a zero residual */
                for (int j = 0; j < c->P->nres && p->ok && rms > 0; j++) g += c->res[j] * c->Jr[j][i] / rms;
                grad[i] = g;
            }
        if (opt_feasible(p) && rms <= c->limit_sqrt) {
            double e = opt_sumsq(p->y, n);
            if (e < c->run_best_val) {
                c->run_best_val = e;
                c->run_best = *p;
            }
        }
    }
    for (int k = 0; k + off < (int)m; k++) {
        out[k + off] = p->ok ? c->cons[k] : 1;
        if (grad)
            for (int i = 0; i < n; i++) grad[(k + off) * n + i] = p->ok ? c->Jc[k][i] : 0;
    }
}

/* Stage 2: minimise sum y^2 (the model enters through the constraints). */
static double stage2_f(unsigned un, const double *y, double *grad, void *data)
{
    (void)data;
    if (grad)
        for (unsigned i = 0; i < un; i++) grad[i] = 2 * y[i];
    return opt_sumsq(y, (int)un);
}

struct opt_local *opt_core_solver(struct opt_core *c, int stage, int maxeval)
{
    const int n = c->P->n, m = c->P->ncons + (stage == 2);
    double lo[MUS_COUNT], hi[MUS_COUNT], tol[OPT_MAX_CONS + 1];
    for (int i = 0; i < n; i++) lo[i] = 0, hi[i] = 1;
    for (int k = 0; k < m; k++) tol[k] = 1e-9;
    struct opt_local_spec s = {
        .n = n,
        .lo = lo,
        .hi = hi,
        .f = stage == 1 ? stage1_f : stage2_f,
        .f_data = c,
        .m = m,
        .cons = cons_f,
        .cons_data = c,
        .cons_tol = tol,
        .ftol_abs = stage == 1 ? 1e-4 * c->P->qtol : 1e-8,
        .xtol_abs = 1e-6,
        .maxeval = maxeval,
    };
    return opt_local_create(&s);
}

struct opt_point opt_core_stage1(struct opt_core *c, struct opt_local *o, const double *y0)
{
    double y[MUS_COUNT];
    memcpy(y, y0, c->P->n * sizeof *y);
    c->stage = 1;
    c->run_best_val = HUGE_VAL;
    memset(&c->run_best, 0, sizeof c->run_best);
    opt_local_run(o, y);
    return c->run_best;
}

/* After stage 2: each muscle switched off in turn, largest first, kept off when the quality holds
 * (objective <= limit, feasible); repeated until no muscle can go. SLSQP on finite differences can
 * stall where the objective is flat in a muscle (a thumb muscle in a finger task), and a muscle that
 * does nothing must not be reported as needed. Works on c->run_best. */
static void switch_off_idle(struct opt_core *c, int n, double limit)
{
    for (int pass = 0; pass < n; pass++) {
        int tried[MUS_COUNT] = {0}, improved = 0;
        while (!improved) {
            int k = -1;
            for (int i = 0; i < n; i++)
                if (!tried[i] && c->run_best.y[i] > 0 && (k < 0 || c->run_best.y[i] > c->run_best.y[k])) k = i;
            if (k < 0) break;
            tried[k] = 1;
            double yt[MUS_COUNT];
            memcpy(yt, c->run_best.y, n * sizeof *yt);
            yt[k] = 0;
            core_eval(c, yt, 0);
            if (opt_feasible(&c->pt) && c->pt.obj <= limit) {
                c->run_best = c->pt;
                improved = 1;
            }
        }
        if (!improved) break;
    }
}

struct opt_point opt_core_stage2(struct opt_core *c, struct opt_local *o, const struct opt_point *r, double limit_obj)
{
    const int n = c->P->n;
    double y[MUS_COUNT];
    memcpy(y, r->y, n * sizeof *y);
    c->limit_sqrt = sqrt(limit_obj);
    c->stage = 2;
    c->run_best = *r;
    c->run_best_val = opt_sumsq(r->y, n);
    opt_local_run(o, y);
    switch_off_idle(c, n, limit_obj);
    return c->run_best;
}
