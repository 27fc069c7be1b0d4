/* test_fitpassive.c: fitting the passive law to a loop (fitpassive.h) and the bounded least squares
 * it runs on (optimize.h, opt_least_squares).
 *  - the least squares against problems solved by hand (Rosenbrock's residuals, free and with its
 *    minimum on a bound), bad problems, a problem that cannot be evaluated;
 *  - the parametrisation: every point of the search box gives a law that dissipates and has k >= 0
 *    (the claim the bounds rest on), and fp_vector inverts fp_params;
 *  - recovery of the tetraplegic MCP row of passive.tsv from synthetic loops: noise-free to 0.1 %,
 *    with noise inside the stated 95 % intervals, intervals narrower than stated fractions, and over
 *    12 independent noise draws the intervals' coverage and the scatter of the estimates agree with
 *    the stated standard errors;
 *  - a loop without hysteresis: the loop fraction at its bound and r reported undetermined;
 *  - the written row, substituted into a copy of passive.tsv, passes the loader;
 *  - the shipped example is what the generator writes; the command's exit codes and plot;
 *  - bad data: file:line: key for every class, exit 2 from the command. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "fitpassive.h"
#include "handsim_run.h"
#include "optimize.h"
#include "passive.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static char tmp[512];
static struct passive_params table[PASSIVE_LEVEL_COUNT][DOF_COUNT];
static struct passive_range rom[PASSIVE_LEVEL_COUNT][DOF_COUNT];
static const double periods[] = {10, 4, 2}; /* the protocol of handsim fit-passive --synthesize */

static int setup(void **state)
{
    (void)state;
    struct hs_error err = {0};
    if (!make_tmp(tmp, sizeof tmp, "fitpassive")) return -1;
    int rc = passive_load_ranges("scenes/hand/passive.tsv", table, rom, &err);
    if (rc) print_error("%s:%d: %s: %s\n", err.file, err.line, err.key, err.msg);
    return rc;
}

static int teardown(void **state)
{
    (void)state;
    remove_tree(tmp);
    return 0;
}

/* ---- opt_least_squares ---- */

/* Rosenbrock as residuals: r1 = 10 (x2 - x1^2), r2 = 1 - x1; S = 0 at (1, 1). */
static int rosen(void *ctx, const double *x, double *res)
{
    (void)ctx;
    res[0] = 10 * (x[1] - x[0] * x[0]);
    res[1] = 1 - x[0];
    return 1;
}

static int never(void *ctx, const double *x, double *res)
{
    (void)ctx, (void)x, (void)res;
    return 0;
}

static void test_lsq_rosenbrock(void **state)
{
    (void)state;
    struct hs_error err = {0};
    struct opt_lsq_result r;
    double lo[2] = {-2, -1}, hi[2] = {2, 3}, x[2] = {-1.2, 1};
    struct opt_lsq P = {.n = 2, .nres = 2, .lo = lo, .hi = hi, .residuals = rosen, .nstarts = 4};
    assert_int_equal(opt_least_squares(&P, x, &r, &err), HS_OK);
    assert_true(fabs(x[0] - 1) < 1e-5 && fabs(x[1] - 1) < 1e-5);
    assert_true(r.ssr < 1e-10);
    assert_int_equal(r.starts_run, 5);
    /* x1 <= 0.5: on that bound S = 100 (x2 - 0.25)^2 + 0.25, least at x2 = 0.25, S = 0.25. */
    hi[0] = 0.5;
    x[0] = -1.2, x[1] = 1;
    assert_int_equal(opt_least_squares(&P, x, &r, &err), HS_OK);
    assert_true(fabs(x[0] - 0.5) < 1e-9 && fabs(x[1] - 0.25) < 1e-5);
    assert_true(fabs(r.ssr - 0.25) < 1e-8);
    /* malformed: lo >= hi; cannot be evaluated anywhere */
    lo[0] = 0.5;
    assert_int_equal(opt_least_squares(&P, x, &r, &err), HS_EINPUT);
    lo[0] = -2;
    P.residuals = never;
    assert_int_equal(opt_least_squares(&P, x, &r, &err), HS_ENUMERIC);
}

