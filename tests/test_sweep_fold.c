/* test_sweep_fold.c: a sensitivity step past a fold of the static posture is reached by letting the hand
 * settle (opt_sensitivity.c, by_settling), not lost. make uncertainty's sensitivity draw 19 (Sobol point 19 of
 * the registry rows that apply to sensitivity) is such a hand: DI1t's MCP ab/adduction arm reverses sign near
 * 80 deg of MCP flexion, the branch of static postures the 10 % steps follow ends between 60 and 70 %, and the
 * finger snaps to the other side. Without the settle, DI1t is lost in that draw ("the static posture did not
 * converge at 70 % activation ... even by continuation"). The test runs the registry sweep of sensitivity's
 * case DI1t up to that draw and checks, for variant 0019:
 *   - DI1t is reported, and MCP_add jumps by more than 20 deg from 60 to 70 % (the premise: if a registry
 *     change moves draw 19 off the fold, this says so; pick the draw that folds then);
 *   - its 70 % posture is the one a dynamic run reaches: the same hand (the variant's data tables) in the
 *     simulate experiment, DI1t ramped from 0 to 70 % in 3 s from the straight posture and held for 57 s more,
 *     ends within 0.5 deg of it at the MCP (a different path to the same rest: the static solve polishes the
 *     settled posture, the simulate run does not). */
#define _XOPEN_SOURCE 700 /* realpath, setenv */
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

/* The last row's value of a trajectory.csv column. */
static double last_of(const char *csv, const char *column)
{
    const char *nl = strchr(csv, '\n');
    int col = -1, k = 0;
    for (const char *p = csv; p && p < nl; k++) {
        const char *e = strpbrk(p, ",\n");
        if ((size_t)(e - p) == strlen(column) && strncmp(p, column, strlen(column)) == 0) col = k;
        p = *e == ',' ? e + 1 : NULL;
    }
    const char *last = csv + strlen(csv) - 1;
    while (last > csv && last[-1] != '\n') last--;
    for (int i = 0; i < col && last; i++) last = strchr(last, ',') ? strchr(last, ',') + 1 : NULL;
    return col >= 0 && last ? strtod(last, NULL) : NAN;
}

static void test_a_fold_is_settled_not_lost(void **state)
{
    (void)state;
    char base[PATH_MAX], sweep[700], out[700], errp[700], path[800];
    assert_non_null(realpath("scenes/sensitivity.cfg", base));
    snprintf(sweep, sizeof sweep, "%s/fold.cfg", tmpdir);
    snprintf(out, sizeof out, "%s/fold", tmpdir);
    snprintf(errp, sizeof errp, "%s/sweep.err", tmpdir);
    char text[PATH_MAX + 200];
    snprintf(text, sizeof text, "base = \"%s\";\nmode = \"registry\";\ndraws = 19;\ncase = \"DI1t\";\n", base);
    write_text_or_fail(sweep, text);
    const char *args[] = {"sweep", sweep, "-o", out, "--jobs", "2", "--quiet", NULL};
    int rc = handsim_run(args, errp, 300);
    assert_true(rc == 0 || rc == 1); /* 1: a draw failed elsewhere; variant 0019 is checked below */
    snprintf(path, sizeof path, "%s/runs/0019/out/results.tsv", out);
    char *res = read_all(path, NULL);
    if (!res) {
        snprintf(path, sizeof path, "%s/runs/0019/log.txt", out);
        char *log = read_all(path, NULL);
        fprintf(stderr, "variant 0019 gave no results: %s\n", log ? log : "(no log)");
        free(log);
    }
    assert_non_null(res);
    const double add60 = value_of(res, "DI1t", "MCP_add@60"), add70 = value_of(res, "DI1t", "MCP_add@70");
    const double flex70 = value_of(res, "DI1t", "MCP_flex@70");
    fprintf(stderr, "DI1t MCP_add 60 %% %.2f, 70 %% %.2f deg; MCP_flex 70 %% %.2f deg\n", add60, add70, flex70);
    assert_true(isfinite(add70) && isfinite(flex70)); /* reported, not lost */
    assert_true(add70 - add60 > 20);                  /* the premise: draw 19 folds there */

    /* the same hand, dynamically: DI1t ramped to 70 % and held until at rest */
    snprintf(sweep, sizeof sweep, "%s/settle.cfg", tmpdir);
    write_text_or_fail(sweep, "experiment = \"simulate\";\ntitle = \"DI1t at 70 %, dynamically\";\n"
                              "@include \"hand/default.cfg\"\nduration_s = 60.0;\ntime_step_ms = 1.0;\n"
                              "activations = ( { muscle = \"DI1t\"; t_s = [0.0, 3.0]; value = [0.0, 0.7]; } );\n"
                              "outputs = { trajectory = true; };\n");
    snprintf(path, sizeof path, "%s/runs/0019/data", out);
    setenv("HANDSIM_DATA", path, 1);
    snprintf(out, sizeof out, "%s/settle", tmpdir);
    const char *sim_args[] = {"run", sweep, "-o", out, "-q", NULL};
    rc = handsim_run(sim_args, errp, 120);
    unsetenv("HANDSIM_DATA");
    assert_int_equal(rc, 0);
    snprintf(path, sizeof path, "%s/trajectory.csv", out);
    char *csv = read_all(path, NULL);
    assert_non_null(csv);
    const double dyn_flex = last_of(csv, "MCP_flex_deg"), dyn_add = last_of(csv, "MCP_add_deg");
    fprintf(stderr, "dynamic rest: MCP_flex %.2f, MCP_add %.2f deg\n", dyn_flex, dyn_add);
    assert_true(fabs(dyn_flex - flex70) < 0.5);
    assert_true(fabs(dyn_add - add70) < 0.5);
    free(csv);
    free(res);
}

static int setup(void **state)
{
    (void)state;
    return make_tmp(tmpdir, sizeof tmpdir, "fold") ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    remove_tree(tmpdir);
    return 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_a_fold_is_settled_not_lost)};
    return cmocka_run_group_tests(tests, setup, teardown);
}
