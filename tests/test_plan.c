/* test_plan.c: handsim plan (src/app/cmd_plan.c, docs/plan.md).
 *  - the statistics by hand: quantiles (type 7), competition ranks either way with NaN last, Spearman's
 *    rho of a known permutation;
 *  - a small plan runs: the key pinch of a fused thumb driven by FPL, with FPL intact against FPL
 *    transferred to zero moment arms at every thumb joint. A unit with no moment arm exerts no joint
 *    moment, so the second thumb only rests on the surface under gravity and its passive moments: its
 *    force must be far below the first's in every draw, so the intact FPL wins 5 of 5 paired draws
 *    (Wilson lower bound 5 / (5 + z^2) = 0.57 > 1/2: decisive) and the plan must rank it first. A
 *    third intervention is the first under another name: its unit repeats the first's (its runs are not
 *    repeated; its folder says so), so the same figure in every draw, probability
 *    1/2 exactly, and "no clear difference". Its table's median is recomputed here from the sweep's
 *    own rows; PLAN.md opens with its bottom line, in words without the plan's identifiers, and its
 *    picture is of the draw nearest the median, whose figure lies within the table's band;
 *  - bad plans and profiles: file:line: key and exit 2, and no output folder (the pinch tasks on the meter
 *    among them: tests/test_plan_meter.c holds their ranking). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "handsim_run.h"
#include "plan.h"
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

static char tmp[512];

static int setup(void **state)
{
    (void)state;
    return make_tmp(tmp, sizeof tmp, "plan") ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    remove_tree(tmp);
    return 0;
}

static const char profile_text[] =
    "hand = { hand_length_cm = 19.0; hand_breadth_cm = 9.0; passive = \"normal\"; strength = 1.0; };\n";

static const char small_plan[] =
    "title = \"FPL intact against FPL without moment arms\";\n"
    "draws = 5;\n"
    "seed = 7;\n"
    "interventions = (\n"
    "  { name = \"FPL_intact\"; surgeries = ( { kind = \"fusion\"; dof = \"IP_flex\"; angle_deg = 20.0; } );\n"
    "    lateral_pattern = \"FPL\"; },\n"
    "  { name = \"FPL_no_arms\"; lateral_pattern = \"FPL\";\n"
    "    surgeries = ( { kind = \"fusion\"; dof = \"IP_flex\"; angle_deg = 20.0; },\n"
    "                  { kind = \"transfer\"; muscle = \"FPL\";\n"
    "                    arms_cm = { CMC_flex = 0.0; CMC_add = 0.0; MP_flex = 0.0; IP_flex = 0.0; }; } ); },\n"
    "  { name = \"FPL_intact_again\"; surgeries = ( { kind = \"fusion\"; dof = \"IP_flex\"; angle_deg = 20.0; } );\n"
    "    lateral_pattern = \"FPL\"; }\n"
    ");\n"
    "tasks = ( { kind = \"lateral_pinch\"; name = \"key\"; starts = 1; } );\n"
    "parameters = ( { key = \"hand.hand_length_cm\"; range = [18.0, 20.0]; } );\n";

/* the value of (case, quantity) in a results.tsv text; NaN when absent */
static double result_of(const char *tsv, const char *cs, const char *q)
{
    char pat[256];
    snprintf(pat, sizeof pat, "\t%s\t%s\t", cs, q);
    const char *at = strstr(tsv, pat);
    return at ? strtod(at + strlen(pat), NULL) : NAN;
}

/* the draws' figures of one unit, from its sweep.tsv: force x ip_stable of case fused_FPL_20 */
static int unit_figures(const char *dir, double *fig, int max)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/sweep/sweep.tsv", dir);
    size_t len;
    char *t = read_all(path, &len);
    assert_non_null(t);
    double force[8], stable[8];
    for (int i = 0; i < 8; i++) force[i] = stable[i] = NAN;
    for (char *l = strtok(t, "\n"); l; l = strtok(NULL, "\n")) {
        int v;
        char st[16], c[64], q[64];
        double x;
        /* variant, status, the one parameter, experiment, case, quantity, value, unit */
        if (sscanf(l, "%d\t%15s\t%*s\t%*s\t%63s\t%63s\t%lf", &v, st, c, q, &x) != 5 || v < 0 || v >= max) continue;
        if (strcmp(st, "ok") || strcmp(c, "fused_FPL_20")) continue;
        if (!strcmp(q, "force")) force[v] = x;
        if (!strcmp(q, "ip_stable")) stable[v] = x;
    }
    free(t);
    int n = 0;
    for (int v = 0; v < max; v++) fig[v] = force[v] * stable[v], n += isfinite(fig[v]);
    return n;
}

