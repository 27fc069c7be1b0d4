/* plan_words.c: PLAN.md's bottom line, for a surgeon rather than a modeller. Plain words only: the
 * interventions and tasks described from what they are (an IP fusion at 20°, the key pinch), never
 * by the plan's identifiers; figures with two significant digits and no scientific notation; posture
 * error in degrees RMS. Every claim is one of the plan's decisive paired comparisons (plan_compare.c):
 * "clearly worse" and "no clear difference" mean what docs/plan.md, "Comparing two interventions",
 * says. Nothing here computes a figure: plan_report.c hands over its summary. */
#include "plan_internal.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* a DoF's name in words */
static const char *dof_words(const char *dof)
{
    static const char *const name[] = {"CMC_flex", "CMC_add", "MP_flex",  "IP_flex",
                                       "MCP_flex", "MCP_add", "PIP_flex", "DIP_flex"};
    static const char *const words[] = {"thumb CMC (flexion)", "thumb CMC (adduction)", "thumb MP",  "thumb IP",
                                        "index MCP",           "index MCP (adduction)", "index PIP", "index DIP"};
    for (size_t k = 0; k < sizeof name / sizeof name[0]; k++)
        if (strcmp(dof, name[k]) == 0) return words[k];
    return dof;
}

/* the quoted string after key in [at, end), into out ("" when absent) */
static void quoted_after(const char *at, const char *end, const char *key, char *out, size_t n)
{
    out[0] = '\0';
    const char *k = strstr(at, key);
    if (!k || (end && k >= end)) return;
    k += strlen(key);
    snprintf(out, n, "%.*s", (int)strcspn(k, "\""), k);
}

/* The intervention's surgeries in words, from the libconfig text plan_read.c wrote for them
 * ({ kind = "fusion"; dof = "IP_flex"; angle_deg = 20.0; }, ...): "" for none. */
static void surgery_words(const struct intervention *iv, char *out, size_t n)
{
    out[0] = '\0';
    size_t k = 0;
    const char *s = iv->surgeries.p;
    for (const char *at = s ? strstr(s, "kind = \"") : NULL; at && k < n;) {
        const char *next = strstr(at + 8, "kind = \"");
        char kind[32], dof[32], mus[32], w[128];
        quoted_after(at, next, "kind = \"", kind, sizeof kind);
        if (strcmp(kind, "fusion") == 0) {
            quoted_after(at, next, "dof = \"", dof, sizeof dof);
            const char *a = strstr(at, "angle_deg = ");
            double deg = a && (!next || a < next) ? strtod(a + 12, NULL) : 0;
            if (strcmp(dof, "IP_flex") == 0) snprintf(w, sizeof w, "IP fusion at %.0f°", deg);
            else snprintf(w, sizeof w, "%s fusion at %.0f°", dof_words(dof), deg);
        } else if (strcmp(kind, "transfer") == 0) {
            quoted_after(at, next, "muscle = \"", mus, sizeof mus);
            snprintf(w, sizeof w, "transfer of %s", mus);
        } else if (strcmp(kind, "zancolli_lasso") == 0) snprintf(w, sizeof w, "Zancolli lasso");
        else snprintf(w, sizeof w, "%s", kind);
        k += (size_t)snprintf(out + k, n - k, "%s%s", k ? " and " : "", w);
        at = next;
    }
}

