/* opt_task.c: the hand as an optimization problem (opt_task.h; docs/model.md, "Finding activations: the
 * optimizer"; seed paper Eqs. 3-5).
 *
 * Variables. The search works on y_i = alpha_i / act_max in [0, 1], so that every variable has the
 * same unit range whatever the bound (over the model's own cap on the unit instead, where that is lower:
 * a patient's weak or denervated muscle, model_activation); muscles outside free_muscle stay at base_act.
 *
 * One evaluation = one static solve (statics.h) at the trial activations, warm-started from the
 * posture of the previous evaluation that was not a finite-difference probe (a step changes the
 * posture little, so Newton needs two or three iterations). If that solve fails it is retried
 * from the base posture (the equilibrium at base_act), then by continuation from the base in
 * CONTINUATION_STEPS equal steps of activation; a point where all three fail cannot be evaluated
 * and is never reported (the search sees a penalty there). The posture found is kept with the
 * point, and the reported answer is re-solved from it, so the answer is the very equilibrium the
 * search evaluated (the static problem of a pad on a surface can have more than one).
 *
 * Constraints, stated as constraints (c(y) <= 0, never "a worse objective"):
 *   - activation bounds: the box 0 <= y <= 1 (Eq. 5), handled natively;
 *   - joint ranges: every DoF that is not fused stays STOP_MARGIN off its hard stops (a joint
 *     pressed into a stop carries the load on the stop's reaction, not on muscles and ligaments),
 *     but for those of stop_free_dof_mask: DoFs the search cannot move, whose stops say nothing
 *     about the pattern;
 *   - physiological range (range_dof_mask): e.g. IP_flex within rom_min..rom_max, the stable IP of
 *     lateral pinch (a hyperextending IP is the failure the surgery is about);
 *   - contact maintained (force tasks): the force of Eq. 4 stays >= CONTACT_MIN_N, the pads press.
 *   A point is feasible when every c <= OPT_FEAS_TOL; only feasible points are optima or answers.
 *
 * Force (Eq. 4) is the sum of the normal forces of the pads in force_pad_mask (by default the index
 * pads: the grip). The certificate compares the force (force tasks: within 1 % or CERT_ABS_FORCE_N)
 * or the objective (position: within 1 % or quality_tol). Defaults (opt_task_default): 8 starts;
 * quality_tol 0.05 deg^2 (position) or 1e-4 N^2 (force). All of a task's state is the struct hand
 * of its opt_solve call. */
#include "opt_task.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define DEFAULT_NSTARTS 8
#define DEFAULT_QTOL_POS_DEG2 0.05
#define DEFAULT_QTOL_FORCE_N2 1e-4
#define DISTINCT_ACT 0.05              /* max-norm distance (activation) that makes solutions distinct */
#define PROGRESS_EVERY 10              /* evaluations between progress calls */
#define CERT_ABS_FORCE_N 1e-3          /* the certificate: force optima closer than this agree */
#define STOP_MARGIN_RAD (0.1 * HS_DEG) /* a DoF this close to a hard stop is "on" it */
#define CONTACT_MIN_N 0.01             /* a force task's pads press with at least this */
#define CONTINUATION_STEPS 4           /* activation steps of the last-resort static solve */

_Static_assert(OPT_MAX_RES >= DOF_COUNT, "a residual per target DoF");
_Static_assert(OPT_MAX_STATE >= DOF_COUNT, "a posture per point");
_Static_assert(OPT_MAX_CONS >= 2 * DOF_COUNT + 2 * DOF_COUNT + 1, "stops, ranges and contact");

/* One constraint of the hand problem: DoF d's angle against a limit, or the task's force. */
enum hcons_kind { HC_ABOVE, HC_BELOW, HC_CONTACT };
struct hcons {
    enum hcons_kind kind;
    int dof;
    double limit; /* rad (ABOVE: q >= limit; BELOW: q <= limit) or N */
};

struct hand {
    const struct opt_task *t;
    int n;
    double act_max;
    double scale[MUS_COUNT];  /* activation of free muscle i = y_i scale[i]: act_max, or the model's
                                    lower cap on that unit (model_activation; 0: a denervated unit) */
    double q_warm[DOF_COUNT]; /* posture of the last evaluation that was not a probe */
    double q_base[DOF_COUNT]; /* equilibrium at base_act */
    int evaluations;
    double best_obj; /* best objective over feasible evaluations, for progress */
    int cancelled;   /* 1: t->cancel was seen set */
    int ncons;
    struct hcons cons[OPT_MAX_CONS];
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
    double f = 0;
    for (int k = 0; k < PAD_COUNT; k++)
        if (t->force_pad_mask & (1u << k)) f += sr->pad_normal_N[k];
    return f;
}

