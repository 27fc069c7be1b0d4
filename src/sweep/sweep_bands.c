/* sweep_bands.c: a registry sweep's figures into bands (sweep_internal.h, sweep_bands_write).
 *
 * DIR/bands.tsv, one row per figure (experiment, case, quantity):
 *   experiment case quantity unit nominal p05 p50 p95 draws failed   (the columns make uncertainty promises)
 *   mean p05_half p95_half method top1 top2 top3 noise failed_why
 * nominal: the figure of variant 0 (every row at its shipped value: the shipped scene's own figure).
 * p05 p50 p95: quantiles over the draws (stats.h, definition 7); draws: how many were drawn; failed: how
 * many of them gave no finite figure (the run failed, or did not report it), left out of the quantiles;
 * failed_why: why (why_failed: the commonest reason with its count, the run's error or the reason the run
 * gave for losing that case, lost_line.h).
 * mean: over the draws (a bool figure's share of draws where it holds). p05_half, p95_half: the same
 * quantiles over the first half of the draws (itself a balanced quasi-random set), so the distance between
 * a band's ends and its half-draw ends says whether the band is stable at this many draws.
 * method and top1..top3: what the figure hangs on. "spearman": the rows with the largest |rho| (rank
 * correlation of figure and drawn value over the draws); noise = 1.96 / sqrt(n - 1), the |rho| that a row
 * the figure does not depend on exceeds in about 5 % of studies, so a top row below it explains nothing.
 * "sobol": first-order indices S_i of the Saltelli design (stats.h), largest first, with the total ST_i.
 * A design of one row at a time (oat) writes DIR/effects.tsv instead: per row and figure the nominal, the
 * value with that row moved alone and the change.
 * DIR/bands.md: the same as a table for UNCERTAINTY.md. Cells with nothing to say are empty, never "nan". */
#include "sweep_internal.h"
#include "estimates.h"
#include "stats.h"
#include "sweep.h"
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* One figure's band and what it hangs on. */
struct band {
    double nominal, p05, p50, p95, mean, p05h, p95h, noise;
    int n, failed;
    char why[400];           /* why the failed draws gave no figure: the commonest reason, its count */
    int top[3];              /* parameter indices, -1 none */
    double topv[3], topt[3]; /* rho, or S_i with ST_i */
};

static double value_of(const struct sweep_figure *f, int v)
{
    for (int k = 0; k < f->n; k++)
        if (f->var[k] == v) return f->val[k];
    return NAN;
}

/* The three parameters with the largest score (|score| for rho), NAN scores left out. */
static void top3(const double *score, const double *second, int d, int absolute, struct band *b)
{
    for (int t = 0; t < 3; t++) {
        b->top[t] = -1;
        double best = -INFINITY;
        for (int p = 0; p < d; p++) {
            int used = 0;
            for (int s = 0; s < t; s++) used |= b->top[s] == p;
            double x = absolute ? fabs(score[p]) : score[p];
            if (!used && !isnan(x) && x > best) best = x, b->top[t] = p;
        }
        if (b->top[t] >= 0) b->topv[t] = score[b->top[t]], b->topt[t] = second ? second[b->top[t]] : NAN;
    }
}

static int rank_indices(const struct sweep *sw, const struct sweep_figure *f, struct band *b)
{
    int N = sw->draws, d = sw->nparams, n = 0;
    double *y = malloc((size_t)N * sizeof *y), *x = malloc((size_t)N * sizeof *x),
           *rho = malloc((size_t)d * sizeof *rho);
    int *var = malloc((size_t)N * sizeof *var);
    if (!y || !x || !rho || !var) {
        free(y);
        free(x);
        free(rho);
        free(var);
        return -1;
    }
    for (int k = 0; k < f->n; k++)
        if (f->var[k] >= 1 && f->var[k] <= N) y[n] = f->val[k], var[n++] = f->var[k];
    for (int p = 0; p < d; p++) {
        for (int k = 0; k < n; k++) x[k] = sweep_registry_x(sw, var[k], p);
        rho[p] = stats_spearman(x, y, n);
    }
    b->noise = n > 3 ? 1.96 / sqrt(n - 1.0) : NAN;
    top3(rho, NULL, d, 1, b);
    free(y);
    free(x);
    free(rho);
    free(var);
    return 0;
}

