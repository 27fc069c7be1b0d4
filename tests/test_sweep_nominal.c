/* test_sweep_nominal.c: a registry sweep's draws continued from its nominal (src/sweep/sweep_nominal.c, sweep key
 * from_nominal; docs/uncertainty.md "Speed"), through the whole program ($HANDSIM, default ./build/handsim):
 *   continued  a sweep of tip pinch with from_nominal, whose base scene has its own optimize_start (so that the
 *              nominal is a continued search of a second, not the full one of a minute): every draw's scene holds
 *              one optimize_start, the nominal's reported pattern value for value in place of the base scene's,
 *              and reports continued = 1 with at most continue_evals x 12 holds (a gradient of 11 muscles), or
 *              loses the case saying the continued search found nothing (never feasible = 0, "none holds");
 *   resumed    the same sweep run again runs nothing (every variant's results.tsv keeps its mtime);
 *   draws_set  settings given to the draws' scenes only: optimize = false in every draw, not in the nominal; the
 *              draws' optimized case is lost with that reason, which bands.tsv's failed_why gives;
 *   full       scripts/uncertainty with UNCERTAINTY_FULL=1 runs each pinch sweep from a copy without draws_set
 *              (the same scene, every other line kept), the other sweeps from their shipped files, and refuses,
 *              beginning nothing, where a file of the copy's name is not its own;
 *   refused    from_nominal outside a registry sweep, an unknown key in it and a quantity that is no name are the
 *              sweep file's errors at their lines (exit 2). */
#define _XOPEN_SOURCE 700 /* mkdtemp */

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include "sweep_fixture.h"

static const char *const MUSCLES[] = {"FPL",  "FPB", "APB", "AdPo", "AdPt", "DI1p",
                                      "DI1t", "FDS", "FDP", "EI",   "EDC",  NULL};

/* The value of case cas's quantity qty in a results.tsv text (NAN when absent). */
static double value_of(const char *t, const char *cas, const char *qty)
{
    char key[160];
    snprintf(key, sizeof key, "\t%s\t%s\t", cas, qty);
    const char *r = strstr(t, key);
    return r ? strtod(r + strlen(key), NULL) : NAN;
}

static char *read_variant(const struct fx *f, int v, const char *file)
{
    char path[300];
    snprintf(path, sizeof path, "%s/runs/%04d/%s", f->out, v, file);
    char *t = fs_read_whole_file(path, NULL);
    if (!t) fail_msg("cannot read %s", path);
    return t;
}

/* A tip pinch scene (the shipped one's meter and hold, one fused case) whose own optimized case is continued too:
 * from the shipped scene's optimum as tests/reference/tip_pinch.tsv prints it, so that the nominal takes a second,
 * not the full search's minute. The draws must start from what the nominal found, not from this. */
static void write_pinch(const struct fx *f)
{
    char scene[300], text[4096];
    snprintf(scene, sizeof scene, "%s/tip.cfg", f->root);
    snprintf(text, sizeof text,
             "experiment = \"tip_pinch\";\ntitle = \"tip pinch, continued\";\n@include \"hand/default.cfg\"\n"
             "meter = { index_start = \"posture\"; posture_deg = { CMC_flex = 25.0; CMC_add = 8.0; MP_flex = -10.0;\n"
             "  IP_flex = -10.0; MCP_flex = 40.0; MCP_add = 0.0; PIP_flex = 30.0; DIP_flex = 10.0; }; };\n"
             "index_hold = { FDP = 1.0; EI = 1.0; DI1p = 1.0; DI1t = 1.0; };\nfusion_angles_deg = [0.0];\n"
             "continue_evals = 8;\n"
             "optimize_start = { FPL = 44.9023; FPB = 0.0; APB = 100.0; AdPo = 99.8706; AdPt = 99.9748;\n"
             "  DI1p = 99.8645; DI1t = 99.9067; FDS = 22.6708; FDP = 77.8632; EI = 0.370233; EDC = 6.24404; };\n");
    write_file(scene, text);
    snprintf(text, sizeof text,
             "base = \"tip.cfg\";\nmode = \"registry\";\ndraws = 3;\nrows = [\"hand_size\", \"specific_tension\"];\n"
             "from_nominal = { case = \"optimized\"; key = \"optimize_start\";\n"
             "  quantities = [\"FPL\", \"FPB\", \"APB\", \"AdPo\", \"AdPt\", \"DI1p\", \"DI1t\", \"FDS\", \"FDP\", "
             "\"EI\", \"EDC\"]; };\n");
    write_file(f->sweep, text);
}

