/* test_sweep.c: parameter sweeps (sweep.h). Expansion of a grid into variants with the right values
 * in their scene.cfg; data-table targets in a private copy of the data folder (the originals never
 * written); reproducible random draws; errors naming the sweep file's line; and the whole program
 * ($HANDSIM, default ./build/handsim): the aggregate matches every variant's results.tsv, a rerun
 * skips finished variants (their results.tsv keep their mtime), a failed variant is reported and
 * sets the exit status, and the generated Slurm array script runs its chunk when given
 * SLURM_ARRAY_TASK_ID, after which collect.sh aggregates. The base scene is scenes/isometric.cfg
 * (milliseconds per run). Every test works in its own mkdtemp folder, removed afterwards. */
#define _XOPEN_SOURCE 700   /* mkdtemp, realpath */

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <dirent.h>
#include <fcntl.h>
#include <libconfig.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "sweep.h"
#include "fsutil.h"

#define assert_double_equal(a, b, eps) assert_true(fabs((double)(a) - (double)(b)) <= (eps))

static char g_repo[512];   /* the repository root (the tests run from it) */

static const char *bin(void)
{
    const char *h = getenv("HANDSIM");
    return h && h[0] ? h : "./build/handsim";
}

/* Run a shell command line (the handsim binary as $H), stderr into err (may be NULL). Exit status. */
static int sh(const char *err, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static int sh(const char *err, const char *fmt, ...)
{
    char cmd[4096];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cmd, sizeof cmd, fmt, ap);
    va_end(ap);
    char full[8192];
    snprintf(full, sizeof full, "H='%s'; (%s) >/dev/null 2>%s", bin(), cmd, err ? err : "/dev/null");
    int st = system(full);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static void rm_rf(const char *path) { fs_remove_tree(path, NULL, 0); }

static void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

struct fx {
    char root[64];
    char sweep[128];             /* root/s.cfg */
    char out[128];               /* root/out */
};

static int setup(void **state)
{
    struct fx *f = calloc(1, sizeof *f);
    snprintf(f->root, sizeof f->root, "/tmp/test_sweep_XXXXXX");
    if (!f || !mkdtemp(f->root)) return -1;
    snprintf(f->sweep, sizeof f->sweep, "%s/s.cfg", f->root);
    snprintf(f->out, sizeof f->out, "%s/out", f->root);
    *state = f;
    return 0;
}

static int teardown(void **state)
{
    struct fx *f = *state;
    rm_rf(f->root);
    free(f);
    return 0;
}

/* The 3 x 3 grid over the isometric scene: strength x hand length. */
static void write_grid(const struct fx *f, const char *strengths)
{
    char text[4096];
    snprintf(text, sizeof text,
             "base = \"%s/scenes/isometric.cfg\";\n"
             "mode = \"grid\";\n"
             "parameters = (\n"
             "  { key = \"hand.strength\"; values = [%s]; },\n"
             "  { key = \"hand.hand_length_cm\"; range = [17.0, 21.0]; steps = 3; }\n"
             ");\n"
             "collect = [\"force\"];\n",
             g_repo, strengths);
    write_file(f->sweep, text);
}

static double cfg_num(const config_t *c, const char *path)
{
    const config_setting_t *s = config_lookup(c, path);
    assert_non_null(s);
    return config_setting_type(s) == CONFIG_TYPE_INT ? config_setting_get_int(s) : config_setting_get_float(s);
}

/* ---- expansion ------------------------------------------------------------------------------ */

static void test_grid_expands_to_nine_scenes(void **state)
{
    struct fx *f = *state;
    write_grid(f, "0.5, 1.0, 2.0");
    static struct sweep sw;
    struct hs_error err = {0};
    assert_int_equal(sweep_load(f->sweep, g_repo, &sw, &err), HS_OK);
    assert_int_equal(sw.nvariants, 9);
    assert_int_equal(sw.nparams, 2);
    const double S[3] = {0.5, 1.0, 2.0}, L[3] = {17, 19, 21};
    int seen[3][3] = {{0}};
    for (int v = 0; v < 9; v++) {
        char dir[256], path[300];
        snprintf(dir, sizeof dir, "%s/runs/%04d", f->out, v);
        int changed = 0;
        assert_int_equal(sweep_write_variant(&sw, v, dir, g_repo, &changed, &err), HS_OK);
        assert_int_equal(changed, 1);
        /* the written scene, read back as a scene reader would */
        config_t c;
        config_init(&c);
        snprintf(path, sizeof path, "%s/scene.cfg", dir);
        assert_int_equal(config_read_file(&c, path), CONFIG_TRUE);
        double s = cfg_num(&c, "hand.strength"), l = cfg_num(&c, "hand.hand_length_cm");
        assert_double_equal(cfg_num(&c, "hand.hand_breadth_cm"), 9.0, 0);   /* the base's other keys kept */
        config_destroy(&c);
        /* grid order: the first parameter outermost */
        assert_double_equal(s, S[v / 3], 0);
        assert_double_equal(l, L[v % 3], 1e-12);
        assert_double_equal(sweep_value_of(&sw, v, 0)->num, s, 0);
        seen[v / 3][v % 3]++;
        /* rewriting the same variant changes nothing (what restart relies on) */
        assert_int_equal(sweep_write_variant(&sw, v, dir, g_repo, &changed, &err), HS_OK);
        assert_int_equal(changed, 0);
    }
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) assert_int_equal(seen[i][j], 1);
    sweep_free(&sw);
}

