/* optimize.c: activations for a posture or a grip force (MODEL.md, "Finding activations:
 * optimization"; seed paper Eqs. 3-5), and the one-muscle sensitivity sweep. The only NLopt user.
 *
 * Variables. The optimizer works on y_i = alpha_i / act_max in [0, 1], so that every variable has
 * the same unit range whatever the bound; muscles outside free_muscle stay at base_act.
 *
 * One evaluation = one static solve (statics.h) at the trial activations, warm-started from the
 * posture of the previous converged evaluation (a step of the optimizer changes the posture
 * little, so Newton needs two or three iterations instead of ten or more). If the warm solve does
 * not converge it is retried from the base posture (the equilibrium at base_act); if that fails
 * too the point is marked failed and its value is the objective at the unconverged posture plus
 * PENALTY, so that a failed static solve is never mistaken for a good point, and it is never
 * reported (the reported answer is always a converged posture).
 *
 * Stage 1: quality. Minimise  f(y) = E(y) + w sum_i y_i^2,  E = Eq. 3 (deg^2) or Eq. 4 (N^2), by
 * NLOPT_LD_SLSQP from nstarts points (start 0 the centre of the box, the others uniform in the box
 * from a splitmix64 stream seeded by `seed`, so the same seed gives the same answer).
 *   Why SLSQP with Gauss-Newton gradients: E is a sum of squared residuals (angles or force) that
 *   are smooth in y away from contact onsets and hard stops, and each costs a full static solve.
 *   The gradient dE/dy = 2 sum_j res_j dres_j/dy takes the residual Jacobian by forward
 *   differences (n warm static solves, each two or three Newton iterations), which stays
 *   accurate right down to E = 0; SLSQP's quasi-Newton model then converges superlinearly and
 *   handles the bounds (Eq. 5) natively, never leaving them. Tried on this model and rejected:
 *   NLOPT_LN_BOBYQA (derivative-free) is as good with 3-4 muscles but with 15 it stalls at
 *   E ~ 0.01 deg^2 and runs out of evaluations: its interpolation model cannot resolve the
 *   rank-8 curvature in 15 dimensions, which is the paper's non-convergence; a forward difference
 *   of E itself (instead of the residuals) is dominated by the curvature term near the minimum
 *   and stalls SLSQP the same way; MMA and CCSA converge but take 2-3 times the evaluations.
 *   A local method is enough because the multistart provides the globality and, as the paper
 *   found, the interesting failure is non-uniqueness, not a rugged landscape.
 *   The effort term w sum y^2 (w = 0.01 quality_tol / nfree, so it can cost at most 1% of
 *   quality_tol) makes the minimum isolated when there are more muscles than target DoFs (the
 *   15-muscle problem is a valley of solutions of equal E): the quasi-Newton model stays
 *   positive definite along the valley and the search stops instead of drifting along it.
 * Stage 2: minimum effort (the paper's "minimum required activation"). From each distinct stage-1
 *   solution of the best quality, NLOPT_LN_COBYLA minimises sum_i alpha_i subject to
 *       sqrt(E(y)) <= sqrt(E_best + quality_tol),
 *   a constrained problem that a lexicographic penalty would only approximate (its weight trades
 *   quality for effort in a way that depends on the problem's scale). COBYLA is NLopt's
 *   derivative-free method with nonlinear inequality constraints. The constraint is written on
 *   sqrt(E), the RMS-like error, because E itself is flat at a reachable target (zero gradient at
 *   E = 0), which would make the feasible tube hard to follow for a linear-model method. Every
 *   feasible point COBYLA visits is a candidate, so its answer is never worse than the stage-1 one.
 * Non-uniqueness: the stage-1 optima within quality_tol of the best and the stage-2 answers are
 *   grouped greedily, starting from the reported one, by max-norm distance in activation >
 *   DISTINCT_ACT; alternatives = groups - 1, alternative_spread = the largest max-norm distance
 *   between group representatives.
 *
 * Force (Eq. 4) is the sum of the normal forces of the pads in force_pad_mask (0: the index pads,
 * the grip). With stable_dof_set, a posture with stable_dof outside its physiological range is
 * refused: it is treated like a failed static solve (penalised, never reported).
 * Defaults: nstarts 0 -> 8; quality_tol 0 -> 0.05 deg^2 (position) or 1e-4 N^2 (force).
 *
 * Sensitivity (EXPERIMENTS.md, "sensitivity"): each muscle alone from 0 to 100 % in nsteps equal
 * steps, the static posture at each step warm-started from the previous one; a muscle is in the
 * positive (negative) list of DoF d if its slope exceeds +SENS_MIN_SLOPE (is below -SENS_MIN_SLOPE). */