/* The residuals whose squares make the objective: target - posture in deg, or target - force in N. */
static int task_residuals(const struct opt_task *t, const double q_rad[DOF_COUNT], double force_N, double *res)
{
    if (t->kind == OPT_FORCE) {
        res[0] = t->target_force_N - force_N;
        return 1;
    }
    int k = 0;
    for (int d = 0; d < DOF_COUNT; d++)
        if (t->target[d]) res[k++] = (t->target_rad[d] - q_rad[d]) / HS_DEG;
    return k;
}

/* The constraints of the task (see the header comment): hard stops of every DoF that moves,
 * physiological ranges of range_dof_mask, contact of a force task. */
static void build_constraints(struct hand *h)
{
    const struct opt_task *t = h->t;
    const struct hand_model *m = t->m;
    h->ncons = 0;
    for (int d = 0; d < DOF_COUNT; d++) {
        if (m->fused[d]) continue;
        if (!(t->stop_free_dof_mask & (1u << d))) {
            h->cons[h->ncons++] = (struct hcons){HC_ABOVE, d, m->stop_min_rad[d] + STOP_MARGIN_RAD};
            h->cons[h->ncons++] = (struct hcons){HC_BELOW, d, m->stop_max_rad[d] - STOP_MARGIN_RAD};
        }
        if (t->range_dof_mask & (1u << d)) {
            h->cons[h->ncons++] = (struct hcons){HC_ABOVE, d, m->rom_min_rad[d]};
            h->cons[h->ncons++] = (struct hcons){HC_BELOW, d, m->rom_max_rad[d]};
        }
    }
    if (t->kind == OPT_FORCE) h->cons[h->ncons++] = (struct hcons){HC_CONTACT, 0, CONTACT_MIN_N};
}

static void constraint_values(const struct hand *h, const double q_rad[DOF_COUNT], double force_N, double *c)
{
    for (int k = 0; k < h->ncons; k++) {
        const struct hcons *s = &h->cons[k];
        c[k] = s->kind == HC_ABOVE   ? s->limit - q_rad[s->dof]
               : s->kind == HC_BELOW ? q_rad[s->dof] - s->limit
                                     : s->limit - force_N;
    }
}

/* The activations the muscles reach at y: a held muscle at its base activation, or at its cap when the
 * model caps it lower (model_activation), so that the answer reports what the statics used. */
static void activations_of(const struct hand *h, const double *y, double act[MUS_COUNT])
{
    for (int u = 0; u < MUS_COUNT; u++) act[u] = model_activation(h->t->m, u, h->t->base_act[u]);
    for (int i = 0; i < h->n; i++) act[h->t->free_muscle[i]] = fmin(fmax(y[i], 0), 1) * h->scale[i];
}

/* Static solve from q0; 1 if it converged to a finite posture. */
int opt_statics_from(const struct hand_model *m, const struct environment *env, const double act[MUS_COUNT],
                     const double q0[DOF_COUNT], struct static_result *sr)
{
    struct hs_error e = {0};
    if (statics_solve(m, env, act, q0, sr, &e) != HS_OK) return 0;
    return sr->converged;
}

/* The static posture at act: warm, then from the base posture, then by continuation from the
 * base in equal steps of activation (each step warm from the last). */
static int hand_statics(const struct hand *h, const double act[MUS_COUNT], const double q_warm[DOF_COUNT],
                        struct static_result *sr)
{
    const struct opt_task *t = h->t;
    if (opt_statics_from(t->m, t->env, act, q_warm, sr)) return 1;
    if (opt_statics_from(t->m, t->env, act, h->q_base, sr)) return 1;
    double q[DOF_COUNT], a[MUS_COUNT];
    memcpy(q, h->q_base, sizeof q);
    for (int s = 1; s <= CONTINUATION_STEPS; s++) {
        double f = (double)s / CONTINUATION_STEPS;
        for (int u = 0; u < MUS_COUNT; u++) a[u] = t->base_act[u] + f * (act[u] - t->base_act[u]);
        if (!opt_statics_from(t->m, t->env, a, q, sr)) return 0;
        memcpy(q, sr->q_rad, sizeof q);
    }
    return 1;
}