/* The small plan and its profile written into the test's folder; prof, plan, out (tmp/OUT) and errp
 * (tmp/OUT.err) their paths, each of 600 bytes. */
static void small_plan_files(const char *out_name, char *prof, char *plan, char *out, char *errp)
{
    snprintf(prof, 600, "%s/profile.cfg", tmp);
    snprintf(plan, 600, "%s/plan.cfg", tmp);
    snprintf(out, 600, "%s/%s", tmp, out_name);
    snprintf(errp, 600, "%s/%s.err", tmp, out_name);
    write_text_or_fail(prof, profile_text);
    write_text_or_fail(plan, small_plan);
}

/* A unit runs the experiment's shipped scene, not a copy of it: in a copy of the data folder whose
 * lateral_pinch.cfg settles for 1.25 s instead of 1.5 s, the generated unit scene says 1.25 (--slurm
 * writes the units and runs nothing). */
static void test_units_run_the_shipped_protocol(void **state)
{
    (void)state;
    char data[600], cmd[2600], prof[600], plan[600], out[600], errp[600], scene[900], err[2000];
    snprintf(data, sizeof data, "%s/data", tmp);
    snprintf(cmd, sizeof cmd,
             "mkdir -p '%s' && cp -r scenes muscles '%s/' && "
             "sed -i 's/^settle_s = 1.5;/settle_s = 1.25;/' '%s/scenes/lateral_pinch.cfg' && "
             "grep -q '^settle_s = 1.25;' '%s/scenes/lateral_pinch.cfg'",
             data, data, data, data);
    assert_int_equal(system(cmd), 0);
    small_plan_files("proto", prof, plan, out, errp);
    const char *was = getenv("HANDSIM_DATA");
    char saved[1024] = "";
    if (was) snprintf(saved, sizeof saved, "%s", was);
    setenv("HANDSIM_DATA", data, 1);
    char args[2000];
    snprintf(args, sizeof args, "plan '%s' '%s' -o '%s' --slurm --quiet", prof, plan, out);
    int rc = handsim_shell(args, errp, err, sizeof err);
    if (was) setenv("HANDSIM_DATA", saved, 1);
    else unsetenv("HANDSIM_DATA");
    if (rc != 0) fail_msg("handsim plan --slurm exited %d: %s", rc, err);
    snprintf(scene, sizeof scene, "%s.units/key/FPL_intact/scene.cfg", out);
    char *text = read_all(scene, NULL);
    assert_non_null(text);
    if (!strstr(text, "settle_s = 1.25;") || strstr(text, "settle_s = 1.5;"))
        fail_msg("the unit's scene does not carry the shipped scene's settle_s:\n%s", text);
    assert_non_null(strstr(text, "experiment = \"lateral_pinch\";"));
    assert_non_null(strstr(text, "fusion_angles_deg = [20")); /* the unit's own setting replaces the scene's */
    assert_null(strstr(text, "fusion_angles_deg = [ 0.0, 10.0"));
    free(text);
}

/* The same intervention under another name is generated the same (scene and sweep, less the name): its runs are not
 * repeated; its folder says whose they are, and holds no sweep of its own. */
static void check_copy_unit(const char *out)
{
    char path[800];
    snprintf(path, sizeof path, "%s/units/key/FPL_intact_again/same_as.txt", out);
    char *same = read_all(path, NULL);
    assert_non_null(same);
    assert_non_null(strstr(same, "units/key/FPL_intact/"));
    free(same);
    snprintf(path, sizeof path, "%s/units/key/FPL_intact_again/scene.cfg", out);
    assert_int_equal(access(path, F_OK), 0);
    snprintf(path, sizeof path, "%s/units/key/FPL_intact_again/sweep", out);
    assert_int_equal(access(path, F_OK), -1);
    snprintf(path, sizeof path, "%s/units/key/FPL_no_arms/same_as.txt", out);
    assert_int_equal(access(path, F_OK), -1); /* another hand: its own runs */
}

