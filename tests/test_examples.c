/* test_examples.c: the shipped examples a newcomer runs first succeed (the README's sweep, the example
 * plan, the palmar grasp and the whole of make demo / make reproduce), and a cylinder that truly cannot start where
 * a scene puts it is described as such, at its line, not as a numerical failure. Each runs the built
 * binary as a child ($HANDSIM, default ./build/handsim). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include "handsim_run.h"
#include <math.h>
#include <sys/stat.h>

static char tmp[256];

static int setup(void **state)
{
    (void)state;
    return make_tmp(tmp, sizeof tmp, "examples") ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    remove_tree(tmp);
    return 0;
}

static char *slurp(const char *dir, const char *name)
{
    char p[600];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    char *t = read_all(p, NULL);
    if (!t) print_error("cannot read %s\n", p);
    assert_non_null(t);
    return t;
}

/* Every row of results.tsv with this quantity has this value. Returns the number of such rows. */
static int every_row(const char *results, const char *quantity, const char *value)
{
    int n = 0;
    char want[128];
    snprintf(want, sizeof want, "\t%s\t", quantity);
    for (const char *l = results; l && *l; l = strchr(l, '\n') ? strchr(l, '\n') + 1 : NULL) {
        const char *q = strstr(l, want), *e = strchr(l, '\n');
        if (!q || (e && q > e)) continue;
        const char *v = q + strlen(want);
        if (strncmp(v, value, strlen(value)) != 0) {
            print_error("row with %s is not %s: %.*s\n", quantity, value, (int)(e ? e - l : 80), l);
            fail();
        }
        n++;
    }
    return n;
}

/* make demo / make reproduce: palmar_dynamic exits 0, every case's static solves converge, and stderr
 * carries no "did not converge" note (case 6 did before the static pad law's onset ramp). */
static void test_palmar_dynamic_converges_every_case(void **state)
{
    (void)state;
    char out[400], err[400];
    snprintf(out, sizeof out, "%s/pd", tmp);
    snprintf(err, sizeof err, "%s/pd.err", tmp);
    const char *args[] = {"run", "scenes/palmar_dynamic.cfg", "-o", out, NULL};
    assert_int_equal(handsim_run(args, err, 300), 0);
    char *e = read_all(err, NULL), *r = slurp(out, "results.tsv");
    assert_non_null(e);
    assert_null(strstr(e, "did not converge"));
    assert_int_equal(every_row(r, "converged", "1"), 8);
    /* the protocol: palmar_dynamic's FDS and FDP are palmar_fixed's for the same cylinder, placed fixed
     * against the thumb's proximal phalanx and the web space (case 1: 4 cm, 0.3 kg, bound 100 %) */
    char fo[400], fe[400];
    snprintf(fo, sizeof fo, "%s/pf", tmp);
    snprintf(fe, sizeof fe, "%s/pf.err", tmp);
    const char *fargs[] = {"run", "scenes/palmar_fixed.cfg", "--case", "d4_m0.3_lim100", "-o", fo, NULL};
    assert_int_equal(handsim_run(fargs, fe, 300), 0);
    char *f = slurp(fo, "results.tsv");
    const char *a = strstr(r, "palmar_dynamic\t1\tFDS\t"), *b = strstr(f, "palmar_fixed\td4_m0.3_lim100\tFDS\t");
    assert_non_null(a);
    assert_non_null(b);
    assert_float_equal(strtod(a + strlen("palmar_dynamic\t1\tFDS\t"), NULL),
                       strtod(b + strlen("palmar_fixed\td4_m0.3_lim100\tFDS\t"), NULL), 1e-6);
    free(f);
    free(e);
    free(r);
}

/* The smallest thumb_clearance of a palmar_dynamic run's results (cm). */
static double least_clearance(const char *results)
{
    double least = INFINITY;
    for (const char *p = results; (p = strstr(p, "\tthumb_clearance\t")); p++)
        least = fmin(least, strtod(p + strlen("\tthumb_clearance\t"), NULL));
    return least;
}

/* The thumb-opening criterion (scenes/palmar_dynamic.cfg): at the scenes' level 0.79 every cylinder
 * starts at least 0.5 cm clear of the opened thumb, and at 0.78 one does not (the lowest level in steps
 * of 0.01). */