/* ---- the parametrisation ---- */

static void test_box_is_physical(void **state)
{
    (void)state;
    /* Corners and interior points of x (K up to 1 N m, q 0.1..40/rad, h 0..1): every branch k >= 0 and
     * M_l <= M_u over +-90 deg about rest. */
    for (int i = 0; i < 512; i++) {
        double x[FP_NPAR];
        x[FP_REST] = 0.3;
        x[FP_K_EXT] = (i & 1) ? 1 : 0.001 * (i % 7);
        x[FP_K_FLEX] = (i & 2) ? 1 : 0.002 * (i % 5);
        x[FP_Q_EXT] = (i & 4) ? 40 : 0.1 + 0.3 * (i % 11);
        x[FP_Q_FLEX] = (i & 8) ? 40 : 0.1 + 0.5 * (i % 13);
        x[FP_H] = (i & 16) ? 1 : (i % 10) / 10.0;
        x[FP_R] = 0.1, x[FP_B] = 0.01;
        struct passive_params p;
        fp_params(x, &p);
        assert_true(p.load.k_ext_Nm >= 0 && p.load.k_flex_Nm >= 0 && p.unload.k_ext_Nm >= 0 && p.unload.k_flex_Nm >= 0);
        double bad;
        assert_int_equal(passive_dissipation_violation(&p, 0.3 - HS_PI / 2, 0.3 + HS_PI / 2, &bad), 0);
        double back[FP_NPAR];
        fp_vector(&p, back);
        for (int k = 0; k < FP_NPAR; k++)
            if (!(k == FP_H && (x[FP_K_EXT] == 0 || x[FP_K_FLEX] == 0))) /* no loop without both sides */
            {
                if (!(fabs(back[k] - x[k]) <= 1e-9 * (1 + fabs(x[k]))))
                    print_error("i %d k %d: %.17g vs %.17g\n", i, k, back[k], x[k]);
                assert_true(fabs(back[k] - x[k]) <= 1e-9 * (1 + fabs(x[k])));
            }
    }
    /* The high MCP row of passive.tsv has this loop form: its h is the recipe's 0.3. */
    double x[FP_NPAR];
    fp_vector(&table[PASSIVE_HIGH][DOF_MCP_FLEX], x);
    assert_true(fabs(x[FP_H] - 0.3) < 1e-6);
}

/* ---- recovery ---- */

/* The --synthesize protocol at rate_hz samples per second: 2 cycles of 10, 4 and 2 s. */
static void write_loop(const char *path, const struct passive_params *p, double rate_hz, double noise,
                       unsigned long seed)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    assert_int_equal(fp_synthesize(f, p, &rom[PASSIVE_HIGH][DOF_MCP_FLEX], periods, 3, 2, rate_hz, noise, seed), 0);
    fclose(f);
}

static void fit_file(const char *path, double rate_hz, struct fp_fit *f)
{
    struct fp_data d;
    struct hs_error err = {0};
    assert_int_equal(fp_data_read(path, &d, &err), HS_OK);
    assert_int_equal(d.nrec, 3);
    assert_int_equal(d.n, (int)lround(32 * rate_hz) + 3); /* 2 x (10 + 4 + 2) s, and each t = 0 */
    int rc = fp_fit(&d, f, &err);
    if (rc) print_error("%s:%d: %s: %s\n", err.file, err.line, err.key, err.msg);
    assert_int_equal(rc, HS_OK);
    fp_data_free(&d);
}

static void test_noise_free(void **state)
{
    (void)state;
    char path[600];
    snprintf(path, sizeof path, "%s/clean.csv", tmp);
    const struct passive_params *truth = &table[PASSIVE_HIGH][DOF_MCP_FLEX];
    write_loop(path, truth, 50, 0, 1);
    static struct fp_fit f;
    fit_file(path, 50, &f);
    double x[FP_NPAR];
    fp_vector(truth, x);
    /* Only the speed is not exact (the slope of a parabola through three samples of a cosine:
     * relative error (w dt)^2 / 6 = 7e-4 at the fastest period, 50 Hz): 0.1 %, 0.01 deg. */
    assert_true(fabs(f.x[FP_REST] - x[FP_REST]) < 0.01 * HS_DEG);
    for (int i = 1; i < FP_NPAR; i++) {
        print_message("%-22s fit %.7g true %.7g\n", fp_par_name[i], f.x[i], x[i]);
        assert_true(fabs(f.x[i] - x[i]) < 1e-3 * fabs(x[i]));
    }
    assert_true(f.rms_Nm < 2e-3);
    assert_int_equal(f.starts_agree, f.starts);
}