static void test_scene_paths_create_and_reach_lists(void **state)
{
    struct fx *f = *state;
    char text[4096];
    snprintf(text, sizeof text,
             "base = \"%s/scenes/palmar_dynamic.cfg\";\n"
             "parameters = (\n"
             "  { key = \"cases.*.object.diameter_cm\"; name = \"dd\"; op = \"add\"; values = [1.0];\n"
             "    with = ( { key = \"cases.*.object.y_cm\"; op = \"add\"; gain = 0.5; } ); },\n"
             "  { key = \"cases.[2].act_max\"; values = [0.5]; },\n"
             "  { key = \"hand.passive\"; values = [\"high\"]; },\n"
             "  { key = \"wall_limit_s\"; values = [100]; }\n"
             ");\n",
             g_repo);
    write_file(f->sweep, text);
    static struct sweep sw;
    struct hs_error err = {0};
    int rc = sweep_load(f->sweep, g_repo, &sw, &err);
    if (rc) fprintf(stderr, "%s:%d: %s: %s\n", err.file, err.line, err.key, err.msg);
    assert_int_equal(rc, HS_OK);
    char dir[256], path[300];
    snprintf(dir, sizeof dir, "%s/v0", f->root);
    int changed;
    assert_int_equal(sweep_write_variant(&sw, 0, dir, g_repo, &changed, &err), HS_OK);
    config_t c;
    config_init(&c);
    snprintf(path, sizeof path, "%s/scene.cfg", dir);
    assert_int_equal(config_read_file(&c, path), CONFIG_TRUE);
    /* case 1 (index 0): 4 cm at y 3.8 -> 5 cm at y 4.3; case 6 (index 5): 8 cm -> 9 cm, y 5.8 -> 6.3 */
    assert_double_equal(cfg_num(&c, "cases.[0].object.diameter_cm"), 5.0, 1e-12);
    assert_double_equal(cfg_num(&c, "cases.[0].object.y_cm"), 4.3, 1e-12);
    assert_double_equal(cfg_num(&c, "cases.[5].object.diameter_cm"), 9.0, 1e-12);
    assert_double_equal(cfg_num(&c, "cases.[5].object.y_cm"), 6.3, 1e-12);
    assert_double_equal(cfg_num(&c, "cases.[0].object.x_cm"), 9.5, 1e-12);      /* untouched */
    assert_double_equal(cfg_num(&c, "cases.[2].act_max"), 0.5, 0);
    assert_double_equal(cfg_num(&c, "cases.[1].act_max"), 1.0, 0);
    assert_string_equal(config_setting_get_string(config_lookup(&c, "hand.passive")), "high");
    assert_double_equal(cfg_num(&c, "wall_limit_s"), 100, 0);                    /* created at the root */
    config_destroy(&c);
    sweep_free(&sw);
}

