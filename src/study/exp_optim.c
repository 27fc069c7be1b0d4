/* exp_optim.c: the experiments built on the optimizer: sensitivity (docs/experiments.md,
 * "sensitivity") and finger (tip pinch and reciprocal postures, "finger"). Their specs: exp_optim.h. */
#include "exp_optim.h"
#include "lost.h"
#include "picture.h"
#include "statics.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* table.md for the sensitivity: the 11 x 15 x 8 angles do not fit one table, so it shows the
 * ranking per DoF and direction with each muscle's rotation per unit activation, and the settled
 * posture of every muscle alone at full activation. */
static void sensitivity_table(const struct run_ctx *rc, const struct sensitivity *S)
{
    char *buf = NULL;
    size_t n = 0;
    FILE *f = open_memstream(&buf, &n);
    if (!f) return;
    fprintf(f, "| DoF | positive direction (flexion, adduction): muscle (deg per unit activation) | negative direction "
               "|\n|---|---|---|\n");
    for (int d = 0; d < DOF_COUNT; d++) {
        fprintf(f, "| %s |", hs_dof_name[d]);
        for (int dir = 0; dir < 2; dir++) {
            for (int rank = 1; rank <= MUS_COUNT; rank++)
                for (int u = 0; u < MUS_COUNT; u++) {
                    int rk = dir == 0 ? S->rank_pos[d][u] : S->rank_neg[d][u];
                    if (rk == rank) fprintf(f, " %s (%.0f)", hs_muscle_abbr[u], S->slope_rad[u][d] / HS_DEG);
                }
            fputs(" |", f);
        }
        fputc('\n', f);
    }
    fprintf(f, "\nSettled posture (deg) with each muscle alone at 100%%:\n\n| muscle |");
    for (int d = 0; d < DOF_COUNT; d++) fprintf(f, " %s |", hs_dof_name[d]);
    fputs("\n|---|", f);
    for (int d = 0; d < DOF_COUNT; d++) fputs("---|", f);
    fputc('\n', f);
    for (int u = 0; u < MUS_COUNT; u++) {
        fprintf(f, "| %s |", hs_muscle_abbr[u]);
        for (int d = 0; d < DOF_COUNT; d++)
            if (S->lost[u]) fputs(" (lost) |", f);
            else fprintf(f, " %.1f |", S->q_rad[u][S->nsteps][d] / HS_DEG);
        fputc('\n', f);
    }
    if (S->nlost)
        fprintf(f,
                "\n%d muscle%s lost (the static posture did not converge at some step, even by continuation): no "
                "figure of %s, and no ranks, which are among every muscle.\n",
                S->nlost, S->nlost == 1 ? "" : "s", S->nlost == 1 ? "it" : "them");
    fclose(f);
    out_set_table_body(rc->out, buf);
    free(buf);
}

int exp_sensitivity_read(const struct exp_inputs *in, struct exp_sensitivity_spec *spec, struct hs_error *err)
{
    static const char *const extra[] = {"steps", NULL};
    int r = check_root_keys(in, extra, err);
    double steps;
    if (r || (r = scene_num(in->sc, NULL, "steps", 10, 1, 10, 0, &steps, err))) return r;
    spec->m = in->hand;
    spec->steps = (int)steps;
    return HS_OK;
}

/* The sweep's figures: every DoF's settled angle at every step, and the ranks, per muscle. */
static int sensitivity_report(const struct run_ctx *rc, const struct sensitivity *S, struct hs_error *err)
{
    int r = HS_OK;
    for (int u = 0; u < MUS_COUNT && !r; u++) {
        const char *cn = hs_muscle_abbr[u];
        if (!run_wants(rc, cn)) continue;
        if (S->lost[u]) { /* lost.h: its line on stderr, no figure */
            struct hs_error lost;
            hs_fail(&lost, HS_ENUMERIC, "", 0, cn,
                    "sensitivity: the static posture did not converge at %.0f %% activation "
                    "(residual %.3g N m), even by continuation from the step before",
                    100 * S->lost_act[u], S->lost_residual_Nm[u]);
            r = case_lost(rc, cn, HS_ENUMERIC, &lost);
            continue;
        }
        for (int k = 0; k <= S->nsteps && !r; k++) {
            int pct = (int)lround(100.0 * k / S->nsteps);
            for (int d = 0; d < DOF_COUNT && !r; d++) {
                char q[48];
                snprintf(q, sizeof q, "%s@%d", hs_dof_name[d], pct);
                r = report(rc, cn, q, S->q_rad[u][k][d] / HS_DEG, "deg", err);
            }
        }
        for (int d = 0; d < DOF_COUNT && !r; d++) {
            char q[48];
            if (S->rank_pos[d][u] > 0) {
                snprintf(q, sizeof q, "rank_%s_pos", hs_dof_name[d]);
                r = report(rc, cn, q, S->rank_pos[d][u], "rank", err);
            }
            if (!r && S->rank_neg[d][u] > 0) {
                snprintf(q, sizeof q, "rank_%s_neg", hs_dof_name[d]);
                r = report(rc, cn, q, S->rank_neg[d][u], "rank", err);
            }
        }
    }
    return r;
}

