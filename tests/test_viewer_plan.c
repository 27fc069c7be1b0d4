/* test_viewer_plan.c: handsim plan --viewer (src/app/view_plan.c) without a browser (tests/test_viewer opens
 * the page in one). A plan of two IP fusions over a key pinch and a grasp of two cylinders, drawing the
 * registry (so that the draws have data folders of their own), with a template of the test's own in its
 * data folder (no node needed):
 *   - DIR/view.html lists one run per intervention x task, a grasp's per object, grouped by task and named
 *     as PLAN.md names them (the table's task and intervention, then their words), each pointing at a
 *     view.html that was written;
 *   - each is the unit's median draw: the draw of PLAN.md's still of it, and (with three draws the median
 *     is a draw's own figure) its run reports the key pinch's median force, the figure of results.tsv;
 *   - PLAN.md and PLAN.html link view.html;
 *   - a task with fewer draws than the plan is viewed at its own median draw, one it ran;
 *   - without the built template --viewer exits 2 before anything runs, naming it and make viewer, and
 *     leaves no folder. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <sys/stat.h>
#include <unistd.h>
#include "handsim_run.h"

static char tmp[256];

static int setup(void **state)
{
    (void)state;
    return make_tmp(tmp, sizeof tmp, "viewer-plan") ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    remove_tree(tmp);
    return 0;
}

static const char PROFILE[] = "hand = { hand_length_cm = 19.0; hand_breadth_cm = 9.0; passive = \"normal\"; };\n";
static const char PLAN[] =
    "title = \"IP fusion at 0 against 40 degrees\";\n"
    "draws = 2;\n"
    "interventions = (\n"
    "  { name = \"fused_0\"; surgeries = ( { kind = \"fusion\"; dof = \"IP_flex\"; angle_deg = 0.0; } ); },\n"
    "  { name = \"fused_40\"; surgeries = ( { kind = \"fusion\"; dof = \"IP_flex\"; angle_deg = 40.0; } ); }\n"
    ");\n"
    "tasks = ( { kind = \"lateral_pinch\"; name = \"key\"; starts = 1; },\n"
    "          { kind = \"palmar_grasp\"; name = \"grasp\";\n"
    "            objects = ( { diameter_cm = 4.0; x_cm = 9.0; }, { diameter_cm = 6.0; x_cm = 9.0; } ); } );\n";

/* the value of (case, quantity) in a results.tsv; NaN when absent (case NULL: any case) */
static double result_of(const char *path, const char *cs, const char *q)
{
    char *t = read_all(path, NULL);
    if (!t) fail_msg("cannot read %s", path);
    double v = NAN;
    for (char *line = strtok(t, "\n"); line; line = strtok(NULL, "\n")) {
        char e[64], c[64], qq[64];
        double x;
        if (sscanf(line, "%63[^\t]\t%63[^\t]\t%63[^\t]\t%lf", e, c, qq, &x) == 4 && (!cs || !strcmp(c, cs)) &&
            !strcmp(qq, q))
            v = x;
    }
    free(t);
    return v;
}

/* a data folder: the shipped scenes and muscles, and (with_template) a view template of the test's own */
static void make_data(const char *data, int with_template)
{
    char cmd[1400];
    snprintf(cmd, sizeof cmd, "mkdir -p '%s' && ln -s \"$PWD/scenes\" \"$PWD/muscles\" '%s/'", data, data);
    assert_int_equal(system(cmd), 0);
    if (!with_template) return;
    char tpl[600];
    snprintf(cmd, sizeof cmd, "mkdir -p '%s/viewer/dist'", data);
    assert_int_equal(system(cmd), 0);
    snprintf(tpl, sizeof tpl, "%s/viewer/dist/view-template.html", data);
    write_text_or_fail(tpl,
                       "<html><script type=\"application/json\" id=\"handsim-data\">@HANDSIM_DATA@</script></html>\n");
}

/* handsim plan --viewer of plan_text with the test's profile and a data folder with the template, into
 * tmp/NAME (out); fails the test on a non-zero exit */
