/* cmd_fitpassive.c: the command `handsim fit-passive` (fitpassive.h does the work).
 *
 *   handsim fit-passive DATA -o FILE [--level L] [--dof D] [--rom MIN,MAX] [--no-plot]
 *       fit the passive law to DATA; FILE gets the passive.tsv row with the fit's report in comments,
 *       FILE's stem + .png a plot of data against fit (when gnuplot is on the PATH)
 *   handsim fit-passive --synthesize -o FILE [--level L] [--dof D] [--noise-Nm S] [--seed N]
 *       a synthetic loop from that row of scenes/hand/passive.tsv (the shipped example and the tests)
 * FILE is written to FILE.tmp and renamed, so a failed run leaves nothing half-written. */
#include "fitpassive.h"
#include "paths.h"
#include "cliopt.h"
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* The loop protocol of --synthesize: three speeds, two cycles each, 50 samples per second. */
static const double synth_periods_s[] = {10, 4, 2};
#define SYNTH_CYCLES 2
#define SYNTH_RATE_HZ 50.0

static void usage(FILE *f)
{
    fprintf(f, "usage: handsim fit-passive DATA -o FILE [--level L] [--dof D] [--rom MIN,MAX] [--no-plot]\n"
               "  fit the passive joint moment law to a measured loop: DATA is CSV (time_s, angle_deg, moment_Nm;\n"
               "  a blank line starts another recording, e.g. another speed). FILE receives the row for\n"
               "  scenes/hand/passive.tsv (level L, default high; DoF D, default MCP_flex; range of motion MIN..MAX\n"
               "  deg, default the measured angles) with the residual and each parameter's standard error in\n"
               "  comments; FILE's stem + .png plots data against fit when gnuplot is installed.\n"
               "       handsim fit-passive --synthesize -o FILE [--level L] [--dof D] [--noise-Nm S] [--seed N]\n"
               "  write a synthetic loop (periods 10, 4, 2 s, two cycles each, 50 Hz, 5..95 %% of the range) from\n"
               "  that row of scenes/hand/passive.tsv with Gaussian moment noise S N m (default 0.005).\n");
}

static int is_executable_on_path(const char *name)
{
    const char *path = getenv("PATH");
    if (!path) return 0;
    char dir[PATH_MAX + 64];
    for (const char *p = path; *p;) {
        const char *c = strchr(p, ':');
        size_t n = c ? (size_t)(c - p) : strlen(p);
        snprintf(dir, sizeof dir, "%.*s/%s", (int)(n < PATH_MAX ? n : PATH_MAX), p, name);
        if (n > 0 && access(dir, X_OK) == 0) return 1;
        if (!c) break;
        p = c + 1;
    }
    return 0;
}

/* FILE's stem (without a trailing .tsv) + ext. */
static void sibling(const char *file, const char *ext, char *out, size_t n)
{
    size_t L = strlen(file);
    if (L > 4 && strcmp(file + L - 4, ".tsv") == 0) L -= 4;
    snprintf(out, n, "%.*s%s", (int)L, file, ext);
}

/* The plot: measured moment against angle (points) and the fit at the same samples (lines, one per
 * recording). Never fails the command: without gnuplot, or if it fails, a message says so. */
static void plot(const struct fp_data *d, const struct fp_fit *f, const char *file, const char *title)
{
    char png[PATH_MAX + 16];
    sibling(file, ".png", png, sizeof png);
    if (!is_executable_on_path("gnuplot")) {
        fprintf(stderr, "handsim: gnuplot not found: no plot (install gnuplot-nox, or make deps-optional)\n");
        return;
    }
    FILE *g = popen("gnuplot 2>/dev/null", "w");
    if (!g) {
        fprintf(stderr, "handsim: could not start gnuplot: no plot\n");
        return;
    }
    fprintf(g, "set terminal png size 900,600 noenhanced\nset output '%s'\n", png);
    fprintf(g,
            "set title '%s'\nset xlabel 'angle (deg)'\nset ylabel 'passive moment (N m)'\nset key top right\n"
            "set grid\n$D << EOD\n",
            title);
    for (int i = 0; i < d->n; i++) {
        if (i > 0 && d->s[i].rec != d->s[i - 1].rec) fprintf(g, "\n\n"); /* a new recording: a new block */
        fprintf(g, "%.5f %.6f %.6f\n", d->s[i].theta_rad / HS_DEG, d->s[i].moment_Nm, fp_predict(f, &d->s[i]));
    }
    fprintf(g, "EOD\nplot $D using 1:2 with points pt 7 ps 0.3 lc rgb '#888888' title 'measured', "
               "$D using 1:3 with lines lw 2 lc rgb '#c00000' title 'fit'\n");
    int rc = pclose(g);
    if (rc != 0) fprintf(stderr, "handsim: gnuplot failed (status %d): no plot\n", rc);
    else fprintf(stderr, "handsim: wrote %s\n", png);
}