static void test_draws_continue_from_the_nominal(void **state)
{
    const struct fx *f = *state;
    write_pinch(f);
    char err[300];
    snprintf(err, sizeof err, "%s/err", f->root);
    int rc = sh(err, "$H sweep '%s' -o '%s' --jobs 2 --quiet", f->sweep, f->out);
    if (rc != 0) {
        char *e = fs_read_whole_file(err, NULL);
        fail_msg("sweep exit %d: %s", rc, e ? e : "");
    }
    char *nom = read_variant(f, 0, "out/results.tsv"), *nscene = read_variant(f, 0, "scene.cfg");
    assert_true(value_of(nom, "optimized", "feasible") == 1); /* the premise: the nominal found a pattern */
    assert_non_null(strstr(nscene, "FPL = 44.9023"));         /* its own start, not replaced */
    for (int v = 1; v <= 3; v++) {
        char *sc = read_variant(f, v, "scene.cfg"), *res = read_variant(f, v, "out/results.tsv");
        const char *g = strstr(sc, "optimize_start");
        assert_non_null(g);
        assert_null(strstr(g + 1, "optimize_start")); /* the base scene's replaced, not a second group */
        for (int i = 0; MUSCLES[i]; i++) {            /* the nominal's pattern, value for value */
            char k[32];
            snprintf(k, sizeof k, " %s = ", MUSCLES[i]);
            const char *at = strstr(g, k);
            assert_non_null(at);
            const double want = value_of(nom, "optimized", MUSCLES[i]), got = strtod(at + strlen(k), NULL);
            if (!(fabs(got - want) <= 1e-9 * fmax(1, fabs(want)))) fail_msg("%s: %g, the nominal's %g", k, got, want);
        }
        /* continued, or lost with the continued search's reason (never "no pattern holds the meter") */
        const double holds = value_of(res, "optimized", "evaluations");
        print_message("draw %d: %g holds, reading %g N (nominal %g N)\n", v, holds,
                      value_of(res, "optimized", "pinch_force"), value_of(nom, "optimized", "pinch_force"));
        if (isnan(
                holds)) { /* lost: the sweep keeps a run's stderr as log.txt, written only when the run said something */
            char *log = read_variant(f, v, "log.txt");
            assert_non_null(strstr(log, "case optimized lost: optimize_start: the continued search ("));
            free(log);
        } else assert_true(value_of(res, "optimized", "continued") == 1 && holds >= 1 && holds <= 8 * 12);
        assert_true(isnan(value_of(res, "optimized", "feasible")) || value_of(res, "optimized", "feasible") == 1);
        free(sc);
        free(res);
    }
    /* resumed: nothing runs again (the draws' scenes, nominal values included, are unchanged) */
    char path[300];
    struct stat st0, st1;
    snprintf(path, sizeof path, "%s/runs/0002/out/results.tsv", f->out);
    assert_int_equal(stat(path, &st0), 0);
    assert_int_equal(sh(err, "$H sweep '%s' -o '%s' --jobs 2 --quiet", f->sweep, f->out), 0);
    assert_int_equal(stat(path, &st1), 0);
    assert_true(st0.st_mtim.tv_sec == st1.st_mtim.tv_sec && st0.st_mtim.tv_nsec == st1.st_mtim.tv_nsec);
    free(nom);
    free(nscene);
}

/* draws_set: the draws' scenes get optimize = false (their optimized case is not run, and says so), the nominal's
 * does not; bands.tsv then gives the optimized case's figures with every draw failed and that reason. */