static void run_plan_view(const char *plan_text, const char *name, char *out, size_t n)
{
    char data[400], prof[400], plan[400], errf[400];
    snprintf(data, sizeof data, "%s/data_%s", tmp, name);
    make_data(data, 1);
    snprintf(prof, sizeof prof, "%s/profile.cfg", tmp);
    snprintf(plan, sizeof plan, "%s/%s.cfg", tmp, name);
    snprintf(out, n, "%s/%s", tmp, name);
    snprintf(errf, sizeof errf, "%s/%s.err", tmp, name);
    write_text_or_fail(prof, PROFILE);
    write_text_or_fail(plan, plan_text);
    setenv("HANDSIM_DATA", data, 1);
    const char *args[] = {"plan", prof, plan, "-o", out, "--viewer", "--quiet", "--jobs", "2", NULL};
    int rc = handsim_run(args, errf, 1200);
    unsetenv("HANDSIM_DATA");
    if (rc != 0) {
        char *m = read_all(errf, NULL);
        fail_msg("handsim plan --viewer: exit %d: %s", rc, m ? m : "");
    }
}

static void test_plan_view(void **state)
{
    (void)state;
    char out[400], path[900];
    run_plan_view(PLAN, "out", out, sizeof out);
    snprintf(path, sizeof path, "%s/view.html", out);
    char *page = read_all(path, NULL);
    assert_non_null(page);
    /* the options in order: the key pinch's interventions, then the grasp's, object by object */
    static const struct {
        const char *value, *label;
    } want[] = {{"views/key/fused_0/view.html", "key · fused_0 (IP fusion at 0° (pinch by the adductor)): draw "},
                {"views/key/fused_40/view.html", "key · fused_40 (IP fusion at 40° (pinch by the adductor)): draw "},
                {"views/grasp/fused_0/object1/view.html",
                 "grasp · fused_0 (IP fusion at 0°), object 1: 4 cm cylinder at x = 9 cm: draw "},
                {"views/grasp/fused_0/object2/view.html",
                 "grasp · fused_0 (IP fusion at 0°), object 2: 6 cm cylinder at x = 9 cm: draw "},
                {"views/grasp/fused_40/object1/view.html",
                 "grasp · fused_40 (IP fusion at 40°), object 1: 4 cm cylinder at x = 9 cm: draw "},
                {"views/grasp/fused_40/object2/view.html",
                 "grasp · fused_40 (IP fusion at 40°), object 2: 6 cm cylinder at x = 9 cm: draw "}};
    const char *at = page;
    int draw[6];
    for (int k = 0; k < 6; k++) {
        char opt[400];
        snprintf(opt, sizeof opt, "<option value=\"%s\">%s", want[k].value, want[k].label);
        const char *o = strstr(at, opt);
        if (!o) fail_msg("view.html has no option '%s' after the one before:\n%s", opt, page);
        assert_int_equal(sscanf(o + strlen(opt), "%d", &draw[k]), 1);
        at = o + 1;
        snprintf(path, sizeof path, "%s/%s", out, want[k].value);
        if (access(path, R_OK) != 0) fail_msg("the option's page %s was not written", path);
    }
    assert_null(strstr(at + 1, "<option")); /* no other */
    assert_non_null(strstr(page, "<optgroup label=\"key: Key pinch\">"));
    assert_non_null(strstr(page, "<optgroup label=\"grasp: Palmar grasp of 2 cylinders\">"));
    free(page);
    /* the median draw: the still's draw, and its run's figure is the median of the key pinch's draws */
    static const char *const iv[] = {"fused_0", "fused_40"};
    for (int i = 0; i < 2; i++) {
        snprintf(path, sizeof path, "%s/stills/key_%s_draw%04d.png", out, iv[i], draw[i]);
        if (access(path, R_OK) != 0) fail_msg("key %s: view of draw %d, but no still of it (%s)", iv[i], draw[i], path);
        snprintf(path, sizeof path, "%s/results.tsv", out);
        const double median = result_of(path, iv[i], "key_median");
        snprintf(path, sizeof path, "%s/views/key/%s/results.tsv", out, iv[i]);
        const double force = result_of(path, NULL, "force") * result_of(path, NULL, "ip_stable");
        if (!(fabs(force - median) <= 1e-5 * fabs(median) + 1e-9))
            fail_msg("key %s: the view's run reports %g N, the plan's median is %g N", iv[i], force, median);
    }
    snprintf(path, sizeof path, "%s/PLAN.md", out);
    char *md = read_all(path, NULL);
    assert_non_null(md);
    assert_non_null(strstr(md, "## The runs in 3D\n\n[view.html](view.html) plays"));
    assert_non_null(strstr(md, "6 of 6 runs"));
    free(md);
    snprintf(path, sizeof path, "%s/PLAN.html", out);
    char *html = read_all(path, NULL);
    assert_non_null(html);
    assert_non_null(strstr(html, "<a href=\"view.html\">view.html</a>"));
    free(html);
}

