/* exp_pinch_opt.c: the optimized case of key and tip pinch (exp_pinch.h, pinch_optimize) through the optimizer's
 * public search (optimize.h, opt_global), and the quiet hold it evaluates. Why a dynamic evaluation where lateral
 * pinch uses the static model: on the meter both digits rest on flat faces, and without friction (the static
 * model's) a jointed digit pressing a flat face slides along it until it leaves it: the static solve finds no
 * balance with both faces pressed for any pattern tried (docs/experiments.md). The hold is the cases' own model.
 * Objective: (200 - F)^2 with F the reading, out of reach, so F is maximised. */
#include "exp_pinch.h"
#include "opt_local.h"
#include "optimize.h"
#include <math.h>
#include <string.h>

#define PO_TARGET_N 200   /* out of reach: the reading is maximised */
#define PO_FACES_REL 0.02 /* the faces' balance within 2 % */
#define PO_MIN_N 0.1      /* both faces pressed: at least 0.1 N each */
#define PO_STILL_M_S 5e-3 /* the block nearly still at the end of the evaluation hold: 5 mm/s */
#define PO_LOST_M 0.03    /* pinch_meter_lost: 3 cm from its place along its slide, neither face pressed */

double pinch_slide_m_s(const struct hand_state *s, const struct environment *env)
{
    const double *v = s->obj.vel_m_s, *a = env->meter_axis;
    return v[0] * a[0] + v[1] * a[1] + v[2] * a[2];
}

double pinch_meter_moved_m(const struct hand_state *s, const struct environment *env)
{
    double moved = 0;
    for (int i = 0; i < 3; i++) moved += (s->obj.centre_m[i] - env->centre_m[i]) * env->meter_axis[i];
    return moved;
}

int pinch_meter_lost(const struct sim *sim)
{
    return sim->s.meter_thumb_N <= 0 && sim->s.meter_index_N <= 0 &&
           fabs(pinch_meter_moved_m(&sim->s, &sim->env)) > PO_LOST_M;
}

double pinch_pad_share(const struct hand_state *s, int pad)
{
    const double face = pad <= PAD_TDP ? s->meter_thumb_N : s->meter_index_N;
    return face > 0 ? s->meter_pad_N[pad] / face : 0;
}

int pinch_hold_quiet(const struct hand_model *m, const struct environment *env, int index_pad,
                     const double q[DOF_COUNT], const double act[MUS_COUNT], double duration_s, double dt_s,
                     struct pinch_hold *out, struct hs_error *err)
{
    struct sim sim;
    int r = sim_init(&sim, m, env, q, act, err);
    if (r) return r;
    memset(out, 0, sizeof *out);
    const long n = lround(duration_s / dt_s);
    for (long i = 0; i < n && !r && !out->lost; i++) {
        if ((r = sim_step(&sim, dt_s, err))) break;
        out->lost = pinch_meter_lost(&sim);
        /* the means over the whole hold, 0 after a loss: continuous in the pattern where the end's figures are not
         * (a loss moves continuously with the pattern; what it cuts off is the force it had come down to) */
        const double th = sim.s.meter_thumb_N, ix = sim.s.meter_index_N;
        out->reading_mean_N += meter_reading_N(th, ix) / (double)n;
        out->pressed_mean_N += fmax(0, fmin(th, ix)) / (double)n;
    }
    out->thumb_N = sim.s.meter_thumb_N, out->index_N = sim.s.meter_index_N;
    out->slide_m_s = pinch_slide_m_s(&sim.s, &sim.env);
    out->thumb_share = pinch_pad_share(&sim.s, PAD_TDP);
    out->index_share = pinch_pad_share(&sim.s, index_pad);
    memcpy(out->q_rad, sim.s.q_rad, sizeof out->q_rad);
    sim_free(&sim);
    return r;
}

/* The starts tried first: the named thumb patterns with the index's hold (index_hold) at several levels, as the
 * hold that keeps the index on the meter is what is sought: the alternative (the pattern that holds tip pinch)
 * with the hold at 1, 0.5 and 0 of index_hold, AdP and FPL with the whole hold. Five, not every pattern at
 * every level: each start is a local search of some 10^2 dynamic holds. named: the thumb's patterns alone,
 * lateral pinch's order (AdP, FPL, alternative). */
static int pinch_starts(const struct exp_pinch_spec *sp, const double named[][MUS_COUNT], int nnamed,
                        double extra[OPT_MAX_EXTRA][MUS_COUNT])
{
    static const struct {
        int pattern;
        double level;
    } start[] = {{2, 1}, {0, 1}, {1, 1}, {2, 0.5}, {2, 0}};
    int nx = 0;
    for (size_t j = 0; j < sizeof start / sizeof start[0] && nx < OPT_MAX_EXTRA; j++) {
        if (start[j].pattern >= nnamed) continue;
        for (int i = 0; i < sp->nfree; i++) {
            const int u = sp->free_muscle[i];
            extra[nx][i] = fmin(1, fmax(0, named[start[j].pattern][u] + start[j].level * sp->hold_act[u]));
        }
        nx++;
    }
    return nx;
}

