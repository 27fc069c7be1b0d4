/* sweep_collect.c: every variant's results.tsv -> DIR/sweep.tsv and DIR/summary.md (sweep.h).
 *
 * A variant's status: "ok" (runs/NNNN/out, published by handsim run only when the run succeeded,
 * and whole: out_validate checks it against the run's stamp, row by row), "invalid" (an out/ that
 * fails that check: a results.tsv emptied, truncated or edited afterwards; the next sweep reruns
 * it), "failed" (runs/NNNN/error.txt: the run's stderr), "stale" (its variant.tsv is not what the
 * sweep file expands to now: the folder is from an older sweep) or "missing" (not run yet).
 * Every variant gets rows in sweep.tsv; one that is not ok gets one row with its status and empty
 * figure cells, so nothing is dropped silently.
 *
 * Statistics per figure (case and quantity) over the ok variants: mean, sample standard deviation
 * (n - 1), min, max and the 5, 25, 50, 75, 95% quantiles by linear interpolation between order
 * statistics (Hyndman and Fan 1996, definition 7, as R's and NumPy's default). A bool figure's mean
 * is the fraction of variants where it is true (e.g. grasp success). Then Pearson's r between
 * each figure and each numeric parameter: which uncertain parameter a result hangs on. */
#include "lost_line.h"
#include "output.h"
#include "stats.h"
#include "sweep_internal.h"
#include "sweep.h"
#include "table.h"
#include <fnmatch.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>


static struct sweep_figure *figure_get(struct sweep_figures *fs, const char *e, const char *c, const char *q,
                                       const char *u)
{
    /* rows of every results.tsv come in the same order: try the one after the last match first */
    for (int k = 0; k < fs->n; k++) {
        int i = (fs->hint + k) % fs->n;
        struct sweep_figure *f = &fs->f[i];
        if (strcmp(f->cas, c) == 0 && strcmp(f->qty, q) == 0 && strcmp(f->exp, e) == 0 && strcmp(f->unit, u) == 0) {
            fs->hint = i + 1;
            return f;
        }
    }
    if (fs->n == fs->cap) {
        int cap = fs->cap ? 2 * fs->cap : 64;
        struct sweep_figure *nf = realloc(fs->f, (size_t)cap * sizeof *nf);
        if (!nf) return NULL;
        fs->f = nf, fs->cap = cap;
    }
    struct sweep_figure *f = &fs->f[fs->n++];
    memset(f, 0, sizeof *f);
    snprintf(f->exp, sizeof f->exp, "%s", e);
    snprintf(f->cas, sizeof f->cas, "%s", c);
    snprintf(f->qty, sizeof f->qty, "%s", q);
    snprintf(f->unit, sizeof f->unit, "%s", u);
    fs->hint = fs->n;
    return f;
}

static int figure_add(struct sweep_figure *f, double v, int variant)
{
    if (f->n == f->cap) {
        int cap = f->cap ? 2 * f->cap : 16;
        double *nv = realloc(f->val, (size_t)cap * sizeof *nv);
        if (!nv) return -1;
        f->val = nv;
        int *ni = realloc(f->var, (size_t)cap * sizeof *ni);
        if (!ni) return -1;
        f->var = ni;
        f->cap = cap;
    }
    f->val[f->n] = v;
    f->var[f->n++] = variant;
    return 0;
}

static void figures_free(struct sweep_figures *fs)
{
    for (int i = 0; i < fs->n; i++) {
        free(fs->f[i].val);
        free(fs->f[i].var);
    }
    free(fs->f);
    for (int v = 0; v < fs->nvariants && fs->why; v++) free(fs->why[v]);
    free(fs->why);
}

/* ---- why a draw gave no figure ------------------------------------------------------------- */

/* A reason as it is counted: "handsim: " dropped, every number (digits with their point, sign and exponent)
 * as '#', at most n - 1 bytes, on one line. */