static void test_recover_shipped_example(void **state)
{
    (void)state;
    static struct fp_fit f;
    fit_file("scenes/hand/examples/mcp_high_loop.csv", 50, &f);
    double x[FP_NPAR];
    fp_vector(&table[PASSIVE_HIGH][DOF_MCP_FLEX], x);
    /* the noise of the example is 0.005 N m: the residual is that noise */
    assert_true(fabs(f.rms_Nm - 0.005) < 0.0005);
    for (int i = 0; i < FP_NPAR; i++) {
        assert_int_equal(f.status[i], FP_FREE);
        assert_true(fabs(f.x[i] - x[i]) <= 1.96 * f.se[i]); /* inside the stated 95 % interval */
    }
    /* and the intervals say something: stated half-widths (1.96 SE) under these limits */
    assert_true(1.96 * f.se[FP_REST] < 0.5 * HS_DEG);
    const int rel[] = {FP_K_EXT, FP_Q_EXT, FP_K_FLEX, FP_Q_FLEX, FP_H, FP_R};
    for (unsigned k = 0; k < sizeof rel / sizeof *rel; k++) assert_true(1.96 * f.se[rel[k]] < 0.1 * x[rel[k]]);
    assert_true(1.96 * f.se[FP_B] < 0.25 * x[FP_B]);
}

static void test_coverage_over_noise_draws(void **state)
{
    (void)state;
    enum { DRAWS = 12 };
    const struct passive_params *truth = &table[PASSIVE_HIGH][DOF_MCP_FLEX];
    double x[FP_NPAR], sum[FP_NPAR] = {0}, sum2[FP_NPAR] = {0}, se_mean[FP_NPAR] = {0};
    fp_vector(truth, x);
    int inside = 0;
    for (int k = 0; k < DRAWS; k++) {
        char path[600];
        snprintf(path, sizeof path, "%s/draw%d.csv", tmp, k);
        write_loop(path, truth, 25, 0.01, 1000 + k);
        static struct fp_fit f;
        fit_file(path, 25, &f);
        for (int i = 0; i < FP_NPAR; i++) {
            inside += fabs(f.x[i] - x[i]) <= 1.96 * f.se[i];
            sum[i] += f.x[i], sum2[i] += f.x[i] * f.x[i], se_mean[i] += f.se[i] / DRAWS;
        }
        remove(path);
    }
    /* 96 intervals of nominal 95 %: 91 expected; under 82 has probability < 1e-3 if they are right */
    print_message("coverage: %d of %d\n", inside, DRAWS * FP_NPAR);
    assert_true(inside >= 82);
    /* the scatter of the estimates over the draws matches the stated SE within a factor 2 (12 draws:
     * the sample SD is within 0.6..1.4 of the true one with 95 % probability) */
    for (int i = 0; i < FP_NPAR; i++) {
        double mean = sum[i] / DRAWS, sd = sqrt(fmax(sum2[i] / DRAWS - mean * mean, 0) * DRAWS / (DRAWS - 1));
        print_message("%-22s sd %.4g  mean SE %.4g\n", fp_par_name[i], sd, se_mean[i]);
        assert_true(sd < 2 * se_mean[i] && sd > 0.5 * se_mean[i]);
    }
}