#include "optimize.h"
#include "statics.h"
#include <math.h>
#include <nlopt.h>
#include <stdint.h>
#include <string.h>

#define DEFAULT_NSTARTS 8
#define DEFAULT_QTOL_POS_DEG2 0.05
#define DEFAULT_QTOL_FORCE_N2 1e-4
#define PENALTY 1e6                      /* added to a failed point's objective (deg^2 or N^2) */
#define EFFORT_FRACTION 0.01             /* the effort term costs at most this fraction of quality_tol */
#define DISTINCT_ACT 0.05                /* max-norm distance (activation) that makes solutions distinct */
#define FD_STEP_Y 1e-4                  /* forward-difference step in scaled activation */
#define PROGRESS_EVERY 10                /* evaluations between progress calls */
#define STAGE2_MAX_RUNS 4                /* distinct stage-1 solutions refined for minimum effort */
#define SENS_MIN_SLOPE_RAD (0.1 * HS_DEG) /* per unit activation: below it a muscle "does not move" d */

/* ---- reproducible random numbers (splitmix64, Steele, Lea & Flood 2014) ---- */

static uint64_t splitmix64(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

static double uniform01(uint64_t *s) { return (double)(splitmix64(s) >> 11) * 0x1.0p-53; }

/* ---- objective ---- */

/* One evaluated point: scaled activations, pure objective, posture, force. */
struct point {
    double y[MUS_COUNT];
    double obj;                  /* E: deg^2 or N^2 */
    double sum_act;              /* sum of the free activations */
    double q_rad[DOF_COUNT];
    double force_N;
    int ok;                      /* the static solve converged */
};

struct evaluator {
    const struct opt_task *t;
    int n;                       /* nfree */
    double act_max;
    double qtol;
    double w_effort;             /* stage-1 effort weight, per unit y^2 */
    double q_warm[DOF_COUNT];    /* posture of the last converged evaluation */
    double q_base[DOF_COUNT];    /* equilibrium at base_act */
    int evaluations;
    double best_obj;             /* best E over converged points, for progress */
    /* the current local run */
    struct point run_best;       /* stage 1: least f; stage 2: least effort among feasible points */
    double run_best_f;
    double limit_sqrt;           /* stage 2: sqrt(E_best + qtol) */
};

/* The objective of a static posture: Eq. 3 in deg^2 or Eq. 4 in N^2. */
static double task_objective(const struct opt_task *t, const double q_rad[DOF_COUNT], double force_N)
{
    if (t->kind == OPT_FORCE) {
        double e = t->target_force_N - force_N;
        return e * e;
    }
    double s = 0;
    for (int d = 0; d < DOF_COUNT; d++)
        if (t->target[d]) {
            double e = (t->target_rad[d] - q_rad[d]) / HS_DEG;
            s += e * e;
        }
    return s;
}

/* The force of Eq. 4: the normal forces of the task's pads (default: the index pads, the grip). */
static double task_force(const struct opt_task *t, const struct static_result *sr)
{
    if (!t->force_pad_mask) return sr->grip_N;
    double f = 0;
    for (int k = 0; k < PAD_COUNT; k++)
        if (t->force_pad_mask & (1u << k)) f += sr->pad_normal_N[k];
    return f;
}

/* A posture the task refuses: stable_dof outside its physiological range (e.g. a hyperextended IP). */
static int refused(const struct opt_task *t, const double q_rad[DOF_COUNT])
{
    if (!t->stable_dof_set) return 0;
    int d = t->stable_dof;
    return q_rad[d] < t->m->rom_min_rad[d] || q_rad[d] > t->m->rom_max_rad[d];
}

static void activations_of(const struct evaluator *ev, const double *y, double act[MUS_COUNT])
{
    memcpy(act, ev->t->base_act, MUS_COUNT * sizeof *act);
    for (int i = 0; i < ev->n; i++) act[ev->t->free_muscle[i]] = fmin(fmax(y[i], 0), 1) * ev->act_max;
}

/* Static solve from q0; 1 if it converged to a finite posture. */
static int solve_from(const struct hand_model *m, const struct environment *env, const double act[MUS_COUNT],
                      const double q0[DOF_COUNT], struct static_result *sr)
{
    struct hs_error e = {0};
    if (statics_solve(m, env, act, q0, sr, &e) != HS_OK) return 0;
    return sr->converged;
}

static void evaluate(struct evaluator *ev, const double *y, struct point *p)
{
    const struct opt_task *t = ev->t;
    double act[MUS_COUNT];
    activations_of(ev, y, act);
    struct static_result sr;
    int ok = solve_from(t->m, t->env, act, ev->q_warm, &sr);
    if (!ok) ok = solve_from(t->m, t->env, act, ev->q_base, &sr);
    ev->evaluations++;
    memset(p, 0, sizeof *p);
    for (int i = 0; i < ev->n; i++) {
        p->y[i] = fmin(fmax(y[i], 0), 1);
        p->sum_act += p->y[i] * ev->act_max;
    }
    memcpy(p->q_rad, sr.q_rad, sizeof p->q_rad);
    p->force_N = task_force(t, &sr);
    p->obj = task_objective(t, sr.q_rad, p->force_N);
    p->ok = ok && isfinite(p->obj) && !refused(t, sr.q_rad);
    if (p->ok) {
        memcpy(ev->q_warm, sr.q_rad, sizeof ev->q_warm);
        if (p->obj < ev->best_obj) ev->best_obj = p->obj;
    }
    if (t->progress && ev->evaluations % PROGRESS_EVERY == 0)
        t->progress(t->progress_ctx, ev->evaluations, ev->best_obj);
}

/* The value the optimizer sees for a point (without the effort term). */
static double guarded(const struct point *p)
{
    if (p->ok) return p->obj;
    return (isfinite(p->obj) ? p->obj : 0) + PENALTY;
}

/* Stage 1: f = E + w sum y^2. */
static double stage1_value(struct evaluator *ev, unsigned n, const double *y, struct point *p)
{
    evaluate(ev, y, p);
    double f = guarded(p);
    for (unsigned i = 0; i < n; i++) f += ev->w_effort * p->y[i] * p->y[i];
    if (f < ev->run_best_f) { ev->run_best_f = f; ev->run_best = *p; }
    return f;
}

/* The residuals whose squares make E: target - posture in deg, or target - force in N. */
static int residuals(const struct opt_task *t, const struct point *p, double res[DOF_COUNT])
{
    if (t->kind == OPT_FORCE) {
        res[0] = t->target_force_N - p->force_N;
        return 1;
    }
    int k = 0;
    for (int d = 0; d < DOF_COUNT; d++)
        if (t->target[d]) res[k++] = (t->target_rad[d] - p->q_rad[d]) / HS_DEG;
    return k;
}

/* f and, when asked, its gradient in the Gauss-Newton form dE/dy = 2 sum_j res_j dres_j/dy: the
 * Jacobian of the residuals (angles or force) by forward differences, each a warm static solve.
 * Differencing the residuals instead of E keeps the gradient accurate near a zero-residual
 * minimum, where a forward difference of E itself is dominated by its curvature term. */
static double stage1_f(unsigned n, const double *y, double *grad, void *data)
{
    struct evaluator *ev = data;
    struct point p0;
    double f = stage1_value(ev, n, y, &p0);
    if (!grad) return f;
    double r0[DOF_COUNT], q_keep[DOF_COUNT];
    int nr = residuals(ev->t, &p0, r0);
    memcpy(q_keep, ev->q_warm, sizeof q_keep);
    for (unsigned i = 0; i < n; i++) {
        double yp[MUS_COUNT];
        memcpy(yp, y, n * sizeof *y);
        double h = y[i] + FD_STEP_Y <= 1 ? FD_STEP_Y : -FD_STEP_Y;
        yp[i] += h;
        memcpy(ev->q_warm, q_keep, sizeof q_keep);
        struct point p1;
        double f1 = stage1_value(ev, n, yp, &p1);
        if (p0.ok && p1.ok) {
            double r1[DOF_COUNT], g = 0;
            residuals(ev->t, &p1, r1);
            for (int j = 0; j < nr; j++) g += 2 * r0[j] * (r1[j] - r0[j]) / h;
            grad[i] = g + 2 * ev->w_effort * y[i];
        } else {
            grad[i] = (f1 - f) / h;   /* across a failed point: the penalty's own slope */
        }
    }
    memcpy(ev->q_warm, q_keep, sizeof q_keep);
    return f;
}


/* Stage 2: minimise the total (scaled) activation ... */
static double stage2_f(unsigned n, const double *y, double *grad, void *data)
{
    (void)grad;
    (void)data;
    double s = 0;
    for (unsigned i = 0; i < n; i++) s += y[i];
    return s;
}

/* ... subject to sqrt(E) - sqrt(E_best + qtol) <= 0. Keeps the least-effort feasible point. */
static double stage2_c(unsigned n, const double *y, double *grad, void *data)
{
    (void)n;
    (void)grad;
    struct evaluator *ev = data;
    struct point p;
    evaluate(ev, y, &p);
    double c = sqrt(guarded(&p)) - ev->limit_sqrt;
    if (p.ok && c <= 0 && p.sum_act < ev->run_best.sum_act) ev->run_best = p;
    return c;
}

static double maxnorm_act(const struct point *a, const struct point *b, int n, double act_max)
{
    double d = 0;
    for (int i = 0; i < n; i++) d = fmax(d, fabs(a->y[i] - b->y[i]) * act_max);
    return d;
}

static int check_task(const struct opt_task *t, struct hs_error *err)
{
    if (!t || !t->m) return hs_fail(err, HS_EINPUT, "", 0, "task", "optimization: no task or no model");
    if (t->kind != OPT_POSITION && t->kind != OPT_FORCE)
        return hs_fail(err, HS_EINPUT, "", 0, "kind", "optimization: unknown kind %d", (int)t->kind);
    if (t->nfree < 1 || t->nfree > MUS_COUNT)
        return hs_fail(err, HS_EINPUT, "", 0, "nfree", "optimization: nfree = %d, need 1..%d", t->nfree, MUS_COUNT);
    int seen[MUS_COUNT] = {0};
    for (int i = 0; i < t->nfree; i++) {
        int u = t->free_muscle[i];
        if (u < 0 || u >= MUS_COUNT)
            return hs_fail(err, HS_EINPUT, "", 0, "free_muscle", "optimization: muscle index %d out of range", u);
        if (seen[u]++)
            return hs_fail(err, HS_EINPUT, "", 0, hs_muscle_abbr[u], "optimization: muscle listed twice");
    }
    if (!(t->act_max > 0 && t->act_max <= 1))
        return hs_fail(err, HS_EINPUT, "", 0, "act_max", "optimization: act_max = %g, need (0, 1]", t->act_max);
    for (int u = 0; u < MUS_COUNT; u++)
        if (!(t->base_act[u] >= 0 && t->base_act[u] <= 1))
            return hs_fail(err, HS_EINPUT, "", 0, hs_muscle_abbr[u], "optimization: base activation %g not in [0, 1]",
                           t->base_act[u]);
    if (t->nstarts < 0) return hs_fail(err, HS_EINPUT, "", 0, "nstarts", "optimization: nstarts = %d < 0", t->nstarts);
    if (!(t->quality_tol >= 0) || !isfinite(t->quality_tol))
        return hs_fail(err, HS_EINPUT, "", 0, "quality_tol", "optimization: quality_tol = %g, need >= 0", t->quality_tol);
    if (t->force_pad_mask >> PAD_COUNT)
        return hs_fail(err, HS_EINPUT, "", 0, "force_pad_mask", "optimization: pad mask 0x%x names no pad", t->force_pad_mask);
    if (t->stable_dof_set && (t->stable_dof < 0 || t->stable_dof >= DOF_COUNT))
        return hs_fail(err, HS_EINPUT, "", 0, "stable_dof", "optimization: DoF index %d out of range", t->stable_dof);
    if (t->kind == OPT_POSITION) {
        int any = 0;
        for (int d = 0; d < DOF_COUNT; d++)
            if (t->target[d]) {
                any = 1;
                if (!isfinite(t->target_rad[d]))
                    return hs_fail(err, HS_EINPUT, "", 0, hs_dof_name[d], "optimization: target angle not finite");
            }
        if (!any) return hs_fail(err, HS_EINPUT, "", 0, "target", "optimization: position task with no target DoF");
    } else {
        if (!(t->target_force_N >= 0) || !isfinite(t->target_force_N))
            return hs_fail(err, HS_EINPUT, "", 0, "target_force_N", "optimization: target force %g N, need >= 0",
                           t->target_force_N);
        if (!t->env || t->env->kind == ENV_NONE)
            return hs_fail(err, HS_EINPUT, "", 0, "env", "optimization: a force task needs an object");
    }
    return HS_OK;
}

static nlopt_opt make_local(nlopt_algorithm alg, int n, double xtol, int maxeval)
{
    nlopt_opt o = nlopt_create(alg, (unsigned)n);
    if (!o) return NULL;
    double lo[MUS_COUNT], hi[MUS_COUNT];
    for (int i = 0; i < n; i++) lo[i] = 0, hi[i] = 1;
    nlopt_set_lower_bounds(o, lo);
    nlopt_set_upper_bounds(o, hi);
    nlopt_set_xtol_abs1(o, xtol);
    nlopt_set_maxeval(o, maxeval);
    return o;
}

static int nlopt_met_tolerance(nlopt_result rc)
{
    return rc == NLOPT_SUCCESS || rc == NLOPT_STOPVAL_REACHED || rc == NLOPT_FTOL_REACHED || rc == NLOPT_XTOL_REACHED;
}

int opt_solve(const struct opt_task *t, struct opt_result *r, struct hs_error *err)
{
    int rc = check_task(t, err);
    if (rc) return rc;
    memset(r, 0, sizeof *r);
    const int n = t->nfree;
    const int nstarts = t->nstarts > 0 ? t->nstarts : DEFAULT_NSTARTS;
    struct evaluator ev;
    memset(&ev, 0, sizeof ev);
    ev.t = t;
    ev.n = n;
    ev.act_max = t->act_max;
    ev.qtol = t->quality_tol > 0 ? t->quality_tol
                                 : (t->kind == OPT_POSITION ? DEFAULT_QTOL_POS_DEG2 : DEFAULT_QTOL_FORCE_N2);
    ev.w_effort = EFFORT_FRACTION * ev.qtol / n;
    ev.best_obj = HUGE_VAL;
    {   /* the base posture: every restart of a failed warm solve begins here */
        double q0[DOF_COUNT] = {0};
        struct static_result sr;
        if (solve_from(t->m, t->env, t->base_act, q0, &sr)) memcpy(ev.q_base, sr.q_rad, sizeof ev.q_base);
        memcpy(ev.q_warm, ev.q_base, sizeof ev.q_warm);
    }

    /* Stage 1: multistart BOBYQA on E + effort. */
    static const int max_keep = 64;
    struct point found[64];
    int nfound = 0, best_start = -1, best_start_met = 0;
    double best_f = HUGE_VAL;
    uint64_t rng = (uint64_t)t->seed * 0x2545F4914F6CDD1DULL + 1;
    nlopt_opt o1 = make_local(NLOPT_LD_SLSQP, n, 1e-5, 150 + 40 * n);
    if (!o1) return hs_fail(err, HS_EINTERNAL, "", 0, "nlopt", "optimization: cannot create the BOBYQA optimizer");
    nlopt_set_min_objective(o1, stage1_f, &ev);
    nlopt_set_ftol_abs(o1, 1e-4 * ev.qtol);
    for (int s = 0; s < nstarts; s++) {
        double y[MUS_COUNT];
        for (int i = 0; i < n; i++) y[i] = s == 0 ? 0.5 : uniform01(&rng);
        ev.run_best_f = HUGE_VAL;
        ev.run_best.ok = 0;
        double f;
        nlopt_result nr = nlopt_optimize(o1, y, &f);
        if (ev.run_best_f == HUGE_VAL) continue;   /* nlopt failed before evaluating: skip the start */
        if (!ev.run_best.ok) continue;
        if (nfound < max_keep) found[nfound++] = ev.run_best;
        if (ev.run_best_f < best_f) {
            best_f = ev.run_best_f;
            best_start = nfound - 1;
            best_start_met = nlopt_met_tolerance(nr);
        }
    }
    nlopt_destroy(o1);
    if (best_start < 0) {
        if (t->progress) t->progress(t->progress_ctx, ev.evaluations, ev.best_obj);
        return hs_fail(err, HS_ENUMERIC, "", 0, "statics",
                       "optimization: no start reached an activation pattern with a converged static posture");
    }
    double E_best = found[0].obj;
    for (int k = 1; k < nfound; k++) E_best = fmin(E_best, found[k].obj);

    /* The stage-1 optima of the best quality, grouped into distinct solutions. */
    struct point rep[64];
    int nrep = 0;
    for (int k = 0; k < nfound; k++) {
        if (found[k].obj > E_best + ev.qtol) continue;
        int dup = 0;
        for (int j = 0; j < nrep && !dup; j++) dup = maxnorm_act(&found[k], &rep[j], n, ev.act_max) <= DISTINCT_ACT;
        if (!dup) rep[nrep++] = found[k];
    }

    /* Stage 2: least total activation within quality_tol of the best, from each distinct solution. */
    struct point chosen = found[best_start], stage2[STAGE2_MAX_RUNS];
    for (int j = 0; j < nrep; j++)
        if (rep[j].sum_act < chosen.sum_act) chosen = rep[j];
    int nstage2 = 0;
    nlopt_opt o2 = make_local(NLOPT_LN_COBYLA, n, 1e-4, 100 + 30 * n);
    if (!o2) return hs_fail(err, HS_EINTERNAL, "", 0, "nlopt", "optimization: cannot create the COBYLA optimizer");
    nlopt_set_min_objective(o2, stage2_f, &ev);
    nlopt_add_inequality_constraint(o2, stage2_c, &ev, 0);
    {
        double step[MUS_COUNT];
        for (int i = 0; i < n; i++) step[i] = 0.05;
        nlopt_set_initial_step(o2, step);
    }
    ev.limit_sqrt = sqrt(E_best + ev.qtol);
    for (int j = 0; j < nrep && j < STAGE2_MAX_RUNS; j++) {
        double y[MUS_COUNT], f;
        memcpy(y, rep[j].y, sizeof y);
        memcpy(ev.q_warm, rep[j].q_rad, sizeof ev.q_warm);
        ev.run_best = rep[j];
        nlopt_optimize(o2, y, &f);
        stage2[nstage2++] = ev.run_best;
        if (ev.run_best.sum_act < chosen.sum_act) chosen = ev.run_best;
    }
    nlopt_destroy(o2);

    /* Distinct solutions of the same quality, beyond the reported one. */
    struct point grp[64 + STAGE2_MAX_RUNS + 1];
    int ngrp = 0;
    grp[ngrp++] = chosen;
    for (int k = 0; k < nrep + nstage2; k++) {
        const struct point *c = k < nrep ? &rep[k] : &stage2[k - nrep];
        int dup = 0;
        for (int j = 0; j < ngrp && !dup; j++) dup = maxnorm_act(c, &grp[j], n, ev.act_max) <= DISTINCT_ACT;
        if (!dup) grp[ngrp++] = *c;
    }
    r->alternatives = ngrp - 1;
    for (int a = 0; a < ngrp; a++)
        for (int b = a + 1; b < ngrp; b++)
            r->alternative_spread = fmax(r->alternative_spread, maxnorm_act(&grp[a], &grp[b], n, ev.act_max));

    /* The answer, from a fresh static solve at the chosen activations (warm from its own posture). */
    activations_of(&ev, chosen.y, r->act);
    struct static_result sr;
    int ok = solve_from(t->m, t->env, r->act, chosen.q_rad, &sr);
    ev.evaluations++;
    memcpy(r->q_rad, sr.q_rad, sizeof r->q_rad);
    r->force_N = task_force(t, &sr);
    r->objective = task_objective(t, sr.q_rad, r->force_N);
    r->evaluations = ev.evaluations;
    r->converged = ok && best_start_met && !refused(t, sr.q_rad);
    if (t->progress) t->progress(t->progress_ctx, ev.evaluations, fmin(ev.best_obj, r->objective));
    return HS_OK;
}

/* ---- sensitivity ---- */

/* Rank the muscles in list (n of them) by |slope| descending (ties: lower index first). */
static void rank_list(const double slope[MUS_COUNT], const int *list, int n, int rank[MUS_COUNT])
{
    for (int a = 0; a < n; a++) {
        int r = 1;
        for (int b = 0; b < n; b++) {
            double sa = fabs(slope[list[a]]), sb = fabs(slope[list[b]]);
            if (sb > sa || (sb == sa && list[b] < list[a])) r++;
        }
        rank[list[a]] = r;
    }
}

int opt_sensitivity(const struct hand_model *m, const struct environment *env, const double base_act[MUS_COUNT],
                    int nsteps, struct sensitivity *out, struct hs_error *err)
{
    if (!m || !out) return hs_fail(err, HS_EINPUT, "", 0, "sensitivity", "sensitivity: no model or no output");
    if (nsteps < 1 || nsteps > 10)
        return hs_fail(err, HS_EINPUT, "", 0, "nsteps", "sensitivity: nsteps = %d, need 1..10", nsteps);
    double base[MUS_COUNT] = {0};
    if (base_act) memcpy(base, base_act, sizeof base);
    for (int u = 0; u < MUS_COUNT; u++)
        if (!(base[u] >= 0 && base[u] <= 1))
            return hs_fail(err, HS_EINPUT, "", 0, hs_muscle_abbr[u], "sensitivity: base activation %g not in [0, 1]",
                           base[u]);
    memset(out, 0, sizeof *out);
    out->nsteps = nsteps;
    double q0[DOF_COUNT] = {0};
    for (int u = 0; u < MUS_COUNT; u++) {
        double act[MUS_COUNT], qw[DOF_COUNT];
        memcpy(act, base, sizeof act);
        memcpy(qw, q0, sizeof qw);
        for (int k = 0; k <= nsteps; k++) {
            act[u] = (double)k / nsteps;
            struct static_result sr;
            int ok = solve_from(m, env, act, qw, &sr);
            if (!ok) ok = solve_from(m, env, act, q0, &sr);
            if (!ok)
                return hs_fail(err, HS_ENUMERIC, "", 0, hs_muscle_abbr[u],
                               "sensitivity: the static posture did not converge at %.0f %% activation "
                               "(residual %.3g N m)", 100.0 * act[u], sr.residual_Nm);
            memcpy(out->q_rad[u][k], sr.q_rad, sizeof qw);
            memcpy(qw, sr.q_rad, sizeof qw);
        }
        for (int d = 0; d < DOF_COUNT; d++) out->slope_rad[u][d] = (out->q_rad[u][nsteps][d] - out->q_rad[u][0][d]) / 1.0;
    }
    for (int d = 0; d < DOF_COUNT; d++) {
        double s[MUS_COUNT];
        int pos[MUS_COUNT], neg[MUS_COUNT], np = 0, nn = 0;
        for (int u = 0; u < MUS_COUNT; u++) {
            s[u] = out->slope_rad[u][d];
            if (s[u] > SENS_MIN_SLOPE_RAD) pos[np++] = u;
            else if (s[u] < -SENS_MIN_SLOPE_RAD) neg[nn++] = u;
        }
        rank_list(s, pos, np, out->rank_pos[d]);
        rank_list(s, neg, nn, out->rank_neg[d]);
    }
    return HS_OK;
}