static void reason_key(const char *in, size_t len, char *out, size_t n)
{
    if (len >= 9 && strncmp(in, "handsim: ", 9) == 0) in += 9, len -= 9;
    size_t o = 0;
    for (size_t i = 0; i < len && o + 1 < n; i++) {
        const char c = in[i];
        const char p = i ? in[i - 1] : ' ';
        const int in_word = (p >= 'a' && p <= 'z') || (p >= 'A' && p <= 'Z') || p == '_'; /* DI1t, d3_x: a name */
        if (!in_word && ((c >= '0' && c <= '9') ||
                         ((c == '.' || c == '-' || c == '+') && i + 1 < len && in[i + 1] >= '0' && in[i + 1] <= '9'))) {
            while (i + 1 < len && ((in[i + 1] >= '0' && in[i + 1] <= '9') || in[i + 1] == '.' ||
                                   ((in[i + 1] == 'e') && i + 2 < len &&
                                    (in[i + 2] == '-' || (in[i + 2] >= '0' && in[i + 2] <= '9')))))
                i += in[i + 1] == 'e' ? 2 : 1;
            if (!(o > 0 && out[o - 1] == '#')) out[o++] = '#';
        } else out[o++] = c == '\t' || c == '\n' || c == '\r' ? ' ' : c;
    }
    out[o] = '\0';
}

static int why_add(char **why, const char *cas, const char *reason, size_t len)
{
    char key[300];
    reason_key(reason, len, key, sizeof key);
    size_t old = *why ? strlen(*why) : 0, add = strlen(cas) + strlen(key) + 3;
    char *w = realloc(*why, old + add);
    if (!w) return -1;
    snprintf(w + old, add, "%s\t%s\n", cas, key);
    *why = w;
    return 0;
}

/* A variant's lost cases, from the lines its run wrote on stderr (runs/NNNN/log.txt of an ok run, error.txt of
 * one that failed or published nothing). */
static int why_from_log(const char *dir, int v, const char *file, char **why)
{
    char path[PATH_MAX];
    snprintf(path, sizeof path, "%s/runs/%04d/%s", dir, v, file);
    char *log = fs_read_whole_file(path, NULL);
    int rc = 0;
    const size_t hl = strlen(LOST_HEAD);
    for (const char *s = log; s && *s && !rc;) {
        const char *eol = strchr(s, '\n'), *end = eol ? eol : s + strlen(s);
        const char *mid = strncmp(s, LOST_HEAD, hl) == 0 ? strstr(s + hl, LOST_MID) : NULL;
        if (mid && mid < end) {
            char cas[64];
            snprintf(cas, sizeof cas, "%.*s", (int)(mid - s - hl), s + hl);
            const char *r = mid + strlen(LOST_MID);
            rc = why_add(why, cas, r, (size_t)(end - r));
        }
        s = eol ? eol + 1 : end;
    }
    free(log);
    return rc;
}

void sweep_why_of(const struct sweep_figures *fs, int v, const char *cas, char *out, size_t n)
{
    out[0] = '\0';
    const char *w = v >= 0 && v < fs->nvariants && fs->why ? fs->why[v] : NULL;
    for (const char *s = w; s && *s; s = strchr(s, '\n') + 1) {
        const char *tab = strchr(s, '\t'), *eol = strchr(s, '\n');
        if (!tab || !eol) break;
        if ((tab - s == 1 && s[0] == '*') || ((size_t)(tab - s) == strlen(cas) && strncmp(s, cas, strlen(cas)) == 0)) {
            snprintf(out, n, "%.*s", (int)(eol - tab - 1), tab + 1);
            return;
        }
    }
}

static int wanted(const struct sweep *sw, const char *quantity)
{
    if (sw->ncollect == 0) return 1;
    for (int i = 0; i < sw->ncollect; i++)
        if (fnmatch(sw->collect[i], quantity, 0) == 0) return 1;
    return 0;
}


/* Markdown-safe copy: '|' escaped, newlines and tabs as spaces. */
static void md(char *out, size_t n, const char *in)
{
    size_t o = 0;
    for (; *in && o + 3 < n; in++) {
        if (*in == '|') {
            out[o++] = '\\';
            out[o++] = '|';
        } else out[o++] = (*in == '\n' || *in == '\t' || *in == '\r') ? ' ' : *in;
    }
    out[o] = '\0';
}

