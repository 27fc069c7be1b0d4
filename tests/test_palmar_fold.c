/* test_palmar_fold.c: a palmar case whose bisection step has no balance on the branch of the solve it continues
 * from is reached by loading FDS from the opened hand (exp_palmar_solve.c, by_loading), not lost.
 * make uncertainty's palmar_fixed draw 133 (of 256: the registry rows that apply to palmar_fixed) is such a
 * hand: with the 4 cm, 0.3 kg cylinder and FDS's bound at 100 %, the recruitment's first solve (FDS 100 %)
 * balances with the index pressing its tip alone, DIP at its extension stop; the bisection's next level,
 * FDS 50 %, has no balance on that branch (relaxing FDS drives PIP into its flexion stop, 0.018 N m left at the
 * MCP). Without the loading the case is lost ("static solve did not converge at FDS 50.0% FDP 0.0%").
 * The test runs that draw alone (the sweep's --task 133 --chunk 1) once with the case whose bound is 100 % and
 * once with the same cylinder bounded at 40 %, whose bisection never asks for 50 %, and checks:
 *   - the 100 % case is reported, converged;
 *   - both give the same least FDS (within the bisection's tolerance and the solves': 0.05 % points) and no FDP:
 *     the least level that holds the cylinder is the hand's, not the bound's, when it lies below both. */
#define _XOPEN_SOURCE 700 /* realpath */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include "handsim_run.h"
#include <limits.h>
#include <math.h>

static char tmpdir[512];

/* The value of (case, quantity) in a results.tsv, or NAN. */
static double value_of(const char *text, const char *cas, const char *q)
{
    char key[128];
    snprintf(key, sizeof key, "\t%s\t%s\t", cas, q);
    const char *p = text ? strstr(text, key) : NULL;
    return p ? strtod(p + strlen(key), NULL) : NAN;
}

/* palmar_fixed's registry draw 133 of 256 with only case cas: its results.tsv (NULL: none; the log said why) */
static char *draw_133(const char *cas)
{
    char base[PATH_MAX], sweep[700], out[700], errp[700], path[800], text[PATH_MAX + 200];
    assert_non_null(realpath("scenes/palmar_fixed.cfg", base));
    snprintf(sweep, sizeof sweep, "%s/%s.cfg", tmpdir, cas);
    snprintf(out, sizeof out, "%s/%s", tmpdir, cas);
    snprintf(errp, sizeof errp, "%s/%s.err", tmpdir, cas);
    snprintf(text, sizeof text, "base = \"%s\";\nmode = \"registry\";\ndraws = 256;\ncase = \"%s\";\n", base, cas);
    write_text_or_fail(sweep, text);
    const char *args[] = {"sweep", sweep, "-o", out, "--task", "133", "--chunk", "1", "--quiet", NULL};
    int rc = handsim_run(args, errp, 120);
    assert_true(rc == 0 || rc == 1); /* 1: the variant failed; its log says why, below */
    snprintf(path, sizeof path, "%s/runs/0133/out/results.tsv", out);
    char *res = read_all(path, NULL);
    if (!res) {
        snprintf(path, sizeof path, "%s/runs/0133/error.txt", out); /* a variant that failed says why there */
        char *log = read_all(path, NULL);
        fprintf(stderr, "%s, draw 133, gave no results: %s\n", cas, log ? log : "(no log)");
        free(log);
    }
    return res;
}

static void test_a_level_past_the_tip_branch_is_loaded_not_lost(void **state)
{
    (void)state;
    char *full = draw_133("d4_m0.3_lim100"), *lim40 = draw_133("d4_m0.3_lim40");
    assert_non_null(full);
    assert_non_null(lim40);
    const double fds100 = value_of(full, "d4_m0.3_lim100", "FDS"), fds40 = value_of(lim40, "d4_m0.3_lim40", "FDS");
    fprintf(stderr, "draw 133, 4 cm 0.3 kg: FDS %.4f %% (bound 100 %%), %.4f %% (bound 40 %%)\n", fds100, fds40);
    assert_true(value_of(full, "d4_m0.3_lim100", "converged") == 1);
    assert_true(value_of(full, "d4_m0.3_lim100", "FDP") == 0 && value_of(lim40, "d4_m0.3_lim40", "FDP") == 0);
    assert_true(fds40 > 0 && fds40 < 40); /* the premise: the level lies below both bounds */
    assert_true(fabs(fds100 - fds40) < 0.05);
    free(full);
    free(lim40);
}

static int setup(void **state)
{
    (void)state;
    return make_tmp(tmpdir, sizeof tmpdir, "pfold") ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    remove_tree(tmpdir);
    return 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_a_level_past_the_tip_branch_is_loaded_not_lost)};
    return cmocka_run_group_tests(tests, setup, teardown);
}