/* A task with fewer draws than its plan (the meter tasks have their own): the view is still its unit's
 * median draw, one the unit ran (draws = 2 is three runs, draw 0 at the nominal values and two drawn, so the
 * median is one run's own figure; the plan's draws = 3 is four). view_plan.c once took the plan's draw count for every task and read past
 * such a unit's figures, pointing the view at a draw that was never run. */
static const char PLAN_FEW[] =
    "title = \"a task of three runs in a plan of four\";\n"
    "draws = 3;\n"
    "interventions = (\n"
    "  { name = \"fused_0\"; surgeries = ( { kind = \"fusion\"; dof = \"IP_flex\"; angle_deg = 0.0; } ); },\n"
    "  { name = \"fused_40\"; surgeries = ( { kind = \"fusion\"; dof = \"IP_flex\"; angle_deg = 40.0; } ); }\n"
    ");\n"
    "tasks = ( { kind = \"lateral_pinch\"; name = \"key\"; starts = 1; draws = 2; } );\n";

static void test_plan_view_task_draws(void **state)
{
    (void)state;
    char out[400], path[900];
    run_plan_view(PLAN_FEW, "few", out, sizeof out);
    snprintf(path, sizeof path, "%s/view.html", out);
    char *page = read_all(path, NULL);
    assert_non_null(page);
    static const char *const iv[] = {"fused_0", "fused_40"};
    for (int i = 0; i < 2; i++) {
        char opt[300];
        snprintf(opt, sizeof opt, "<option value=\"views/key/%s/view.html\">", iv[i]);
        const char *o = strstr(page, opt);
        if (!o) fail_msg("view.html has no option for key %s:\n%s", iv[i], page);
        const char *d = strstr(o, ": draw ");
        int draw = -1;
        if (!d || sscanf(d + 7, "%d", &draw) != 1) fail_msg("key %s: the option names no draw:\n%s", iv[i], o);
        snprintf(path, sizeof path, "%s/stills/key_%s_draw%04d.png", out, iv[i], draw);
        if (access(path, R_OK) != 0) fail_msg("key %s: view of draw %d, which has no still (%s)", iv[i], draw, path);
        snprintf(path, sizeof path, "%s/results.tsv", out);
        const double median = result_of(path, iv[i], "key_median");
        snprintf(path, sizeof path, "%s/views/key/%s/results.tsv", out, iv[i]);
        const double force = result_of(path, NULL, "force") * result_of(path, NULL, "ip_stable");
        if (!(fabs(force - median) <= 1e-5 * fabs(median) + 1e-9))
            fail_msg("key %s: the view's run reports %g N, the plan's median %g N", iv[i], force, median);
    }
    free(page);
}

static void test_plan_view_needs_the_template(void **state)
{
    (void)state;
    char data[400], prof[400], plan[400], out[400], errf[400];
    snprintf(data, sizeof data, "%s/bare", tmp);
    make_data(data, 0);
    snprintf(prof, sizeof prof, "%s/profile.cfg", tmp);
    snprintf(plan, sizeof plan, "%s/plan.cfg", tmp);
    snprintf(out, sizeof out, "%s/none", tmp);
    snprintf(errf, sizeof errf, "%s/none.err", tmp);
    write_text_or_fail(prof, PROFILE);
    write_text_or_fail(plan, PLAN);
    setenv("HANDSIM_DATA", data, 1);
    const char *args[] = {"plan", prof, plan, "-o", out, "--viewer", "--quiet", NULL};
    int rc = handsim_run(args, errf, 60);
    unsetenv("HANDSIM_DATA");
    char *msg = read_all(errf, NULL);
    assert_non_null(msg);
    if (rc != 2 || !strstr(msg, "/bare/viewer/dist/view-template.html: --viewer: not found") ||
        !strstr(msg, "make viewer"))
        fail_msg("exit %d: %s", rc, msg);
    free(msg);
    assert_int_not_equal(access(out, F_OK), 0); /* nothing ran, no folder */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_plan_view_needs_the_template, setup, teardown),
        cmocka_unit_test_setup_teardown(test_plan_view, setup, teardown),
        cmocka_unit_test_setup_teardown(test_plan_view_task_draws, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