static const char *status_of(const struct sweep *sw, const char *dir, int v, char *err1, size_t n)
{
    char path[PATH_MAX];
    err1[0] = '\0';
    /* the folder must be this sweep's variant v */
    snprintf(path, sizeof path, "%s/runs/%04d/variant.tsv", dir, v);
    char *have = fs_read_whole_file(path, NULL);
    if (!have) return "missing";
    char want[8192];
    size_t o = (size_t)snprintf(want, sizeof want, "parameter\tvalue\n");
    for (int p = 0; p < sw->nparams && o < sizeof want; p++) {
        char val[96];
        sweep_value_text(sweep_value_of(sw, v, p), val, sizeof val);
        o += (size_t)snprintf(want + o, sizeof want - o, "%s\t%s\n", sw->param[p].name, val);
    }
    int same = strcmp(have, want) == 0;
    free(have);
    if (!same) return "stale";
    snprintf(path, sizeof path, "%s/runs/%04d/out", dir, v);
    struct hs_error verr = {0};
    if (access(path, F_OK) == 0) {
        if (out_validate(path, &verr) == 0) return "ok";
        hs_error_format(&verr, err1, n);
        return "invalid";
    }
    snprintf(path, sizeof path, "%s/runs/%04d/error.txt", dir, v);
    char *e = fs_read_whole_file(path, NULL);
    if (!e) return "missing";
    /* the first line that says what went wrong (handsim's own message if there is one) */
    const char *line = e, *pick = NULL;
    for (const char *s = e; *s; s = strchr(s, '\n') ? strchr(s, '\n') + 1 : s + strlen(s)) {
        if (!pick && s[0] && s[0] != '\n') pick = s;
        if (strncmp(s, "handsim: ", 9) == 0) {
            pick = s;
            break;
        }
    }
    line = pick ? pick : "(no message)";
    size_t L = strcspn(line, "\n");
    snprintf(err1, n, "%.*s", (int)(L < n ? L : n - 1), line);
    free(e);
    return "failed";
}

static void param_desc(const struct sweep_param *p, char *out, size_t n)
{
    size_t o = 0;
    switch (p->source) {
    case SWEEP_VALUES:
        for (int i = 0; i < p->nvalues && o < n; i++) {
            char v[96];
            sweep_value_text(&p->values[i], v, sizeof v);
            o += (size_t)snprintf(out + o, n - o, "%s%s", i ? ", " : "", v);
        }
        break;
    case SWEEP_RANGE:
        if (p->nvalues) snprintf(out, n, "%g to %g in %d steps", p->lo, p->hi, p->nvalues);
        else snprintf(out, n, "uniform in [%g, %g]", p->lo, p->hi);
        break;
    case SWEEP_UNIFORM: snprintf(out, n, "uniform in [%g, %g]", p->lo, p->hi); break;
    case SWEEP_NORMAL:
        o = (size_t)snprintf(out, n, "normal, mean %g, sd %g", p->mean, p->sd);
        if (isfinite(p->lo) || isfinite(p->hi)) snprintf(out + o, n - o, ", truncated to [%g, %g]", p->lo, p->hi);
        break;
    case SWEEP_REGISTRY: {
        const struct est_row *r = p->est;
        if (r->dist == EST_CHOICE) {
            for (int i = 0; i < r->nchoices && o < n; i++)
                o += (size_t)snprintf(out + o, n - o, "%s%s", i ? " | " : "", r->choice[i]);
        } else if (r->dist == EST_NORMAL)
            snprintf(out, n, "normal, mean %g, sd %g (+-3 sd), nominal %g %s", r->a, r->b, r->nominal, r->unit);
        else
            snprintf(out, n, "%s in [%g, %g], nominal %g %s", r->dist == EST_UNIFORM ? "uniform" : "log-uniform", r->a,
                     r->b, r->nominal, r->unit);
        break;
    }
    }
}

/* ---- gather: every variant's status and rows ------------------------------------------------ */

enum { MAX_Q_SEEN = 512 };

struct gathered {
    char *status;            /* per variant: 'o' ok, 'f' failed, 'i' invalid, 's' stale, 'm' missing */
    char (*errline)[300];    /* a failed or invalid variant's first error line */
    struct sweep_figures fs; /* the wanted figures of the ok variants */
    char (*q_seen)[64];      /* the quantities the ok variants report, for the collect check */
    int nq_seen, nok, nfail, nmiss, ninvalid;
};

static void gathered_free(struct gathered *g)
{
    free(g->status);
    free(g->errline);
    free(g->q_seen);
    figures_free(&g->fs);
}