static int hand_eval(void *ctx, const double *y, int probe, double *res, double *cons, double *figure,
                     double state[OPT_MAX_STATE])
{
    struct hand *h = ctx;
    const struct opt_task *t = h->t;
    double act[MUS_COUNT];
    if (t->cancel && atomic_load_explicit(t->cancel, memory_order_relaxed)) {
        /* cancelled: every evaluation from now on fails at once, so the searches end in their
         * iteration limits without another static solve; opt_solve then reports the cancel */
        h->cancelled = 1;
        for (int k = 0; k < OPT_MAX_RES; k++) res[k] = 0;
        for (int k = 0; k < h->ncons; k++) cons[k] = 1; /* violated, as for a point that cannot be evaluated */
        *figure = 0;
        return 0;
    }
    activations_of(h, y, act);
    struct static_result sr;
    int ok = hand_statics(h, act, h->q_warm, &sr);
    h->evaluations++;
    double force = task_force(t, &sr);
    task_residuals(t, sr.q_rad, force, res);
    constraint_values(h, sr.q_rad, force, cons);
    double obj = task_objective(t, sr.q_rad, force);
    *figure = t->kind == OPT_FORCE ? force : obj;
    memcpy(state, sr.q_rad, DOF_COUNT * sizeof *state);
    ok = ok && isfinite(obj);
    if (ok && !probe) {
        memcpy(h->q_warm, sr.q_rad, sizeof h->q_warm);
        double worst = -HUGE_VAL;
        for (int k = 0; k < h->ncons; k++) worst = fmax(worst, cons[k]);
        if (worst <= OPT_FEAS_TOL && obj < h->best_obj) h->best_obj = obj;
    }
    if (t->progress && h->evaluations % PROGRESS_EVERY == 0) t->progress(t->progress_ctx, h->evaluations, h->best_obj);
    return ok;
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
        if (seen[u]++) return hs_fail(err, HS_EINPUT, "", 0, hs_muscle_abbr[u], "optimization: muscle listed twice");
    }
    if (!(t->act_max > 0 && t->act_max <= 1))
        return hs_fail(err, HS_EINPUT, "", 0, "act_max", "optimization: act_max = %g, need (0, 1]", t->act_max);
    for (int u = 0; u < MUS_COUNT; u++)
        if (!(t->base_act[u] >= 0 && t->base_act[u] <= 1))
            return hs_fail(err, HS_EINPUT, "", 0, hs_muscle_abbr[u], "optimization: base activation %g not in [0, 1]",
                           t->base_act[u]);
    if (t->nstarts < 1 || t->nstarts > 256)
        return hs_fail(err, HS_EINPUT, "", 0, "nstarts",
                       "optimization: nstarts = %d, need 1..256 (opt_task_default: 8)", t->nstarts);
    if (t->nextra < 0 || t->nextra > OPT_MAX_EXTRA)
        return hs_fail(err, HS_EINPUT, "", 0, "nextra", "optimization: %d extra starts, at most %d", t->nextra,
                       OPT_MAX_EXTRA);
    for (int k = 0; k < t->nextra; k++)
        for (int u = 0; u < MUS_COUNT; u++)
            if (!isfinite(t->extra_start[k][u]))
                return hs_fail(err, HS_EINPUT, "", 0, hs_muscle_abbr[u], "optimization: extra start %d not finite", k);
    if (!(t->quality_tol > 0) || !isfinite(t->quality_tol))
        return hs_fail(err, HS_EINPUT, "", 0, "quality_tol", "optimization: quality_tol = %g, need > 0",
                       t->quality_tol);
    if (t->kind == OPT_FORCE && !t->force_pad_mask)
        return hs_fail(err, HS_EINPUT, "", 0, "force_pad_mask", "optimization: a force task names no pad");
    if (t->force_pad_mask >> PAD_COUNT)
        return hs_fail(err, HS_EINPUT, "", 0, "force_pad_mask", "optimization: pad mask 0x%x names no pad",
                       t->force_pad_mask);
    if (t->range_dof_mask >> DOF_COUNT)
        return hs_fail(err, HS_EINPUT, "", 0, "range_dof_mask", "optimization: DoF mask 0x%x names no DoF",
                       t->range_dof_mask);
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

struct opt_task opt_task_default(enum opt_kind kind)
{
    struct opt_task t;
    memset(&t, 0, sizeof t);
    t.kind = kind;
    t.act_max = 1;
    t.force_pad_mask = 1u << PAD_IPP | 1u << PAD_IMP | 1u << PAD_IDP;
    t.nstarts = DEFAULT_NSTARTS;
    t.seed = 1;
    t.quality_tol = kind == OPT_POSITION ? DEFAULT_QTOL_POS_DEG2 : DEFAULT_QTOL_FORCE_N2;
    return t;
}

/* The task's struct hand: the variables' scales, the constraints and the base posture (every restart
 * of a failed warm solve begins there). */
static void hand_setup(struct hand *h, const struct opt_task *t)
{
    memset(h, 0, sizeof *h);
    h->t = t;
    h->n = t->nfree;
    h->act_max = t->act_max;
    for (int i = 0; i < h->n; i++) h->scale[i] = model_activation(t->m, t->free_muscle[i], t->act_max);
    h->best_obj = HUGE_VAL;
    build_constraints(h);
    double q0[DOF_COUNT] = {0};
    struct static_result sr;
    if (opt_statics_from(t->m, t->env, t->base_act, q0, &sr)) memcpy(h->q_base, sr.q_rad, sizeof h->q_base);
    memcpy(h->q_warm, h->q_base, sizeof h->q_warm);
}