int exp_sensitivity_run(const struct exp_sensitivity_spec *spec, const struct run_ctx *rc, struct hs_error *err)
{
    out_set_table_text(rc->out, rc->com->title,
                       "Each muscle alone, activation 0..100% in equal steps; settled angle of every DoF (deg). "
                       "rank_<DoF>_pos / _neg: the muscle's rank (1 = most rotation per increment of activation) "
                       "among the muscles that rotate that DoF in the positive (flexion, adduction) or negative "
                       "direction.");
    const struct environment none = environment_default();
    double base[MUS_COUNT] = {0};
    struct sensitivity *S = malloc(sizeof *S); /* 12 kB: the heap, not the stack */
    if (!S) return hs_fail(err, HS_EINTERNAL, "", 0, "", "sensitivity: out of memory");
    int r = opt_sensitivity(spec->m, &none, base, spec->steps, S, err);
    if (!r) {
        sensitivity_table(rc, S);
        r = sensitivity_report(rc, S, err);
    }
    free(S);
    return r;
}

int report_certificate(const struct run_ctx *rc, const char *title, const char *note, const char *case_name,
                       const struct opt_result *res, const char *spread_unit, struct hs_error *err)
{
    int r = report(rc, case_name, "converged", res->converged, "bool", err);
    if (!r) r = report(rc, case_name, "optima", res->optima, "count", err);
    if (!r) r = report(rc, case_name, "optima_spread", res->optima_spread, spread_unit, err);
    if (r || res->converged) return r;
    /* the cases of this run that are not converged, named in the table's note */
    char *missing = rc->unconverged;
    size_t len = strlen(missing);
    snprintf(missing + len, rc->unconverged_size - len, "%s%s", len ? ", " : "", case_name);
    fprintf(stderr,
            "handsim: warning: case %s: the optimization is not converged: doubling the starts moved "
            "the optimum from %.4g to %.4g (more than 1 %%); raise starts\n",
            case_name, res->figure_half, res->figure);
    char *full = NULL;
    size_t n = 0;
    FILE *f = open_memstream(&full, &n);
    if (!f) return r;
    fprintf(f,
            "%s\n\nNOT CONVERGED (doubling the optimizer's starts moved the optimum by more than 1 %%; "
            "raise starts): %s.",
            note, missing);
    fclose(f);
    out_set_table_text(rc->out, title, full);
    free(full);
    return r;
}

struct opt_progress {
    struct progress *p;
};

/* An activation as a percentage, with the optimizer's round-off below 1e-6 % shown as 0. */
static double pct(double a) { return fabs(a) < 1e-8 ? 0 : 100 * a; }

static void on_progress(void *ctx, int evals, double best)
{
    struct opt_progress *op = ctx;
    char note[64];
    snprintf(note, sizeof note, "best objective %.4g", best);
    progress_note(op->p, note);
    progress_update(op->p, evals);
}

/* EI and EDC act almost in parallel (Table 3: MCP -0.90 and -0.86, PIP -0.27, DIP -0.21 cm; they differ
 * at the MCP's ab/adduction, 0.13 against -0.02 cm), so a posture fixes their combined pull and hardly
 * their split: the split the optimizer reports is its minimum-effort tie-break. At the reported total
 * T = EI + EDC, EI is moved over every value the bounds allow (EDC = T - EI) in PARALLEL_STEPS steps,
 * each a static solve; the range of EI at which the objective stays within quality_tol of the
 * reported one is the range over which the split can vary at the same objective. */
#define PARALLEL_STEPS 40
struct parallel_split {
    double total, ei_min, ei_max;
};