/* Write through FILE.tmp; the writer returns HS_OK or a status with err filled. */
static int write_atomic(const char *file, int (*writer)(FILE *, void *, struct hs_error *), void *ctx,
                        struct hs_error *err)
{
    char tmp[PATH_MAX + 8];
    snprintf(tmp, sizeof tmp, "%s.tmp", file);
    FILE *o = fopen(tmp, "w");
    if (!o) return hs_fail(err, HS_EINPUT, file, 0, "-o", "cannot write: %s", strerror(errno));
    int rc = writer(o, ctx, err);
    if (!rc && ferror(o)) rc = hs_fail(err, HS_EINTERNAL, tmp, 0, "-o", "write failed: %s", strerror(errno));
    if (rc && !err->file[0])
        snprintf(err->file, sizeof err->file, "%.500s", tmp); /* a write error names the file written */
    if (fclose(o) != 0 && !rc) rc = hs_fail(err, HS_EINTERNAL, tmp, 0, "-o", "write failed: %s", strerror(errno));
    if (!rc && rename(tmp, file) != 0)
        rc = hs_fail(err, HS_EINPUT, file, 0, "-o", "cannot rename: %s", strerror(errno));
    if (rc) remove(tmp);
    return rc;
}

struct synth_ctx {
    const struct passive_params *p;
    const struct passive_range *rom;
    const char *level, *dof;
    double noise_Nm;
    unsigned long seed;
};

static int write_synth(FILE *o, void *ctx, struct hs_error *err)
{
    const struct synth_ctx *s = ctx;
    fprintf(o,
            "# Synthetic passive loop: handsim fit-passive --synthesize --level %s --dof %s --noise-Nm %g --seed %lu\n"
            "# from that row of scenes/hand/passive.tsv; theta(t) = mid - A cos(2 pi t / T) over 5..95 %% of the\n"
            "# row's range (%g..%g deg), periods 10, 4, 2 s (one recording each, two cycles), 50 Hz; the moment\n"
            "# is passive_moment at the exact speed plus Gaussian noise of SD %g N m (the angle is exact).\n",
            s->level, s->dof, s->noise_Nm, s->seed, s->rom->min_rad / HS_DEG, s->rom->max_rad / HS_DEG, s->noise_Nm);
    if (fp_synthesize(o, s->p, s->rom, synth_periods_s, 3, SYNTH_CYCLES, SYNTH_RATE_HZ, s->noise_Nm, s->seed))
        return hs_fail(err, HS_EINTERNAL, "", 0, "-o", "write failed: %s", strerror(errno));
    return HS_OK;
}

struct fit_out {
    const struct fp_data *d;
    const struct fp_fit *f;
    const struct passive_range *rom;
    const char *level, *dof, *source;
};