static void test_small_plan_ranks_by_physics(void **state)
{
    (void)state;
    char prof[600], plan[600], out[600], errp[600], path[800];
    small_plan_files("out", prof, plan, out, errp);
    const char *args[] = {"plan", prof, plan, "-o", out, "--quiet", "--jobs", "2", NULL};
    int rc = handsim_run(args, errp, 300);
    if (rc != 0) {
        char *e = read_all(errp, NULL);
        print_error("handsim plan exited %d: %s\n", rc, e ? e : "");
        free(e);
    }
    assert_int_equal(rc, 0);
    snprintf(path, sizeof path, "%s/results.tsv", out);
    char *res = read_all(path, NULL);
    assert_non_null(res);
    snprintf(path, sizeof path, "%s/.handsim", out);
    assert_int_equal(access(path, F_OK), 0); /* published as a run's folder */

    /* every draw: the intact FPL presses, the unit without arms barely does (its thumb rests) */
    enum { N = 5 };
    double a[N], b[N];
    char ud[800];
    snprintf(ud, sizeof ud, "%s/units/key/FPL_intact", out);
    assert_int_equal(unit_figures(ud, a, N), N);
    snprintf(ud, sizeof ud, "%s/units/key/FPL_no_arms", out);
    assert_int_equal(unit_figures(ud, b, N), N);
    for (int v = 0; v < N; v++) {
        assert_true(a[v] > 1.0);
        assert_true(b[v] < 0.5 * a[v]);
    }
    check_copy_unit(out);
    /* the table: the median of the five draws is the third, sorted here; p05 at position 0.2 */
    double s[N];
    memcpy(s, a, sizeof s);
    for (int i = 0; i < N; i++)
        for (int j = i + 1; j < N; j++)
            if (s[j] < s[i]) {
                double t = s[i];
                s[i] = s[j];
                s[j] = t;
            }
    const double p05 = s[0] + 0.2 * (s[1] - s[0]), p95 = s[3] + 0.8 * (s[4] - s[3]);
    assert_float_equal(result_of(res, "FPL_intact", "key_median"), s[2], 1e-6 * s[2]);
    assert_float_equal(result_of(res, "FPL_intact", "key_p05"), p05, 1e-6 * s[2]);
    assert_float_equal(result_of(res, "FPL_intact", "key_p95"), p95, 1e-6 * s[2]);
    assert_float_equal(result_of(res, "FPL_intact", "key_draws"), N, 0);
    /* ranks from the clear differences only: the two intact ones share 1, both clearly above the third */
    assert_float_equal(result_of(res, "FPL_intact", "key_rank"), 1, 0);
    assert_float_equal(result_of(res, "FPL_intact_again", "key_rank"), 1, 0);
    assert_float_equal(result_of(res, "FPL_no_arms", "key_rank"), 3, 0);
    assert_float_equal(result_of(res, "FPL_intact", "overall_rank"), 1, 0);
    free(res);

    /* comparisons.tsv: 5 wins of 5, p = 1, Wilson [5 / (5 + z^2), 1], decisive; the copy: 5 ties,
     * p = 1/2, Wilson 1/2 +- z sqrt(1/4n + z^2/4n^2) / (1 + z^2/n) (phat = 1/2: centre 1/2), no clear
     * difference */
    const double z = 1.959963984540054, lo5 = 5 / (5 + z * z);
    const double half = z / (1 + z * z / 5) * sqrt(0.25 / 5 + z * z / (4.0 * 25));
    snprintf(path, sizeof path, "%s/comparisons.tsv", out);
    char *cmp = read_all(path, NULL), row[256];
    assert_non_null(cmp);
    snprintf(row, sizeof row, "key\tFPL_intact\tFPL_no_arms\t5\t5\t0\t0\t1.000000\t%.6f\t1.000000\ta_better\n", lo5);
    if (!strstr(cmp, row)) fail_msg("comparisons.tsv lacks the row\n%s\nin\n%s", row, cmp);
    snprintf(row, sizeof row,
             "key\tFPL_intact\tFPL_intact_again\t5\t0\t5\t0\t0.500000\t%.6f\t%.6f\tno_clear_difference\n", 0.5 - half,
             0.5 + half);
    if (!strstr(cmp, row)) fail_msg("comparisons.tsv lacks the row\n%s\nin\n%s", row, cmp);
    snprintf(row, sizeof row, "key\tFPL_no_arms\tFPL_intact_again\t5\t0\t0\t5\t0.000000\t0.000000\t%.6f\tb_better\n",
             1 - lo5);
    if (!strstr(cmp, row)) fail_msg("comparisons.tsv lacks the row\n%s\nin\n%s", row, cmp);
    free(cmp);

    snprintf(path, sizeof path, "%s/PLAN.md", out);
    char *md = read_all(path, NULL);
    assert_non_null(md);
    /* the bottom line first, in words: no identifier of the plan, no exponent, no rho */
    const char *head = "# FPL intact against FPL without moment arms\n\n## Bottom line\n\n";
    if (strncmp(md, head, strlen(head)) != 0) fail_msg("PLAN.md does not open with its bottom line:\n%.300s", md);
    const char *bl = md + strlen(head), *next = strstr(bl, "\n## ");
    assert_non_null(next);
    char bottom[4096];
    snprintf(bottom, sizeof bottom, "%.*s", (int)(next - bl), bl);
    static const char *const banned[] = {"_", "e+", "e-0", "rho", "Spearman", "deg^2", "FPL_intact"};
    for (size_t k = 0; k < sizeof banned / sizeof banned[0]; k++)
        if (strstr(bottom, banned[k])) fail_msg("the bottom line holds '%s':\n%s", banned[k], bottom);
    if (!strstr(bottom, "no clear difference") || !strstr(bottom, "in every draw"))
        fail_msg("the bottom line lacks the comparisons:\n%s", bottom);
    /* the technical comparison table follows it, with both verdicts */
    assert_true(strstr(md, "| FPL_intact | FPL_no_arms | 5 | 5 | 0 | 0 | 1.00 [0.57, 1.00] | FPL_intact better |") >
                next);
    assert_non_null(
        strstr(md, "| FPL_intact | FPL_intact_again | 5 | 0 | 5 | 0 | 0.50 [0.17, 0.83] | no clear difference |"));
    assert_non_null(strstr(md, "(the runs of FPL_intact)"));
    assert_non_null(strstr(md, "| FPL_intact |"));

    /* the picture: the draw nearest the median, its figure inside the band; the caption names it */
    const char *img = strstr(md, "![key FPL_intact draw ");
    if (!img) fail_msg("no picture of the intact FPL in PLAN.md");
    int d = -1;
    assert_int_equal(sscanf(img, "![key FPL_intact draw %d]", &d), 1);
    assert_true(d >= 0 && d < N);
    for (int v = 0; v < N; v++) assert_true(fabs(a[d] - s[2]) <= fabs(a[v] - s[2]));
    assert_true(a[d] >= p05 && a[d] <= p95);
    /* the draw's own run says the same figure, and the picture and its scene exist */
    snprintf(path, sizeof path, "%s/units/key/FPL_intact/sweep/runs/%04d/out/results.tsv", out, d);
    char *run = read_all(path, NULL);
    assert_non_null(run);
    assert_float_equal(result_of(run, "fused_FPL_20", "force") * result_of(run, "fused_FPL_20", "ip_stable"), a[d],
                       1e-9);
    free(run);
    char caption[128];
    snprintf(caption, sizeof caption, "draw %04d of the 5, the median draw. In this draw: %.2f N", d, a[d]);
    assert_non_null(strstr(md, caption));
    snprintf(path, sizeof path, "%s/stills/key_FPL_intact_draw%04d.png", out, d);
    assert_int_equal(access(path, F_OK), 0);
    free(md);
}