void plan_iv_words(const struct plan *p, const struct task *t, int i, char *out, size_t n)
{
    const struct intervention *iv = &p->iv[i];
    char surg[256];
    surgery_words(iv, surg, sizeof surg);
    size_t k = (size_t)snprintf(out, n, "%s", surg[0] ? surg : "no surgery");
    const int dflt = strcmp(iv->pattern, iv->ip_fused ? "AdP" : "optimized") == 0;
    if (k < n && plan_kind_has_pattern(t->kind)) {
        static const char *const pat[] = {"AdP",         "pinch by the adductor",
                                          "FPL",         "pinch by FPL",
                                          "alternative", "the alternative pattern: AdP, APB and FPL at 30%",
                                          "optimized",   "the free thumb's best pattern"};
        for (int q = 0; q < 8; q += 2)
            if (strcmp(plan_task_pattern(t, iv), pat[q]) == 0)
                k += (size_t)snprintf(out + k, n - k, " (%s)", pat[q + 1]);
    } else if (k < n && !dflt) /* the same hand as another in this task: say what sets it apart */
        k += (size_t)snprintf(out + k, n - k, ", with the %s key-pinch pattern", iv->pattern);
    if (k < n && iv->nmuscles && (t->kind == KIND_TIP_PINCH || t->kind == KIND_RECIPROCAL)) {
        k += (size_t)snprintf(out + k, n - k, ", stimulating ");
        for (int m = 0; m < iv->nmuscles && k < n; m++)
            k += (size_t)snprintf(out + k, n - k, "%s%s",
                                  m == 0                  ? ""
                                  : m == iv->nmuscles - 1 ? " and "
                                                          : ", ",
                                  iv->muscles[m]);
    }
    /* two interventions the words cannot tell apart: the plan's order can */
    for (int j = 0; j < p->nint && k < n; j++) {
        if (j == i) continue;
        char other[320];
        surgery_words(&p->iv[j], other, sizeof other);
        if (strcmp(other, surg) == 0 &&
            (plan_kind_has_pattern(t->kind) ? !strcmp(plan_task_pattern(t, &p->iv[j]), plan_task_pattern(t, iv))
                                            : !strcmp(p->iv[j].pattern, iv->pattern)) &&
            p->iv[j].nmuscles == iv->nmuscles &&
            (iv->nmuscles == 0 || memcmp(p->iv[j].muscles, iv->muscles, sizeof iv->muscles) == 0)) {
            snprintf(out + k, n - k, " (the plan's intervention %d of %d)", i + 1, p->nint);
            break;
        }
    }
}

void plan_task_words(const struct plan *p, const struct task *t, char *out, size_t n)
{
    static const char *const kind_words[PLAN_NKINDS] = {
        "Tip-pinch posture", "Reciprocal posture",           "Key pinch",
        "Palmar grasp",      "Key pinch on the pinch meter", "Tip pinch on the pinch meter"};
    size_t k = (size_t)snprintf(out, n, "%s", kind_words[t->kind]);
    if (t->kind == KIND_TIP_PINCH || t->kind == KIND_RECIPROCAL) {
        static const char *const dn[4] = {"MCP", "PIP", "DIP", "MCP abduction"};
        const char *sep = " (target ";
        for (int d = 0; d < 4 && k < n; d++)
            if (isfinite(t->target_deg[d]))
                k += (size_t)snprintf(out + k, n - k, "%s%s %.0f°", sep, dn[d], t->target_deg[d]), sep = ", ";
        if (k < n) k += (size_t)snprintf(out + k, n - k, ")");
    } else if (t->kind == KIND_GRASP && k < n)
        k += (size_t)snprintf(out + k, n - k, " of %d cylinder%s", t->nobj, t->nobj == 1 ? "" : "s");
    /* a second task of the same kind: its own name, in words */
    int same = 0;
    for (int j = 0; j < p->ntask; j++) same += p->task[j].kind == t->kind;
    if (same > 1 && k < n) {
        k += (size_t)snprintf(out + k, n - k, ", \"");
        for (const char *c = t->name; *c && k + 1 < n; c++) out[k++] = *c == '_' ? ' ' : *c;
        if (k < n) snprintf(out + k, n - k, "\"");
        out[n - 1] = '\0';
    }
}

/* two significant digits, never scientific notation */
static void plain_number(double v, char *out, size_t n)
{
    double a = fabs(v);
    if (a == 0) snprintf(out, n, "0");
    else if (a < 0.01) snprintf(out, n, "less than 0.01");
    else if (a < 1) snprintf(out, n, "%.2f", v);
    else if (a < 10) snprintf(out, n, "%.1f", v);
    else snprintf(out, n, "%.0f", v);
}

void plan_value_words(const struct task *t, double v, char *out, size_t n)
{
    char num[32];
    plain_number(v, num, sizeof num);
    const char *about = fabs(v) < 0.01 ? "" : "about "; /* "0 N", "less than 0.01 N" stand alone */
    if (!isfinite(v)) snprintf(out, n, "no figure (every run failed)");
    else if (t->kind == KIND_LATERAL || plan_kind_is_meter(t->kind)) snprintf(out, n, "%s%s N", about, num);
    else if (t->kind == KIND_GRASP) snprintf(out, n, "%s%s%% of them held", about, num);
    else snprintf(out, n, "%s%s° RMS from the target", about, num);
}

/* "in every draw", "in 50 of 64 draws" (wins of the better one, n the draws both ran of the task's nd): the pairs the
 * comparison rests on, named when a draw is missing from them */