static void test_draws_set_reaches_the_draws_only(void **state)
{
    const struct fx *f = *state;
    write_pinch(f);
    char text[1024];
    snprintf(text, sizeof text,
             "base = \"tip.cfg\";\nmode = \"registry\";\ndraws = 2;\nrows = [\"hand_size\"];\n"
             "draws_set = { optimize = false; };\n");
    write_file(f->sweep, text);
    char err[300];
    snprintf(err, sizeof err, "%s/err", f->root);
    const int rc = sh(err, "$H sweep '%s' -o '%s' --jobs 2 --quiet", f->sweep, f->out);
    if (rc != 0) fail_msg("sweep exit %d: %s", rc, fs_read_whole_file(err, NULL));
    char *nom = read_variant(f, 0, "out/results.tsv"), *nscene = read_variant(f, 0, "scene.cfg");
    assert_true(value_of(nom, "optimized", "feasible") == 1); /* the nominal ran its search */
    assert_null(strstr(nscene, "optimize = false"));
    for (int v = 1; v <= 2; v++) {
        char *sc = read_variant(f, v, "scene.cfg"), *res = read_variant(f, v, "out/results.tsv");
        char *log = read_variant(f, v, "log.txt");
        assert_non_null(strstr(sc, "optimize = false"));
        assert_true(isnan(value_of(res, "optimized", "pinch_force")));
        assert_false(isnan(value_of(res, "alternative", "pinch_force"))); /* the named cases ran */
        assert_non_null(strstr(log, "case optimized lost: optimize: false"));
        free(sc), free(res), free(log);
    }
    char path[300];
    snprintf(path, sizeof path, "%s/bands.tsv", f->out);
    char *bands = fs_read_whole_file(path, NULL);
    assert_non_null(bands);
    const char *row = strstr(bands, "\toptimized\tpinch_force\t");
    assert_non_null(row);
    const size_t L = strcspn(row, "\n");
    print_message("%.*s\n", (int)L, row);
    assert_non_null(strstr(row, "optimize: false")); /* failed_why */
    assert_true((size_t)(strstr(row, "optimize: false") - row) < L);
    free(bands), free(nom), free(nscene);
}

/* The sweep file a study's Slurm task of experiment name runs (from its sweep.sbatch; a fresh string). */
static char *task_sweep(const struct fx *f, const char *name)
{
    char path[300];
    snprintf(path, sizeof path, "%s/uncertainty/%s/sweep.sbatch", f->out, name);
    char *t = fs_read_whole_file(path, NULL);
    if (!t) fail_msg("cannot read %s", path);
    const char *a = strstr(t, " sweep '");
    assert_non_null(a);
    a += strlen(" sweep '");
    char *r = strndup(a, strcspn(a, "'"));
    free(t);
    return r;
}

/* scripts/uncertainty --slurm into OUT with the environment ENV: cd REPO, ENV, OUT */
#define STUDY_SLURM "cd '%s' && HANDSIM_BIN=\"$H\" %s bash scripts/uncertainty --slurm '%s'"

/* UNCERTAINTY_FULL=1: the key pinch's tasks run a copy of its sweep file without draws_set, whose base is the same
 * scene and which keeps every other line (so that a cluster run bands the optimized case too); finger, which has no
 * draws_set, runs its shipped file; without the variable the key pinch does too; and a file of the copy's name that
 * the script did not write is kept and refused (exit 2) before any sweep is begun. */
static void test_full_study_leaves_out_draws_set(void **state)
{
    const struct fx *f = *state;
    char err[300], path[PATH_MAX + 64], want[PATH_MAX], got[PATH_MAX];
    snprintf(err, sizeof err, "%s/err", f->root);
    int rc = sh(err, STUDY_SLURM, g_repo, "UNCERTAINTY_FULL=1", f->out);
    if (rc != 0) fail_msg("exit %d: %s", rc, fs_read_whole_file(err, NULL));
    char *k = task_sweep(f, "key_pinch"), *fi = task_sweep(f, "finger");
    snprintf(path, sizeof path, "%s/uncertainty/sweeps/key_pinch.cfg", f->out);
    assert_int_equal(access(path, F_OK), 0);
    assert_non_null(realpath(path, want));
    assert_non_null(realpath(k, got));
    assert_string_equal(got, want);
    snprintf(path, sizeof path, "%s/scenes/sweeps/uncertainty/finger.cfg", g_repo);
    assert_non_null(realpath(path, want));
    assert_non_null(realpath(fi, got));
    assert_string_equal(got, want);
    char *copy = fs_read_whole_file(k, NULL);
    snprintf(path, sizeof path, "%s/scenes/sweeps/uncertainty/key_pinch.cfg", g_repo);
    char *shipped = fs_read_whole_file(path, NULL);
    assert_non_null(copy), assert_non_null(shipped);
    assert_non_null(strstr(shipped, "\ndraws_set = { optimize = false; };\n")); /* the premise */
    assert_null(strstr(copy, "draws_set ="));
    int lines_shipped = 0, lines_copy = 0;
    for (char *l = strtok(shipped, "\n"); l; l = strtok(NULL, "\n"), lines_shipped++) {
        if (strncmp(l, "draws_set", 9) == 0) continue;
        if (strncmp(l, "base = \"", 8) == 0) { /* the same scene, reached from the copy's folder */
            const char *b = strstr(copy, "\nbase = \"");
            assert_non_null(b);
            b += strlen("\nbase = \"");
            char scene[PATH_MAX], *bs = strndup(b, strcspn(b, "\""));
            snprintf(path, sizeof path, "%s/scenes/key_pinch.cfg", g_repo);
            assert_non_null(realpath(path, want));
            assert_non_null(realpath(bs, scene));
            assert_string_equal(scene, want);
            free(bs);
        } else if (!strstr(copy, l)) fail_msg("the copy lacks the shipped line '%s'", l);
    }
    for (const char *c = copy; (c = strchr(c, '\n')); c++) lines_copy++;
    assert_int_equal(lines_copy, lines_shipped); /* one line out (draws_set), one in (who wrote it) */
    free(k), free(fi), free(copy), free(shipped);
    rm_rf(f->out);
    assert_int_equal(sh(NULL, STUDY_SLURM, g_repo, "", f->out), 0);
    k = task_sweep(f, "key_pinch");
    assert_non_null(strstr(k, "scenes/sweeps/uncertainty/key_pinch.cfg"));
    free(k);
    rm_rf(f->out);
    snprintf(path, sizeof path, "%s/uncertainty/sweeps", f->out);
    assert_int_equal(sh(NULL, "mkdir -p '%s'", path), 0);
    snprintf(path, sizeof path, "%s/uncertainty/sweeps/tip_pinch.cfg", f->out);
    write_file(path, "a user's own file\n");
    assert_int_equal(sh(err, STUDY_SLURM, g_repo, "UNCERTAINTY_FULL=1", f->out), 2);
    char *e = fs_read_whole_file(err, NULL), *kept = fs_read_whole_file(path, NULL);
    assert_non_null(e), assert_non_null(kept);
    assert_non_null(strstr(e, "tip_pinch.cfg exists and was not written by this script: not replaced"));
    assert_string_equal(kept, "a user's own file\n");
    snprintf(path, sizeof path, "%s/uncertainty/key_pinch", f->out);
    assert_int_equal(access(path, F_OK), -1); /* no sweep begun */
    free(e), free(kept);
}