/* --slurm writes the same sweeps beside DIR with their scripts; run by hand (as tests/test_sweep_run.c does) and
 * collected, they publish the same table as the local run of test_small_plan_ranks_by_physics. */
static void test_slurm_scripts_by_hand(void **state)
{
    (void)state;
    char prof[600], plan[600], out[600], errp[600], cmd[4096], path[800];
    small_plan_files("slurm_out", prof, plan, out, errp);
    const char *args[] = {"plan", prof, plan, "-o", out, "--slurm", "--quiet", NULL};
    assert_int_equal(handsim_run(args, errp, 120), 0);
    struct stat st;
    assert_int_not_equal(stat(out, &st), 0); /* nothing published before the jobs ran */
    snprintf(path, sizeof path, "%s.units/submit.sh", out);
    char *sub = read_all(path, NULL);
    assert_non_null(sub);
    assert_non_null(strstr(sub, "key/FPL_intact/sweep/sweep.sbatch"));
    assert_non_null(strstr(sub, "plan-collect.sh"));
    /* FPL_intact_again repeats FPL_intact's unit: no job of its own */
    assert_null(strstr(sub, "FPL_intact_again"));
    free(sub);
    snprintf(path, sizeof path, "%s.units/key/FPL_intact_again/sweep", out);
    assert_int_equal(access(path, F_OK), -1);
    const char *const units[] = {"key/FPL_intact", "key/FPL_no_arms"};
    for (int u = 0; u < 2; u++) {
        snprintf(cmd, sizeof cmd,
                 "SLURM_ARRAY_TASK_ID=0 bash '%s.units/%s/sweep/sweep.sbatch' >/dev/null 2>&1 && "
                 "bash '%s.units/%s/sweep/collect.sh' >/dev/null 2>&1",
                 out, units[u], out, units[u]);
        assert_int_equal(system(cmd), 0);
    }
    snprintf(cmd, sizeof cmd, "bash '%s.units/plan-collect.sh' 2>/dev/null", out);
    assert_int_equal(system(cmd), 0);
    char a[800];
    snprintf(a, sizeof a, "%s/out", tmp);
    assert_int_equal(same_output_file(out, a, "results.tsv", "between --slurm and the local run"), 1);
}