static void draws_words(int wins, int n, int nd, char *out, size_t len)
{
    if (wins == n && n == nd) snprintf(out, len, "in every draw");
    else if (wins == n) snprintf(out, len, "in all %d draws both computed, of %d", n, nd);
    else snprintf(out, len, "in %d of %d draws%s", wins, n, n < nd ? " both computed" : "");
}

/* the intervention that clearly beats x with the best place in order (-1: none beats it directly) */
static int clear_winner(const struct plan_summary *s, int t, int NI, const int *order, int x)
{
    for (int b = 0; b < NI; b++)
        if (s->pair[t][order[b]][x].verdict > 0) return order[b];
    return -1;
}

/* The task's runs lost to a numerical stop, in plain words (their reasons are in the technical part: plan_lost_section). */
static void lost_counts(const struct unit unit[PLAN_MAX_TASKS][PLAN_MAX_INTERVENTIONS], int t, int NI, int runs,
                        struct sbuf *md)
{
    int lost = 0;
    for (int i = 0; i < NI; i++) lost += unit[t][i].nruns_lost;
    if (lost)
        plan_sb_add(md,
                    " In %d of the task's %d draws over its interventions the model stopped numerically: each is a "
                    "lost version of the hand for its intervention, left out of the comparisons it would enter (why: "
                    "\"Lost draws\" below).",
                    lost, runs);
}

void plan_lost_section(const struct plan *p, const struct unit unit[PLAN_MAX_TASKS][PLAN_MAX_INTERVENTIONS],
                       struct sbuf *md)
{
    int any = 0;
    for (int t = 0; t < p->ntask; t++)
        for (int i = 0; i < p->nint; i++) any |= unit[t][i].nruns_lost > 0;
    if (!any) return;
    plan_sb_add(md, "## Lost draws\n\nA run that stops numerically (exit 3: a pad beyond the depth its law was fitted "
                    "to, a state that runs away, a static solve that does not converge), or that loses the unit's "
                    "one case so, gives that draw of that intervention no figure. It is counted here with the "
                    "reason the run gave (numbers written #, so that like stops count together), and every "
                    "comparison it would enter rests on the draws both interventions computed (comparisons.tsv's "
                    "draws; the pairs column below).\n\n| task | intervention | lost | reasons |\n|---|---|---|---|\n");
    for (int t = 0; t < p->ntask; t++)
        for (int i = 0; i < p->nint; i++) {
            const struct unit *u = &unit[t][i];
            if (!u->nruns_lost) continue;
            plan_sb_add(md, "| %s | %s | %d of %d runs | ", p->task[t].name, p->iv[i].name, u->nruns_lost, u->nruns);
            for (int w = 0; w < u->nlost_why; w++) {
                char cell[256];
                size_t o = 0;
                for (const char *c = u->lost[w].why; *c && o + 3 < sizeof cell; c++) {
                    if (*c == '|') cell[o++] = '\\';
                    cell[o++] = *c;
                }
                cell[o] = '\0';
                plan_sb_add(md, "%s%d x %s", w ? "; " : "", u->lost[w].n, cell);
            }
            if (u->nlost_other) plan_sb_add(md, "; %d for other reasons", u->nlost_other);
            plan_sb_add(md, " |\n");
        }
    plan_sb_add(md, "\n");
}

/* What a task's runs did not give: the meter's zero readings by why, the unreachable starts, the lost and the failed
 * runs. */