/* Errors name the sweep file and the line of the offending key. */
static void test_bad_paths_name_the_line(void **state)
{
    struct fx *f = *state;
    static const struct { const char *param, *msg; } bad[] = {
        {"{ key = \"objekt.z_cm\"; values = [1.0]; }", "no such group"},
        {"{ key = \"cases.[0].act_max\"; values = [1.0]; }", "no such group"},  /* isometric has no cases */
        {"{ key = \"hand\"; values = [1.0]; }", "group or list"},
        {"{ key = \"hand.nonesuch\"; op = \"scale\"; values = [1.0]; }", "nothing to scale"},
        {"{ key = \"data:muscles/moment_arms.tsv:XYZ:dof1\"; values = [1.0]; }", "no row 'XYZ'"},
        {"{ key = \"data:muscles/moment_arms.tsv:FPL:dof9\"; values = [1.0]; }", "no column 'dof9'"},
        {"{ key = \"hand.strength\"; distribution = \"normal\"; mean = 1.0; sd = 0.1; }", "mode = \"random\""},
        {"{ key = \"hand.strength\"; range = [0.5, 1.0]; }", "steps"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        char text[4096];
        snprintf(text, sizeof text, "base = \"%s/scenes/isometric.cfg\";\nparameters = (\n  { key = \"hand.strength\"; values = [1.0]; },\n  %s\n);\n",
                 g_repo, bad[i].param);
        write_file(f->sweep, text);
        static struct sweep sw;
        struct hs_error err = {0};
        assert_int_equal(sweep_load(f->sweep, g_repo, &sw, &err), HS_EINPUT);
        if (!strstr(err.msg, bad[i].msg)) fprintf(stderr, "case %zu: %s\n", i, err.msg);
        assert_non_null(strstr(err.msg, bad[i].msg));
        assert_string_equal(err.file, f->sweep);
        assert_int_equal(err.line, 4);
    }
    /* a key the scene does not know (created by the sweep, refused by handsim check): exit 2 at its line */
    char text[4096], errf[160];
    snprintf(text, sizeof text, "base = \"%s/scenes/isometric.cfg\";\nparameters = (\n\n  { key = \"hand.strenght\"; values = [1.0, 2.0]; }\n);\n", g_repo);
    write_file(f->sweep, text);
    snprintf(errf, sizeof errf, "%s/err.txt", f->root);
    assert_int_equal(sh(errf, "$H sweep %s -o %s -q", f->sweep, f->out), 2);
    char *e = fs_read_whole_file(errf, NULL), want[256];
    snprintf(want, sizeof want, "%s:4: hand.strenght:", f->sweep);
    assert_non_null(e);
    if (!strstr(e, want)) fprintf(stderr, "%s", e);
    assert_non_null(strstr(e, want));
    free(e);
}

static void test_data_targets_use_a_private_copy(void **state)
{
    struct fx *f = *state;
    char text[4096];
    snprintf(text, sizeof text,
             "base = \"%s/scenes/isometric.cfg\";\n"
             "parameters = (\n"
             "  { key = \"data:muscles/moment_arms.tsv:FPL:*\"; name = \"FPL\"; op = \"scale\"; values = [1.2]; },\n"
             "  { key = \"data:scenes/hand/contact.tsv:lateral_centre_x_cm:value\"; name = \"dx\"; op = \"add\"; values = [-0.2]; },\n"
             "  { key = \"data:muscles/muscles.tsv:abbr=FDS:F0_N\"; name = \"FDS_F0\"; values = [12.5]; }\n"
             ");\n",
             g_repo);
    write_file(f->sweep, text);
    char orig_arms[PATH_MAX + 32], orig_contact[PATH_MAX + 32];
    snprintf(orig_arms, sizeof orig_arms, "%s/muscles/moment_arms.tsv", g_repo);
    snprintf(orig_contact, sizeof orig_contact, "%s/scenes/hand/contact.tsv", g_repo);
    char *before_a = fs_read_whole_file(orig_arms, NULL), *before_c = fs_read_whole_file(orig_contact, NULL);
    assert_non_null(before_a);
    static struct sweep sw;
    struct hs_error err = {0};
    assert_int_equal(sweep_load(f->sweep, g_repo, &sw, &err), HS_OK);
    char dir[256], path[400];
    snprintf(dir, sizeof dir, "%s/v0", f->root);
    int changed;
    assert_int_equal(sweep_write_variant(&sw, 0, dir, g_repo, &changed, &err), HS_OK);
    /* FPL 0.83 0.85 1.0 0.98 x 1.2; FDP untouched; the note column and comments kept */
    snprintf(path, sizeof path, "%s/data/muscles/moment_arms.tsv", dir);
    char *a = fs_read_whole_file(path, NULL);
    assert_non_null(a);
    assert_non_null(strstr(a, "\nFPL\t0.996\t1.02\t1.2\t1.176\t"));
    assert_non_null(strstr(a, "\nFDP\t1.11\t0.11\t0.79\t0.41\t"));
    assert_non_null(strstr(a, "transcription loss"));
    assert_int_equal(strlen(a), strlen(before_a) + 2);   /* "0.83" -> "0.996", "0.85" -> "1.02", "1.0" -> "1.2", "0.98" -> "1.176" */
    snprintf(path, sizeof path, "%s/data/scenes/hand/contact.tsv", dir);
    char *c = fs_read_whole_file(path, NULL);
    assert_non_null(strstr(c, "\nlateral_centre_x_cm\t1.1\tdocs/model.md"));
    /* a row chosen by another column than the first */
    snprintf(path, sizeof path, "%s/data/muscles/muscles.tsv", dir);
    char *m = fs_read_whole_file(path, NULL);
    assert_non_null(m);
    const char *fds = strstr(m, "\tFDS\tindex\t");
    assert_non_null(fds);
    int tabs = 0;
    const char *q = fds;
    for (; *q && tabs < 6; q++) tabs += *q == '\t';   /* abbr digit a b C | F0_N */
    assert_true(strncmp(q, "12.5\t", 5) == 0);
    free(m);
    /* the rest of the data folder: links to the originals */
    struct stat st;
    snprintf(path, sizeof path, "%s/data/muscles/muscles.tsv", dir);
    assert_int_equal(lstat(path, &st), 0);
    assert_true(S_ISREG(st.st_mode));                    /* rewritten */
    snprintf(path, sizeof path, "%s/data/muscles/tendons.tsv", dir);
    assert_int_equal(lstat(path, &st), 0);
    assert_true(S_ISLNK(st.st_mode));
    snprintf(path, sizeof path, "%s/data/scenes/hand/segments.tsv", dir);
    assert_int_equal(lstat(path, &st), 0);
    assert_true(S_ISLNK(st.st_mode));
    /* and the originals are as they were */
    char *after_a = fs_read_whole_file(orig_arms, NULL), *after_c = fs_read_whole_file(orig_contact, NULL);
    assert_string_equal(after_a, before_a);
    assert_string_equal(after_c, before_c);
    free(a); free(c); free(before_a); free(before_c); free(after_a); free(after_c);
    sweep_free(&sw);
}

static void test_random_draws_are_reproducible(void **state)
{
    struct fx *f = *state;
    char text[4096];
    for (int seed = 1; seed <= 2; seed++) {
        snprintf(text, sizeof text,
                 "base = \"%s/scenes/isometric.cfg\";\nmode = \"random\"; draws = 400; seed = %d;\n"
                 "parameters = (\n"
                 "  { key = \"hand.hand_length_cm\"; distribution = \"normal\"; mean = 19.0; sd = 1.0; min = 17.0; },\n"
                 "  { key = \"hand.strength\"; range = [0.8, 1.2]; },\n"
                 "  { key = \"hand.passive\"; values = [\"normal\", \"high\"]; }\n);\n",
                 g_repo, seed);
        write_file(f->sweep, text);
        static struct sweep a, b;
        struct hs_error err = {0};
        assert_int_equal(sweep_load(f->sweep, g_repo, &a, &err), HS_OK);
        assert_int_equal(sweep_load(f->sweep, g_repo, &b, &err), HS_OK);
        assert_int_equal(a.nvariants, 400);
        double m = 0, s2 = 0, lo = 1e9;
        int high = 0;
        for (int v = 0; v < 400; v++) {
            for (int p = 0; p < 3; p++) {
                assert_memory_equal(sweep_value_of(&a, v, p), sweep_value_of(&b, v, p), sizeof(struct sweep_value));
            }
            double x = sweep_value_of(&a, v, 0)->num, y = sweep_value_of(&a, v, 1)->num;
            m += x / 400, s2 += x * x / 400;
            if (x < lo) lo = x;
            assert_true(y >= 0.8 && y <= 1.2);
            high += strcmp(sweep_value_of(&a, v, 2)->str, "high") == 0;
        }
        assert_true(lo >= 17.0);                          /* truncated */
        assert_true(fabs(m - 19.0) < 0.2);                /* a normal of sd 1, truncated 2 sd below: mean ~19.06 */
        assert_true(fabs(sqrt(s2 - m * m) - 1.0) < 0.15);
        assert_true(high > 150 && high < 250);
        static double first;
        if (seed == 1) first = sweep_value_of(&a, 0, 0)->num;
        else assert_true(first != sweep_value_of(&a, 0, 0)->num);   /* another seed, other draws */
        sweep_free(&a);
        sweep_free(&b);
    }
}

/* ---- the whole program ---------------------------------------------------------------------- */

/* results.tsv of variant v: the FDP force */
static double fdp_force(const char *runs_out, int v)
{
    char path[300];
    snprintf(path, sizeof path, "%s/runs/%04d/out/results.tsv", runs_out, v);
    char *t = fs_read_whole_file(path, NULL);
    assert_non_null(t);
    const char *r = strstr(t, "\tFDP\tforce\t");
    assert_non_null(r);
    double x = strtod(r + strlen("\tFDP\tforce\t"), NULL);
    free(t);
    return x;
}

/* Every "force" row of every variant's results.tsv is in sweep.tsv with its variant's values. */
static void check_aggregate(const char *out, int nvariants)
{
    char path[300];
    snprintf(path, sizeof path, "%s/sweep.tsv", out);
    char *agg = fs_read_whole_file(path, NULL);
    assert_non_null(agg);
    assert_true(strncmp(agg, "variant\tstatus\thand.strength\thand.hand_length_cm\texperiment\tcase\tquantity\tvalue\tunit\n", 84) == 0);
    int rows = 0;
    for (const char *s = strchr(agg, '\n') + 1; *s; s = strchr(s, '\n') + 1) rows++;
    int expected = 0;
    for (int v = 0; v < nvariants; v++) {
        char vp[300];
        snprintf(vp, sizeof vp, "%s/runs/%04d/variant.tsv", out, v);
        char *vt = fs_read_whole_file(vp, NULL), s[32], l[32];
        assert_non_null(vt);
        assert_int_equal(sscanf(vt, "parameter\tvalue\nhand.strength\t%31s\nhand.hand_length_cm\t%31s", s, l), 2);
        free(vt);
        snprintf(vp, sizeof vp, "%s/runs/%04d/out/results.tsv", out, v);
        char *res = fs_read_whole_file(vp, NULL);
        assert_non_null(res);
        char *save = NULL;
        for (char *line = strtok_r(res, "\n", &save); line; line = strtok_r(NULL, "\n", &save)) {
            char e[64], c[64], q[64], val[64], u[64];
            if (sscanf(line, "%63[^\t]\t%63[^\t]\t%63[^\t]\t%63[^\t]\t%63s", e, c, q, val, u) != 5) continue;
            if (strcmp(q, "force") != 0) continue;
            char row[512];
            snprintf(row, sizeof row, "\n%04d\tok\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n", v, s, l, e, c, q, val, u);
            if (!strstr(agg, row)) fprintf(stderr, "missing row:%s", row);
            assert_non_null(strstr(agg, row));
            expected++;
        }
        free(res);
    }
    assert_int_equal(rows, expected);
    assert_int_equal(expected, nvariants * 16);     /* isometric: 15 muscles and "extensor" */
    free(agg);
}

static void test_run_aggregates_and_resumes(void **state)
{
    struct fx *f = *state;
    write_grid(f, "0.5, 1.0, 2.0");
    assert_int_equal(sh(NULL, "$H sweep %s -o %s --jobs 2 -q", f->sweep, f->out), 0);
    check_aggregate(f->out, 9);
    /* physics through the sweep: isometric force is proportional to strength */
    assert_double_equal(fdp_force(f->out, 7), 2 * fdp_force(f->out, 4), 1e-3);
    assert_double_equal(fdp_force(f->out, 1), 0.5 * fdp_force(f->out, 4), 1e-3);
    /* the summary's mean of FDP force: the mean of the nine */
    double mean = 0;
    for (int v = 0; v < 9; v++) mean += fdp_force(f->out, v) / 9;
    char path[300], want[128];
    snprintf(path, sizeof path, "%s/summary.md", f->out);
    char *sum = fs_read_whole_file(path, NULL);
    snprintf(want, sizeof want, "| FDP | force | N | 9 | %.6g |", mean);
    assert_non_null(sum);
    if (!strstr(sum, want)) fprintf(stderr, "%s\nwanted %s\n", sum, want);
    assert_non_null(strstr(sum, want));
    assert_non_null(strstr(sum, "9 ok, 0 failed, 0 not run"));
    free(sum);

    /* resume: remove one variant's results; a rerun runs that one only */
    struct stat st[9];
    for (int v = 0; v < 9; v++) {
        snprintf(path, sizeof path, "%s/runs/%04d/out/results.tsv", f->out, v);
        assert_int_equal(stat(path, &st[v]), 0);
    }
    snprintf(path, sizeof path, "%s/runs/0004/out", f->out);
    rm_rf(path);
    nanosleep(&(struct timespec){0, 20000000}, NULL);
    char errf[160];
    snprintf(errf, sizeof errf, "%s/err.txt", f->root);
    assert_int_equal(sh(errf, "$H sweep %s -o %s --jobs 2", f->sweep, f->out), 0);
    char *e = fs_read_whole_file(errf, NULL);
    assert_non_null(strstr(e, "ran 1 variant in"));
    assert_non_null(strstr(e, "(8 already done)"));
    free(e);
    for (int v = 0; v < 9; v++) {
        struct stat now;
        snprintf(path, sizeof path, "%s/runs/%04d/out/results.tsv", f->out, v);
        assert_int_equal(stat(path, &now), 0);
        int same = now.st_mtim.tv_sec == st[v].st_mtim.tv_sec && now.st_mtim.tv_nsec == st[v].st_mtim.tv_nsec;
        assert_int_equal(same, v != 4);
    }
    check_aggregate(f->out, 9);

    /* a changed value makes those variants stale: rerun with strength 3 instead of 2 */
    write_grid(f, "0.5, 1.0, 3.0");
    assert_int_equal(sh(errf, "$H sweep %s -o %s --jobs 2", f->sweep, f->out), 0);
    e = fs_read_whole_file(errf, NULL);
    assert_non_null(strstr(e, "ran 3 variants in"));
    free(e);
    assert_double_equal(fdp_force(f->out, 7), 3 * fdp_force(f->out, 4), 1e-3);
    check_aggregate(f->out, 9);
}

static void test_failed_variant_is_reported(void **state)
{
    struct fx *f = *state;
    write_grid(f, "1.0, 50.0, 2.0");    /* strength 50 is out of the scene's range: variants 3..5 fail */
    char errf[160], path[300];
    snprintf(errf, sizeof errf, "%s/err.txt", f->root);
    assert_int_equal(sh(errf, "$H sweep %s -o %s -q", f->sweep, f->out), 1);
    for (int v = 0; v < 9; v++) {
        snprintf(path, sizeof path, "%s/runs/%04d/error.txt", f->out, v);
        char *e = fs_read_whole_file(path, NULL);
        if (v >= 3 && v <= 5) {
            assert_non_null(e);
            assert_non_null(strstr(e, "hand.strength: 50 is out of range"));
            assert_non_null(strstr(e, "exited with status 2"));
        } else assert_null(e);
        free(e);
    }
    snprintf(path, sizeof path, "%s/sweep.tsv", f->out);
    char *t = fs_read_whole_file(path, NULL);
    assert_non_null(strstr(t, "\n0004\tfailed\t50\t19\t\t\t\t\t\n"));
    assert_non_null(strstr(t, "\n0006\tok\t2\t17\tisometric\tFDP\tforce\t"));
    free(t);
    snprintf(path, sizeof path, "%s/summary.md", f->out);
    char *s = fs_read_whole_file(path, NULL);
    assert_non_null(strstr(s, "6 ok, 3 failed"));
    assert_non_null(strstr(s, "| 0005 | hand.strength = 50, hand.hand_length_cm = 21 |"));
    assert_non_null(strstr(s, "| FDP | force | N | 6 |"));
    free(s);
    /* a rerun tries the failed ones again, and they fail again */
    assert_int_equal(sh(errf, "$H sweep %s -o %s", f->sweep, f->out), 1);
    char *e = fs_read_whole_file(errf, NULL);
    assert_non_null(strstr(e, "ran 3 variants in"));
    assert_non_null(strstr(e, "variant 0003 failed"));
    free(e);
}

static void test_slurm_tasks_and_collect(void **state)
{
    struct fx *f = *state;
    write_grid(f, "0.5, 1.0, 2.0");
    assert_int_equal(sh(NULL, "$H sweep %s -o %s --slurm --chunk 4", f->sweep, f->out), 0);
    char path[300];
    snprintf(path, sizeof path, "%s/sweep.sbatch", f->out);
    char *script = fs_read_whole_file(path, NULL);
    assert_non_null(script);
    assert_non_null(strstr(script, "\n#SBATCH --array=0-2\n"));     /* 9 variants in chunks of 4 */
    assert_non_null(strstr(script, "--task \"${SLURM_ARRAY_TASK_ID"));
    assert_non_null(strstr(script, "--chunk 4"));
    free(script);
    assert_int_equal(sh(NULL, "true"), 0);
    /* nothing ran yet */
    snprintf(path, sizeof path, "%s/runs/0000/out/results.tsv", f->out);
    assert_int_not_equal(access(path, F_OK), 0);
    /* the array task 1 runs variants 4..7, and only those */
    assert_int_equal(sh(NULL, "cd / && SLURM_ARRAY_TASK_ID=1 bash %s/sweep.sbatch", f->out), 0);
    for (int v = 0; v < 9; v++) {
        snprintf(path, sizeof path, "%s/runs/%04d/out/results.tsv", f->out, v);
        assert_int_equal(access(path, F_OK) == 0, v >= 4 && v <= 7);
    }
    /* collecting now: five variants missing, said so, exit 1 */
    assert_int_equal(sh(NULL, "bash %s/collect.sh", f->out), 1);
    snprintf(path, sizeof path, "%s/sweep.tsv", f->out);
    char *t = fs_read_whole_file(path, NULL);
    assert_non_null(strstr(t, "\n0000\tmissing\t0.5\t17\t"));
    assert_non_null(strstr(t, "\n0005\tok\t1\t21\tisometric\t"));
    free(t);
    /* without SLURM_ARRAY_TASK_ID the script refuses */
    assert_int_not_equal(sh(NULL, "env -u SLURM_ARRAY_TASK_ID bash %s/sweep.sbatch", f->out), 0);
    assert_int_equal(sh(NULL, "SLURM_ARRAY_TASK_ID=0 bash %s/sweep.sbatch && SLURM_ARRAY_TASK_ID=2 bash %s/sweep.sbatch", f->out, f->out), 0);
    assert_int_equal(sh(NULL, "bash %s/collect.sh", f->out), 0);
    check_aggregate(f->out, 9);
    /* a task past the end is an input error */
    assert_int_equal(sh(NULL, "SLURM_ARRAY_TASK_ID=3 bash %s/sweep.sbatch", f->out), 2);
}

/* The file at path holds a, and b unless b is NULL (what a command said on stderr). */
static void file_has(const char *path, const char *a, const char *b)
{
    char *e = fs_read_whole_file(path, NULL);
    assert_non_null(e);
    if (!strstr(e, a) || (b && !strstr(e, b))) fprintf(stderr, "%s: %s\n", path, e);
    assert_non_null(strstr(e, a));
    if (b) assert_non_null(strstr(e, b));
    free(e);
}

/* An output folder whose name carries a line break and a command, or shell syntax, never reaches a
 * generated script: refused (exit 2) before anything is written, and nothing runs. A folder with a
 * space is fine: quoted where the shell reads it, double-quoted in the #SBATCH lines. */
static void test_slurm_scripts_refuse_injection(void **state)
{
    struct fx *f = *state;
    write_grid(f, "1.0");
    char pwned[160], path[400];
    snprintf(pwned, sizeof pwned, "%s/PWNED", f->root);
    assert_int_equal(sh(NULL, "$H sweep %s -o \"%s/x\"$'\\n'\"touch %s #\" --slurm", f->sweep, f->root, pwned), 2);
    assert_int_equal(sh(NULL, "$H sweep %s -o '%s/y$(touch %s)' --slurm", f->sweep, f->root, pwned), 2);
    assert_int_equal(sh(NULL, "$H sweep %s -o '%s/z`touch %s`' --slurm", f->sweep, f->root, pwned), 2);
    assert_int_equal(sh(NULL, "$H sweep %s -o '%s/q\"' --slurm", f->sweep, f->root), 2);
    assert_int_not_equal(access(pwned, F_OK), 0);
    /* nothing was created for the refused folders: only s.cfg in the test's folder */
    DIR *d = opendir(f->root);
    int n = 0;
    for (struct dirent *e; (e = readdir(d));) n += e->d_name[0] != '.';
    closedir(d);
    assert_int_equal(n, 1);
    /* a space: the scripts run and collect as usual */
    assert_int_equal(sh(NULL, "$H sweep %s -o '%s/a b' --slurm --chunk 4", f->sweep, f->root), 0);
    snprintf(path, sizeof path, "%s/a b/sweep.sbatch", f->root);
    char *script = fs_read_whole_file(path, NULL);
    assert_non_null(script);
    char want[400];
    snprintf(want, sizeof want, "\n#SBATCH --output=\"%s/a b/slurm/task_%%a.log\"\n", f->root);
    assert_non_null(strstr(script, want));
    free(script);
    assert_int_equal(sh(NULL, "SLURM_ARRAY_TASK_ID=0 bash '%s/a b/sweep.sbatch' && bash '%s/a b/collect.sh'", f->root, f->root), 0);
    snprintf(path, sizeof path, "%s/a b/sweep.tsv", f->root);
    assert_int_equal(access(path, F_OK), 0);
    assert_int_not_equal(access(pwned, F_OK), 0);
}

/* SIGHUP to the sweep process alone (a closed session): passed on to the running variants, which
 * remove their staging folders; the sweep exits 129 and leaves no variant process behind. */
static void test_sighup_forwarded_to_variants(void **state)
{
    struct fx *f = *state;
    char base[200], text[1024];
    snprintf(base, sizeof base, "%s/long.cfg", f->root);
    write_file(base, "experiment = \"simulate\";\nduration_s = 600.0;\nhand = { strength = 1.0; };\n"
                     "activations = ( { muscle = \"FDS\"; t_s = [0.0]; value = [0.3]; } );\n");
    snprintf(text, sizeof text, "base = \"long.cfg\";\nparameters = ( { key = \"hand.strength\"; values = [0.9, 1.0]; } );\n");
    write_file(f->sweep, text);
    fflush(NULL);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        if (!freopen("/dev/null", "w", stderr)) _exit(126);
        execl(bin(), bin(), "sweep", f->sweep, "-o", f->out, "--jobs", "2", "-q", (char *)NULL);
        _exit(127);
    }
    /* wait until both variants have their staging folders */
    char cmd[600];
    snprintf(cmd, sizeof cmd, "test $(ls -d %s/runs/*/out.staging-* 2>/dev/null | wc -l) -eq 2", f->out);
    for (int i = 0; i < 200 && system(cmd) != 0; i++) nanosleep(&(struct timespec){0, 50000000}, NULL);
    assert_int_equal(system(cmd), 0);
    kill(pid, SIGHUP);
    int st = 0;
    assert_int_equal(waitpid(pid, &st, 0), pid);
    assert_true(WIFEXITED(st));
    assert_int_equal(WEXITSTATUS(st), 129);
    snprintf(cmd, sizeof cmd, "ls -d %s/runs/*/out.staging-* >/dev/null 2>&1", f->out);
    assert_int_not_equal(system(cmd), 0);
    snprintf(cmd, sizeof cmd, "pgrep -f '%s/[r]uns/' >/dev/null", f->out);   /* [r]: not this shell itself */
    assert_int_not_equal(system(cmd), 0);
}