/* A plan without parameters draws the registry of estimates: each unit's sweep is a registry sweep that
 * holds at their nominal the rows the profile fixes (profile_text states hand_length_cm and
 * hand_breadth_cm: hand_size and hand_breadth_ratio; a profile that states neither fixes none), and
 * draw k holds the same values under both interventions (their variant.tsv files are identical),
 * draw 0 the nominal hand. */
static void test_registry_draws_paired(void **state)
{
    (void)state;
    static const char plan_text[] = "draws = 2;\n"
                                    "interventions = ( { name = \"fused\"; surgeries = ( { kind = \"fusion\"; dof = "
                                    "\"IP_flex\"; angle_deg = 20.0; } ); },\n"
                                    "                  { name = \"free\"; } );\n"
                                    "tasks = ( { kind = \"lateral_pinch\"; name = \"key\"; starts = 1; } );\n";
    char prof[600], plan[600], out[600], errp[600], path[900];
    snprintf(prof, sizeof prof, "%s/profile.cfg", tmp);
    snprintf(plan, sizeof plan, "%s/registry_plan.cfg", tmp);
    snprintf(out, sizeof out, "%s/registry_out", tmp);
    snprintf(errp, sizeof errp, "%s/registry.err", tmp);
    write_text_or_fail(prof, profile_text);
    write_text_or_fail(plan, plan_text);
    const char *args[] = {"plan", prof, plan, "-o", out, "--quiet", "--jobs", "2", NULL};
    int rc = handsim_run(args, errp, 300);
    if (rc > 1) {
        char *e = read_all(errp, NULL);
        fail_msg("handsim plan exited %d: %s", rc, e ? e : "");
    }
    snprintf(path, sizeof path, "%s/units/key/fused/sweep.cfg", out);
    char *sw = read_all(path, NULL);
    assert_non_null(sw);
    assert_non_null(strstr(sw, "mode = \"registry\"; draws = 2;"));
    assert_non_null(strstr(sw, "fix = [\"hand_size\", \"hand_breadth_ratio\"];"));
    free(sw);
    for (int v = 0; v < 3; v++) { /* draw 0 the nominal, draws 1 and 2 the design's */
        char pa[900], pb[900];
        snprintf(pa, sizeof pa, "%s/units/key/fused/sweep/runs/%04d/variant.tsv", out, v);
        snprintf(pb, sizeof pb, "%s/units/key/free/sweep/runs/%04d/variant.tsv", out, v);
        char *a = read_all(pa, NULL), *b = read_all(pb, NULL);
        assert_non_null(a);
        assert_non_null(b);
        if (strcmp(a, b) != 0) fail_msg("draw %d differs between the interventions:\n%s\n---\n%s", v, a, b);
        assert_null(strstr(a, "hand_size")); /* fixed by the profile: not a parameter */
        assert_non_null(strstr(a, "specific_tension"));
        free(a), free(b);
    }
    snprintf(path, sizeof path, "%s/results.tsv", out);
    char *res = read_all(path, NULL);
    assert_non_null(res);
    double n = result_of(res, "fused", "key_draws");
    assert_true(n >= 1 && n <= 3); /* the draws + 1 that ran */
    free(res);
    snprintf(path, sizeof path, "%s/PLAN.md", out);
    char *md = read_all(path, NULL);
    assert_non_null(md);
    assert_non_null(
        strstr(md, "Held at their nominal because the profile states them: hand_size, hand_breadth_ratio."));
    free(md);

    /* a profile that states no size fixes no row */
    write_text_or_fail(prof, "hand = { passive = \"normal\"; };\n");
    snprintf(out, sizeof out, "%s/registry_slurm", tmp);
    const char *sargs[] = {"plan", prof, plan, "-o", out, "--slurm", "--quiet", NULL};
    assert_int_equal(handsim_run(sargs, errp, 120), 0);
    snprintf(path, sizeof path, "%s.units/key/free/sweep.cfg", out);
    sw = read_all(path, NULL);
    assert_non_null(sw);
    assert_non_null(strstr(sw, "fix = [];"));
    free(sw);
    write_text_or_fail(prof, profile_text);
}