static int parallel_split(const struct opt_task *t, const struct opt_result *res, struct parallel_split *ps)
{
    int has = 0;
    for (int i = 0; i < t->nfree; i++) has |= (t->free_muscle[i] == MUS_EI) | (t->free_muscle[i] == MUS_EDC) << 1;
    if (has != 3) return 0;
    const double T = res->act[MUS_EI] + res->act[MUS_EDC];
    const double cap_ei = model_activation(t->m, MUS_EI, t->act_max),
                 cap_edc = model_activation(t->m, MUS_EDC, t->act_max);
    const double lo = fmax(0, T - cap_edc), hi = fmin(T, cap_ei);
    ps->total = T, ps->ei_min = res->act[MUS_EI], ps->ei_max = res->act[MUS_EI];
    for (int k = 0; k <= PARALLEL_STEPS; k++) {
        double act[MUS_COUNT];
        memcpy(act, res->act, sizeof act);
        act[MUS_EI] = lo + (hi - lo) * k / PARALLEL_STEPS;
        act[MUS_EDC] = T - act[MUS_EI];
        double obj = opt_objective_at(t, act, res->q_rad, NULL);
        if (!(obj <= res->objective + t->quality_tol)) continue;
        ps->ei_min = fmin(ps->ei_min, act[MUS_EI]), ps->ei_max = fmax(ps->ei_max, act[MUS_EI]);
    }
    return 1;
}

static int muscle_or_all(const char *name) { return strcmp(name, "all") == 0 ? 0 : hs_muscle_from_abbr(name); }

static const char finger_note[] =
    "Position optimization (Eq. 3) of the listed muscles toward the target posture, the thumb abducted out of "
    "the way by APL. Activations in % (the least sum of squared activations among solutions of the best "
    "quality), the posture reached (deg), the objective (deg^2), and how many other solutions of about the "
    "same quality the starts found (alternatives). total_pct: the sum of the activations reported (pct_sum: a sum of "
    "percentages); "
    "total_pct_stage1: the same at the best-quality optimum before the minimum-effort stage. converged: "
    "doubling the optimizer's starts changed the optimum by less than 1 % (or less than quality_tol_deg2); "
    "optima: the distinct local optima the starts reached; optima_spread: the range of their objectives. "
    "EI and EDC act almost in parallel (their moment arms differ only at the MCP's ab/adduction): the posture "
    "fixes their sum, EI_EDC_total, not their split. EI can be anywhere from EI_min to EI_max (EDC the rest of "
    "the total) with the objective within quality_tol of the one reported, so the EI and EDC columns are the "
    "minimum-effort tie-break, not a finding; read EI_EDC_total. With objective = \"position\" (the seed "
    "paper's Eq. 3 alone, no effort tie-break) the split is wherever the search stopped.";

/* A finger case's optimization task, on top of the scene-level settings already in t. */
static int read_finger_case(const struct exp_inputs *in, int c, struct opt_task *t, struct hs_error *err)
{
    static const char *const case_extra[] = {"task", "target_deg", "act_max", "muscles", NULL};
    const struct scene *sc = in->sc;
    const void *cg = sc->case_setting[c];
    const char *cn = sc->case_name[c];
    int r = check_case_keys(in, c, case_extra, err);
    if (r) return r;
    t->m = in->case_hand[c];
    char mus[MUS_COUNT][32];
    if ((r = scene_str_list(sc, cg, "muscles", muscle_or_all, mus, MUS_COUNT, &t->nfree, err))) return r;
    if (t->nfree == 1 && strcmp(mus[0], "all") == 0) { /* all 15 at once (docs/model.md: beyond the paper) */
        t->nfree = MUS_COUNT;
        for (int u = 0; u < MUS_COUNT; u++) snprintf(mus[u], sizeof mus[u], "%s", hs_muscle_abbr[u]);
    }
    if (t->nfree == 0)
        return hs_fail(err, HS_EINPUT, sc->path, scene_line(cg), "muscles", "case %s lists no muscles", cn);
    for (int i = 0; i < t->nfree; i++) t->free_muscle[i] = hs_muscle_from_abbr(mus[i]);
    if ((r = scene_num(sc, cg, "act_max", 1.0, 0.01, 1, 0, &t->act_max, err))) return r;
    const void *tg = scene_group(sc, cg, "target_deg");
    if (!tg)
        return hs_fail(err, HS_EINPUT, sc->path, scene_line(cg), "target_deg",
                       "case %s needs target_deg = { MCP = ...; PIP = ...; DIP = ...; }", cn);
    static const char *const tkeys[] = {"MCP", "PIP", "DIP", "MCP_add", NULL};
    static const int tdofs[] = {DOF_MCP_FLEX, DOF_PIP_FLEX, DOF_DIP_FLEX, DOF_MCP_ADD};
    if ((r = scene_check_keys(sc, tg, "target_deg", tkeys, err))) return r;
    for (int k = 0; k < 4 && !r; k++) {
        if (!scene_group(sc, tg, tkeys[k])) continue;
        double v;
        r = scene_num(sc, tg, tkeys[k], 0, -90, 180, 1, &v, err);
        t->target[tdofs[k]] = 1;
        t->target_rad[tdofs[k]] = v * HS_DEG;
    }
    return r;
}