static void task_counts(const struct task *tk, const struct unit unit[PLAN_MAX_TASKS][PLAN_MAX_INTERVENTIONS], int t,
                        int NI, struct sbuf *md)
{
    int failed = 0, runs = 0, unreach = 0;
    for (int i = 0; i < NI; i++)
        failed += unit[t][i].nruns_failed, runs += unit[t][i].nruns, unreach += unit[t][i].nruns_unreachable;
    int all_zero = plan_kind_is_meter(tk->kind);
    for (int i = 0; i < NI; i++)
        for (int dr = 0; dr < tk->ndraws && unit[t][i].fig; dr++)
            all_zero &= !isfinite(unit[t][i].fig[dr]) || unit[t][i].fig[dr] == 0;
    if (all_zero)
        plan_sb_add(md,
                    " The model gave no usable pinch on the meter under any intervention, in any version of the hand, "
                    "so it cannot rank them on this reading.");
    int unstable = 0, off_pads = 0, not_held = 0, no_pattern = 0;
    for (int i = 0; i < NI; i++)
        unstable += unit[t][i].n_unstable, off_pads += unit[t][i].n_off_pads, not_held += unit[t][i].n_not_held,
            no_pattern += unit[t][i].n_no_pattern;
    if (unstable + off_pads + not_held + no_pattern) {
        const int nz[4] = {unstable, off_pads, not_held, no_pattern};
        static const char *const why[4] = {"the index gave way in",
                                           "the meter was pressed by another part of the digits than the two pads in",
                                           "the meter was not held in", "no stimulation pattern tried held it in"};
        plan_sb_add(md, " Of the task's %d runs, %d count as no usable pinch (0 N):", runs,
                    unstable + off_pads + not_held + no_pattern);
        for (int z = 0, sep = 0; z < 4; z++)
            if (nz[z]) { plan_sb_add(md, "%s %s %d", sep++ ? "," : "", why[z], nz[z]); }
        plan_sb_add(md, ".");
    }
    if (unreach)
        plan_sb_add(md,
                    " In %d of the task's %d runs the cylinder started where that drawn hand, opened, could not make "
                    "room for it: counted as not held.",
                    unreach, runs);
    lost_counts(unit, t, NI, runs, md);
    if (failed)
        plan_sb_add(md,
                    " %d of the task's %d runs failed; a draw whose run failed is left out of the comparisons "
                    "it would enter.",
                    failed, runs);
}

/* One task's paragraph: the best interventions, then each clearly worse one with the clear win that
 * puts it there. */
static void task_line(const struct plan *p, const struct unit unit[PLAN_MAX_TASKS][PLAN_MAX_INTERVENTIONS],
                      const struct plan_summary *s, int t, struct sbuf *md)
{
    const struct task *tk = &p->task[t];
    const int NI = p->nint, hb = plan_kind_higher_better[tk->kind];
    char tw[256], w[512], v[96], d[64];
    plan_task_words(p, tk, tw, sizeof tw);
    static const char *const what[PLAN_NKINDS] = {
        "how far the index stays from the target, lower is better",
        "how far the index stays from the target, lower is better",
        "force of the thumb pad on the side of the index, higher is better",
        "share of the cylinders held at the end, higher is better",
        "the meter's reading between the thumb and the side of the index, counted only while the index holds "
        "steady, higher is better",
        "the meter's reading between the thumb's and the index's tips, counted only while the index holds steady, "
        "higher is better"};
    plan_sb_add(md, "- **%s** (%s).", tw, what[tk->kind]);
    if (tk->ndraws != p->ndraws) plan_sb_add(md, " Tried in %d versions of the hand.", tk->ndraws);
    /* interventions in rank order, then by median (better first), then in the plan's order */
    int order[PLAN_MAX_INTERVENTIONS], nbest = 0, any = 0;
    for (int i = 0; i < NI; i++) order[i] = i, any |= isfinite(s->med[t][i]) != 0;
    if (!any) {
        plan_sb_add(md, " No run succeeded, so the plan says nothing about this task.\n");
        return;
    }
    for (int a = 0; a < NI; a++)
        for (int b = a + 1; b < NI; b++) {
            int x = order[a], y = order[b];
            double mx = hb ? s->med[t][x] : -s->med[t][x], my = hb ? s->med[t][y] : -s->med[t][y];
            if (!isfinite(mx)) mx = -INFINITY;
            if (!isfinite(my)) my = -INFINITY;
            if (s->rank[t][y] < s->rank[t][x] || (s->rank[t][y] == s->rank[t][x] && my > mx))
                order[a] = y, order[b] = x;
        }
    for (int a = 0; a < NI; a++) nbest += s->rank[t][order[a]] == 1;
    /* the best: one value for all when their figures read the same */
    int same = 1;
    char v0[96];
    plan_value_words(tk, s->med[t][order[0]], v0, sizeof v0);
    for (int a = 1; a < nbest; a++) {
        plan_value_words(tk, s->med[t][order[a]], v, sizeof v);
        same &= strcmp(v, v0) == 0;
    }
    if (nbest == NI && NI > 1) plan_sb_add(md, " No clear difference among the interventions:");
    else if (nbest > 1) plan_sb_add(md, " Best, with no clear difference among them:");
    else plan_sb_add(md, " Best:");
    for (int a = 0; a < nbest; a++) {
        plan_iv_words(p, tk, order[a], w, sizeof w);
        plan_value_words(tk, s->med[t][order[a]], v, sizeof v);
        plan_sb_add(md, "%s %s", a == 0 ? "" : a == nbest - 1 ? " and" : same ? "," : ";", w);
        if (!same) plan_sb_add(md, ", %s", v);
    }
    if (same) plan_sb_add(md, "%s %s", nbest > 1 ? ", each" : ",", v0);
    plan_sb_add(md, ".");
    /* the others in order, those with the same rank, figure words and clear loss told together */
    for (int a = nbest; a < NI;) {
        const int x = order[a];
        plan_value_words(tk, s->med[t][x], v, sizeof v);
        const int by = clear_winner(s, t, NI, order, x); /* -1: none beats x directly */
        const struct plan_pair *pr = by >= 0 ? &s->pair[t][by][x] : NULL;
        int end = a + 1;
        for (; end < NI; end++) {
            const int y = order[end], by_y = clear_winner(s, t, NI, order, y);
            char vy[96];
            plan_value_words(tk, s->med[t][y], vy, sizeof vy);
            const struct plan_pair *py = by_y >= 0 ? &s->pair[t][by_y][y] : NULL;
            if (s->rank[t][y] != s->rank[t][x] || strcmp(vy, v) || by_y != by ||
                (pr && (py->a_better != pr->a_better || py->equal != pr->equal || py->n != pr->n)))
                break;
        }
        for (int g = a; g < end; g++) {
            plan_iv_words(p, tk, order[g], w, sizeof w);
            if (g == a) plan_sb_add(md, " %c%s", w[0] >= 'a' && w[0] <= 'z' ? w[0] - 'a' + 'A' : w[0], w + 1);
            else plan_sb_add(md, "%s%s", g == end - 1 ? " and " : "; ", w);
        }
        plan_sb_add(md, "%s give%s %s", end - a > 1 ? "," : "", end - a > 1 ? "" : "s", v);
        if (pr) {
            char bw[512];
            plan_iv_words(p, tk, by, bw, sizeof bw);
            draws_words(pr->a_better, pr->n, tk->ndraws, d, sizeof d);
            plan_sb_add(md, " (%sworse than %s %s", end - a > 1 ? "each " : "", bw, d);
            if (pr->equal) plan_sb_add(md, ", equal in %d", pr->equal);
            plan_sb_add(md, ").");
        } else if (!isfinite(s->med[t][x])) plan_sb_add(md, ": every run failed.");
        else plan_sb_add(md, " (behind through a chain of clear differences; see the comparisons).");
        a = end;
    }
    task_counts(tk, unit, t, NI, md);
    plan_sb_add(md, "\n");
}