struct bad_case {
    const char *what;
    const char *profile; /* NULL: profile_text */
    const char *plan;    /* NULL: small_plan */
    const char *expect;  /* in stderr, with FILE standing for the file's path */
};

/* A grasp of one object: its unit has no objectK folders (they are made from two objects up), and PLAN.md's
 * still is drawn from the unit's own runs (it looked for object1/ and the plan exited 4). */
static void test_grasp_of_one_object(void **state)
{
    (void)state;
    static const char plan_text[] =
        "draws = 1;\n"
        "interventions = ( { name = \"none\"; } );\n"
        "tasks = ( { kind = \"palmar_grasp\";\n"
        "  objects = ( { diameter_cm = 4.0; mass_kg = 0.3; x_cm = 9.5; ei_act = 0.08; } ); } );\n";
    char prof[600], plan[600], out[600], errp[600], path[900];
    snprintf(prof, sizeof prof, "%s/profile.cfg", tmp);
    snprintf(plan, sizeof plan, "%s/one_object.cfg", tmp);
    snprintf(out, sizeof out, "%s/one_object_out", tmp);
    snprintf(errp, sizeof errp, "%s/one_object.err", tmp);
    write_text_or_fail(prof, profile_text);
    write_text_or_fail(plan, plan_text);
    const char *args[] = {"plan", prof, plan, "-o", out, "--quiet", NULL};
    int rc = handsim_run(args, errp, 300);
    char *e = read_all(errp, NULL);
    if (rc > 1) fail_msg("handsim plan exited %d: %s", rc, e ? e : "");
    free(e);
    snprintf(path, sizeof path, "%s/units/palmar_grasp/none/sweep/sweep.tsv", out);
    struct stat st;
    assert_int_equal(stat(path, &st), 0); /* the unit's own folder, no object1/ */
    char *md = read_all((snprintf(path, sizeof path, "%s/PLAN.md", out), path), NULL);
    assert_non_null(md);
    assert_non_null(strstr(md, "stills/palmar_grasp_none_draw"));
    assert_null(strstr(md, "cannot copy the draw's scene"));
    free(md);
}