/* Results that are not what the run published count for nothing: a header-only file, a dropped row,
 * a nan, an empty and a garbage file are each "invalid" (a row in sweep.tsv, named in summary.md,
 * exit 1); the next sweep refuses to replace them (they are not what it wrote) until they are moved
 * away, then reruns exactly those five and ends with all nine whole. */
static void test_collect_validates_and_reruns(void **state)
{
    struct fx *f = *state;
    write_grid(f, "0.5, 1.0, 2.0");
    assert_int_equal(sh(NULL, "$H sweep %s -o %s --jobs 2 -q", f->sweep, f->out), 0);
    char path[300];
    snprintf(path, sizeof path, "%s/runs/0002/out/results.tsv", f->out);
    char *orig = fs_read_whole_file(path, NULL);
    assert_non_null(orig);
    char *dropped = strdup(orig), *nan = strdup(orig);
    char *second = strchr(strchr(dropped, '\n') + 1, '\n') + 1;          /* after the header and first row */
    memmove(strchr(dropped, '\n') + 1, second, strlen(second) + 1);     /* the first row dropped */
    char *tab = strstr(nan, "\tforce\t") + 7;                          /* the first value */
    memcpy(tab, "nan", 3);
    memmove(tab + 3, strchr(tab, '\t'), strlen(strchr(tab, '\t')) + 1);
    const char *bad[5] = {"experiment\tcase\tquantity\tvalue\tunit\n", dropped, nan, "", "\x7f\x01garbage\n"};
    for (int i = 0; i < 5; i++) {
        snprintf(path, sizeof path, "%s/runs/%04d/out/results.tsv", f->out, i + 1);
        write_file(path, bad[i]);
    }
    free(orig), free(dropped), free(nan);
    assert_int_equal(sh(NULL, "$H sweep %s -o %s --collect -q", f->sweep, f->out), 1);
    snprintf(path, sizeof path, "%s/sweep.tsv", f->out);
    char *t = fs_read_whole_file(path, NULL);
    for (int v = 1; v <= 5; v++) {
        char want[32];
        snprintf(want, sizeof want, "\n%04d\tinvalid\t", v);
        assert_non_null(strstr(t, want));
    }
    assert_null(strstr(t, "\tnan\t"));
    free(t);
    snprintf(path, sizeof path, "%s/summary.md", f->out);
    char *sm = fs_read_whole_file(path, NULL);
    assert_non_null(strstr(sm, "4 ok, 0 failed, 5 with invalid results"));
    assert_non_null(strstr(sm, "| FDP | force | N | 4 |"));
    free(sm);
    /* those files are not the ones the runs published: the sweep does not replace them (a user's edit
     * and a damaged copy look alike), it names the first; once they are moved away it reruns exactly those */
    char errf[160];
    snprintf(errf, sizeof errf, "%s/err.txt", f->root);
    assert_int_equal(sh(errf, "$H sweep %s -o %s --jobs 2", f->sweep, f->out), 2);
    file_has(errf, "'runs/0001/out/results.tsv'", "changed since handsim wrote it");
    assert_int_equal(sh(NULL, "rm -r %s/runs/000[1-5]/out", f->out), 0);
    assert_int_equal(sh(errf, "$H sweep %s -o %s --jobs 2", f->sweep, f->out), 0);
    file_has(errf, "ran 5 variants in", "(4 already done)");
    check_aggregate(f->out, 9);
}