static int sobol_indices(const struct sweep *sw, const struct sweep_figure *f, struct band *b)
{
    int N = sw->draws, d = sw->nparams, n = 0;
    double *fA = malloc((size_t)N * sizeof *fA), *fB = malloc((size_t)N * sizeof *fB);
    double *fAB = malloc((size_t)N * (size_t)d * sizeof *fAB), *S = malloc((size_t)d * sizeof *S),
           *ST = malloc((size_t)d * sizeof *ST);
    if (!fA || !fB || !fAB || !S || !ST) {
        free(fA);
        free(fB);
        free(fAB);
        free(S);
        free(ST);
        return -1;
    }
    /* the points j whose every run of the design reported the figure */
    for (int j = 0; j < N; j++) {
        double a = value_of(f, 1 + j), bb = value_of(f, 1 + N + j);
        int whole = !isnan(a) && !isnan(bb);
        for (int i = 0; i < d && whole; i++) whole = !isnan(value_of(f, 1 + 2 * N + i * N + j));
        if (!whole) continue;
        fA[n] = a, fB[n] = bb;
        for (int i = 0; i < d; i++) fAB[(size_t)i * N + n] = value_of(f, 1 + 2 * N + i * N + j);
        n++;
    }
    for (int p = 0; p < d; p++) S[p] = ST[p] = NAN;
    if (n >= 2) {
        /* compact the AB_i columns to stride n */
        for (int i = 1; i < d; i++) memmove(fAB + (size_t)i * n, fAB + (size_t)i * N, (size_t)n * sizeof *fAB);
        stats_sobol_indices(fA, fB, fAB, n, d, S, ST);
    }
    b->noise = NAN;
    top3(S, ST, d, 0, b);
    free(fA);
    free(fB);
    free(fAB);
    free(S);
    free(ST);
    return 0;
}

/* Why the draws that gave figure f no value failed: "K x REASON" for the commonest reason (the run's error, or
 * the reason its case was lost: sweep_figures.why), "; and K' other" for the rest; a draw with no known reason
 * did not report the figure (e.g. a rank only given to the muscles that move its DoF). */
static void why_failed(const struct sweep *sw, const struct sweep_figures *fs, const struct sweep_figure *f,
                       struct band *b)
{
    b->why[0] = '\0';
    if (b->failed <= 0) return;
    const int N = sw->draws;
    char(*r)[300] = calloc((size_t)N, sizeof *r);
    if (!r) return;
    int nr = 0;
    for (int v = 1; v <= N; v++) {
        int have = 0;
        for (int k = 0; k < f->n && !have; k++) have = f->var[k] == v;
        if (have) continue;
        sweep_why_of(fs, v, f->cas, r[nr], sizeof r[nr]);
        if (!r[nr][0]) snprintf(r[nr], sizeof r[nr], "not reported");
        nr++;
    }
    int best = -1, best_n = 0;
    for (int i = 0; i < nr; i++) {
        int c = 0;
        for (int j = 0; j < nr; j++) c += strcmp(r[i], r[j]) == 0;
        if (c > best_n) best_n = c, best = i;
    }
    if (best >= 0) {
        int o = snprintf(b->why, sizeof b->why, "%d x %.300s", best_n, r[best]);
        if (nr > best_n && o > 0 && (size_t)o < sizeof b->why)
            snprintf(b->why + o, sizeof b->why - (size_t)o, "; %d other", nr - best_n);
    }
    free(r);
}

static int band_of(const struct sweep *sw, const struct sweep_figure *f, struct band *b)
{
    int N = sw->draws, half = N / 2, n = 0, nh = 0;
    double *all = malloc((size_t)(N + 1) * sizeof *all), *h = malloc((size_t)(N + 1) * sizeof *h);
    if (!all || !h) {
        free(all);
        free(h);
        return -1;
    }
    for (int k = 0; k < f->n; k++) {
        int v = f->var[k];
        if (v >= 1 && v <= N) all[n++] = f->val[k];
        if (v >= 1 && v <= half) h[nh++] = f->val[k];
    }
    b->nominal = value_of(f, 0);
    b->n = n, b->failed = N - n;
    b->p05 = stats_quantile(all, n, 0.05), b->p50 = stats_quantile(all, n, 0.5), b->p95 = stats_quantile(all, n, 0.95);
    b->mean = stats_mean(all, n);
    b->p05h = stats_quantile(h, nh, 0.05), b->p95h = stats_quantile(h, nh, 0.95);
    free(all);
    free(h);
    return sw->design == SWEEP_SOBOL ? sobol_indices(sw, f, b) : rank_indices(sw, f, b);
}