/* Each bad plan or profile, and the line of stderr that must name it (file:line: key). */
static const struct bad_case cases[] = {
    {"a misspelt intervention key", NULL,
     "tasks = ( { kind = \"lateral_pinch\"; } );\n"
     "interventions = ( { name = \"a\"; },\n"
     "  { name = \"b\"; surgerys = ( ); } );\n"
     "parameters = ( { key = \"hand.hand_length_cm\"; range = [18.0, 20.0]; } );\n",
     "plan.cfg:3: interventions[1].surgerys: unknown key"},
    {"an unknown task", NULL,
     "interventions = ( { name = \"a\"; } );\n"
     "parameters = ( { key = \"hand.hand_length_cm\"; range = [18.0, 20.0]; } );\n"
     "tasks = ( { kind = \"tip_pinch\"; },\n"
     "          { kind = \"key_pinch\"; } );\n",
     "plan.cfg:4: tasks[1].kind: 'key_pinch' is not one of"},
    {"a fused pattern without a fusion", NULL,
     "tasks = ( { kind = \"lateral_pinch\"; } );\n"
     "parameters = ( { key = \"hand.hand_length_cm\"; range = [18.0, 20.0]; } );\n"
     "interventions = ( { name = \"a\";\n"
     "                    lateral_pattern = \"AdP\"; } );\n",
     "plan.cfg:4: interventions[0].lateral_pattern:"},
    {"a reversed parameter range (the sweep's check, at the plan's line)", NULL,
     "tasks = ( { kind = \"lateral_pinch\"; } );\n"
     "interventions = ( { name = \"a\"; } );\n"
     "parameters = (\n"
     "  { key = \"hand.hand_length_cm\"; range = [18.0, 20.0]; },\n"
     "  { key = \"hand.strength\"; range = [1.0, 0.5]; }\n"
     ");\n",
     "plan.cfg:5:"},
    {"an empty parameter list (none at all draws the registry)", NULL,
     "tasks = ( { kind = \"lateral_pinch\"; } );\n"
     "interventions = ( { name = \"a\"; } );\n"
     "parameters = ( );\n",
     "plan.cfg:3: parameters: expected a non-empty list"},
    {"a draw count out of range", NULL,
     "draws = 0;\ntasks = ( { kind = \"lateral_pinch\"; } );\ninterventions = ( { name = \"a\"; } );\n"
     "parameters = ( { key = \"hand.hand_length_cm\"; range = [18.0, 20.0]; } );\n",
     "plan.cfg:1: draws: 0 is out of range"},
    {"a fusion outside the joint's stops (the model's check, at the intervention's line)", NULL,
     "tasks = ( { kind = \"lateral_pinch\"; starts = 1; } );\n"
     "parameters = ( { key = \"hand.hand_length_cm\"; range = [18.0, 20.0]; } );\n"
     "draws = 1;\n"
     "interventions = ( { name = \"a\"; },\n"
     "  { name = \"b\"; surgeries = ( { kind = \"fusion\"; dof = \"IP_flex\"; angle_deg = 110.0; } ); } );\n",
     "plan.cfg:5: interventions[1]: in task lateral_pinch: surgeries[0].angle_deg: fusion angle 110.0 deg is outside"},
    {"an unknown DoF in a surgery", NULL,
     "tasks = ( { kind = \"lateral_pinch\"; } );\n"
     "parameters = ( { key = \"hand.hand_length_cm\"; range = [18.0, 20.0]; } );\n"
     "interventions = ( { name = \"a\";\n"
     "  surgeries = ( { kind = \"fusion\";\n"
     "                  dof = \"IP_flx\"; angle_deg = 10.0; } ); } );\n",
     "plan.cfg:5: interventions[0].surgeries[0].dof: 'IP_flx' is not a DoF"},
    /* the pinch tasks on the meter: their keys, their counts, their kind, the model's checks at their lines */
    {"a grasp's key in a meter task", NULL,
     "interventions = ( { name = \"a\"; } );\n"
     "parameters = ( { key = \"hand.hand_length_cm\"; range = [18.0, 20.0]; } );\n"
     "tasks = ( { kind = \"key_pinch_meter\";\n"
     "            objects = ( ); } );\n",
     "plan.cfg:4: tasks[0].objects: unknown key in tasks (expected one of: kind, name, draws, starts, optimize, "
     "effort)"},
    {"a meter task's effort not one of its two", NULL,
     "interventions = ( { name = \"a\"; } );\n"
     "parameters = ( { key = \"hand.hand_length_cm\"; range = [18.0, 20.0]; } );\n"
     "tasks = ( { kind = \"tip_pinch_meter\";\n"
     "            effort = \"maximal\"; } );\n",
     "plan.cfg:4: tasks[0].effort:"},
    {"a meter task's optimize not a truth value", NULL,
     "interventions = ( { name = \"a\"; } );\n"
     "parameters = ( { key = \"hand.hand_length_cm\"; range = [18.0, 20.0]; } );\n"
     "tasks = ( { kind = \"key_pinch_meter\";\n"
     "            optimize = \"no\"; } );\n",
     "plan.cfg:4: tasks[0].optimize:"},
    {"optimize in a lateral pinch task (its search is the static model's, cheap: no such key)", NULL,
     "interventions = ( { name = \"a\"; } );\n"
     "parameters = ( { key = \"hand.hand_length_cm\"; range = [18.0, 20.0]; } );\n"
     "tasks = ( { kind = \"lateral_pinch\"; optimize = false; } );\n",
     "plan.cfg:3: tasks[0].optimize: unknown key"},
    {"a meter task's starts out of range", NULL,
     "interventions = ( { name = \"a\"; } );\n"
     "parameters = ( { key = \"hand.hand_length_cm\"; range = [18.0, 20.0]; } );\n"
     "tasks = ( { kind = \"tip_pinch_meter\"; starts = 0; } );\n",
     "plan.cfg:3: tasks[0].starts: 0 is out of range"},
    {"a meter task's draws not whole", NULL,
     "interventions = ( { name = \"a\"; } );\n"
     "parameters = ( { key = \"hand.hand_length_cm\"; range = [18.0, 20.0]; } );\n"
     "tasks = ( { kind = \"key_pinch_meter\";\n"
     "            draws = 2.5; } );\n",
     "plan.cfg:4: tasks[0].draws: 2.5 is not a whole number"},
    {"a misspelt meter kind", NULL,
     "interventions = ( { name = \"a\"; } );\n"
     "parameters = ( { key = \"hand.hand_length_cm\"; range = [18.0, 20.0]; } );\n"
     "tasks = ( { kind = \"key_pinch_metre\"; } );\n",
     "plan.cfg:3: tasks[0].kind: 'key_pinch_metre' is not one of"},
    {"two meter tasks of one name", NULL,
     "interventions = ( { name = \"a\"; } );\n"
     "parameters = ( { key = \"hand.hand_length_cm\"; range = [18.0, 20.0]; } );\n"
     "tasks = ( { kind = \"key_pinch_meter\"; },\n"
     "          { kind = \"key_pinch_meter\"; } );\n",
     "plan.cfg:4: tasks[1].name: task 'key_pinch_meter' appears twice"},
    {"a fusion outside the stops in a meter task (the model's check, at the intervention's line)", NULL,
     "tasks = ( { kind = \"tip_pinch_meter\"; } );\n"
     "parameters = ( { key = \"hand.hand_length_cm\"; range = [18.0, 20.0]; } );\n"
     "draws = 1;\n"
     "interventions = ( { name = \"a\"; },\n"
     "  { name = \"b\"; surgeries = ( { kind = \"fusion\"; dof = \"IP_flex\"; angle_deg = 110.0; } ); } );\n",
     "plan.cfg:5: interventions[1]: in task tip_pinch_meter: surgeries[0].angle_deg: fusion angle 110.0 deg is "
     "outside"},
    {"a meter parameter beyond its key's bounds (the experiment's check, at the parameter's line)", NULL,
     "tasks = ( { kind = \"key_pinch_meter\"; } );\n"
     "interventions = ( { name = \"a\"; } );\n"
     "parameters = ( { key = \"meter.thickness_cm\"; range = [0.5, 20.0]; } );\n",
     "plan.cfg:3: meter.thickness_cm: in task key_pinch_meter, at meter.thickness_cm = 20 (the high end of what it "
     "draws)"},
    {"a misspelt profile key", "# a profile\nhand = {\n  strenght = 0.5;\n};\n", NULL,
     "profile.cfg:3: hand.strenght: unknown key"},
    {"a profile with something besides its hand", "hand = { strength = 0.5; };\ncases = ();\n", NULL,
     "profile.cfg:2: cases: unknown key in a profile"},
    {"a libconfig syntax error", NULL, "draws = 4\ntasks = (;\n", "plan.cfg:2:"},
};

