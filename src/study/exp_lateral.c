/* exp_lateral.c: lateral (key) pinch, the thumb's distal pad pressing on a flat surface that
 * stands in for the radial side of the index finger (docs/experiments.md, "lateral_pinch").
 * Every case is a dynamic settle: the pad's friction on the surface takes part in the balance
 * (a static solve would have to assume it away), and the tangential force is a reported figure.
 * Its spec: exp_lateral.h. */
#include "exp_lateral.h"
#include "optimize.h"
#include "statics.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

struct lp_case {
    char name[64];
    double act[MUS_COUNT];
    int fused;
    double fusion_rad;
};

static int settle_case(const struct run_ctx *rc, const struct hand_model *base, const struct environment *env,
                       const struct lp_case *k, double settle_s, double *force_N, struct hs_error *err)
{
    struct hand_model m = *base; /* this case's own copy (a fusion changes it); the simulation reads it */
    if (k->fused) {
        struct surgery s = {.kind = SURGERY_FUSION, .dof = DOF_IP_FLEX, .angle_rad = k->fusion_rad};
        int r = surgery_apply(&m, &s, err);
        if (r) return r;
    }
    double q0[DOF_COUNT] = {0};
    struct sim sim;
    int r = sim_init(&sim, &m, env, q0, NULL, err);
    if (r) return r;
    memcpy(sim.s.alpha, k->act, sizeof sim.s.alpha);
    r = run_dynamic(rc, &sim, k->name, settle_s, NULL, NULL, NULL, 1, err);
    const struct hand_state *s = &sim.s;
    const char *cn = k->name;
    if (!r) r = report(rc, cn, "force", s->pad_normal_N[PAD_TDP], "N", err);
    if (force_N) *force_N = s->pad_normal_N[PAD_TDP];
    if (!r) r = report(rc, cn, "friction", s->pad_friction_N[PAD_TDP], "N", err);
    static const int dofs[4] = {DOF_CMC_FLEX, DOF_CMC_ADD, DOF_MP_FLEX, DOF_IP_FLEX};
    for (int i = 0; i < 4 && !r; i++) r = report(rc, cn, hs_dof_short[dofs[i]], s->q_rad[dofs[i]] / HS_DEG, "deg", err);
    /* stable: the IP holds within its physiological range instead of hyperextending toward its stop */
    int stable = k->fused || s->q_rad[DOF_IP_FLEX] > m.rom_min_rad[DOF_IP_FLEX];
    if (!r) r = report(rc, cn, "ip_stable", stable, "bool", err);
    sim_free(&sim);
    return r;
}

void lateral_named_patterns(double named[LP_NAMED][MUS_COUNT])
{
    memset(named, 0, LP_NAMED * sizeof *named);
    named[0][MUS_ADPO] = named[0][MUS_ADPT] = 1;                     /* fused_AdP_* */
    named[1][MUS_FPL] = 1;                                           /* fused_FPL_* */
    named[2][MUS_ADPO] = named[2][MUS_ADPT] = named[2][MUS_APB] = 1; /* alternative */
    named[2][MUS_FPL] = 0.3;
}

void lateral_opt_task(struct opt_task *t, const struct hand_model *m, const struct environment *env, int nfree,
                      const int *free_muscle, int nstarts, unsigned seed)
{
    *t = opt_task_default(OPT_FORCE);
    t->m = m;
    t->env = env;
    t->nfree = nfree;
    memcpy(t->free_muscle, free_muscle, nfree * sizeof *free_muscle);
    t->act_max = 1;
    t->target_force_N = 200; /* out of reach: the force is maximised */
    t->force_pad_mask = 1u << PAD_TDP;
    t->range_dof_mask = 1u << DOF_IP_FLEX;
    t->nstarts = nstarts;
    t->seed = seed;
    t->quality_tol = 1; /* N^2 of (200 - F)^2: about 0.003 N of force */
    t->nextra = LP_NAMED;
    lateral_named_patterns(t->extra_start);
}

int exp_lateral_pinch_read(const struct exp_inputs *in, struct exp_lateral_pinch_spec *spec, struct hs_error *err)
{
    static const char *const extra[] = {"fusion_angles_deg", "settle_s", "optimize_muscles", "starts", "seed", NULL};
    const struct scene *sc = in->sc;
    int r = check_root_keys(in, extra, err);
    if (r) return r;
    if (sc->object.kind != ENV_PLANE)
        return hs_fail(err, HS_EINPUT, sc->path, 0, "object.kind", "lateral_pinch needs object.kind = \"plane\"");
    spec->m = in->hand;
    spec->env = sc->object;
    double starts, seed;
    if ((r = scene_num_list(sc, NULL, "fusion_angles_deg", spec->fusion_deg, LP_MAX_ANGLES, &spec->nangles, err)))
        return r;
    if (!spec->nangles) {
        static const double dflt[5] = {0, 10, 20, 30, 40};
        memcpy(spec->fusion_deg, dflt, sizeof dflt);
        spec->nangles = 5;
    }
    for (int a = 0; a < spec->nangles; a++) spec->fusion_rad[a] = spec->fusion_deg[a] * HS_DEG;
    if ((r = scene_num(sc, NULL, "settle_s", 1.5, 0.1, 60, 0, &spec->settle_s, err))) return r;
    if ((r = scene_num(sc, NULL, "starts", 6, 1, 256, 0, &starts, err))) return r;
    if ((r = scene_num(sc, NULL, "seed", 1, 0, 4294967295.0, 0, &seed, err))) return r;
    spec->nstarts = (int)starts;
    spec->seed = (unsigned)seed;
    char om[MUS_COUNT][32];
    if ((r = scene_str_list(sc, NULL, "optimize_muscles", hs_muscle_from_abbr, om, MUS_COUNT, &spec->nfree, err)))
        return r;
    if (!spec->nfree) {
        static const char *const dflt[] = {"FPL", "FPB", "APB", "AdPo", "AdPt", "EPL"};
        for (int i = 0; i < 6; i++) snprintf(om[i], 32, "%s", dflt[i]);
        spec->nfree = 6;
    }
    for (int i = 0; i < spec->nfree; i++) spec->free_muscle[i] = hs_muscle_from_abbr(om[i]);
    /* every case is a dynamic settle of settle_s */
    return check_duration(in, NULL, spec->settle_s, err);
}