static void num(FILE *f, double x)
{
    if (isfinite(x)) fprintf(f, "\t%.6g", x);
    else fputc('\t', f);
}

static void top_text(const struct sweep *sw, const struct band *b, int t, char *out, size_t n)
{
    out[0] = '\0';
    int p = b->top[t];
    if (p < 0) return;
    if (sw->design == SWEEP_SOBOL) snprintf(out, n, "%s S=%.2f ST=%.2f", sw->param[p].name, b->topv[t], b->topt[t]);
    else snprintf(out, n, "%s %+.2f", sw->param[p].name, b->topv[t]);
}

/* bands.md's failed cell: K/N, and why when some failed ('|' kept out of the table's cells). */
static void md_failed(FILE *f, const struct sweep *sw, const struct band *b)
{
    fprintf(f, " %d/%d", b->failed, sw->draws);
    if (b->why[0]) {
        fputs(" (", f);
        for (const char *c = b->why; *c; c++) fputc(*c == '|' ? '/' : *c, f);
        fputc(')', f);
    }
    fputs(" |", f);
}

static void md_row(FILE *f, const struct sweep *sw, const struct sweep_figure *fg, const struct band *b)
{
    fprintf(f, "| %s | %s | %s |", fg->cas, fg->qty, fg->unit);
    if (isfinite(b->nominal)) fprintf(f, " %.4g |", b->nominal);
    else fprintf(f, " (failed) |");
    if (b->n == 0) fprintf(f, " | | |"), md_failed(f, sw, b);
    else if (strcmp(fg->unit, "bool") == 0)
        fprintf(f, " true in %.0f %% of draws | | |", 100 * b->mean), md_failed(f, sw, b);
    else {
        double w = b->p95 - b->p05, mv = fmax(fabs(b->p05h - b->p05), fabs(b->p95h - b->p95));
        fprintf(f, " %.4g | [%.4g, %.4g] |", b->p50, b->p05, b->p95);
        if (w > 1e-12 * (1 + fabs(b->p50))) fprintf(f, " %.0f %% |", 100 * mv / w);
        else fprintf(f, " %s |", mv > 1e-12 * (1 + fabs(b->p50)) ? "(band 0)" : "0 %");
        md_failed(f, sw, b);
    }
    for (int t = 0; t < 3; t++) {
        char s[200];
        top_text(sw, b, t, s, sizeof s);
        if (s[0] && sw->design != SWEEP_SOBOL && fabs(b->topv[t]) < b->noise)
            fprintf(f, "%s%s (noise)", t ? ", " : " ", s);
        else fprintf(f, "%s%s", t ? (s[0] ? ", " : "") : " ", s);
    }
    fprintf(f, " |\n");
}

/* Which rows the failed draws hang on: Spearman's rho of each row's drawn value with failure (1: the draw gave
 * no figure at all), over the draws. */