/* The thumb's DoFs, when no free muscle of the case crosses the thumb; else 0. The finger experiment has
 * no object and no contact between the digits (environment_default), so the thumb's posture is set by
 * the held activations (APL's thumb_apl_act) and its passive moments alone, the same at every point of
 * the search. A thumb that APL holds on its abduction stop (a strong APL on a lax thumb: specific
 * tension drawn high at the normal passive level) is a thumb held fully aside, not a pattern the index
 * cannot make: its stops are left out of the search's constraints (opt_task.h, stop_free_dof_mask). */
static unsigned idle_thumb_dofs(const struct opt_task *t)
{
    for (int i = 0; i < t->nfree; i++) {
        const int u = t->free_muscle[i];
        if (t->m->geometric[u]) return 0; /* a line-of-action unit: its arms are the posture's */
        for (int d = DOF_CMC_FLEX; d <= DOF_IP_FLEX; d++)
            if (t->m->moment_arm_m[u][d] != 0) return 0;
    }
    return 1u << DOF_CMC_FLEX | 1u << DOF_CMC_ADD | 1u << DOF_MP_FLEX | 1u << DOF_IP_FLEX;
}

int exp_finger_read(const struct exp_inputs *in, struct exp_finger_spec *spec, struct hs_error *err)
{
    static const char *const root_extra[] = {"thumb_apl_act", "starts", "seed", "quality_tol_deg2", "objective", NULL};
    static const char *const objectives[] = {"position_then_effort", "position", NULL};
    const struct scene *sc = in->sc;
    int r = check_root_keys(in, root_extra, err);
    if (r) return r;
    double apl, starts, seed, qtol;
    if ((r = scene_num(sc, NULL, "thumb_apl_act", 0.3, 0, 1, 0, &apl, err))) return r;
    if ((r = scene_num(sc, NULL, "starts", 8, 1, 256, 0, &starts, err))) return r;
    if ((r = scene_num(sc, NULL, "seed", 1, 0, 4294967295.0, 0, &seed, err))) return r;
    /* > 0: a tolerance of zero would call only the bit-identical optimum "the same quality" */
    if ((r = scene_num(sc, NULL, "quality_tol_deg2", 1.0, 1e-9, 1e6, 0, &qtol, err))) return r;
    /* position_then_effort (default): the position error, then the least effort among the solutions of
     * its best quality; position: the seed paper's Eq. 3 alone */
    char objective[32];
    if ((r = scene_str(sc, NULL, "objective", "position_then_effort", objectives, objective, sizeof objective, err)))
        return r;
    /* every case's dynamic confirmation runs FINGER_CONFIRM_S */
    if ((r = check_duration(in, NULL, FINGER_CONFIRM_S, err))) return r;
    spec->ncases = sc->ncases;
    for (int c = 0; c < sc->ncases && !r; c++) {
        struct exp_finger_case *k = &spec->c[c];
        snprintf(k->name, sizeof k->name, "%s", sc->case_name[c]);
        struct opt_task *t = &k->task;
        *t = opt_task_default(OPT_POSITION);
        t->base_act[MUS_APL] = apl;
        t->nstarts = (int)starts;
        t->seed = (unsigned)seed;
        t->quality_tol = qtol;
        t->position_only = strcmp(objective, "position") == 0;
        r = read_finger_case(in, c, t, err);
        if (!r) t->stop_free_dof_mask = idle_thumb_dofs(t);
    }
    return r;
}

