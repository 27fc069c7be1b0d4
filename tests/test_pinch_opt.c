/* test_pinch_opt.c: the continued search of the pinch meter's optimized case (src/study/exp_pinch_opt.c,
 * pinch_continue; scene keys optimize_start and continue_evals; docs/uncertainty.md "Speed"), through the whole
 * program (./build/handsim, $HANDSIM):
 *   returns    on the shipped key and tip pinch scenes, started from the full search's optimum as
 *              tests/reference/<scene>.tsv prints it (six significant digits: a start a little off the optimum),
 *              the bounded search reports continued = 1 and a reading within 1 % of the full search's
 *              (the reference's pinch_force), with at most continue_evals x 12 holds;
 *   ignored    a start away from the optimum moves the answer: the same run from the optimum with every muscle
 *              moved 10 points toward the middle of its range ends elsewhere (another reading, or the case lost
 *              saying the continued search found nothing), so the first check is not one that any start passes;
 *   keys       optimize_start naming a muscle outside optimize_muscles, or a level outside 0..100, and
 *              continue_evals outside 0..1000 are refused with the scene's file:line and key (exit 2). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "handsim_run.h"
#include <math.h>
#include <stdio.h>

static const char *const MUSCLES[] = {"FPL",  "FPB", "APB", "AdPo", "AdPt", "DI1p",
                                      "DI1t", "FDS", "FDP", "EI",   "EDC",  NULL};

static char tmpdir[256];

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *t = malloc((size_t)n + 1);
    if (t && fread(t, 1, (size_t)n, f) != (size_t)n) n = 0;
    if (t) t[n] = '\0';
    fclose(f);
    return t;
}

/* case cas's quantity qty in a results table's text, NAN when absent */
static double value_of(const char *t, const char *cas, const char *qty)
{
    char key[160];
    snprintf(key, sizeof key, "\t%s\t%s\t", cas, qty);
    const char *r = t ? strstr(t, key) : NULL;
    return r ? strtod(r + strlen(key), NULL) : NAN;
}

/* The shipped scene with optimize_start = the reference's optimized pattern, each level moved `shift` points toward
 * the middle of 0..100, run for its optimized case alone: its results' text (NULL: no results) and its stderr. */
static char *run_continued(const char *scene, const char *ref, double shift, char *log, size_t nlog)
{
    char path[400], text[8192], *base = slurp(scene), *r = slurp(ref);
    assert_non_null(base);
    assert_non_null(r);
    int n = snprintf(text, sizeof text, "%s\ncontinue_evals = 16;\noptimize_start = {", base);
    for (int i = 0; MUSCLES[i]; i++) {
        double a = value_of(r, "optimized", MUSCLES[i]);
        assert_false(isnan(a));
        a += a < 50 ? shift : -shift;
        n += snprintf(text + n, sizeof text - (size_t)n, " %s = %.6g;", MUSCLES[i], a);
    }
    snprintf(text + n, sizeof text - (size_t)n, " };\n");
    free(base);
    free(r);
    snprintf(path, sizeof path, "%s/s.cfg", tmpdir);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
    char out[300], errp[300];
    snprintf(out, sizeof out, "%s/out", tmpdir);
    snprintf(errp, sizeof errp, "%s/err", tmpdir);
    remove_tree(out);
    const char *args[] = {"run", path, "-o", out, "--case", "optimized", "--quiet", "--results-only", NULL};
    const int st = handsim_run(args, errp, 300);
    char *e = slurp(errp);
    snprintf(log, nlog, "%s", e ? e : "");
    free(e);
    snprintf(path, sizeof path, "%s/results.tsv", out);
    assert_true(st == 0 || st == 3); /* 3: the one case run was lost */
    return st == 0 ? slurp(path) : NULL;
}

static void check_returns(const char *scene, const char *ref)
{
    char log[2048];
    char *r = slurp(ref), *res = run_continued(scene, ref, 0, log, sizeof log);
    const double full = value_of(r, "optimized", "pinch_force");
    if (!res) fail_msg("%s: no results: %s", scene, log);
    const double got = value_of(res, "optimized", "pinch_force"), holds = value_of(res, "optimized", "evaluations");
    print_message("%s: continued %.4f N in %g holds, full search %.4f N\n", scene, got, holds, full);
    assert_true(value_of(res, "optimized", "continued") == 1);
    assert_true(holds >= 1 && holds <= 16 * 12);
    if (!(fabs(got - full) <= 0.01 * full)) fail_msg("%s: %.4f N, the full search's %.4f N", scene, got, full);
    /* ignored: moved 10 points off the optimum, the same search does not come back to it */
    char *far = run_continued(scene, ref, 10, log, sizeof log);
    const double moved = value_of(far, "optimized", "pinch_force");
    print_message("%s: from 10 points off: %s\n", scene, far ? "" : log);
    if (far) print_message("  %.4f N\n", moved);
    else assert_non_null(strstr(log, "case optimized lost: optimize_start: the continued search ("));
    assert_true(!far || fabs(moved - full) > 0.01 * full);
    free(far);
    free(res);
    free(r);
}

static void test_continued_search_returns_to_the_optimum(void **state)
{
    (void)state;
    check_returns("scenes/key_pinch.cfg", "tests/reference/key_pinch.tsv");
    check_returns("scenes/tip_pinch.cfg", "tests/reference/tip_pinch.tsv");
}

/* A scene with the given body after the experiment line: `handsim check` exits 2 and names line and key. */
static void refused(const char *body, int line, const char *key)
{
    char path[300], errp[300], msg[2048], want[128], args[400];
    snprintf(path, sizeof path, "%s/k.cfg", tmpdir);
    snprintf(errp, sizeof errp, "%s/err", tmpdir);
    char text[2048];
    snprintf(text, sizeof text, "experiment = \"key_pinch\";\n%s", body);
    write_text_or_fail(path, text);
    snprintf(args, sizeof args, "check %s", path);
    int st = handsim_shell(args, errp, msg, sizeof msg);
    snprintf(want, sizeof want, "k.cfg:%d: %s", line, key);
    if (st != 2 || !strstr(msg, want)) fail_msg("exit %d, message '%s': want exit 2 and '%s'", st, msg, want);
}

static void test_continue_keys_refused(void **state)
{
    (void)state;
    refused("optimize_muscles = [\"FPL\", \"APB\"];\noptimize_start = {\n FPL = 10.0;\n EDC = 5.0;\n};\n", 5,
            "optimize_start.EDC");
    refused("optimize_start = {\n FPL = 120.0;\n};\n", 3, "optimize_start.FPL");
    refused("continue_evals = -1;\n", 2, "continue_evals");
}

static int setup(void **state)
{
    (void)state;
    return make_tmp(tmpdir, sizeof tmpdir, "pinchopt") ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    remove_tree(tmpdir);
    return 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_continued_search_returns_to_the_optimum),
        cmocka_unit_test(test_continue_keys_refused),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