static void test_no_loop(void **state)
{
    (void)state;
    struct passive_params p = table[PASSIVE_HIGH][DOF_MCP_FLEX];
    double x[FP_NPAR];
    fp_vector(&p, x);
    x[FP_H] = 0; /* both branches the mean: only the damper dissipates */
    fp_params(x, &p);
    char path[600];
    snprintf(path, sizeof path, "%s/noloop.csv", tmp);
    write_loop(path, &p, 25, 0.005, 7);
    static struct fp_fit f;
    fit_file(path, 25, &f);
    /* h ends on its lower bound (a loop of negative width would create energy), or just above it
     * within its interval; r then has no effect at h = 0 */
    if (f.status[FP_H] == FP_AT_BOUND) {
        assert_true(f.x[FP_H] < 1e-5);
        assert_int_equal(f.status[FP_R], FP_UNDETERMINED);
    } else {
        assert_true(f.x[FP_H] <= 1.96 * f.se[FP_H]);
    }
    assert_true(fabs(f.x[FP_B] - x[FP_B]) <= 1.96 * f.se[FP_B]);
}

/* ---- the row ---- */

static char *slurp(const char *path)
{
    size_t n;
    char *s = read_all(path, &n);
    assert_non_null(s);
    return s;
}

static void test_row_loads(void **state)
{
    (void)state;
    static struct fp_fit f;
    fit_file("scenes/hand/examples/mcp_high_loop.csv", 50, &f);
    char row_path[600], tsv[600];
    snprintf(row_path, sizeof row_path, "%s/row.tsv", tmp);
    FILE *o = fopen(row_path, "w");
    struct hs_error err = {0};
    assert_int_equal(fp_write_row(o, &f, "high", "MCP_flex", &rom[PASSIVE_HIGH][DOF_MCP_FLEX], "test fit", &err),
                     HS_OK);
    fclose(o);
    char *rows = slurp(row_path), *row = strstr(rows, "\nhigh\tMCP_flex\t");
    assert_non_null(row);
    row++;
    /* a copy of passive.tsv with its high MCP_flex row replaced by the fitted one */
    char *table_text = slurp("scenes/hand/passive.tsv"), *old = strstr(table_text, "\nhigh\tMCP_flex\t");
    assert_non_null(old);
    char *old_end = strchr(old + 1, '\n');
    snprintf(tsv, sizeof tsv, "%s/passive.tsv", tmp);
    o = fopen(tsv, "w");
    fprintf(o, "%.*s\n%s%s", (int)(old - table_text), table_text, row, old_end + 1);
    fclose(o);
    static struct passive_params t2[PASSIVE_LEVEL_COUNT][DOF_COUNT];
    static struct passive_range r2[PASSIVE_LEVEL_COUNT][DOF_COUNT];
    int rc = passive_load_ranges(tsv, t2, r2, &err);
    if (rc) print_error("%s:%d: %s: %s\n", err.file, err.line, err.key, err.msg);
    assert_int_equal(rc, HS_OK);
    /* the loaded row is the fit (7 significant digits) */
    const struct passive_params *a = &t2[PASSIVE_HIGH][DOF_MCP_FLEX], *b = &f.p;
    assert_true(fabs(a->rest_rad - b->rest_rad) < 1e-6);
    assert_true(fabs(a->load.k_flex_Nm - b->load.k_flex_Nm) <= 1e-6 * b->load.k_flex_Nm);
    assert_true(fabs(a->unload.q_ext_per_rad - b->unload.q_ext_per_rad) <= 1e-6 * b->unload.q_ext_per_rad);
    assert_true(fabs(a->rate.r - b->rate.r) <= 1e-6 * b->rate.r);
    assert_true(fabs(a->viscous_Nm_s_per_rad - b->viscous_Nm_s_per_rad) <= 1e-4 * b->viscous_Nm_s_per_rad);
    /* and the recipe line's end moments are the fitted mean curve's at the range ends (0 and 90 deg) */
    char *rec = strstr(rows, "#   high\tMCP_flex\t");
    assert_non_null(rec);
    double rest, lo, hi, me, mf;
    assert_int_equal(sscanf(rec, "#   high\tMCP_flex\t%lf\t%lf\t%lf\t%lf\t%lf", &rest, &lo, &hi, &me, &mf), 5);
    assert_true(lo == 0 && hi == 90);
    double mean, dm, half;
    passive_split(b, 0, &mean, &dm, &half);
    assert_true(fabs(me - mean) < 1e-5 * fabs(mean));
    passive_split(b, HS_PI / 2, &mean, &dm, &half);
    assert_true(fabs(mf + mean) < 1e-5 * fabs(mean));
    free(rows);
    free(table_text);
}