static int write_fit(FILE *o, void *ctx, struct hs_error *err)
{
    const struct fit_out *w = ctx;
    const struct fp_fit *f = w->f;
    const struct fp_data *d = w->d;
    double lo = HUGE_VAL, hi = -HUGE_VAL, wmax = 0;
    for (int i = 0; i < d->n; i++) {
        lo = fmin(lo, d->s[i].theta_rad), hi = fmax(hi, d->s[i].theta_rad);
        wmax = fmax(wmax, fabs(d->s[i].omega_rad_s));
    }
    fprintf(o, "# Passive moment of %s %s fitted by handsim fit-passive to %s:\n", w->level, w->dof, d->path);
    fprintf(o, "#   %d samples in %d recording%s, angles %.2f..%.2f deg, speeds up to %.3g rad/s\n", d->n, d->nrec,
            d->nrec == 1 ? "" : "s", lo / HS_DEG, hi / HS_DEG, wmax);
    fprintf(o, "#   residual: rms %.4g N m, largest %.4g N m; %d of %d starts reached the same minimum\n", f->rms_Nm,
            f->max_abs_Nm, f->starts_agree, f->starts);
    if (w->rom->min_rad < lo - 1e-9 || w->rom->max_rad > hi + 1e-9)
        fprintf(o, "#   NOTE: the row's range %.2f..%.2f deg extends beyond the measured angles: extrapolated there\n",
                w->rom->min_rad / HS_DEG, w->rom->max_rad / HS_DEG);
    fprintf(o, "# Parameters (fitpassive.h: the mean curve's K and q, the loop fraction h, r, B), standard error\n"
               "# from the curvature and the 95 %% interval estimate +- 1.96 SE (errors taken independent and of\n"
               "# equal variance: drift or model error in a real recording make these too narrow):\n");
    for (int i = 0; i < FP_NPAR; i++) {
        double v = fp_par_value(i, f->x[i]), se = fp_par_value(i, f->se[i]);
        fprintf(o, "#   %-22s %12.6g", fp_par_name[i], v);
        if (f->status[i] == FP_FREE) fprintf(o, "  SE %10.4g  [%.6g, %.6g]\n", se, v - 1.96 * se, v + 1.96 * se);
        else if (f->status[i] == FP_AT_BOUND)
            fprintf(o, "  at a bound of the search (fitpassive.c): held there, no interval\n");
        else fprintf(o, "  not determined by these data (no effect on the moment)\n");
    }
    fprintf(o, "# Fixed: v_unit_rad_s = %g (only h g is identifiable), v_lin_rad_s = %g (as passive.tsv)\n",
            FP_V_UNIT_RAD_S, FP_V_LIN_RAD_S);
    return fp_write_row(o, f, w->level, w->dof, w->rom, w->source, err);
}