static void md_failures(FILE *f, const struct sweep *sw, const struct sweep_figures *fs)
{
    int N = sw->draws, d = sw->nparams, nfail = 0;
    double *fail = calloc((size_t)N, sizeof *fail), *x = malloc((size_t)N * sizeof *x),
           *rho = malloc((size_t)d * sizeof *rho);
    if (!fail || !x || !rho) {
        free(fail);
        free(x);
        free(rho);
        return;
    }
    for (int j = 0; j < N; j++) fail[j] = 1;
    for (int i = 0; i < fs->n; i++)
        for (int k = 0; k < fs->f[i].n; k++)
            if (fs->f[i].var[k] >= 1 && fs->f[i].var[k] <= N) fail[fs->f[i].var[k] - 1] = 0;
    for (int j = 0; j < N; j++) nfail += fail[j] != 0;
    if (nfail > 0) {
        for (int p = 0; p < d; p++) {
            for (int j = 0; j < N; j++) x[j] = sweep_registry_x(sw, 1 + j, p);
            rho[p] = stats_spearman(x, fail, N);
        }
        struct band b;
        top3(rho, NULL, d, 1, &b);
        fprintf(
            f,
            "%d of the %d draws failed (no figure at all; `summary.md` lists them with their error). Failure goes with",
            nfail, N);
        for (int t = 0; t < 3 && b.top[t] >= 0; t++)
            fprintf(f, "%s %s (rho %+.2f)", t ? "," : "", sw->param[b.top[t]].name, b.topv[t]);
        fprintf(f, " (noise: |rho| below %.2f). The bands below are over the draws that succeeded.\n\n",
                1.96 / sqrt(N - 1.0));
    }
    free(fail), free(x), free(rho);
}

static void md_head(FILE *f, const struct sweep *sw, const struct sweep_figures *fs)
{
    const char *bn = strrchr(sw->base, '/');
    fprintf(f, "### %s (`%s`)\n\n", sw->experiment, bn ? bn + 1 : sw->base);
    fprintf(f, "%d draws of the %d registry rows that apply to %s (%s sequence", sw->draws, sw->nparams, sw->experiment,
            sw->sequence);
    if (sw->design == SWEEP_SOBOL) fprintf(f, ", Saltelli's A/B/AB_i design: %d runs in all", sw->nvariants - 1);
    fprintf(f, "); nominal = every row at its shipped value.");
    if (sw->design == SWEEP_RANK)
        fprintf(f,
                " What a figure hangs on is by rank correlation: first-order Sobol indices need N (d + 2) = %d runs "
                "here, %d times this study (`UNCERTAINTY_DESIGN=sobol make uncertainty`, or `--slurm`).",
                sw->draws * (sw->nparams + 2), sw->nparams + 2);
    fprintf(f, " Rows drawn:");
    for (int p = 0; p < sw->nparams; p++) fprintf(f, "%s %s", p ? "," : "", sw->param[p].name);
    fprintf(f, ".\n\n");
    md_failures(f, sw, fs);
    fprintf(f,
            "| case | quantity | unit | nominal | median | 5-95 %% band | half the draws move its ends by | failed | "
            "hangs on (%s) |\n"
            "|---|---|---|---|---|---|---|---|---|\n",
            sw->design == SWEEP_SOBOL ? "first-order Sobol index S, total ST"
                                      : "Spearman's rho; (noise): below 1.96/sqrt(n-1)");
}

/* bands.md shows every figure of an experiment up to MD_ALL of them; beyond (sensitivity reports about 1400, all
 * angles in deg), the MD_SHOWN with the widest 5-95 % bands, and says so: bands.tsv holds them all. */
enum { MD_ALL = 200, MD_SHOWN = 40 };

static double width(const struct band *b) { return b->n == 0 || !isfinite(b->p95 - b->p05) ? -1 : b->p95 - b->p05; }