struct po_ctx {
    const struct exp_pinch_spec *sp;
    const struct environment *env;
    double q0[DOF_COUNT], dt_s;
    const atomic_int *cancel;
};

static void po_act(const struct po_ctx *c, const double *y, double act[MUS_COUNT])
{
    memset(act, 0, MUS_COUNT * sizeof *act);
    for (int i = 0; i < c->sp->nfree; i++) act[c->sp->free_muscle[i]] = y[i];
}

static int po_eval(void *ctx, const double *y, int probe, double *res, double *cons, double *figure,
                   double state[OPT_MAX_STATE])
{
    struct po_ctx *c = ctx;
    (void)probe;
    if (c->cancel && atomic_load(c->cancel)) return 0;
    const struct hand_model *m = c->sp->m;
    double act[MUS_COUNT];
    po_act(c, y, act);
    struct pinch_hold h;
    struct hs_error e = {0};
    if (pinch_hold_quiet(m, c->env, c->sp->index_pad, c->q0, act, c->sp->eval_s, c->dt_s, &h, &e))
        return 0; /* a pad through a face */
    const double th = h.thumb_N, ix = h.index_N, F = meter_reading_N(th, ix);
    /* a lost hold scores its mean reading over the hold, not the end's 0 of every lost hold: the local search
     * then has a slope toward holds that last and press longer */
    res[0] = PO_TARGET_N - (h.lost ? h.reading_mean_N : F);
    int k = 0;
    cons[k++] = PO_MIN_N - h.pressed_mean_N; /* both faces pressed over the hold, on average: continuous */
    cons[k++] = (th - ix) - PO_FACES_REL * F;
    cons[k++] = (ix - th) - PO_FACES_REL * F;
    cons[k++] = PO_MIN_N - th;
    cons[k++] = PO_MIN_N - ix;
    cons[k++] = 1e3 * (fabs(h.slide_m_s) - PO_STILL_M_S); /* in mm/s */
    cons[k++] = PN_ON_PADS - h.thumb_share;               /* the pinch asked for: the named pads press */
    cons[k++] = PN_ON_PADS - h.index_share;
    /* the joints in degrees, so that one degree outside weighs as a newton does */
    for (int d = DOF_MCP_FLEX; d <= DOF_DIP_FLEX; d++) {
        cons[k++] = (m->rom_min_rad[d] - h.q_rad[d]) / HS_DEG;
        cons[k++] = (h.q_rad[d] - m->rom_max_rad[d]) / HS_DEG;
    }
    cons[k++] = m->fused[DOF_IP_FLEX] ? -1 : (m->rom_min_rad[DOF_IP_FLEX] - h.q_rad[DOF_IP_FLEX]) / HS_DEG;
    cons[k++] = m->fused[DOF_IP_FLEX] ? -1 : (h.q_rad[DOF_IP_FLEX] - m->rom_max_rad[DOF_IP_FLEX]) / HS_DEG;
    *figure = F;
    memcpy(state, h.q_rad, DOF_COUNT * sizeof *state);
    return 1;
}

#define PO_NCONS (8 + 2 * 4 + 2)

int pinch_opt_read(const struct scene *sc, struct exp_pinch_spec *sp, struct hs_error *err)
{
    double n;
    int r = scene_num(sc, NULL, "continue_evals", 0, 0, 1000, 0, &n, err); /* 0: 40 + 8 nfree */
    if (r) return r;
    sp->continue_evals = (int)n;
    int search;
    if ((r = scene_bool(sc, NULL, "optimize", 1, &search, err))) return r;
    sp->no_search = !search;
    const void *g = scene_group(sc, NULL, "optimize_start");
    if (!g) return HS_OK;
    const char *keys[PN_MAX_FREE + 1];
    for (int i = 0; i < sp->nfree; i++) keys[i] = hs_muscle_abbr[sp->free_muscle[i]];
    keys[sp->nfree] = NULL;
    if ((r = scene_check_keys(sc, g, "optimize_start (the optimize_muscles only)", keys, err))) return r;
    for (int i = 0; i < sp->nfree && !r; i++) {
        const int u = sp->free_muscle[i];
        r = scene_num(sc, g, hs_muscle_abbr[u], 0, 0, 100, 0, &n, err);
        sp->start_act[u] = 0.01 * n;
    }
    sp->continued = 1;
    return r;
}

/* One bounded SLSQP run of the optimized case's problem from y0 (continue_evals evaluations, each with its
 * forward-difference gradient: nfree + 1 holds; the default, 40 + 8 nfree, is one of the full search's local runs):
 * its best feasible point, or ok = 0; *holds: the holds it took. HS_OK or an error (out of memory). */
static int local_run(const struct po_ctx *c, const struct opt_problem *P, const double *y0, struct opt_point *end,
                     int *holds, struct hs_error *err)
{
    struct opt_core core;
    memset(&core, 0, sizeof core);
    core.P = P;
    const int evals = c->sp->continue_evals ? c->sp->continue_evals : 40 + 8 * c->sp->nfree;
    struct opt_local *o = opt_core_solver(&core, 1, evals);
    if (!o) return hs_fail(err, HS_EINTERNAL, "", 0, "nlopt", "optimization: cannot create the optimizer");
    *end = opt_core_stage1(&core, o, y0);
    opt_local_free(o);
    *holds = core.evaluations;
    if (c->cancel && atomic_load(c->cancel))
        return hs_fail(err, HS_ECANCELLED, "", 0, "", "the pinch optimization was cancelled");
    return HS_OK;
}