static void put_values(FILE *out, const struct sweep *sw, int v)
{
    for (int p = 0; p < sw->nparams; p++) {
        char val[96];
        sweep_value_text(sweep_value_of(sw, v, p), val, sizeof val);
        fprintf(out, "\t%s", val);
    }
}

/* One ok variant's results.tsv: its wanted rows into sweep.tsv and the figures. 0, 1 (the file does
 * not read as results: errline says why, the variant counts as failed) or -1 (out of memory). */
static int gather_ok(const struct sweep *sw, const char *dir, int v, FILE *out, struct gathered *g)
{
    char rp[PATH_MAX];
    struct hs_error terr = {0};
    snprintf(rp, sizeof rp, "%s/runs/%04d/out/results.tsv", dir, v);
    struct table *t = NULL;
    int ce, cc, cq, cv, cu;
    if (table_load(rp, &t, &terr) || (ce = table_col(t, "experiment", &terr)) < 0 ||
        (cc = table_col(t, "case", &terr)) < 0 || (cq = table_col(t, "quantity", &terr)) < 0 ||
        (cv = table_col(t, "value", &terr)) < 0 || (cu = table_col(t, "unit", &terr)) < 0) {
        hs_error_format(&terr, g->errline[v], sizeof g->errline[v]);
        table_free(t);
        return 1;
    }
    for (int r = 0; r < t->nrows; r++) {
        const char *q = table_cell(t, r, cq);
        int known = 0;
        for (int k = 0; k < g->nq_seen && !known; k++) known = strcmp(g->q_seen[k], q) == 0;
        if (!known && g->nq_seen < MAX_Q_SEEN) snprintf(g->q_seen[g->nq_seen++], sizeof g->q_seen[0], "%s", q);
        if (!wanted(sw, q)) continue;
        fprintf(out, "%04d\tok", v);
        put_values(out, sw, v);
        fprintf(out, "\t%s\t%s\t%s\t%s\t%s\n", table_cell(t, r, ce), table_cell(t, r, cc), q, table_cell(t, r, cv),
                table_cell(t, r, cu));
        char *end;
        double x = strtod(table_cell(t, r, cv), &end);
        struct sweep_figure *f = figure_get(&g->fs, table_cell(t, r, ce), table_cell(t, r, cc), q,
                                            table_cell(t, r, cu));
        if (!f || (!*end && isfinite(x) && figure_add(f, x, v))) {
            table_free(t);
            return -1;
        }
    }
    table_free(t);
    return 0;
}

/* Every variant's status, its rows of sweep.tsv (into out) and the figures. */
static int gather(const struct sweep *sw, const char *dir, FILE *out, struct gathered *g, const char *path,
                  struct hs_error *err)
{
    g->status = calloc((size_t)sw->nvariants, 1);
    g->errline = calloc((size_t)sw->nvariants, sizeof *g->errline);
    g->q_seen = calloc(MAX_Q_SEEN, sizeof *g->q_seen);
    g->fs.why = calloc((size_t)sw->nvariants, sizeof *g->fs.why);
    g->fs.nvariants = g->fs.why ? sw->nvariants : 0;
    if (!g->status || !g->errline || !g->q_seen || !g->fs.why)
        return hs_fail(err, HS_EINTERNAL, path, 0, "", "out of memory");
    for (int v = 0; v < sw->nvariants; v++) {
        const char *st = status_of(sw, dir, v, g->errline[v], sizeof g->errline[v]);
        if (strcmp(st, "ok") == 0) {
            int r = gather_ok(sw, dir, v, out, g);
            if (r < 0) return hs_fail(err, HS_EINTERNAL, path, 0, "", "out of memory");
            if (r > 0) st = "failed";
            else if (why_from_log(dir, v, "log.txt", &g->fs.why[v]))
                return hs_fail(err, HS_EINTERNAL, path, 0, "", "out of memory");
        }
        /* a failed run's lost cases first (they say why more closely), then its error for every case */
        if ((st[0] == 'f' || st[0] == 'i') && (why_from_log(dir, v, "error.txt", &g->fs.why[v]) ||
                                               why_add(&g->fs.why[v], "*", g->errline[v], strlen(g->errline[v]))))
            return hs_fail(err, HS_EINTERNAL, path, 0, "", "out of memory");
        if (strcmp(st, "ok") != 0) {
            fprintf(out, "%04d\t%s", v, st);
            put_values(out, sw, v);
            fprintf(out, "\t\t\t\t\t\n");
        }
        g->status[v] = st[0];
        if (st[0] == 'o') g->nok++;
        else if (st[0] == 'f' || st[0] == 'i') g->nfail++, g->ninvalid += st[0] == 'i';
        else g->nmiss++;
    }
    return HS_OK;
}