static int write_bands(const struct sweep *sw, const char *dir, const struct sweep_figures *fs, struct hs_error *err)
{
    char *tsv = NULL, *md = NULL;
    size_t tl = 0, ml = 0;
    FILE *t = open_memstream(&tsv, &tl), *m = open_memstream(&md, &ml);
    if (!t || !m) {
        if (t) fclose(t);
        if (m) fclose(m);
        free(tsv);
        free(md);
        return hs_fail(err, HS_EINTERNAL, dir, 0, "", "out of memory");
    }
    fprintf(t, "experiment\tcase\tquantity\tunit\tnominal\tp05\tp50\tp95\tdraws\tfailed\tmean\tp05_half\tp95_"
               "half\tmethod\ttop1\ttop2\ttop3\tnoise\tfailed_why\n");
    md_head(m, sw, fs);
    int rc = HS_OK;
    struct band *all = calloc((size_t)fs->n + 1, sizeof *all);
    if (!all) rc = hs_fail(err, HS_EINTERNAL, dir, 0, "", "out of memory");
    for (int i = 0; i < fs->n && !rc; i++) {
        const struct sweep_figure *fg = &fs->f[i];
        struct band b;
        if (band_of(sw, fg, &b)) {
            rc = hs_fail(err, HS_EINTERNAL, dir, 0, "", "out of memory");
            break;
        }
        why_failed(sw, fs, fg, &b);
        all[i] = b;
        fprintf(t, "%s\t%s\t%s\t%s", fg->exp, fg->cas, fg->qty, fg->unit);
        num(t, b.nominal), num(t, b.p05), num(t, b.p50), num(t, b.p95);
        fprintf(t, "\t%d\t%d", sw->draws, b.failed);
        num(t, b.mean), num(t, b.p05h), num(t, b.p95h);
        fprintf(t, "\t%s", sw->design == SWEEP_SOBOL ? "sobol" : "spearman");
        for (int k = 0; k < 3; k++) {
            char s[200];
            top_text(sw, &b, k, s, sizeof s);
            fprintf(t, "\t%s", s);
        }
        num(t, b.noise);
        fprintf(t, "\t%s\n", b.why);
        if (fs->n <= MD_ALL) md_row(m, sw, fg, &b);
    }
    if (!rc && fs->n > MD_ALL) { /* the widest bands, widest first */
        unsigned char *shown = calloc((size_t)fs->n, 1);
        for (int k = 0; k < MD_SHOWN && shown; k++) {
            int best = -1;
            for (int i = 0; i < fs->n; i++)
                if (!shown[i] && (best < 0 || width(&all[i]) > width(&all[best]))) best = i;
            if (best < 0) break;
            shown[best] = 1;
            md_row(m, sw, &fs->f[best], &all[best]);
        }
        free(shown);
        fprintf(m,
                "\n%s reports %d figures: shown are the %d with the widest 5-95 %% bands; "
                "`uncertainty/bands.tsv` holds every one.\n",
                sw->experiment, fs->n, MD_SHOWN);
    }
    free(all);
    fputc('\n', m);
    fclose(t);
    fclose(m);
    char path[PATH_MAX];
    snprintf(path, sizeof path, "%s/bands.tsv", dir);
    if (!rc && own_write(sw->own, path, tsv, tl)) rc = hs_fail(err, HS_EINTERNAL, path, 0, "", "cannot write");
    snprintf(path, sizeof path, "%s/bands.md", dir);
    if (!rc && own_write(sw->own, path, md, ml)) rc = hs_fail(err, HS_EINTERNAL, path, 0, "", "cannot write");
    free(tsv);
    free(md);
    return rc;
}

/* One row at a time: per row and figure, the change from the nominal. */
static int write_effects(const struct sweep *sw, const char *dir, const struct sweep_figures *fs, struct hs_error *err)
{
    char *tsv = NULL;
    size_t tl = 0;
    FILE *t = open_memstream(&tsv, &tl);
    if (!t) return hs_fail(err, HS_EINTERNAL, dir, 0, "", "out of memory");
    fprintf(t, "row\tvalue\texperiment\tcase\tquantity\tunit\tnominal\tmoved\tchange\n");
    for (int p = 0; p < sw->nparams; p++) {
        char val[96];
        sweep_value_text(sweep_value_of(sw, 1 + p, p), val, sizeof val);
        for (int i = 0; i < fs->n; i++) {
            const struct sweep_figure *fg = &fs->f[i];
            double a = value_of(fg, 0), b = value_of(fg, 1 + p);
            fprintf(t, "%s\t%s\t%s\t%s\t%s\t%s", sw->param[p].name, val, fg->exp, fg->cas, fg->qty, fg->unit);
            num(t, a), num(t, b), num(t, b - a);
            fputc('\n', t);
        }
    }
    fclose(t);
    char path[PATH_MAX];
    snprintf(path, sizeof path, "%s/effects.tsv", dir);
    int rc = own_write(sw->own, path, tsv, tl) ? hs_fail(err, HS_EINTERNAL, path, 0, "", "cannot write") : HS_OK;
    free(tsv);
    return rc;
}

int sweep_bands_write(const struct sweep *sw, const char *dir, const struct sweep_figures *fs, struct hs_error *err)
{
    if (sw->design == SWEEP_OAT) return write_effects(sw, dir, fs, err);
    return write_bands(sw, dir, fs, err);
}