int fitpassive_main(int argc, char **argv, struct hs_error *err)
{
    const char *data = NULL, *out = NULL, *level = "high", *dof = "MCP_flex", *rom_arg = NULL;
    int synth = 0, no_plot = 0;
    double noise = 0.005, seed = 1;
    enum { O_LEVEL = 256, O_DOF, O_ROM, O_NOISE, O_SEED, O_SYNTH, O_NOPLOT };
    static const struct option longopts[] = {{"help", no_argument, 0, 'h'},
                                             {"out", required_argument, 0, 'o'},
                                             {"level", required_argument, 0, O_LEVEL},
                                             {"dof", required_argument, 0, O_DOF},
                                             {"rom", required_argument, 0, O_ROM},
                                             {"noise-Nm", required_argument, 0, O_NOISE},
                                             {"seed", required_argument, 0, O_SEED},
                                             {"synthesize", no_argument, 0, O_SYNTH},
                                             {"no-plot", no_argument, 0, O_NOPLOT},
                                             {0, 0, 0, 0}};
    struct cli cl;
    if (cli_begin(&cl, "fit-passive", argc, argv, "ho:", longopts, err)) return (int)err->status;
    int v, r = HS_OK;
    while (!r && (v = cli_next(&cl, err)) != CLI_DONE) {
        switch (v) {
        case CLI_ERROR: r = HS_EINPUT; break;
        case 'h':
            cli_end(&cl);
            usage(stdout);
            return 0;
        case 'o': out = cl.arg; break;
        case O_LEVEL: level = cl.arg; break;
        case O_DOF: dof = cl.arg; break;
        case O_ROM: rom_arg = cl.arg; break;
        case O_NOISE: r = cli_double(cl.flag, cl.arg, 0, 1e3, "a noise level", "N m", &noise, err); break;
        case O_SEED: {
            int sd = 0;
            r = cli_int(cl.flag, cl.arg, 0, 2147483647, "a seed", &sd, err);
            seed = sd;
            break;
        }
        case O_SYNTH: synth = 1; break;
        case O_NOPLOT: no_plot = 1; break;
        default: break;
        }
    }
    char **ops;
    int nops = r ? 0 : cli_operands(&cl, &ops);
    if (nops > 1) r = hs_fail(err, HS_EINPUT, "", 0, ops[1], "only one DATA file per fit (handsim fit-passive --help)");
    else if (nops == 1) data = ops[0];
    cli_end(&cl);
    if (r) return (int)err->status;
    int lev = hs_passive_level_from_name(level), d = hs_dof_from_name(dof);
    if (lev < 0) hs_fail(err, HS_EINPUT, "", 0, "--level", "unknown level '%s' (normal, intermediate, high)", level);
    else if (d < 0) hs_fail(err, HS_EINPUT, "", 0, "--dof", "unknown degree of freedom '%s'", dof);
    else if (!out) hs_fail(err, HS_EINPUT, "", 0, "-o", "needs an output FILE (handsim fit-passive --help)");
    else if (synth && data) hs_fail(err, HS_EINPUT, "", 0, data, "--synthesize reads no DATA");
    else if (!synth && !data)
        hs_fail(err, HS_EINPUT, "", 0, "fit-passive", "needs a DATA file (handsim fit-passive --help)");
    if (err->status) return (int)err->status;
    level = hs_passive_level_name[lev];
    dof = hs_dof_name[d];

    if (synth) {
        char dir[PATH_MAX], path[PATH_MAX + 32];
        hs_data_dir(dir, sizeof dir);
        snprintf(path, sizeof path, "%s/scenes/hand/passive.tsv", dir);
        struct passive_params table[PASSIVE_LEVEL_COUNT][DOF_COUNT];
        struct passive_range rom[PASSIVE_LEVEL_COUNT][DOF_COUNT];
        if (passive_load_ranges(path, table, rom, err)) return (int)err->status;
        struct synth_ctx c = {&table[lev][d], &rom[lev][d], level, dof, noise, (unsigned long)seed};
        if (write_atomic(out, write_synth, &c, err)) return (int)err->status;
        fprintf(stderr, "handsim: wrote %s\n", out);
        return 0;
    }

    struct fp_data dat;
    if (fp_data_read(data, &dat, err)) return (int)err->status;
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (int i = 0; i < dat.n; i++) lo = fmin(lo, dat.s[i].theta_rad), hi = fmax(hi, dat.s[i].theta_rad);
    struct passive_range rom = {lo, hi};
    if (rom_arg) {
        double a, b;
        char tail;
        if (sscanf(rom_arg, "%lf,%lf%c", &a, &b, &tail) != 2 || !isfinite(a) || !isfinite(b) || !(a < b)) {
            hs_fail(err, HS_EINPUT, "", 0, "--rom", "'%s' is not MIN,MAX in deg with MIN < MAX", rom_arg);
            fp_data_free(&dat);
            return (int)err->status;
        }
        rom = (struct passive_range){a * HS_DEG, b * HS_DEG};
    }
    struct fp_fit f;
    int rc = fp_fit(&dat, &f, err);
    if (!rc && !(rom.min_rad < f.p.rest_rad && f.p.rest_rad < rom.max_rad))
        rc = hs_fail(err, HS_EINPUT, "", 0, "--rom",
                     "the fitted rest angle %.2f deg is outside the range %.7g..%.7g deg", f.p.rest_rad / HS_DEG,
                     rom.min_rad / HS_DEG, rom.max_rad / HS_DEG);
    char source[400];
    const char *base = strrchr(data, '/');
    snprintf(source, sizeof source, "fit to %s (rms %.3g N m; handsim fit-passive)", base ? base + 1 : data, f.rms_Nm);
    for (char *p = source; *p; p++)
        if (*p == '\t' || *p == '\n' || *p == '\r') *p = ' '; /* a cell of a tab-separated table */
    struct fit_out w = {&dat, &f, &rom, level, dof, source};
    if (!rc) rc = write_atomic(out, write_fit, &w, err);
    if (!rc) {
        fprintf(stderr, "handsim: wrote %s (rms residual %.4g N m)\n", out, f.rms_Nm);
        if (!no_plot) {
            char title[700];
            snprintf(title, sizeof title, "%s %s: %s", level, dof, base ? base + 1 : data);
            for (char *p = title; *p; p++)
                if (*p == '\'') *p = ' '; /* inside a gnuplot string */
            plot(&dat, &f, out, title);
        }
    }
    fp_data_free(&dat);
    return rc ? (int)err->status : 0;
}