static void test_bad_input(void **state)
{
    (void)state;
    char prof[600], plan[600], out[600], errp[600];
    snprintf(prof, sizeof prof, "%s/profile.cfg", tmp);
    snprintf(plan, sizeof plan, "%s/plan.cfg", tmp);
    snprintf(out, sizeof out, "%s/bad_out", tmp);
    snprintf(errp, sizeof errp, "%s/bad_stderr.txt", tmp);
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        write_text_or_fail(prof, cases[k].profile ? cases[k].profile : profile_text);
        write_text_or_fail(plan, cases[k].plan ? cases[k].plan : small_plan);
        const char *args[] = {"plan", prof, plan, "-o", out, "--quiet", NULL};
        int rc = handsim_run(args, errp, 120);
        char *e = read_all(errp, NULL);
        if (rc != 2 || !e || !strstr(e, cases[k].expect))
            print_error("%s: exit %d, stderr: %s(expected exit 2 and '%s')\n", cases[k].what, rc, e ? e : "",
                        cases[k].expect);
        assert_int_equal(rc, 2);
        assert_non_null(e);
        assert_non_null(strstr(e, cases[k].expect));
        free(e);
        struct stat st;
        assert_int_not_equal(stat(out, &st), 0); /* nothing published */
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_small_plan_ranks_by_physics), cmocka_unit_test(test_units_run_the_shipped_protocol),
        cmocka_unit_test(test_slurm_scripts_by_hand),       cmocka_unit_test(test_registry_draws_paired),
        cmocka_unit_test(test_grasp_of_one_object),         cmocka_unit_test(test_bad_input),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