/* The answer, re-solved from the very posture the search found at the chosen activations, with the
 * search's certificate and optima; HS_ENUMERIC when it does not reproduce a feasible posture. */
static int answer(struct hand *h, const struct opt_outcome *o, struct opt_result *r, struct hs_error *err)
{
    const struct opt_task *t = h->t;
    activations_of(h, o->chosen.y, r->act);
    struct static_result sr;
    double q0[DOF_COUNT];
    memcpy(q0, o->chosen.state, sizeof q0);
    int ok = hand_statics(h, r->act, q0, &sr);
    h->evaluations++;
    memcpy(r->q_rad, sr.q_rad, sizeof r->q_rad);
    r->force_N = task_force(t, &sr);
    r->objective = task_objective(t, sr.q_rad, r->force_N);
    double c[OPT_MAX_CONS], worst = -HUGE_VAL;
    constraint_values(h, sr.q_rad, r->force_N, c);
    for (int k = 0; k < h->ncons; k++) worst = fmax(worst, c[k]);
    if (!ok || !isfinite(r->objective) || worst > OPT_FEAS_TOL)
        return hs_fail(err, HS_ENUMERIC, "", 0, "optimization",
                       "optimization: the chosen activation pattern does not reproduce a feasible converged "
                       "posture when solved again (constraint margin %.3g)",
                       worst);
    r->evaluations = h->evaluations;
    r->alternatives = o->alternatives;
    r->alternative_spread = o->alternative_spread * h->act_max;
    r->converged = o->converged;
    r->figure = o->best.figure;
    r->figure_half = o->figure_half;
    r->optima = o->optima;
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (int k = 0; k < o->optima; k++) lo = fmin(lo, o->rep[k].figure), hi = fmax(hi, o->rep[k].figure);
    r->optima_spread = hi - lo;
    for (int i = 0; i < h->n; i++) {
        r->total_act_stage1 += o->best.y[i] * h->scale[i];
        r->total_act += o->chosen.y[i] * h->scale[i];
    }
    r->starts_run = o->starts_run;
    if (t->progress) t->progress(t->progress_ctx, h->evaluations, fmin(h->best_obj, r->objective));
    return HS_OK;
}

int opt_solve(const struct opt_task *t, struct opt_result *r, struct hs_error *err)
{
    int rc = check_task(t, err);
    if (rc) return rc;
    memset(r, 0, sizeof *r);
    struct hand h;
    hand_setup(&h, t);
    double extra[OPT_MAX_EXTRA][MUS_COUNT];
    for (int k = 0; k < t->nextra; k++)
        for (int i = 0; i < h.n; i++)
            extra[k][i] = h.scale[i] > 0 ? fmin(fmax(t->extra_start[k][t->free_muscle[i]] / h.scale[i], 0), 1) : 0;
    const int nstarts = t->nstarts;
    struct opt_problem P = {
        .n = h.n,
        .ncons = h.ncons,
        .eval = hand_eval,
        .ctx = &h,
        .qtol = t->quality_tol,
        .nstarts = nstarts,
        .skip = t->seed > 1 ? (int)fmin((t->seed - 1.0) * 2 * nstarts, 1 << 20) : 0,
        .nextra = t->nextra,
        .extra = (const double(*)[MUS_COUNT])extra,
        .stage2 = !t->position_only,
        .no_effort = t->position_only,
        .distinct = DISTINCT_ACT / h.act_max,
    };
    double res[OPT_MAX_RES];
    P.nres = task_residuals(t, h.q_base, 0, res);
    P.cert_abs = t->kind == OPT_FORCE ? CERT_ABS_FORCE_N : P.qtol;
    struct opt_outcome *o = malloc(sizeof *o); /* large (the optima): the heap, not the stack */
    if (!o) return hs_fail(err, HS_EINTERNAL, "", 0, "optimization", "optimization: out of memory");
    rc = opt_global(&P, o, err);
    if (h.cancelled)
        rc = hs_fail(err, HS_ECANCELLED, "", 0, "optimization", "cancelled after %d evaluations", h.evaluations);
    else if (rc && t->progress) t->progress(t->progress_ctx, h.evaluations, h.best_obj);
    else if (!rc) rc = answer(&h, o, r, err);
    free(o);
    return rc;
}

double opt_objective_at(const struct opt_task *t, const double act[MUS_COUNT], const double q0[DOF_COUNT],
                        double q_out[DOF_COUNT])
{
    double zero[DOF_COUNT] = {0};
    struct static_result sr;
    if (!opt_statics_from(t->m, t->env, act, q0 ? q0 : zero, &sr)) return NAN;
    if (q_out) memcpy(q_out, sr.q_rad, sizeof sr.q_rad);
    return task_objective(t, sr.q_rad, task_force(t, &sr));
}