static void test_opening_levels_are_the_criterions(void **state)
{
    (void)state;
    char scene[400], out[400], err[400];
    snprintf(out, sizeof out, "%s/pd79", tmp);
    snprintf(err, sizeof err, "%s/pd79.err", tmp);
    const char *args[] = {"run", "scenes/palmar_dynamic.cfg", "-o", out, NULL};
    assert_int_equal(handsim_run(args, err, 300), 0);
    char *r = slurp(out, "results.tsv");
    double at79 = least_clearance(r);
    free(r);
    snprintf(scene, sizeof scene, "%s/pd78.cfg", tmp);
    char *text = read_all("scenes/palmar_dynamic.cfg", NULL);
    assert_non_null(text);
    char *a = strstr(text, "thumb_epb_act = 0.79;"), *b = strstr(text, "thumb_apb_act = 0.79;");
    assert_non_null(a);
    assert_non_null(b);
    memcpy(a, "thumb_epb_act = 0.78;", 21);
    memcpy(b, "thumb_apb_act = 0.78;", 21);
    write_text_or_fail(scene, text);
    free(text);
    snprintf(out, sizeof out, "%s/pd78", tmp);
    const char *args78[] = {"run", scene, "-o", out, NULL};
    assert_int_equal(handsim_run(args78, err, 300), 0);
    r = slurp(out, "results.tsv");
    double at78 = least_clearance(r);
    free(r);
    print_message("least thumb clearance: %.3f cm at 0.79, %.3f cm at 0.78\n", at79, at78);
    assert_true(at79 >= 0.5);
    assert_true(at78 < 0.5);
}

/* The README's sweep: 16 variants, none failed (variant 0000 did not converge before). */
static void test_palmar_grasp_sweep_has_no_failed_variant(void **state)
{
    (void)state;
    char out[400], err[400];
    snprintf(out, sizeof out, "%s/sw", tmp);
    snprintf(err, sizeof err, "%s/sw.err", tmp);
    const char *args[] = {"sweep", "scenes/sweeps/palmar_grasp_object.cfg", "-o", out, "--jobs", "2", NULL};
    int rc = handsim_run(args, err, 600);
    char *e = read_all(err, NULL);
    if (rc != 0) print_error("%s\n", e ? e : "");
    assert_int_equal(rc, 0);
    assert_non_null(strstr(e, "(16 variants: 0 failed, 0 not run)"));
    free(e);
}

/* make plan-example: exit 0, and every run of its 65 paired registry draws either succeeds or ends as an
 * outcome of the grasp it ran. No draw is refused as input: the passive rest rows keep the levels ordered over
 * their whole drawn box (scenes/estimates/model.tsv; tests/test_estimates.c), where before 28 runs were refused
 * ("levels not ordered at IP_flex") and the plan exited 1. A cylinder that starts where the drawn hand, opened,
 * cannot make room for it ("the object cannot be reached") is a grasp that holds nothing there: PLAN.md counts
 * it as not held. A run that stops numerically (exit 3: in the meter tasks, a pad that starts or goes beyond its
 * data) is a lost draw of its unit: every other failure line on stderr must be one of those, and PLAN.md's bottom
 * line must count as many ("In N of the task's R runs the model stopped numerically", summed over its tasks). No
 * run may fail otherwise. And the two meter tasks rank: each has a pair whose difference is clear. */
static void test_plan_example_every_run_succeeds_or_is_a_grasp_outcome(void **state)
{
    (void)state;
    char out[400], err[400];
    snprintf(out, sizeof out, "%s/plan", tmp);
    snprintf(err, sizeof err, "%s/plan.err", tmp);
    const char *args[] = {
        "plan", "scenes/plans/tetraplegic_high.cfg", "scenes/plans/plan_tetraplegic_high.cfg", "-o", out, "--quiet",
        NULL};
    int rc = handsim_run(args, err, 2400);
    char *e = read_all(err, NULL);
    assert_non_null(e);
    if (rc != 0) print_error("%s\n", e);
    assert_int_equal(rc, 0);
    int nunreach = 0, nstop = 0;
    for (char *line = strtok(e, "\n"); line; line = strtok(NULL, "\n")) {
        if (!strstr(line, " failed: ")) continue;
        if (strstr(line, "the object cannot be reached")) nunreach++;
        else nstop++;
    }
    free(e);
    char *plan = slurp(out, "PLAN.md");
    assert_null(strstr(plan, "runs failed"));
    /* PLAN.md's "Lost draws": | task | intervention | N of R runs | reasons |, a unit that repeats another's (its
     * same_as.txt) counting the runs it reads, which stopped once */
    int nlost = 0;
    for (const char *at = strstr(plan, "\n## Lost draws"); at && (at = strstr(at + 1, "\n| ")) != NULL;) {
        char task[64], iv[64], path[600];
        int n = 0;
        if (sscanf(at, "\n| %63s | %63s | %d of", task, iv, &n) != 3) continue;
        snprintf(path, sizeof path, "%s/units/%s/%s/same_as.txt", out, task, iv);
        if (access(path, F_OK) != 0) nlost += n;
    }
    if (nlost != nstop) fail_msg("%d runs failed on stderr as no grasp outcome, PLAN.md counts %d lost", nstop, nlost);
    if (nunreach > 0) assert_non_null(strstr(plan, "counted as not held"));
    else assert_null(strstr(plan, "counted as not held"));
    free(plan);
    /* the pinch tasks on the meter rank the interventions (issue 33): in each, some pair differs clearly, which with
     * every reading 0 N (the full command's holds on this hand) none did */
    char *cmp = slurp(out, "comparisons.tsv");
    static const char *const meter[2] = {"key_pinch_meter", "tip_pinch_meter"};
    for (int t = 0; t < 2; t++) {
        int clear = 0;
        for (const char *at = cmp; (at = strstr(at, meter[t])) != NULL; at++) {
            const char *eol = strchr(at, '\n');
            const char *v = strstr(at, "\ta_better\n"), *w = strstr(at, "\tb_better\n");
            clear += (at == cmp || at[-1] == '\n') && ((v && (!eol || v < eol)) || (w && (!eol || w < eol)));
        }
        if (!clear) fail_msg("%s: no pair of interventions differs clearly (comparisons.tsv)", meter[t]);
    }
    free(cmp);
}

