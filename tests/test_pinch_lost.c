/* test_pinch_lost.c: a named pinch case whose hold the numerics stop (a pad pushed beyond the depth its law was
 * fitted to: lost.h) loses that case only, with its reason, and the run goes on (src/study/exp_pinch.c).
 *   one lost   the shipped key pinch scene (its optimized case not searched: optimize = false) at a 5 ms step,
 *              where the stiff start of one named hold drives the thumb's distal pad through the meter in its
 *              first step: the run exits 0, stderr names each lost case ("handsim: case NAME lost: REASON"),
 *              a lost case has no row in results.tsv, every other named case reports its pinch_force, and the
 *              table's note names the lost case with its reason. Before, one case's stop ended the run (exit 3)
 *              and a sweep lost every case of that draw. The check is not empty: at least one named case is
 *              lost and at least one reports (else the step no longer makes the case this test is about).
 *   all lost   a run of the one case the 5 ms step loses (--case fused_FPL_20): every case it ran is lost, so
 *              the run ends with that case's error (exit 3) and publishes nothing, as every experiment's does
 *              (experiment.c: a run with nothing to report is a failure).
 * Runs ./build/handsim ($HANDSIM). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "handsim_run.h"
#include <stdio.h>
#include <string.h>
#include <unistd.h>

static const char *const NAMED[] = {"fused_AdP_0", "fused_AdP_20", "fused_FPL_0", "fused_FPL_20", "alternative"};
#define NNAMED 5

/* A scene of the shipped key pinch with its optimized case left out, in dir/s.cfg. */
static void write_scene(const char *dir, char *path, size_t n)
{
    char cwd[400], text[1024];
    assert_non_null(getcwd(cwd, sizeof cwd));
    snprintf(path, n, "%s/s.cfg", dir);
    snprintf(text, sizeof text, "@include \"%s/scenes/key_pinch.cfg\"\noptimize = false;\n", cwd);
    write_text_or_fail(path, text);
}

/* Does results.tsv hold a row of case cs with quantity qu? */
static int has_row(const char *tsv, const char *cs, const char *qu)
{
    char want[160];
    snprintf(want, sizeof want, "\t%s\t%s\t", cs, qu);
    return strstr(tsv, want) != NULL;
}

static void test_one_case_lost_the_others_reported(void **state)
{
    (void)state;
    char dir[256], scene[320], errp[300], out[300], res[320], table[320];
    assert_non_null(make_tmp(dir, sizeof dir, "pinchlost"));
    write_scene(dir, scene, sizeof scene);
    snprintf(errp, sizeof errp, "%s/err", dir);
    snprintf(out, sizeof out, "%s/out", dir);
    snprintf(res, sizeof res, "%s/results.tsv", out);
    snprintf(table, sizeof table, "%s/table.md", out);
    const char *args[] = {"run", scene, "-o", out, "--dt", "0.005", "--quiet", NULL};
    const int st = handsim_run(args, errp, 300);
    size_t n;
    char *msg = read_all(errp, &n);
    if (st != 0) fail_msg("exit %d: %s", st, msg ? msg : "");
    char *tsv = read_all(res, &n), *md = read_all(table, &n);
    assert_non_null(tsv), assert_non_null(md);
    int lost = 0, reported = 0;
    for (int k = 0; k < NNAMED; k++) {
        char line[128], note[128];
        snprintf(line, sizeof line, "handsim: case %s lost: ", NAMED[k]);
        snprintf(note, sizeof note, "Lost (no figures): case %s: ", NAMED[k]);
        const char *at = strstr(msg, line);
        if (at) {
            print_message("%.200s\n", at);
            lost++;
            /* the reason is the step's: a pad beyond its fitted depth, said where and when */
            const char *eol = strchr(at, '\n');
            const char *why = strstr(at, "deep into the object");
            assert_true(why && (!eol || why < eol));
            if (has_row(tsv, NAMED[k], "pinch_force")) fail_msg("lost case %s has figures", NAMED[k]);
            if (!strstr(md, note)) fail_msg("the table's note does not name the lost case %s", NAMED[k]);
        } else {
            reported++;
            if (!has_row(tsv, NAMED[k], "pinch_force")) fail_msg("case %s neither lost nor reported", NAMED[k]);
        }
    }
    print_message("5 ms step: %d named cases lost, %d reported\n", lost, reported);
    assert_true(lost >= 1 && reported >= 1);
    free(tsv), free(md), free(msg);
    remove_tree(dir);
}

static void test_every_case_lost_fails_the_run(void **state)
{
    (void)state;
    char dir[256], scene[320], errp[300], out[300];
    assert_non_null(make_tmp(dir, sizeof dir, "pinchlost1"));
    write_scene(dir, scene, sizeof scene);
    snprintf(errp, sizeof errp, "%s/err", dir);
    snprintf(out, sizeof out, "%s/out", dir);
    const char *args[] = {"run", scene, "-o", out, "--dt", "0.005", "--case", "fused_FPL_20", "--quiet", NULL};
    const int st = handsim_run(args, errp, 300);
    size_t n;
    char *msg = read_all(errp, &n);
    const int lost = msg && strstr(msg, "handsim: case fused_FPL_20 lost: ") != NULL;
    if (st != 3 || !lost) fail_msg("exit %d, case lost %d: %s", st, lost, msg ? msg : "");
    assert_int_equal(access(out, F_OK), -1); /* nothing half-written */
    free(msg);
    remove_tree(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_one_case_lost_the_others_reported),
        cmocka_unit_test(test_every_case_lost_fails_the_run),
    };
    return cmocka_run_group_tests_name("pinch_lost", tests, NULL, NULL);
}