/* ---- the command ---- */

static void test_example_is_generated(void **state)
{
    (void)state;
    char out[600], errp[600];
    snprintf(out, sizeof out, "%s/gen.csv", tmp);
    snprintf(errp, sizeof errp, "%s/gen.err", tmp);
    const char *args[] = {"fit-passive", "--synthesize", "--level", "high", "--dof", "MCP_flex", "--noise-Nm",
                          "0.005",       "--seed",       "1",       "-o",   out,     NULL};
    assert_int_equal(handsim_run(args, errp, 60), 0);
    char *a = slurp(out), *b = slurp("scenes/hand/examples/mcp_high_loop.csv");
    assert_string_equal(a, b);
    free(a);
    free(b);
}

static void test_command_fit_and_plot(void **state)
{
    (void)state;
    char out[600], png[600], errp[600];
    snprintf(out, sizeof out, "%s/fit.tsv", tmp);
    snprintf(png, sizeof png, "%s/fit.png", tmp);
    snprintf(errp, sizeof errp, "%s/fit.err", tmp);
    const char *args[] = {"fit-passive", "scenes/hand/examples/mcp_high_loop.csv", "-o", out, "--rom", "0,90", NULL};
    /* without gnuplot on the PATH: a message, no plot, still success */
    const char *path = getenv("PATH");
    char *saved = path ? strdup(path) : NULL;
    setenv("PATH", "/nonexistent", 1);
    int rc = handsim_run(args, errp, 60);
    if (saved) setenv("PATH", saved, 1);
    assert_int_equal(rc, 0);
    char *e = slurp(errp);
    assert_non_null(strstr(e, "gnuplot not found"));
    free(e);
    struct stat st;
    assert_int_not_equal(stat(png, &st), 0);
    char *t = slurp(out);
    assert_non_null(strstr(t, "\nhigh\tMCP_flex\t"));
    assert_null(strstr(t, "nan"));
    free(t);
    /* with gnuplot (when the machine has it): a PNG */
    if (saved && system("command -v gnuplot >/dev/null 2>&1") == 0) {
        assert_int_equal(handsim_run(args, errp, 60), 0);
        char *p = slurp(png);
        assert_memory_equal(p, "\x89PNG", 4);
        free(p);
    }
    free(saved);
    /* a rest angle outside the stated range: bad input, nothing written */
    const char *bad[] = {"fit-passive", "scenes/hand/examples/mcp_high_loop.csv", "-o", out, "--rom", "40,90", NULL};
    remove(out);
    assert_int_equal(handsim_run(bad, errp, 60), 2);
    assert_int_not_equal(stat(out, &st), 0);
}

/* ---- bad data ---- */

struct bad_case {
    const char *name, *text;
    int line;
    const char *key;
};

/* A valid file: a comment (line 1), the column names (line 2), then 50 samples of a slow loop,
 * sample i on line 3 + i (t = 0.1 i s); with line `repl` replaced by `text` when repl > 0. */
static void good_file(char *buf, size_t cap, int repl, const char *text)
{
    snprintf(buf, cap, "# comment\ntime_s,angle_deg,moment_Nm\n");
    for (int i = 0; i < 50; i++) {
        double t = 0.1 * i, th = 30 - 20 * cos(2 * HS_PI * t / 4);
        size_t L = strlen(buf);
        if (3 + i == repl) snprintf(buf + L, cap - L, "%s\n", text);
        else snprintf(buf + L, cap - L, "%.2f,%.4f,%.5f\n", t, th, -0.01 * (th - 30));
    }
}