/* make reproduce (scripts/reproduce, what make demo runs too, without frames): exit 0, and no static
 * solve that did not converge named on its output (palmar_dynamic case 6 was, before the static pad law's
 * onset ramp). It runs the build's binaries (./build/handsim, handsim-core). */
static void test_reproduce_succeeds(void **state)
{
    (void)state;
    char cmd[1200], log[400];
    snprintf(log, sizeof log, "%s/reproduce.log", tmp);
    snprintf(cmd, sizeof cmd, "bash scripts/reproduce '%s/out' > '%s' 2>&1", tmp, log);
    int rc = system(cmd);
    char *t = read_all(log, NULL);
    assert_non_null(t);
    if (rc != 0) print_error("%s\n", t);
    assert_int_equal(rc, 0);
    assert_null(strstr(t, "did not converge"));
    assert_null(strstr(t, "not a PNG"));
    free(t);
}

/* A cylinder that starts where the thumb, opened by EPB and APB at full activation, is: the only balance
 * with it there presses the web space with 562 N, beyond the pads' data (100 N). The run says so (exit 2, the case's x_cm line, "cannot be reached", what
 * holds the hand) instead of a residual of 1e12 N m. */
static void test_unreachable_object_is_an_input_error(void **state)
{
    (void)state;
    char scene[400], out[400], err[400];
    snprintf(scene, sizeof scene, "%s/unreachable.cfg", tmp);
    snprintf(out, sizeof out, "%s/unreach", tmp);
    snprintf(err, sizeof err, "%s/unreach.err", tmp);
    write_text_or_fail(scene, "experiment = \"palmar_dynamic\";\n"
                              "@include \"hand/default.cfg\"\n"
                              "duration_s = 0.1;\n"
                              "thumb_epb_act = 1.0;\n"
                              "thumb_apb_act = 1.0;\n"
                              "object = { kind = \"free_cylinder\"; length_cm = 12.0; z_cm = 2.0; };\n"
                              "cases = (\n"
                              "  { name = \"in_thumb\"; ei_act = 0.18;\n"
                              "    object = { diameter_cm = 5.0; mass_kg = 0.9;\n"
                              "               x_cm = 6.0; y_cm = 4.0; }; }\n"
                              ");\n");
    const char *args[] = {"run", scene, "-o", out, NULL};
    assert_int_equal(handsim_run(args, err, 300), 2);
    char *e = read_all(err, NULL);
    assert_non_null(e);
    char where[500];
    snprintf(where, sizeof where, "%s:10: object.x_cm: case in_thumb: the object cannot be reached", scene);
    if (!strstr(e, where)) print_error("%s\n", e);
    assert_non_null(strstr(e, where));
    assert_non_null(strstr(e, "web presses"));
    struct stat st;
    assert_int_not_equal(stat(out, &st), 0); /* nothing published */
    free(e);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_palmar_dynamic_converges_every_case, setup, teardown),
        cmocka_unit_test_setup_teardown(test_opening_levels_are_the_criterions, setup, teardown),
        cmocka_unit_test_setup_teardown(test_palmar_grasp_sweep_has_no_failed_variant, setup, teardown),
        cmocka_unit_test_setup_teardown(test_plan_example_every_run_succeeds_or_is_a_grasp_outcome, setup, teardown),
        cmocka_unit_test_setup_teardown(test_unreachable_object_is_an_input_error, setup, teardown),
        cmocka_unit_test_setup_teardown(test_reproduce_succeeds, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