int exp_lateral_pinch_run(const struct exp_lateral_pinch_spec *spec, const struct run_ctx *rc, struct hs_error *err)
{
    const char *title = rc->com->title;
    const double settle_s = spec->settle_s;
    int r = HS_OK;
    char note[2048];
    snprintf(note, sizeof note,
             "The thumb's distal pad (a sphere sector) on a fixed plane with normal +Z at z = %.2f cm, the radial "
             "surface of the index proximal phalanx. force = normal force on the surface (N), friction = tangential "
             "force (N), thumb posture (deg), ip_stable = the IP stays within its range (1) or hyperextends (0). "
             "Each case is a dynamic settle of %.1f s from the straight thumb. optimized: the pattern of the "
             "listed muscles that maximises the force of the optimizer's static (friction-free) model with a "
             "stable IP, off the hard stops and in contact, its starts including the named patterns; static_force "
             "= that model's force for it (N); converged = doubling the optimizer's starts moved that optimum by "
             "less than 1 %%; optima = distinct local optima found; optima_spread = the range of their static "
             "forces (N).",
             100 * spec->env.plane_point_m[2], settle_s);
    out_set_table_text(rc->out, title, note);
    const struct hand_model *m = spec->m;
    const struct environment *env = &spec->env;
    struct lp_case k;
    /* The named patterns of docs/experiments.md: the current strategy (IP fused; AdP alone, FPL alone,
     * each at full activation) and the alternative. They are settled as cases, and they are
     * starts of the force optimization, so its optimum is at least as good as each of them in
     * the optimizer's (static) model wherever the pattern is feasible there. */
    double named[LP_NAMED][MUS_COUNT], alt_force = NAN, opt_force = NAN;
    lateral_named_patterns(named);
    for (int which = 0; which < 2 && !r; which++)
        for (int a = 0; a < spec->nangles && !r; a++) {
            memset(&k, 0, sizeof k);
            snprintf(k.name, sizeof k.name, "fused_%s_%g", which ? "FPL" : "AdP", spec->fusion_deg[a]);
            if (!run_wants(rc, k.name)) continue;
            memcpy(k.act, named[which], sizeof k.act);
            k.fused = 1;
            k.fusion_rad = spec->fusion_rad[a];
            r = settle_case(rc, m, env, &k, settle_s, NULL, err);
        }
    if (!r && run_wants(rc, "alternative")) {
        memset(&k, 0, sizeof k);
        snprintf(k.name, sizeof k.name, "alternative");
        memcpy(k.act, named[2], sizeof k.act);
        r = settle_case(rc, m, env, &k, settle_s, &alt_force, err);
    }
    if (!r && run_wants(rc, "optimized")) {
        /* force optimization (Eq. 4) toward an unreachable force: it maximises the normal force;
         * the IP must stay within its range (stable), a constraint like the others (optimize.h) */
        struct opt_task t;
        lateral_opt_task(&t, m, env, spec->nfree, spec->free_muscle, spec->nstarts, spec->seed);
        t.cancel = rc->opt->cancel;
        struct opt_result res;
        if ((r = opt_solve(&t, &res, err))) return r;
        memset(&k, 0, sizeof k);
        snprintf(k.name, sizeof k.name, "optimized");
        memcpy(k.act, res.act, sizeof k.act);
        r = settle_case(rc, m, env, &k, settle_s, &opt_force, err);
        for (int i = 0; i < spec->nfree && !r; i++)
            r = report(rc, k.name, hs_muscle_abbr[t.free_muscle[i]],
                       fabs(res.act[t.free_muscle[i]]) < 1e-8 ? 0 : 100 * res.act[t.free_muscle[i]], "pct", err);
        /* the optimizer's own figure: the static (friction-free) force at the pattern it chose */
        if (!r) r = report(rc, k.name, "static_force", res.force_N, "N", err);
        /* The optimum is that of the static model; force is the dynamic settle, where friction
         * holds the pad where it lands. When the two disagree so much that the alternative
         * settles to more force, say so instead of letting "optimized" read as "best". */
        if (!r && isfinite(alt_force) && alt_force > opt_force * (1 + 0.01)) {
            fprintf(stderr,
                    "handsim: warning: case optimized: its dynamic settle (%.2f N) is below the "
                    "alternative's (%.2f N): the optimizer's static model (%.2f N at its optimum) and the "
                    "dynamic settle disagree here\n",
                    opt_force, alt_force, res.force_N);
            size_t len = strlen(note);
            snprintf(note + len, sizeof note - len,
                     " WARNING: the optimized pattern settles to %.2f N, less than the alternative's %.2f N; the "
                     "optimizer maximises the static, friction-free force (static_force), which the dynamic "
                     "settle does not reach here.",
                     opt_force, alt_force);
            out_set_table_text(rc->out, title, note);
        }
        if (!r) r = report_certificate(rc, title, note, k.name, &res, "N", err);
    }
    return r;
}