static void test_bad_data(void **state)
{
    (void)state;
    static char good[4096], c1[4096], c2[4096], c3[4096], c4[4096], c5[4096], c6[8192], c7[4096];
    good_file(good, sizeof good, 0, NULL);
    good_file(c1, sizeof c1, 11, "0.65,20,0"); /* line 10 is at 0.7 s */
    good_file(c2, sizeof c2, 5, "0.20,30,nan");
    good_file(c3, sizeof c3, 6, "0.30,30");
    good_file(c4, sizeof c4, 7, "x.40,30,0");
    /* too few samples: 20 in all, the last on line 21 */
    snprintf(c5, sizeof c5, "time_s,angle_deg,moment_Nm\n");
    for (int i = 0; i < 20; i++) {
        size_t L = strlen(c5);
        snprintf(c5 + L, sizeof c5 - L, "%d,%d,0.1\n", i, i % 2 ? 10 : 30);
    }
    /* after a blank line (53), a recording of 2 samples from line 54 */
    snprintf(c6, sizeof c6, "%s\n0,10,0.1\n0.1,11,0.1\n", good);
    /* the joint only flexes */
    snprintf(c7, sizeof c7, "time_s,angle_deg,moment_Nm\n");
    for (int i = 0; i < 50; i++) {
        size_t L = strlen(c7);
        snprintf(c7 + L, sizeof c7 - L, "%.2f,%.3f,0.01\n", 0.04 * i, 10 + 0.8 * i);
    }
    const struct bad_case cases[] = {
        {"time", c1, 11, "time_s"},     {"nan", c2, 5, "moment_Nm"}, {"columns", c3, 6, "row"},
        {"number", c4, 7, "time_s"},    {"few", c5, 21, "samples"},  {"short", c6, 54, "recording"},
        {"oneway", c7, 2, "angle_deg"},
    };
    char path[600], errp[600], out[600];
    snprintf(path, sizeof path, "%s/good.csv", tmp);
    write_text_or_fail(path, good);
    struct fp_data d;
    struct hs_error err = {0};
    assert_int_equal(fp_data_read(path, &d, &err), HS_OK);
    assert_int_equal(d.n, 50);
    assert_int_equal(d.s[0].line, 3);
    /* the speed at even spacing is the central difference: at sample 10, (theta_11 - theta_9) / 0.2 s */
    assert_true(fabs(d.s[10].omega_rad_s - (d.s[11].theta_rad - d.s[9].theta_rad) / (d.s[11].t_s - d.s[9].t_s)) < 1e-9);
    fp_data_free(&d);
    snprintf(out, sizeof out, "%s/bad_out.tsv", tmp);
    snprintf(errp, sizeof errp, "%s/bad.err", tmp);
    for (unsigned k = 0; k < sizeof cases / sizeof *cases; k++) {
        const struct bad_case *c = &cases[k];
        snprintf(path, sizeof path, "%s/bad_%s.csv", tmp, c->name);
        write_text_or_fail(path, c->text);
        memset(&err, 0, sizeof err);
        int rc = fp_data_read(path, &d, &err);
        if (rc != HS_EINPUT || err.line != c->line || strcmp(err.key, c->key) != 0)
            print_error("%s: rc %d, %s:%d: %s: %s\n", c->name, rc, err.file, err.line, err.key, err.msg);
        assert_int_equal(rc, HS_EINPUT);
        assert_int_equal(err.line, c->line);
        assert_string_equal(err.key, c->key);
        assert_null(d.s);
        /* the command: exit 2, "handsim: FILE:LINE: KEY: ...", no output file */
        const char *args[] = {"fit-passive", path, "-o", out, NULL};
        assert_int_equal(handsim_run(args, errp, 60), 2);
        char want[800];
        snprintf(want, sizeof want, "handsim: %s:%d: %s: ", path, c->line, c->key);
        char *e = slurp(errp);
        if (strncmp(e, want, strlen(want)) != 0) print_error("%s: got %s", c->name, e);
        assert_true(strncmp(e, want, strlen(want)) == 0);
        free(e);
        struct stat st;
        assert_int_not_equal(stat(out, &st), 0);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_lsq_rosenbrock),
        cmocka_unit_test(test_box_is_physical),
        cmocka_unit_test(test_noise_free),
        cmocka_unit_test(test_recover_shipped_example),
        cmocka_unit_test(test_coverage_over_noise_draws),
        cmocka_unit_test(test_no_loop),
        cmocka_unit_test(test_row_loads),
        cmocka_unit_test(test_example_is_generated),
        cmocka_unit_test(test_command_fit_and_plot),
        cmocka_unit_test(test_bad_data),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