/* The same sweep file named by another path (relative from its folder, absolute in a Slurm script)
 * finds its variants done; a change to a data table makes them stale. */
static void test_resume_by_content_not_path(void **state)
{
    struct fx *f = *state;
    write_grid(f, "0.5, 1.0");
    assert_int_equal(sh(NULL, "H=$(realpath \"$H\") && cd %s && \"$H\" sweep s.cfg -o out -q", f->root), 0);
    char errf[160];
    snprintf(errf, sizeof errf, "%s/err.txt", f->root);
    assert_int_equal(sh(errf, "$H sweep %s/./s.cfg -o %s/../%s/out", f->root, f->root, strrchr(f->root, '/') + 1), 0);
    file_has(errf, "ran 0 variants in", "(6 already done)");
    /* moving the sweep file keeps its variants too */
    char moved[200];
    snprintf(moved, sizeof moved, "%s/sub", f->root);
    assert_int_equal(mkdir(moved, 0777), 0);
    assert_int_equal(sh(errf, "cp %s %s/s.cfg && $H sweep %s/s.cfg -o %s", f->sweep, moved, moved, f->out), 0);
    file_has(errf, "(6 already done)", NULL);
}

/* collect = ["forse"]: a name the experiment never reports is the sweep file's error (exit 2, its
 * line), not an empty sweep.tsv with exit 0. */