void plan_bottom_line(const struct plan *p, const struct unit unit[PLAN_MAX_TASKS][PLAN_MAX_INTERVENTIONS],
                      const struct plan_summary *s, struct sbuf *md)
{
    const int draws = p->ndraws, NI = p->nint;
    plan_sb_add(md, "## Bottom line\n\n");
    plan_sb_add(
        md,
        "What the model says for this hand, tried in %d plausible versions (draws) in which what is only "
        "estimated about it varies within its range; in a task every intervention meets the same %d versions. A "
        "figure is the middle value over them. \"Worse\" is said only where one intervention beats the other "
        "in clearly more than half of the versions (the rule is under \"Comparing two interventions\" "
        "below); otherwise the plan says \"no clear difference\". The model is a model: these are "
        "comparisons between interventions on a simulated hand, not predictions for the patient.\n\n",
        draws, draws);
    for (int t = 0; t < p->ntask; t++) task_line(p, unit, s, t, md);
    if (s->counted < 2) {
        plan_sb_add(md, "\n");
        return;
    } /* one task: its line is the whole answer */
    /* overall: the interventions sharing the first place */
    int first = 0;
    for (int i = 0; i < NI; i++) first += s->overall[i] == 1;
    plan_sb_add(md, "\nTaking the %d tasks as equally important, ", s->counted);
    static const struct task neutral = {.kind = KIND_GRASP}; /* words without a task's detail (the pinch's pattern) */
    const struct task *lt = &neutral;
    for (int i = 0, k = 0; i < NI; i++) {
        if (s->overall[i] != 1) continue;
        char w[512];
        plan_iv_words(p, lt, i, w, sizeof w);
        plan_sb_add(md, "%s%s", k == 0 ? "" : k == first - 1 ? " and " : ", ", w);
        k++;
    }
    plan_sb_add(md,
                " come%s first overall (the lowest average place over the tasks, a place counting only clear "
                "differences).\n\n",
                first == 1 ? "s" : "");
}