int exp_finger_run(const struct exp_finger_spec *spec, const struct run_ctx *rc, struct hs_error *err)
{
    const char *title = rc->com->title;
    char note[sizeof finger_note + 2048]; /* the note, and the cases lost (lost.h) */
    snprintf(note, sizeof note, "%s", finger_note);
    out_set_table_text(rc->out, title, note);
    int r = HS_OK, have_prev = 0, prev_nfree = 0, prev_free[MUS_COUNT] = {0};
    double prev_act[MUS_COUNT] = {0};
    const struct environment none = environment_default();
    for (int c = 0; c < spec->ncases && !r; c++) {
        const char *cn = spec->c[c].name;
        if (!run_wants(rc, cn)) continue;
        struct opt_task t = spec->c[c].task;
        t.env = &none;
        /* the previous case's optimum is a start when it used the same muscles (a sweep over
         * targets: the neighbouring answer is the natural first guess) */
        if (have_prev && prev_nfree == t.nfree && memcmp(prev_free, t.free_muscle, sizeof prev_free) == 0) {
            memcpy(t.extra_start[0], prev_act, sizeof prev_act);
            t.nextra = 1;
        }
        struct opt_progress op;
        char label[96];
        snprintf(label, sizeof label, "%s case %s", rc->com->scene_name, cn);
        op.p = progress_begin(label, 1e9, rc->opt->quiet);
        progress_unit(op.p, "evaluations");
        t.progress = on_progress;
        t.progress_ctx = &op;
        t.cancel = rc->opt->cancel;
        struct opt_result res;
        r = opt_solve(&t, &res, err);
        progress_end(op.p);
        if (r) { /* no feasible pattern: the case is lost (lost.h), the next one goes on */
            r = case_lost_noted(rc, cn, r, note, sizeof note, err);
            continue;
        }
        have_prev = 1;
        prev_nfree = t.nfree;
        memcpy(prev_free, t.free_muscle, sizeof prev_free);
        memcpy(prev_act, res.act, sizeof prev_act);
        for (int i = 0; i < t.nfree && !r; i++)
            r = report(rc, cn, hs_muscle_abbr[t.free_muscle[i]], pct(res.act[t.free_muscle[i]]), "pct", err);
        static const int shown[4] = {DOF_MCP_FLEX, DOF_PIP_FLEX, DOF_DIP_FLEX, DOF_MCP_ADD};
        for (int k = 0; k < 4 && !r; k++)
            r = report(rc, cn, hs_dof_short[shown[k]], res.q_rad[shown[k]] / HS_DEG, "deg", err);
        if (!r) r = report(rc, cn, "objective", res.objective, "deg^2", err);
        if (!r) r = report(rc, cn, "alternatives", res.alternatives, "count", err);
        if (!r) r = report(rc, cn, "total_pct", 100 * res.total_act, "pct_sum", err);
        if (!r) r = report(rc, cn, "total_pct_stage1", 100 * res.total_act_stage1, "pct_sum", err);
        struct parallel_split ps;
        if (!r && parallel_split(&t, &res, &ps)) {
            r = report(rc, cn, "EI_EDC_total", pct(ps.total), "pct_sum", err);
            if (!r) r = report(rc, cn, "EI_min", pct(ps.ei_min), "pct", err);
            if (!r) r = report(rc, cn, "EI_max", pct(ps.ei_max), "pct", err);
        }
        if (!r) r = report_certificate(rc, title, note, cn, &res, "deg^2", err);
        /* the answer is confirmed by a dynamic run settling to the same posture. What the confirmation
         * shows is its trajectory, its frames and the note below: it gives no figure. A quiet run that
         * records neither (a sweep's variant, `--results-only -q`) skips it: in make uncertainty it was
         * 13 x 3 s of dynamics per draw, half of the finger experiment's CPU, for nothing read. */
        const int confirm_seen = !rc->opt->quiet || rc->com->want_trajectory || rc->opt->frames.frame;
        if (!r && confirm_seen) {
            struct sim sim;
            double zero[DOF_COUNT] = {0};
            if ((r = sim_init(&sim, t.m, &none, zero, NULL, err))) break;
            memcpy(sim.s.alpha, res.act, sizeof sim.s.alpha);
            r = run_dynamic(rc, &sim, cn, FINGER_CONFIRM_S, NULL, NULL, NULL, 1, err);
            double worst = 0;
            for (int d = DOF_MCP_FLEX; d < DOF_COUNT; d++) worst = fmax(worst, fabs(sim.s.q_rad[d] - res.q_rad[d]));
            if (!r && worst > 0.5 * HS_DEG && !rc->opt->quiet)
                fprintf(stderr, "handsim: note: case %s: the dynamic run settles %.2f deg from the static optimum\n",
                        cn, worst / HS_DEG);
            sim_free(&sim);
        }
        if (!r) r = run_still(rc, t.m, &none, res.q_rad, res.act, cn, err);
    }
    return r;
}

void exp_finger_targets(const struct exp_finger_spec *spec, struct picture *out)
{
    out->ntargets = spec->ncases;
    for (int c = 0; c < spec->ncases; c++) {
        struct picture_target *pt = &out->target[c];
        const struct opt_task *t = &spec->c[c].task;
        snprintf(pt->case_name, sizeof pt->case_name, "%s", spec->c[c].name);
        for (int d = 0; d < DOF_COUNT; d++) pt->set[d] = t->target[d], pt->q_rad[d] = t->target_rad[d];
    }
}
