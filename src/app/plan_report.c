/* plan_report.c: what handsim plan concludes from its units' figures: per task the medians, 5-95%
 * bands and paired comparisons of the interventions (plan_compare.c), ranks from the decisive
 * comparisons only, their mean rank, the parameter each figure hangs on, into results.tsv
 * (out_result), comparisons.tsv and PLAN.md: its bottom line in plain words first (plan_words.c), then
 * the technical tables and the pictures, each drawn at its unit's median draw. Contract: the figures
 * are read, never changed; a unit whose every draw failed ranks last and has no row in results.tsv. */
#define _XOPEN_SOURCE 700 /* snprintf of paths, access */
#include "plan.h"
#include "plan_internal.h"
#include "view_markdown.h"
#include "view_plan.h"
#include "fsutil.h"
#include "stats.h"
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* Ties (docs/plan.md): a posture error within 0.05 deg RMS (below the optimizer's own tolerance of
 * 1 deg^2 on the summed squares, which is 0.06 deg RMS at 2.7 deg RMS over three joints and less
 * beyond), a force within 0.01 N (the table's printed precision), a share of objects held exactly. */
const double plan_kind_tie[PLAN_NKINDS] = {0.05, 0.05, 0.01, 1e-9, 0.01, 0.01};

/* markdown of a figure: the unit's precision, never scientific notation */
static void fmt_fig(char *out, size_t n, double v, enum plan_kind k)
{
    if (!isfinite(v)) snprintf(out, n, "-");
    else if (k == KIND_GRASP) snprintf(out, n, "%.0f", v);
    else snprintf(out, n, "%.2f", v);
}

void plan_summarize(const struct plan *p, const struct unit unit[PLAN_MAX_TASKS][PLAN_MAX_INTERVENTIONS],
                    struct plan_summary *s)
{
    const int NI = p->nint, NT = p->ntask;
    for (int t = 0; t < NT; t++) {
        const enum plan_kind k = p->task[t].kind;
        const int draws = p->task[t].ndraws;
        int beats[PLAN_MAX_INTERVENTIONS * PLAN_MAX_INTERVENTIONS] = {0};
        for (int i = 0; i < NI; i++) {
            s->med[t][i] = stats_quantile_finite(unit[t][i].fig, draws, 0.5);
            s->lo[t][i] = stats_quantile_finite(unit[t][i].fig, draws, 0.05);
            s->hi[t][i] = stats_quantile_finite(unit[t][i].fig, draws, 0.95);
        }
        for (int i = 0; i < NI; i++)
            for (int j = 0; j < NI; j++) {
                plan_compare(unit[t][i].fig, unit[t][j].fig, draws, plan_kind_higher_better[k], plan_kind_tie[k],
                             &s->pair[t][i][j]);
                /* a unit with a figure is ahead of one whose every draw failed, as in stats_ranks_competition */
                beats[i * NI + j] = i != j && (s->pair[t][i][j].verdict > 0 ||
                                               (isfinite(s->med[t][i]) && !isfinite(s->med[t][j])));
            }
        plan_rank_decisive(beats, NI, s->rank[t]);
    }
    /* a task where no intervention has a figure says nothing about their order: left out of the mean */
    s->counted = 0;
    for (int i = 0; i < NI; i++) {
        s->meanrank[i] = 0;
        s->counted = 0;
        for (int t = 0; t < NT; t++) {
            int any = 0;
            for (int j = 0; j < NI; j++) any |= isfinite(s->med[t][j]) != 0;
            if (any) s->meanrank[i] += s->rank[t][i], s->counted++;
        }
        s->meanrank[i] = s->counted ? s->meanrank[i] / s->counted : NAN;
    }
    stats_ranks_competition(s->meanrank, NI, 0, s->overall);
}

/* results.tsv (the table's numbers) and comparisons.tsv (every ordered pair once, a before b) */
static int write_tables(struct out *o, const struct plan *p, struct unit unit[PLAN_MAX_TASKS][PLAN_MAX_INTERVENTIONS],
                        const struct plan_summary *s, struct hs_error *err)
{
    const int NI = p->nint, NT = p->ntask;
    int rc = HS_OK;
    for (int t = 0; t < NT && !rc; t++)
        for (int i = 0; i < NI && !rc; i++) {
            const char *u = plan_kind_unit[p->task[t].kind];
            const int draws = p->task[t].ndraws;
            char q[96];
            struct {
                const char *suffix;
                double v;
                const char *unit;
            } row[] = {{"median", s->med[t][i], u},
                       {"p05", s->lo[t][i], u},
                       {"p95", s->hi[t][i], u},
                       {"draws", draws - unit[t][i].nfailed, "count"},
                       {"rank", s->rank[t][i], "rank"}};
            for (size_t k = 0; k < sizeof row / sizeof row[0] && !rc; k++) {
                if (!isfinite(row[k].v)) continue; /* no draw succeeded: PLAN.md says so */
                snprintf(q, sizeof q, "%s_%s", p->task[t].name, row[k].suffix);
                rc = out_result(o, p->iv[i].name, q, row[k].v, row[k].unit, err);
            }
        }
    for (int i = 0; i < NI && !rc; i++) {
        if (!s->counted) break; /* no task has a figure: PLAN.md says so */
        rc = out_result(o, p->iv[i].name, "mean_rank", s->meanrank[i], "rank", err);
        if (!rc) rc = out_result(o, p->iv[i].name, "overall_rank", s->overall[i], "rank", err);
    }
    struct sbuf c = {0};
    plan_sb_add(&c, "task\ta\tb\tdraws\ta_better\tequal\tb_better\tp_a_beats_b\twilson95_lo\twilson95_hi\tverdict\n");
    for (int t = 0; t < NT; t++)
        for (int i = 0; i < NI; i++)
            for (int j = i + 1; j < NI; j++) {
                const struct plan_pair *pr = &s->pair[t][i][j];
                plan_sb_add(&c, "%s\t%s\t%s\t%d\t%d\t%d\t%d\t", p->task[t].name, p->iv[i].name, p->iv[j].name, pr->n,
                            pr->a_better, pr->equal, pr->b_better);
                if (pr->n) plan_sb_add(&c, "%.6f\t%.6f\t%.6f\t", pr->p, pr->lo, pr->hi);
                else plan_sb_add(&c, "\t\t\t");
                plan_sb_add(&c, "%s\n",
                            pr->verdict > 0   ? "a_better"
                            : pr->verdict < 0 ? "b_better"
                                              : "no_clear_difference");
            }
    char path[PATH_MAX];
    out_path(o, "comparisons.tsv", path, sizeof path);
    if (!rc && (c.oom || sweep_util_write(path, c.p, c.n)))
        rc = hs_fail(err, HS_EINTERNAL, path, 0, "", "cannot write: %s", c.oom ? "out of memory" : strerror(errno));
    free(c.p);
    return rc;
}

/* a meter cell's draws that scored 0 N, by why (plan_units.c, meter_figure) */
static void meter_zeros(const struct unit *u, struct sbuf *md)
{
    const int n[4] = {u->n_unstable, u->n_off_pads, u->n_not_held, u->n_no_pattern};
    static const char *const why[4] = {"index gave way", "pressed off the pads", "meter not held",
                                       "no pattern held the meter"};
    if (!n[0] && !n[1] && !n[2] && !n[3]) return;
    plan_sb_add(md, " (0 N in");
    for (int k = 0, first = 1; k < 4; k++)
        if (n[k]) plan_sb_add(md, "%s %d: %s", first ? "" : ";", n[k], why[k]), first = 0;
    plan_sb_add(md, ")");
}

/* "With 64 draws" or, when a task has its own count, "With 64 draws (12 in key_pinch_meter)" */
static void draws_note(const struct plan *p, struct sbuf *md)
{
    plan_sb_add(md, "%d draws", p->ndraws);
    int any = 0;
    for (int t = 0; t < p->ntask; t++)
        if (p->task[t].ndraws != p->ndraws)
            plan_sb_add(md, "%s%d in %s", any++ ? ", " : " (", p->task[t].ndraws, p->task[t].name);
    if (any) plan_sb_add(md, ")");
}

/* the technical table: median [5%, 95%] #rank per cell */
static void figures_table(const struct plan *p, struct unit unit[PLAN_MAX_TASKS][PLAN_MAX_INTERVENTIONS],
                          const struct plan_summary *s, struct sbuf *md)
{
    const int draws = p->ndraws, NI = p->nint, NT = p->ntask;
    int fewest = draws;
    for (int t = 0; t < NT; t++) fewest = p->task[t].ndraws < fewest ? p->task[t].ndraws : fewest;
    plan_sb_add(
        md, "## The figures\n\nEach cell: the median of the task's figure over the draws, [5%%, 95%%] band (quantiles "
            "interpolated between the sorted draws), and the intervention's rank in the task: 1 + the number of "
            "interventions clearly better than it, directly or through a chain of clear differences (the rule "
            "under \"Comparing two interventions\"), so interventions with no clear difference between them "
            "can share a rank. With ");
    draws_note(p, md);
    plan_sb_add(md,
                " the band's ends rest on the %s draws at either end: read it as the spread of plausible outcomes, not "
                "as a confidence interval of the median.",
                fewest < 20    ? "one or two most extreme"
                : fewest < 100 ? "three to five most extreme"
                               : "most extreme few percent of");
    for (int t = 0; t < NT; t++)
        if (plan_kind_is_meter(p->task[t].kind)) {
            plan_sb_add(
                md, " A pinch on the meter counts only with the index stable: a draw whose index gave way (a joint "
                    "outside its range), whose meter was pressed off the pads (held by another part of the digits than "
                    "the thumb's distal pad and the task's index pad: not the pinch asked for), whose meter was not "
                    "held (squeezed out, faces unequal or still moving) or whose optimization found no pattern that "
                    "held the meter scores 0 N, and the cell says how many.");
            break;
        }
    plan_sb_add(md, "\n\n");
    plan_sb_add(md, "| intervention |");
    for (int t = 0; t < NT; t++)
        plan_sb_add(md, " %s: %s, %s (%s better) |", p->task[t].name, plan_kind_figure[p->task[t].kind],
                    plan_kind_unit[p->task[t].kind], plan_kind_higher_better[p->task[t].kind] ? "higher" : "lower");
    plan_sb_add(md, " mean rank | overall |\n|---|");
    for (int t = 0; t < NT; t++) plan_sb_add(md, "---|");
    plan_sb_add(md, "---|---|\n");
    for (int i = 0; i < NI; i++) {
        plan_sb_add(md, "| %s |", p->iv[i].name);
        for (int t = 0; t < NT; t++) {
            char a[32], b[32], c[32];
            enum plan_kind k = p->task[t].kind;
            fmt_fig(a, sizeof a, s->med[t][i], k), fmt_fig(b, sizeof b, s->lo[t][i], k),
                fmt_fig(c, sizeof c, s->hi[t][i], k);
            plan_sb_add(md, " %s [%s, %s] #%d", a, b, c, s->rank[t][i]);
            if (unit[t][i].nruns_failed)
                plan_sb_add(md, " (%d of %d runs failed)", unit[t][i].nruns_failed, unit[t][i].nruns);
            if (unit[t][i].copy_of) plan_sb_add(md, " (the runs of %s)", p->iv[unit[t][i].copy_of - 1].name);
            if (unit[t][i].nruns_lost)
                plan_sb_add(md, " (%d of %d runs lost: a numerical stop)", unit[t][i].nruns_lost, unit[t][i].nruns);
            if (unit[t][i].nruns_unreachable)
                plan_sb_add(md, " (%d of %d runs: start out of the hand's reach, not held)",
                            unit[t][i].nruns_unreachable, unit[t][i].nruns);
            meter_zeros(&unit[t][i], md);
            plan_sb_add(md, " |");
        }
        if (isfinite(s->meanrank[i])) plan_sb_add(md, " %.2f | %d |\n", s->meanrank[i], s->overall[i]);
        else plan_sb_add(md, " - | - |\n");
    }
    plan_sb_add(md,
                "\nOverall: by the mean of the per-task ranks (lower is better), equal means sharing a rank; every "
                "task weighs the same. A figure whose every draw failed ranks last; a task where no intervention has "
                "a figure is left out of the mean. results.tsv holds these numbers.\n\n");
}

/* every pair of interventions per task: the paired counts, the probability and its interval */
static void comparisons(const struct plan *p, const struct plan_summary *s, struct sbuf *md)
{
    const int NI = p->nint;
    plan_sb_add(md,
                "## Comparing two interventions\n\nDraw k is the same hand under every intervention, so two "
                "interventions are compared draw by draw, over the draws both ran. The probability that A beats B is "
                "the share of those draws in which A's figure is better, a tie counting half (a posture error within "
                "0.05 deg RMS, a force within 0.01 N, the same share of objects held); with it, its 95%% Wilson score "
                "interval, which says how precisely that many draws pin the share down. A difference is called clear "
                "(decisive) when the interval excludes 1/2: the draws are then unlikely (below 5%%) to have come from "
                "two interventions that each win half of the plausible hands. Otherwise: no clear difference. With "
                "%.0f draws, a clear difference needs one intervention to win about %.0f%% of them. Pairs: the draws "
                "both interventions computed, which the comparison rests on. comparisons.tsv holds every pair.\n\n",
                (double)p->ndraws, 100 * (0.5 + 0.98 / sqrt(p->ndraws > 0 ? p->ndraws : 1)));
    for (int t = 0; t < p->ntask; t++) {
        const int nd = p->task[t].ndraws;
        plan_sb_add(md, "**%s**", p->task[t].name);
        if (nd != p->ndraws)
            plan_sb_add(md, " (%d draws: %s)", nd,
                        nd < 6 ? "too few for any difference to be clear"
                               : "a clear difference needs about two thirds of them or more");
        plan_sb_add(md, "\n\n| A | B | pairs | A better | equal | B better | P(A beats B) [95%% Wilson] | verdict |\n"
                        "|---|---|---|---|---|---|---|---|\n");
        for (int i = 0; i < NI; i++)
            for (int j = i + 1; j < NI; j++) {
                const struct plan_pair *pr = &s->pair[t][i][j];
                plan_sb_add(md, "| %s | %s | %d | %d | %d | %d | ", p->iv[i].name, p->iv[j].name, pr->n, pr->a_better,
                            pr->equal, pr->b_better);
                if (pr->n) plan_sb_add(md, "%.2f [%.2f, %.2f] | ", pr->p, pr->lo, pr->hi);
                else plan_sb_add(md, "- | ");
                if (pr->verdict) plan_sb_add(md, "%s better |\n", pr->verdict > 0 ? p->iv[i].name : p->iv[j].name);
                else plan_sb_add(md, "no clear difference |\n");
            }
        plan_sb_add(md, "\n");
    }
}

/* the parameter each figure hangs on most (Spearman's rho) */
static void hangs_on(const struct plan *p, struct unit unit[PLAN_MAX_TASKS][PLAN_MAX_INTERVENTIONS], struct sbuf *md)
{
    const int NI = p->nint, NT = p->ntask;
    plan_sb_add(
        md,
        "## What each figure hangs on\n\nThe parameter with the largest |Spearman's rho| between its drawn "
        "values and the figure across the draws (- when the figure is the same in every draw):\n\n| intervention |");
    for (int t = 0; t < NT; t++) plan_sb_add(md, " %s |", p->task[t].name);
    plan_sb_add(md, "\n|---|");
    for (int t = 0; t < NT; t++) plan_sb_add(md, "---|");
    plan_sb_add(md, "\n");
    for (int i = 0; i < NI; i++) {
        plan_sb_add(md, "| %s |", p->iv[i].name);
        for (int t = 0; t < NT; t++) {
            const struct unit *u = &unit[t][i];
            const int draws = p->task[t].ndraws;
            int kb = -1;
            double rb = 0;
            for (int k = 0; k < u->npar; k++) {
                double x[PLAN_MAX_DRAWS + 1];
                for (int v = 0; v < draws; v++) x[v] = u->par[v * SWEEP_MAX_PARAMS + k];
                double r = stats_spearman_finite(x, u->fig, draws);
                if (isfinite(r) && fabs(r) > fabs(rb)) rb = r, kb = k;
            }
            if (kb >= 0) plan_sb_add(md, " %s (%+.2f) |", u->parname[kb], rb);
            else plan_sb_add(md, " - |");
        }
        plan_sb_add(md, "\n");
    }
    plan_sb_add(md, "\n");
}

static void tasks_section(const struct plan *p, struct sbuf *md)
{
    plan_sb_add(md, "## The tasks\n\n");
    for (int t = 0; t < p->ntask; t++) {
        const struct task *tk = &p->task[t];
        plan_sb_add(md, "- **%s** (%s): ", tk->name, plan_kind_names[tk->kind]);
        if (tk->kind == KIND_LATERAL)
            plan_sb_add(md,
                        "the lateral_pinch experiment on the intervention's hand; the figure is the thumb pad's normal "
                        "force at the end of the settle, counted as 0 N when the IP hyperextends (ip_stable = 0). The "
                        "stimulation: fused_AdP (adductor at full command) or fused_FPL for a fused IP, the "
                        "alternative pattern (AdP, APB, FPL at 30%%), or the optimized pattern of the free thumb "
                        "(the default without an IP fusion); the profile's activation bounds cap every command.\n");
        else if (plan_kind_is_meter(tk->kind))
            plan_sb_add(
                md,
                "the %s experiment on the intervention's hand: the thumb's distal pad and the index's %s on the "
                "two faces of the pinch meter, the index free and held by its own muscles. The figure is the "
                "meter's reading (pinch_force) at the end of the hold, counted only when the index held stable "
                "(index_stable: the meter held, its faces within 2%% and at rest, every index joint within its "
                "range); otherwise 0 N, as a reading taken while the index gives way is no usable pinch. The "
                "stimulation is the intervention's key-pinch pattern, as in lateral_pinch, with the scene's index "
                "hold added; the optimized pattern searches the thumb's and the index's muscles and scores 0 N when "
                "none of its patterns held the meter.%s%s\n",
                plan_kind_experiment(tk->kind),
                tk->kind == KIND_KEY_METER ? "middle phalanx (radial side)" : "distal pad",
                tk->no_search ? " Here (optimize = false) an intervention whose pattern is the optimized one runs the "
                                "alternative pattern with the index hold instead, as the search holds the meter a few "
                                "hundred times for each hand: its reading is that pattern's, not the free thumb's best "
                                "(the search starts from it, among other patterns)."
                              : "",
                tk->effort_search
                    ? " Effort (effort = strongest_held): a clinic records the strongest pinch the patient holds, and "
                      "an FNS patient's effort is the stimulator's command, which scales the whole pattern (the "
                      "thumb's muscles and the index hold alike, each up to the profile's cap); so a named pattern is "
                      "read at the strongest command (100, 75, 50, 25% down to the first held, then one step "
                      "halfway above it) whose hold keeps the index stable, the meter seated where the index stands "
                      "under that command's hold (the registry's rows that would place the index otherwise are not "
                      "drawn). Each run's effort (pct) and effort_holds say which command was read."
                    : "");
        else if (tk->kind == KIND_GRASP)
            plan_sb_add(md,
                        "the palmar_dynamic grasp of %d cylinder%s (sizes and starting positions of the plan), each "
                        "object its own run; the figure is the percentage of the objects held at the end, among "
                        "those whose run succeeded in that draw.\n",
                        tk->nobj, tk->nobj == 1 ? "" : "s");
        else
            plan_sb_add(md,
                        "the finger experiment's position optimization toward the target posture; the figure is the "
                        "RMS of the angle errors over the targeted joints at the optimum, sqrt(objective / joints), in "
                        "deg (the objective being their sum of squares in deg^2).\n");
    }
    plan_sb_add(md, "\n");
}

/* the settle (hold) time of a pinch protocol (its figure is the force at its end), as the shipped scene's text
 * gives it; the experiments' default 1.5 s when it does not */
static double pinch_settle_s(const struct plan *p, enum plan_kind kind)
{
    const char *s = p->protocol[plan_protocol_of(kind)].p, *at = s ? strstr(s, "settle_s = ") : NULL;
    double v = at ? strtod(at + 11, NULL) : 0;
    return v > 0 ? v : 1.5;
}

/* A meter draw's picture time: the end of its hold (hold_time in the draw's results.tsv: a hold that lost the meter
 * ends early, and a picture after the run's end cannot be drawn), else the protocol's settle time; 0 when the case
 * held nothing to draw (an optimized case none of whose patterns held the meter reports feasible = 0 and no hold). */
static double meter_at_s(const char *run, const char *cn, double settle_s)
{
    char path[PATH_MAX + 200], pat[160];
    snprintf(path, sizeof path, "%s/out/results.tsv", run);
    char *t = fs_read_whole_file(path, NULL);
    snprintf(pat, sizeof pat, "\t%s\tfeasible\t0\t", cn);
    double at = t && strstr(t, pat) ? 0 : settle_s;
    snprintf(pat, sizeof pat, "\t%s\thold_time\t", cn);
    const char *h = t && at > 0 ? strstr(t, pat) : NULL;
    if (h) at = fmin(settle_s, strtod(h + strlen(pat), NULL));
    free(t);
    return at;
}

/* One picture: intervention i in task t at its median draw, from a copy of that draw's scene named for
 * what it shows (the picture's own header names its scene). */
static int picture(struct out *o, const struct plan *p, struct unit unit[PLAN_MAX_TASKS][PLAN_MAX_INTERVENTIONS],
                   const struct plan_summary *s, const char *uroot, int t, int i, const char *role, struct sbuf *md,
                   struct hs_error *err)
{
    const struct task *tk = &p->task[t];
    const int draws = tk->ndraws, v = plan_median_draw(&unit[t][i], draws, s->med[t][i]);
    char tw[256], iw[512], rel[256], png[PATH_MAX], cfg[PATH_MAX], run[PATH_MAX + 128], src[PATH_MAX + 160],
        data[PATH_MAX + 160], logp[PATH_MAX + 8], cn[64], at[32] = "", a[32], b[32], c[32];
    plan_task_words(p, tk, tw, sizeof tw);
    plan_iv_words(p, tk, i, iw, sizeof iw);
    if (v < 0) {
        plan_sb_add(md, "%s, %s (%s): not drawn, no draw ran.\n\n", tw, iw, role);
        return HS_OK;
    }
    char runs_rel[256];
    plan_unit_rel(p, t, plan_unit_runs_of(&unit[t][i], i), 0, runs_rel, sizeof runs_rel);
    snprintf(run, sizeof run, "%s/%s/sweep/runs/%04d", uroot, runs_rel, v);
    snprintf(src, sizeof src, "%s/scene.cfg", run);
    snprintf(data, sizeof data, "%s/data", run);
    snprintf(rel, sizeof rel, "stills/%s_%s_draw%04d", tk->name, p->iv[i].name, v);
    char relp[300], relc[300];
    snprintf(relp, sizeof relp, "%s.png", rel), snprintf(relc, sizeof relc, "%s.cfg", rel);
    out_path(o, relp, png, sizeof png);
    out_path(o, relc, cfg, sizeof cfg);
    size_t len;
    char *text = fs_read_whole_file(src, &len), msg[512] = "";
    if (fs_mkdir_p(cfg, 1, NULL, 0) || !text || sweep_util_write(cfg, text, len)) {
        free(text);
        return hs_fail(err, HS_EINTERNAL, cfg, 0, "", "cannot copy the draw's scene %s: %s", src, strerror(errno));
    }
    free(text);
    const int pat = plan_kind_has_pattern(tk->kind);
    if (pat)
        plan_lateral_case(tk, &p->iv[i], cn, sizeof cn), snprintf(at, sizeof at, "%.17g", pinch_settle_s(p, tk->kind));
    if (plan_kind_is_meter(tk->kind)) snprintf(at, sizeof at, "%g", meter_at_s(run, cn, pinch_settle_s(p, tk->kind)));
    if (tk->kind == KIND_GRASP) snprintf(at, sizeof at, "1.9");
    snprintf(logp, sizeof logp, "%s.log", png);
    const int nothing = plan_kind_is_meter(tk->kind) && strtod(at, NULL) <= 0;
    int sr = nothing ? -1
                     : plan_render_still(cfg, pat ? cn : NULL, at[0] ? at : NULL, png, logp,
                                         access(data, F_OK) == 0 ? data : NULL);
    if (nothing) snprintf(msg, sizeof msg, "no pattern the optimizer tried held the meter: there is no hold to draw");
    if (sr && !nothing) {
        char *e = fs_read_whole_file(logp, NULL);
        snprintf(msg, sizeof msg, "%.*s", e ? (int)strcspn(e, "\n") : 0, e ? e : "");
        free(e);
    }
    remove(logp);
    fmt_fig(a, sizeof a, unit[t][i].fig[v], tk->kind), fmt_fig(b, sizeof b, s->lo[t][i], tk->kind);
    fmt_fig(c, sizeof c, s->hi[t][i], tk->kind);
    const char *u = plan_kind_unit[tk->kind];
    plan_sb_add(md,
                "**%s, %s** (%s): draw %04d of the %d, the median draw. In this draw: %s %s; the band over the "
                "draws: %s to %s %s.",
                tw, iw, role, v, draws, a, u, b, c, u);
    if (tk->kind == KIND_GRASP) plan_sb_add(md, " The picture shows the first cylinder near the end of its run.");
    if (tk->kind == KIND_LATERAL)
        plan_sb_add(md, " The picture shows the end of the settle, where the force is taken.");
    if (plan_kind_is_meter(tk->kind))
        plan_sb_add(md, " The picture shows the end of the hold (t = %s s), where the reading is taken.", at);
    if (!sr) plan_sb_add(md, "\n\n![%s %s draw %04d](%s)\n\n", tk->name, p->iv[i].name, v, relp);
    else plan_sb_add(md, " Not drawn (%s).\n\n", msg[0] ? msg : "handsim render failed");
    return HS_OK;
}

/* PLAN.html beside PLAN.md: the same text as one page (view_markdown.h), its stills linked from stills/ */
static int plan_report_html(struct out *o, const struct sbuf *md, const char *mdpath, struct hs_error *err)
{
    char html[PATH_MAX], base[PATH_MAX];
    out_path(o, "PLAN.html", html, sizeof html);
    snprintf(base, sizeof base, "%s", mdpath);
    char *slash = strrchr(base, '/');
    if (slash) *slash = '\0';
    return view_markdown_write(md->p, md->n, slash ? base : ".", html, err);
}

int plan_report(struct out *o, const struct plan *p, struct unit unit[PLAN_MAX_TASKS][PLAN_MAX_INTERVENTIONS],
                const char *profile, const char *planfile, const char *uroot, const char *ulabel, struct sbuf *md,
                struct hs_error *err)
{
    const int NI = p->nint, NT = p->ntask;
    static struct plan_summary s;
    memset(&s, 0, sizeof s);
    plan_summarize(p, unit, &s);
    int rc = write_tables(o, p, unit, &s, err);

    plan_sb_add(md, "# %s\n\n", p->title);
    plan_bottom_line(p, unit, &s, md);
    plan_sb_add(md,
                "The sections below are for the modeller: profile `%s`, plan `%s`, %d intervention%s x %d task%s, each "
                "judged over ",
                profile, planfile, NI, NI == 1 ? "" : "s", NT, NT == 1 ? "" : "s");
    draws_note(p, md);
    plan_sb_add(md, " (draw k holds the same parameter values for every intervention of a task). ");
    if (p->registry) {
        plan_sb_add(
            md, "The draws are the registry of estimates' (scenes/estimates/): every row that applies to the task's "
                "experiment, draw 0 with every row at its nominal value, the other draws a quasi-random design over "
                "them (each unit's sweep.cfg and bands.md name the rows). Held at their nominal because the profile "
                "states them: ");
        for (int k = 0; k < p->nfix; k++) plan_sb_add(md, "%s%s", k ? ", " : "", p->fix[k]);
        plan_sb_add(md, "%s.\n\n", p->nfix ? "" : "none");
    } else
        plan_sb_add(md,
                    "The draws are of the plan's own parameters (seed %.0f), not of the whole registry of "
                    "estimates: what the plan leaves out is held at its shipped value.\n\n",
                    p->seed);
    figures_table(p, unit, &s, md);
    comparisons(p, &s, md);
    plan_lost_section(p, unit, md);
    hangs_on(p, unit, md);
    tasks_section(p, md);
    /* Pictures: per task the baseline (the plan's first intervention) and the best (rank 1, the best
     * median among those), each at its median draw, so that the figure it shows lies in its band: from 3 draws
     * up the median draw lies between the interpolated 5 % and 95 % quantiles; of 2, both lie outside them. */
    plan_sb_add(md,
                "## Pictures\n\nPer task, the baseline (the plan's first intervention) and the best, each drawn at "
                "its median draw (the draw whose figure is nearest the median), so the picture shows a hand whose "
                "figure lies inside the table's band (from three draws up: of two, each lies just outside the band "
                "interpolated between them): the finger at its optimized posture, the key pinch at the end "
                "of its settle, a pinch on the meter at the end of its hold, the grasp of the first object near its "
                "end. Each picture's scene is beside it "
                "(stills/*.cfg; its data folder is the draw's, in %s/).\n\n",
                ulabel);
    for (int t = 0; t < NT && !rc; t++) {
        const int hb = plan_kind_higher_better[p->task[t].kind];
        int best = -1;
        for (int i = 0; i < NI; i++)
            if (s.rank[t][i] == 1 && isfinite(s.med[t][i]) &&
                (best < 0 || (hb ? s.med[t][i] > s.med[t][best] : s.med[t][i] < s.med[t][best])))
                best = i;
        rc = picture(o, p, unit, &s, uroot, t, 0, best == 0 ? "baseline, and the best" : "baseline", md, err);
        if (!rc && best > 0) rc = picture(o, p, unit, &s, uroot, t, best, "best", md, err);
    }
    plan_sb_add(md,
                "Every intervention x task is one sweep in `%s/TASK/INTERVENTION/` (scene.cfg, sweep.cfg, "
                "sweep/sweep.tsv and each draw's run; a grasp has a folder per object). A draw's posture can be "
                "drawn with `handsim render %s/TASK/INTERVENTION/sweep/runs/NNNN/scene.cfg` (with "
                "HANDSIM_DATA=%s/TASK/INTERVENTION/sweep/runs/NNNN/data when it has one).\n",
                ulabel, ulabel, ulabel);
    if (!rc && p->viewer) rc = plan_view_write(o, p, unit, &s, uroot, md, err); /* --viewer: view.html */
    if (md->oom) rc = hs_fail(err, HS_EINTERNAL, "", 0, "", "out of memory");
    char mdpath[PATH_MAX];
    out_path(o, "PLAN.md", mdpath, sizeof mdpath);
    if (!rc && sweep_util_write(mdpath, md->p, md->n))
        rc = hs_fail(err, HS_EINTERNAL, mdpath, 0, "", "cannot write: %s", strerror(errno));
    if (!rc) rc = plan_report_html(o, md, mdpath, err);
    out_set_table_text(o, p->title,
                       "The plan's figures per intervention: TASK_median, TASK_p05, TASK_p95 (the 5-95% "
                       "band over the draws), TASK_draws (draws that succeeded), TASK_rank (from the clear "
                       "paired differences only); mean_rank and overall_rank. PLAN.md reads them; "
                       "comparisons.tsv holds every pair's paired probability and its Wilson interval.");
    return rc;
}