static void test_collect_typo_is_an_input_error(void **state)
{
    struct fx *f = *state;
    char text[1024];
    snprintf(text, sizeof text,
             "base = \"%s/scenes/isometric.cfg\";\nparameters = ( { key = \"hand.strength\"; values = [1.0]; } );\n"
             "collect = [\"forse\"];\n", g_repo);
    write_file(f->sweep, text);
    char errf[160];
    snprintf(errf, sizeof errf, "%s/err.txt", f->root);
    assert_int_equal(sh(errf, "$H sweep %s -o %s -q", f->sweep, f->out), 2);
    char *e = fs_read_whole_file(errf, NULL);
    char want[300];
    snprintf(want, sizeof want, "%s:3: collect: 'forse' matches no quantity the experiment reports (it reports: force)", f->sweep);
    if (!strstr(e, want)) fprintf(stderr, "%s\n", e);
    assert_non_null(strstr(e, want));
    free(e);
    char path[300];
    snprintf(path, sizeof path, "%s/sweep.tsv", f->out);
    assert_int_not_equal(access(path, F_OK), 0);
    /* a pattern that matches is fine */
    snprintf(text, sizeof text,
             "base = \"%s/scenes/isometric.cfg\";\nparameters = ( { key = \"hand.strength\"; values = [1.0]; } );\n"
             "collect = [\"for*\"];\n", g_repo);
    write_file(f->sweep, text);
    assert_int_equal(sh(NULL, "$H sweep %s -o %s -q", f->sweep, f->out), 0);
}