/* Every collect pattern must name something the experiment reports: a typo ("forse") would
 * otherwise give an empty sweep.tsv and exit 0. */
static int check_collect(const struct sweep *sw, const struct gathered *g, struct hs_error *err)
{
    for (int i = 0; i < sw->ncollect && g->nok > 0; i++) {
        int hit = 0;
        for (int k = 0; k < g->nq_seen && !hit; k++) hit = fnmatch(sw->collect[i], g->q_seen[k], 0) == 0;
        if (hit) continue;
        char list[400] = "";
        size_t o = 0;
        for (int k = 0; k < g->nq_seen && o + 70 < sizeof list; k++)
            o += (size_t)snprintf(list + o, sizeof list - o, "%s%s", k ? ", " : "", g->q_seen[k]);
        return hs_fail(err, HS_EINPUT, sw->path, sw->collect_line, "collect",
                       "'%s' matches no quantity the experiment reports (it reports: %s%s)", sw->collect[i], list,
                       o + 70 >= sizeof list ? ", ..." : "");
    }
    return HS_OK;
}

/* ---- statistics ------------------------------------------------------------------------------ */

struct figure_stats {
    double mean, sd; /* sd: sample (n - 1), NAN for one value */
    double min, q05, q25, median, q75, q95, max;
};

/* -1: out of memory. */
static int figure_stats(const struct sweep_figure *g, struct figure_stats *st)
{
    double *s = malloc((size_t)g->n * sizeof *s);
    if (!s) return -1;
    memcpy(s, g->val, (size_t)g->n * sizeof *s);
    stats_sort(s, g->n);
    st->mean = stats_mean(s, g->n);
    st->sd = stats_sd(s, g->n);
    st->min = s[0], st->max = s[g->n - 1];
    st->q05 = stats_quantile_sorted(s, g->n, 0.05), st->q25 = stats_quantile_sorted(s, g->n, 0.25);
    st->median = stats_quantile_sorted(s, g->n, 0.5);
    st->q75 = stats_quantile_sorted(s, g->n, 0.75), st->q95 = stats_quantile_sorted(s, g->n, 0.95);
    free(s);
    return 0;
}

/* Pearson's r between figure g and numeric parameter p over g's variants (stats.h); NAN where either does
 * not vary (a relative spread below the rounding of the printed results) or out of memory. */
static double pearson(const struct sweep *sw, const struct sweep_figure *g, int p)
{
    double *x = malloc((size_t)(g->n + 1) * sizeof *x);
    if (!x) return NAN;
    for (int k = 0; k < g->n; k++) x[k] = sweep_value_of(sw, g->var[k], p)->num;
    double r = stats_pearson(x, g->val, g->n);
    free(x);
    return r;
}

/* ---- summary.md ------------------------------------------------------------------------------ */