static void refused(const struct fx *f, const char *text, const char *want)
{
    write_file(f->sweep, text);
    char err[300];
    snprintf(err, sizeof err, "%s/err", f->root);
    int rc = sh(err, "$H sweep '%s' -o '%s' --quiet", f->sweep, f->out);
    char *e = fs_read_whole_file(err, NULL);
    if (rc != 2 || !e || !strstr(e, want)) fail_msg("exit %d, '%s': want exit 2 and '%s'", rc, e ? e : "", want);
    free(e);
}

static void test_bad_from_nominal_refused(void **state)
{
    const struct fx *f = *state;
    char text[1024];
    snprintf(text, sizeof text,
             "base = \"%s/scenes/isometric.cfg\";\nmode = \"grid\";\n"
             "parameters = ( { key = \"hand.strength\"; values = [1.0]; } );\n"
             "from_nominal = { case = \"a\"; key = \"b\"; quantities = [\"c\"]; };\n",
             g_repo);
    refused(f, text, "s.cfg:4: from_nominal: is for a registry sweep");
    snprintf(text, sizeof text,
             "base = \"%s/scenes/isometric.cfg\";\nmode = \"registry\";\n"
             "from_nominal = { case = \"a\";\n key = \"b\";\n quantities = [\"c\"];\n colour = 1; };\n",
             g_repo);
    refused(f, text, "s.cfg:6: colour: unknown key in from_nominal");
    snprintf(text, sizeof text,
             "base = \"%s/scenes/isometric.cfg\";\nmode = \"registry\";\n"
             "from_nominal = { case = \"a\";\n key = \"b\";\n quantities = [\"c d\"]; };\n",
             g_repo);
    refused(f, text, "s.cfg:5: from_nominal.quantities");
    snprintf(text, sizeof text,
             "base = \"%s/scenes/isometric.cfg\";\nmode = \"registry\";\n"
             "draws_set = {\n optimize = [1.0]; };\n",
             g_repo);
    refused(f, text, "s.cfg:4: optimize: draws_set: expected a number");
}

static int setup_repo(void **state)
{
    if (!getcwd(g_repo, sizeof g_repo)) return -1;
    return setup(state);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_draws_continue_from_the_nominal, setup_repo, teardown),
        cmocka_unit_test_setup_teardown(test_draws_set_reaches_the_draws_only, setup_repo, teardown),
        cmocka_unit_test_setup_teardown(test_full_study_leaves_out_draws_set, setup_repo, teardown),
        cmocka_unit_test_setup_teardown(test_bad_from_nominal_refused, setup_repo, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