/* Sweep file errors that gave a misleading message or broke a variant's files: base naming the
 * sweep file itself, a tab or line break in a string value, a base scene whose @include is a folder
 * (libconfig's scanner exited with its own message). Each: exit 2, "file:line: key: ...". */
static void test_sweep_file_errors_named(void **state)
{
    struct fx *f = *state;
    char errf[160], text[1024];
    snprintf(errf, sizeof errf, "%s/err.txt", f->root);
    struct { const char *sweep, *want; } cases[] = {
        {"base = \"s.cfg\";\nparameters = ( { key = \"hand.strength\"; values = [1.0]; } );\n",
         "s.cfg:1: base: names this sweep file itself"},
        {"base = \"base.cfg\";\nparameters = ( { key = \"title\"; values = [\"a\\tb\"]; } );\n",
         "s.cfg:2: values: entry 1 is not a number, bool or string (< 64 characters, no tab or line break)"},
        {"base = \"base.cfg\";\nparameters = ( { key = \"title\"; values = [\"a\\nb\"]; } );\n",
         "s.cfg:2: values: entry 1"},
        {"base = \"inc.cfg\";\nparameters = ( { key = \"hand.strength\"; values = [1.0]; } );\n",
         "inc.cfg:2: @include: 'folder' is a folder"},
        {"base = \"none.cfg\";\nparameters = ( { key = \"hand.strength\"; values = [1.0]; } );\n",
         "s.cfg:1: base: cannot open the base scene (looked for "},
    };
    char path[300];
    snprintf(path, sizeof path, "%s/base.cfg", f->root);
    write_file(path, "experiment = \"isometric\";\nhand = { strength = 1.0; };\n");
    snprintf(path, sizeof path, "%s/inc.cfg", f->root);
    write_file(path, "experiment = \"isometric\";\n@include \"folder\"\n");
    snprintf(path, sizeof path, "%s/folder", f->root);
    assert_int_equal(mkdir(path, 0777), 0);
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        snprintf(text, sizeof text, "%s", cases[i].sweep);
        write_file(f->sweep, text);
        assert_int_equal(sh(errf, "$H sweep %s -o %s -q", f->sweep, f->out), 2);
        char *e = fs_read_whole_file(errf, NULL);
        if (!strstr(e, cases[i].want)) fprintf(stderr, "case %zu: %s\n", i, e);
        assert_non_null(strstr(e, cases[i].want));
        assert_int_equal(strchr(e, '\n') - e + 1, (long)strlen(e));   /* one line */
        free(e);
    }
}

/* A sweep writes only into a new, empty or sweep folder: -o naming a project folder is refused
 * (exit 2) and nothing is added to it; the sweep's own folder is reused. */
static void test_sweep_refuses_a_foreign_folder(void **state)
{
    struct fx *f = *state;
    write_grid(f, "1.0");
    char proj[200], path[300];
    snprintf(proj, sizeof proj, "%s/proj", f->root);
    assert_int_equal(mkdir(proj, 0777), 0);
    snprintf(path, sizeof path, "%s/thesis.tex", proj);
    write_file(path, "years of work");
    char errf[160];
    snprintf(errf, sizeof errf, "%s/err.txt", f->root);
    assert_int_equal(sh(errf, "$H sweep %s -o %s -q", f->sweep, proj), 2);
    file_has(errf, "holds 'thesis.tex', which is not this sweep's", NULL);
    assert_int_equal(sh(NULL, "$H sweep %s -o %s --slurm", f->sweep, proj), 2);
    DIR *d = opendir(proj);
    int n = 0;
    for (struct dirent *de; (de = readdir(d));) n += de->d_name[0] != '.';
    closedir(d);
    assert_int_equal(n, 1);   /* thesis.tex only */
    assert_int_equal(sh(NULL, "$H sweep %s -o %s -q && $H sweep %s -o %s -q", f->sweep, f->out, f->sweep, f->out), 0);
}

/* case = NAME: every variant runs that case alone (run --case), so sweep.tsv holds its rows and no other
 * case's; a case that names nothing is refused at its line. */
static void test_case_key_runs_one_case(void **state)
{
    struct fx *f = *state;
    char text[2048];
    snprintf(text, sizeof text,
             "base = \"%s/scenes/lateral_pinch.cfg\";\nparameters = ( { key = \"hand.strength\"; values = [1.0]; } );\n"
             "case = \"alternative\";\n", g_repo);
    write_file(f->sweep, text);
    assert_int_equal(sh(NULL, "$H sweep %s -o %s --jobs 1 -q", f->sweep, f->out), 0);
    char path[300];
    snprintf(path, sizeof path, "%s/sweep.tsv", f->out);
    char *tsv = fs_read_whole_file(path, NULL);
    assert_non_null(tsv);
    int rows = 0, other = 0;
    for (char *line = strtok(tsv, "\n"); line; line = strtok(NULL, "\n")) {
        if (strncmp(line, "0000\tok\t", 8) != 0) continue;
        rows++;
        other += strstr(line, "\talternative\t") == NULL;
    }
    free(tsv);
    assert_true(rows > 0);
    assert_int_equal(other, 0);
    snprintf(text, sizeof text, "base = \"%s/scenes/lateral_pinch.cfg\";\nparameters = ( { key = \"hand.strength\"; values = [1.0]; } );\n"
             "case = \"\";\n", g_repo);
    write_file(f->sweep, text);
    char errf[160];
    snprintf(errf, sizeof errf, "%s/err.txt", f->root);
    assert_int_equal(sh(errf, "$H sweep %s -o %s/bad -q", f->sweep, f->root), 2);
    char *e = fs_read_whole_file(errf, NULL);
    assert_non_null(e);
    assert_non_null(strstr(e, ":3: case: "));
    free(e);
}