static void summary_head(FILE *f, const struct sweep *sw, const struct gathered *g)
{
    fprintf(f, "# Sweep %s\n\n", sw->name);
    fprintf(f, "Sweep file `%s`, base scene `%s`; %s mode", sw->path, sw->base,
            sw->design   ? "registry"
            : sw->random ? "random"
                         : "grid");
    if (sw->design)
        fprintf(f, " (%s design, %d draws, %s points; variant 0 the base scene; bands in `bands.md`)",
                sw->design == SWEEP_SOBOL ? "Sobol-index"
                : sw->design == SWEEP_OAT ? "one-at-a-time"
                                          : "rank",
                sw->design == SWEEP_OAT ? sw->nparams : sw->draws, sw->sequence);
    else if (sw->random) fprintf(f, " (seed %llu)", sw->seed);
    fprintf(f, ", %d variants: %d ok, %d failed", sw->nvariants, g->nok, g->nfail - g->ninvalid);
    if (g->ninvalid) fprintf(f, ", %d with invalid results (rerun `handsim sweep` to run them again)", g->ninvalid);
    fprintf(f, ", %d not run%s.\n\n", g->nmiss,
            g->nmiss ? " (missing or from an older sweep file: rerun `handsim sweep` to run them)" : "");
    fprintf(f, "Every row of every variant is in `sweep.tsv`; variant NNNN's scene, results and any error are in "
               "`runs/NNNN/`.\n\n## Parameters\n\n| parameter | keys | values |\n|---|---|---|\n");
    for (int p = 0; p < sw->nparams; p++) {
        char d[600], nm[160];
        param_desc(&sw->param[p], d, sizeof d);
        md(nm, sizeof nm, sw->param[p].name);
        fprintf(f, "| %s | ", nm);
        for (int t = 0; t < sw->param[p].ntargets; t++) {
            const struct sweep_target *tg = &sw->param[p].target[t];
            char k[300];
            md(k, sizeof k, tg->key);
            fprintf(f, "%s`%s` (%s", t ? ", " : "", k,
                    tg->op == SWEEP_SCALE  ? "scale"
                    : tg->op == SWEEP_ADD  ? "add"
                    : tg->op == SWEEP_REST ? "rest"
                                           : "set");
            if (tg->gain != 1) fprintf(f, ", gain %g", tg->gain);
            fprintf(f, ")");
        }
        fprintf(f, " | %s |\n", d);
    }
    if (sw->ncollect) {
        fprintf(f, "\nCollected quantities:");
        for (int i = 0; i < sw->ncollect; i++) fprintf(f, " `%s`", sw->collect[i]);
        fprintf(f, ".\n");
    }
}

static int summary_figures(FILE *f, const struct gathered *g)
{
    const struct sweep_figures *fs = &g->fs;
    fprintf(f, "\n## Figures over the %d variants that ran\n\n", g->nok);
    int multi_exp = 0;
    for (int i = 1; i < fs->n; i++) multi_exp |= strcmp(fs->f[i].exp, fs->f[0].exp) != 0;
    fprintf(f,
            "| %scase | quantity | unit | n | mean | sd | min | 5%% | 25%% | median | 75%% | 95%% | max "
            "|\n|%s---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
            multi_exp ? "experiment | " : "", multi_exp ? "---|" : "");
    for (int i = 0; i < fs->n; i++) {
        const struct sweep_figure *fg = &fs->f[i];
        if (multi_exp) fprintf(f, "| %s ", fg->exp);
        fprintf(f, "| %s | %s | %s | %d |", fg->cas, fg->qty, fg->unit, fg->n);
        if (fg->n == 0) {
            fprintf(f, " | | | | | | | | |\n");
            continue;
        }
        struct figure_stats st;
        if (figure_stats(fg, &st)) return -1;
        if (fg->n > 1) fprintf(f, " %.6g | %.4g |", st.mean, st.sd);
        else fprintf(f, " %.6g | |", st.mean);
        fprintf(f, " %.6g | %.6g | %.6g | %.6g | %.6g | %.6g | %.6g |\n", st.min, st.q05, st.q25, st.median, st.q75,
                st.q95, st.max);
    }
    return 0;
}

static void summary_correlations(FILE *f, const struct sweep *sw, const struct gathered *g)
{
    int numeric[SWEEP_MAX_PARAMS], nnum = 0;
    for (int p = 0; p < sw->nparams; p++) {
        numeric[p] = 1;
        for (int v = 0; v < sw->nvariants && numeric[p]; v++) numeric[p] = sweep_value_of(sw, v, p)->type != SWEEP_STR;
        nnum += numeric[p];
    }
    if (!nnum || !g->fs.n || g->nok <= 2) return;
    fprintf(f, "\n## Correlation with the varied values\n\nPearson's r between each figure and each numeric "
               "parameter over the variants that ran (empty where either does not vary).\n\n| case | quantity |");
    for (int p = 0; p < sw->nparams; p++)
        if (numeric[p]) {
            char nm[160];
            md(nm, sizeof nm, sw->param[p].name);
            fprintf(f, " %s |", nm);
        }
    fprintf(f, "\n|---|---|");
    for (int p = 0; p < nnum; p++) fprintf(f, "---|");
    fprintf(f, "\n");
    for (int i = 0; i < g->fs.n; i++) {
        const struct sweep_figure *fg = &g->fs.f[i];
        fprintf(f, "| %s | %s |", fg->cas, fg->qty);
        for (int p = 0; p < sw->nparams; p++) {
            if (!numeric[p]) continue;
            double r = pearson(sw, fg, p);
            if (isnan(r)) fprintf(f, " |");
            else fprintf(f, " %+.2f |", r);
        }
        fprintf(f, "\n");
    }
}