/* The continued search, for a sweep's draws (docs/uncertainty.md, "Speed"): one local run from optimize_start (the
 * nominal hand's optimum, which the sweep passes on: from_nominal). It finds at most the optimum of the basin it
 * starts in on the drawn hand; the full search's certificate and distinct optima are not computed. Measured
 * against the full search on 12 draws of each pinch experiment, it is not a substitute for it (the docs). */
static int pinch_continue(const struct po_ctx *c, const struct opt_problem *P, struct pinch_opt_result *out,
                          struct hs_error *err)
{
    double y0[MUS_COUNT];
    for (int i = 0; i < c->sp->nfree; i++) y0[i] = c->sp->start_act[c->sp->free_muscle[i]];
    struct opt_point end;
    int r = local_run(c, P, y0, &end, &out->evaluations, err);
    out->continued = 1;
    if (r || !end.ok) return r; /* !ok: no evaluation of the run held the meter: the caller loses the case */
    out->feasible = 1;
    po_act(c, end.y, out->act);
    out->reading_N = end.figure;
    return HS_OK;
}

#define PO_POLISH_RUNS 3     /* at most this many local runs continued from the full search's best */
#define PO_POLISH_GAIN 0.001 /* ... while each reads at least 0.1 % more */

/* The full search's best, polished: its best local run can end at its evaluation budget short of the top of its
 * basin (measured on key pinch: a local run continued from the search's printed optimum read 4.453 N against its
 * 4.401 N, test_pinch_opt). So local runs continue from the best while each holds the meter and reads at least
 * PO_POLISH_GAIN more; *y and *figure: the best, updated. */
static int pinch_polish(const struct po_ctx *c, const struct opt_problem *P, double y[MUS_COUNT], double *figure,
                        int *holds, struct hs_error *err)
{
    for (int k = 0; k < PO_POLISH_RUNS; k++) {
        struct opt_point end;
        int n = 0, r = local_run(c, P, y, &end, &n, err);
        *holds += n;
        if (r) return r;
        if (!end.ok || !(end.figure > *figure * (1 + PO_POLISH_GAIN))) break;
        memcpy(y, end.y, (size_t)c->sp->nfree * sizeof *y);
        *figure = end.figure;
    }
    return HS_OK;
}

int pinch_optimize(const struct exp_pinch_spec *sp, const struct environment *env, const double q0[DOF_COUNT],
                   const double named[][MUS_COUNT], int nnamed, double dt_s, const atomic_int *cancel,
                   struct pinch_opt_result *out, struct hs_error *err)
{
    struct po_ctx c = {.sp = sp, .env = env, .dt_s = dt_s, .cancel = cancel};
    memcpy(c.q0, q0, sizeof c.q0);
    double extra[OPT_MAX_EXTRA][MUS_COUNT];
    const int nx = pinch_starts(sp, named, nnamed, extra);
    struct opt_problem P = {
        .n = sp->nfree,
        .nres = 1,
        .ncons = PO_NCONS,
        .eval = po_eval,
        .ctx = &c,
        .qtol = 1,        /* N^2 of (200 - F)^2: about 0.003 N of reading */
        .cert_abs = 0.05, /* N: readings closer than this agree */
        .nstarts = sp->nstarts,
        .skip = 0,
        .nextra = nx,
        .extra = (const double(*)[MUS_COUNT])extra,
        .stage2 = 0,
        .no_effort = 1,
        .distinct = 0.05,
    };
    memset(out, 0, sizeof *out);
    if (sp->continued) return pinch_continue(&c, &P, out, err);
    struct opt_outcome o;
    int r = opt_global(&P, &o, err);
    if (cancel && atomic_load(cancel))
        return hs_fail(err, HS_ECANCELLED, "", 0, "", "the pinch optimization was cancelled");
    if (r == HS_ENUMERIC && o.evaluations > 0) { /* evaluated, none held: the case's finding, not an error */
        memset(err, 0, sizeof *err);
        out->evaluations = o.evaluations;
        return HS_OK;
    }
    if (r) return r;
    double y[MUS_COUNT], figure = o.best.figure;
    memcpy(y, o.best.y, sizeof y);
    out->evaluations = o.evaluations;
    if ((r = pinch_polish(&c, &P, y, &figure, &out->evaluations, err))) return r;
    out->feasible = 1;
    po_act(&c, y, out->act);
    out->reading_N = figure;
    out->converged = o.converged;
    out->optima = o.optima;
    double lo = INFINITY, hi = -INFINITY;
    for (int i = 0; i < o.optima; i++) lo = fmin(lo, o.rep[i].figure), hi = fmax(hi, o.rep[i].figure);
    out->optima_spread_N = o.optima > 0 ? hi - lo : 0;
    return HS_OK;
}