/* A case the model cannot compute is lost, not the run (src/io/lost_line.h), and a registry sweep says why
 * each figure failed. The finger scene's thumb is held aside by APL alone: at a strength of 2.5 and APL 1.0 on
 * the normal passive level it rests on its abduction stop (CMC_add -43 deg). A case whose free muscles include
 * one that crosses the thumb (EPB) keeps the thumb's stops as constraints, and EPB only abducts further: no
 * pattern is feasible and the case is lost. The index-only case does not constrain the thumb it cannot move
 * and is solved (before, the thumb's stop made it infeasible too, and the first case's failure lost the run). */
static void test_a_lost_case_keeps_the_others(void **state)
{
    struct fx *f = *state;
    char scene[160], text[2048], errf[160], path[300];
    static const char target[] = "task = \"tip_pinch_thin\"; target_deg = { MCP = 40.0; PIP = 45.0; DIP = 15.0; }; "
                                 "passive = \"normal\"; act_max = 1.0;";
    snprintf(scene, sizeof scene, "%s/lost.cfg", f->root);
    snprintf(text, sizeof text,
             "experiment = \"finger\";\ntitle = \"a lost case\";\nhand = { strength = 2.5; };\nthumb_apl_act = 1.0;\n"
             "starts = 2;\ncases = (\n  { name = \"thumb_on_stop\"; %s muscles = [\"FDS\", \"EI\", \"EDC\", \"PI1\", \"EPB\"]; },\n"
             "  { name = \"index_only\"; %s muscles = [\"FDS\", \"EI\", \"EDC\", \"PI1\"]; }\n);\n", target, target);
    write_file(scene, text);
    snprintf(errf, sizeof errf, "%s/err.txt", f->root);
    assert_int_equal(sh(errf, "$H run %s -o %s/run -q --results-only", scene, f->root), 0);
    char *e = fs_read_whole_file(errf, NULL);
    assert_non_null(e);
    assert_non_null(strstr(e, "handsim: case thumb_on_stop lost: "));
    assert_non_null(strstr(e, "feasible activation pattern"));
    free(e);
    snprintf(path, sizeof path, "%s/run/results.tsv", f->root);
    char *res = fs_read_whole_file(path, NULL);
    assert_non_null(res);
    assert_non_null(strstr(res, "finger\tindex_only\tFDS\t"));
    assert_null(strstr(res, "thumb_on_stop"));
    free(res);
    snprintf(path, sizeof path, "%s/run/table.md", f->root);
    char *md = fs_read_whole_file(path, NULL);
    assert_non_null(md);
    assert_non_null(strstr(md, "Lost (no figures): case thumb_on_stop"));
    free(md);
    /* a run whose every case is lost has nothing to say: a numerical failure (exit 3), nothing published */
    assert_int_equal(sh(errf, "$H run %s -o %s/one -q --results-only --case thumb_on_stop", scene, f->root), 3);
    snprintf(path, sizeof path, "%s/one", f->root);
    assert_int_equal(access(path, F_OK), -1);

    /* At APL 0.3 and the shipped strength the EPB case is solved; drawn stronger (specific_tension up to
     * x2.5), it is lost in some draws, and its figures' failed_why says why. */
    snprintf(text, sizeof text,
             "experiment = \"finger\";\ntitle = \"lost in some draws\";\nthumb_apl_act = 0.3;\nstarts = 2;\n"
             "cases = ( { name = \"with_epb\"; %s muscles = [\"FDS\", \"EI\", \"EDC\", \"PI1\", \"EPB\"]; } );\n", target);
    write_file(scene, text);
    snprintf(text, sizeof text, "base = \"%s\";\nmode = \"registry\";\ndraws = 8;\nrows = [\"specific_tension\"];\n", scene);
    write_file(f->sweep, text);
    assert_int_equal(sh(NULL, "HANDSIM_DATA='%s' $H sweep %s -o %s --jobs 2 -q", g_repo, f->sweep, f->out), 1);
    snprintf(path, sizeof path, "%s/bands.tsv", f->out);
    char *tsv = fs_read_whole_file(path, NULL);
    assert_non_null(tsv);
    assert_non_null(strstr(strtok(tsv, "\n"), "\tfailed\t"));
    assert_non_null(strstr(tsv, "\tnoise\tfailed_why"));
    int rows = 0;
    for (char *line = strtok(NULL, "\n"); line; line = strtok(NULL, "\n")) {
        if (strncmp(line, "finger\twith_epb\tFDS\t", 20) != 0) continue;
        rows++;
        const char *why = strrchr(line, '\t');
        assert_non_null(why);
        /* some draws lost, each for this reason, with its numbers as # */
        assert_non_null(strstr(why, " x optimization: optimization: none of # starts reached a feasible"));
        assert_true(atoi(why + 1) >= 1 && atoi(why + 1) < 8);
    }
    assert_int_equal(rows, 1);
    free(tsv);
}

int main(void)
{
    if (!getcwd(g_repo, sizeof g_repo)) return 1;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_grid_expands_to_nine_scenes, setup, teardown),
        cmocka_unit_test_setup_teardown(test_scene_paths_create_and_reach_lists, setup, teardown),
        cmocka_unit_test_setup_teardown(test_bad_paths_name_the_line, setup, teardown),
        cmocka_unit_test_setup_teardown(test_data_targets_use_a_private_copy, setup, teardown),
        cmocka_unit_test_setup_teardown(test_random_draws_are_reproducible, setup, teardown),
        cmocka_unit_test_setup_teardown(test_run_aggregates_and_resumes, setup, teardown),
        cmocka_unit_test_setup_teardown(test_failed_variant_is_reported, setup, teardown),
        cmocka_unit_test_setup_teardown(test_slurm_tasks_and_collect, setup, teardown),
        cmocka_unit_test_setup_teardown(test_slurm_scripts_refuse_injection, setup, teardown),
        cmocka_unit_test_setup_teardown(test_sighup_forwarded_to_variants, setup, teardown),
        cmocka_unit_test_setup_teardown(test_collect_validates_and_reruns, setup, teardown),
        cmocka_unit_test_setup_teardown(test_resume_by_content_not_path, setup, teardown),
        cmocka_unit_test_setup_teardown(test_collect_typo_is_an_input_error, setup, teardown),
        cmocka_unit_test_setup_teardown(test_sweep_file_errors_named, setup, teardown),
        cmocka_unit_test_setup_teardown(test_sweep_refuses_a_foreign_folder, setup, teardown),
        cmocka_unit_test_setup_teardown(test_case_key_runs_one_case, setup, teardown),
        cmocka_unit_test_setup_teardown(test_a_lost_case_keeps_the_others, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