static void summary_failures(FILE *f, const struct sweep *sw, const struct gathered *g)
{
    if (g->nfail) {
        fprintf(f, "\n## Failed variants (%d)\n\n| variant | values | error |\n|---|---|---|\n", g->nfail);
        for (int v = 0; v < sw->nvariants; v++) {
            if (g->status[v] != 'f' && g->status[v] != 'i') continue;
            fprintf(f, "| %04d | ", v);
            for (int p = 0; p < sw->nparams; p++) {
                char val[96], nm[160];
                sweep_value_text(sweep_value_of(sw, v, p), val, sizeof val);
                md(nm, sizeof nm, sw->param[p].name);
                fprintf(f, "%s%s = %s", p ? ", " : "", nm, val);
            }
            char e[700];
            md(e, sizeof e, g->errline[v]);
            if (g->status[v] == 'i') fprintf(f, " | invalid results: %s |\n", e);
            else fprintf(f, " | %s (`runs/%04d/error.txt`) |\n", e, v);
        }
    }
    if (g->nmiss) {
        fprintf(f, "\n## Not run (%d)\n\n", g->nmiss);
        int shown = 0;
        for (int v = 0; v < sw->nvariants; v++)
            if (g->status[v] == 'm' || g->status[v] == 's') {
                if (shown++ < 200)
                    fprintf(f, "%s%04d%s", shown > 1 ? ", " : "", v, g->status[v] == 's' ? " (stale)" : "");
            }
        fprintf(f, "%s\n", shown > 200 ? ", ..." : "");
    }
}

/* ---- the collect ----------------------------------------------------------------------------- */

int sweep_collect(const struct sweep *sw, const char *dir, int *nfailed, int *nmissing, struct hs_error *err)
{
    char path[PATH_MAX];
    snprintf(path, sizeof path, "%s/sweep.tsv", dir);
    struct gathered g = {0};
    char *tsv = NULL, *text = NULL;
    size_t tsv_len = 0, len = 0;
    FILE *out = open_memstream(&tsv, &tsv_len);
    int rc = out ? HS_OK : hs_fail(err, HS_EINTERNAL, path, 0, "", "out of memory");
    if (!rc) {
        fprintf(out, "variant\tstatus");
        for (int p = 0; p < sw->nparams; p++) fprintf(out, "\t%s", sw->param[p].name);
        fprintf(out, "\texperiment\tcase\tquantity\tvalue\tunit\n");
        rc = gather(sw, dir, out, &g, path, err);
        fclose(out);
    }
    if (!rc) rc = check_collect(sw, &g, err);
    if (!rc && own_write(sw->own, path, tsv, tsv_len)) rc = hs_fail(err, HS_EINTERNAL, path, 0, "", "cannot write");
    FILE *f = rc ? NULL : open_memstream(&text, &len);
    if (!rc && !f) rc = hs_fail(err, HS_EINTERNAL, path, 0, "", "out of memory");
    if (f) {
        summary_head(f, sw, &g);
        int oom = summary_figures(f, &g);
        if (!oom) summary_correlations(f, sw, &g), summary_failures(f, sw, &g);
        fclose(f);
        snprintf(path, sizeof path, "%s/summary.md", dir);
        if (oom) rc = hs_fail(err, HS_EINTERNAL, path, 0, "", "out of memory");
        else if (own_write(sw->own, path, text, len)) rc = hs_fail(err, HS_EINTERNAL, path, 0, "", "cannot write");
    }
    if (!rc && sw->design) rc = sweep_bands_write(sw, dir, &g.fs, err); /* a registry sweep's bands */
    if (!rc && sw->viewer) rc = sweep_view_write(sw, dir, err);         /* the variants' views, to choose from */
    free(text);
    free(tsv);
    if (nfailed) *nfailed = g.nfail;
    if (nmissing) *nmissing = g.nmiss;
    gathered_free(&g);
    return rc;
}
