/* test_experiments.c: every experiment of the paper runs from its scene and its results.tsv holds
 * every case and quantity docs/experiments.md names; physical sanity per experiment: forces
 * non-negative, angles within the hard stops, activations within their bounds, and a heavier object
 * of the same size never needs less activation. Runs ./build/handsim ($HANDSIM). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#define MAXROWS 4096
struct row {
    char exp[32], cas[64], q[48], unit[16];
    double v;
};
static struct row rows[MAXROWS];
static int nrows;
static char tmpdir[128];

static int setup(void **state)
{
    (void)state;
    snprintf(tmpdir, sizeof tmpdir, "/tmp/handsim_exp_XXXXXX");
    return mkdtemp(tmpdir) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[256];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmpdir);
    return system(cmd) == 0 ? 0 : -1;
}

/* Run a scene (scenes/NAME.cfg, or a path ending in .cfg) and load its results.tsv. */
static void run_scene(const char *name)
{
    const char *bin = getenv("HANDSIM") && getenv("HANDSIM")[0] ? getenv("HANDSIM") : "./build/handsim";
    char cmd[1024], path[512], scene[256];
    const char *base = strrchr(name, '/') ? strrchr(name, '/') + 1 : name;
    if (strstr(name, ".cfg")) snprintf(scene, sizeof scene, "%s", name);
    else snprintf(scene, sizeof scene, "scenes/%s.cfg", name);
    snprintf(cmd, sizeof cmd, "%s run %s -o %s/%.60s -q --wall-limit 120", bin, scene, tmpdir, base);
    int st = system(cmd);
    assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 0);
    snprintf(path, sizeof path, "%s/%.60s/results.tsv", tmpdir, base);
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    char line[512];
    nrows = 0;
    assert_non_null(fgets(line, sizeof line, f));
    assert_string_equal(line, "experiment\tcase\tquantity\tvalue\tunit\n");
    while (fgets(line, sizeof line, f) && nrows < MAXROWS) {
        struct row *r = &rows[nrows];
        char val[64];
        if (sscanf(line, "%31[^\t]\t%63[^\t]\t%47[^\t]\t%63[^\t]\t%15[^\n]", r->exp, r->cas, r->q, val, r->unit) != 5)
            fail_msg("%s: malformed row '%s'", path, line);
        char *end;
        r->v = strtod(val, &end);
        if (*end || !isfinite(r->v)) fail_msg("%s: value '%s' is not a finite number", path, val);
        nrows++;
    }
    fclose(f);
}

static const struct row *find(const char *cas, const char *q)
{
    for (int i = 0; i < nrows; i++)
        if (!strcmp(rows[i].cas, cas) && !strcmp(rows[i].q, q)) return &rows[i];
    return NULL;
}

static double get(const char *cas, const char *q)
{
    const struct row *r = find(cas, q);
    if (!r) fail_msg("missing case %s quantity %s", cas, q);
    return r->v;
}

/* Hard stops of scenes/hand/joints.tsv (deg), by results.tsv quantity name. */
static const struct {
    const char *q;
    double lo, hi;
} stops[] = {
    {"CMC_flex", -40, 60}, {"CMC_add", -60, 30}, {"MP", -25, 95},   {"IP", -30, 95},
    {"MCP", -15, 105},     {"MCP_add", -30, 57}, {"PIP", -15, 115}, {"DIP", -25, 105},
};

static void check_common(double act_max_pct)
{
    for (int i = 0; i < nrows; i++) {
        const struct row *r = &rows[i];
        if (!strcmp(r->unit, "N") && strcmp(r->q, "residual_moment")) assert_true(r->v >= -1e-9);
        if (!strcmp(r->unit, "pct")) {
            assert_true(r->v >= -1e-9);
            assert_true(r->v <= act_max_pct + 1e-6);
        }
        if (!strcmp(r->unit, "bool")) assert_true(r->v == 0 || r->v == 1);
        if (!strcmp(r->unit, "deg"))
            for (size_t k = 0; k < sizeof stops / sizeof stops[0]; k++)
                if (!strcmp(r->q, stops[k].q)) {
                    if (r->v < stops[k].lo - 1 || r->v > stops[k].hi + 1)
                        fail_msg("%s %s = %g deg outside the stops [%g, %g]", r->cas, r->q, r->v, stops[k].lo,
                                 stops[k].hi);
                }
    }
}

static void test_isometric(void **state)
{
    (void)state;
    run_scene("isometric");
    static const char *const m[] = {"FDP", "FDS", "EI",  "EDC", "PI1",  "DI1p", "FPL",  "FPB",
                                    "EPL", "EPB", "APL", "APB", "AdPo", "AdPt", "DI1t", "extensor"};
    /* The model is calibrated to reproduce the paper's F_iso exactly with every joint at 0 deg (Table 2,
     * muscles/muscles.tsv): the experiment must give those numbers back, and the extensor mechanism the
     * table's EI + EDC (13.7 + 13.8 N). */
    static const double fiso[] = {57.9, 60.9, 13.7, 13.8, 19.2, 19.5, 81.9, 27.7,
                                  22.7, 19.9, 65.5, 17.3, 45.2, 17.1, 40.2, 27.5};
    for (int i = 0; i < 16; i++) assert_float_equal(get(m[i], "force"), fiso[i], 0.05);
    assert_int_equal(nrows, 16);
    check_common(100);
}

static void test_sensitivity(void **state)
{
    (void)state;
    run_scene("sensitivity");
    assert_non_null(find("FDS", "MCP_flex@50"));
    assert_non_null(find("APL", "CMC_add@100"));
    assert_non_null(find("FDS", "rank_MCP_flex_pos"));
    assert_non_null(find("EI", "rank_MCP_flex_neg"));
    assert_float_equal(get("FDS", "rank_MCP_flex_pos"), 1, 0);
    /* Every muscle moves some DoF by more than 2 deg at full activation: none is inert (FPB and APB were,
     * while the thumb rested where they are slack), and every muscle is ranked. */
    static const char *const mus[] = {"FDP", "FDS", "EI",  "EDC", "PI1",  "DI1p", "FPL", "FPB",
                                      "EPL", "EPB", "APL", "APB", "AdPo", "AdPt", "DI1t"};
    static const char *const dof[] = {"CMC_flex", "CMC_add", "MP_flex",  "IP_flex",
                                      "MCP_flex", "MCP_add", "PIP_flex", "DIP_flex"};
    char q0[32], q1[32];
    for (int u = 0; u < 15; u++) {
        double most = 0;
        for (int d = 0; d < 8; d++) {
            snprintf(q0, sizeof q0, "%s@0", dof[d]);
            snprintf(q1, sizeof q1, "%s@100", dof[d]);
            most = fmax(most, fabs(get(mus[u], q1) - get(mus[u], q0)));
        }
        if (!(most > 2.0)) fail_msg("%s moves no DoF by more than 2 deg (largest %.2f deg)", mus[u], most);
        int ranked = 0;
        for (int i = 0; i < nrows; i++) ranked |= !strcmp(rows[i].cas, mus[u]) && !strncmp(rows[i].q, "rank_", 5);
        if (!ranked) fail_msg("%s is not ranked", mus[u]);
    }
    /* With every muscle off, the thumb rests within 3 deg of its passive rest angles (0 deg: the resting
     * posture, scenes/hand/passive_recipe.tsv) against gravity, palm vertical. */
    for (int d = 0; d < 4; d++) {
        snprintf(q0, sizeof q0, "%s@0", dof[d]);
        if (fabs(get("FDS", q0)) > 3.0)
            fail_msg("relaxed thumb %s = %.2f deg, more than 3 deg from rest", dof[d], get("FDS", q0));
    }
}

static void test_finger(void **state)
{
    (void)state;
    run_scene("finger");
    for (int c = 1; c <= 13; c++) {
        char cn[8];
        snprintf(cn, sizeof cn, "%d", c);
        static const char *const q[] = {"MCP", "PIP", "DIP", "MCP_add", "objective", "alternatives", "EI"};
        for (int k = 0; k < 7; k++) assert_non_null(find(cn, q[k]));
        double bound = c >= 10 ? 40 : 100;
        const char *mus[] = {"FDS", "EI", "EDC", "PI1"};
        for (int k = 0; k < 4; k++) {
            const struct row *r = find(cn, mus[k]);
            if (r) assert_true(r->v <= bound + 1e-6);
        }
        /* the objective is the squared distance of the reported posture from the case's target (the
         * paper's Table 5: tip pinch thin 40/45/15, thick 20/25/15, reciprocal 90/0/0 deg) */
        static const double T[3][3] = {{40, 45, 15}, {20, 25, 15}, {90, 0, 0}};
        const double *t = T[c <= 3 ? 0 : c <= 6 ? 1 : 2];
        double e = 0;
        static const char *const j[] = {"MCP", "PIP", "DIP"};
        for (int k = 0; k < 3; k++) e += (get(cn, j[k]) - t[k]) * (get(cn, j[k]) - t[k]);
        assert_float_equal(get(cn, "objective"), e, 1e-3 * (1 + e));
    }
    assert_null(find("4", "FDS")); /* only the muscles the case uses */
    check_common(100);
}

static void test_lateral_pinch(void **state)
{
    (void)state;
    run_scene("lateral_pinch");
    static const char *const q[] = {"force", "friction", "CMC_flex", "CMC_add", "MP", "IP", "ip_stable"};
    const char *cases[] = {"fused_AdP_0", "fused_AdP_40", "fused_FPL_0", "fused_FPL_20", "alternative", "optimized"};
    for (int c = 0; c < 6; c++)
        for (int k = 0; k < 7; k++) assert_non_null(find(cases[c], q[k]));
    for (int i = 0; i < nrows; i++)
        if (!strcmp(rows[i].q, "friction")) assert_true(rows[i].v <= 0.5 * get(rows[i].cas, "force") * 1.05 + 1e-6);
    assert_float_equal(get("fused_AdP_20", "IP"), 20, 0.5); /* the fused joint holds its angle */
    /* The pinch forces, pinned: the figures of tests/reference/lateral_pinch.tsv (made from commit 757eac2,
     * tests/reference/CHANGES.md), within its tolerance for N (1e-5 relative). The README once quoted
     * other forces for these cases and nothing noticed when they drifted; a change that moves them on purpose
     * regenerates the references, says why in CHANGES.md and updates these lines with the same figures. */
    static const struct {
        const char *cas, *q;
        double N;
    } pin[] = {
        {"optimized", "force", 18.3867},    {"optimized", "static_force", 20.7522}, {"alternative", "force", 13.4268},
        {"fused_FPL_0", "force", 8.2744},   {"fused_FPL_40", "force", 7.67401},     {"fused_AdP_0", "force", 10.3287},
        {"fused_AdP_40", "force", 10.8556},
    };
    for (size_t k = 0; k < sizeof pin / sizeof pin[0]; k++)
        if (fabs(get(pin[k].cas, pin[k].q) - pin[k].N) > 1e-5 * pin[k].N)
            fail_msg("lateral_pinch %s %s = %g N, pinned at %g N", pin[k].cas, pin[k].q, get(pin[k].cas, pin[k].q),
                     pin[k].N);
    /* the optimizer's static force is the force of its pattern in the frictionless static model; the settle,
     * in which friction takes part, ends below it (docs/experiments.md, "How to read it") */
    assert_true(get("optimized", "force") < get("optimized", "static_force"));
    check_common(100);
}

static void test_palmar_fixed(void **state)
{
    (void)state;
    run_scene("palmar_fixed");
    static const double d[] = {4, 6, 8}, mass[] = {0.3, 0.9, 1.8};
    for (int i = 0; i < 3; i++)
        for (int lim = 0; lim < 2; lim++) {
            double prev = -1;
            for (int k = 0; k < 3; k++) {
                char cn[64];
                snprintf(cn, sizeof cn, "d%g_m%g_lim%d", d[i], mass[k], lim ? 40 : 100);
                double total = get(cn, "FDS") + get(cn, "FDP");
                assert_true(total >= prev - 1e-6); /* heavier never needs less */
                prev = total;
                double N = 1.4 * mass[k] * 9.80665 / (4 * 0.5);
                /* A case whose static balance converged holds exactly the required force when feasible. One
                 * that did not converge says so (a residual below 1e-3 N m: the pad law's step where a pad
                 * starts touching leaves no exact balance) and then holds at least the required force. */
                if (get(cn, "converged") == 1) {
                    /* where the relaxed finger already presses harder than needed (no activation), the
                     * force is the passive grip, at least N; otherwise the search stops at N */
                    if (get(cn, "feasible") == 1 && total > 0.1) assert_float_equal(get(cn, "force"), N, 0.01 * N);
                    else if (get(cn, "feasible") == 1) assert_true(get(cn, "force") >= N * 0.99);
                    else assert_true(get(cn, "force") < N);
                } else {
                    assert_true(get(cn, "residual") > 1e-6 && get(cn, "residual") < 1e-3);
                    if (get(cn, "feasible") == 1) assert_true(get(cn, "force") >= N * 0.99);
                }
                assert_true(get(cn, "FDS") <= (lim ? 40 : 100) + 1e-6);
            }
        }
    check_common(100);
}

/* The shipped scene: every case reports every quantity, and a case that succeeds has its object at rest
 * before the end (success requires it at the end; settle_time is when it came to rest). Which cases succeed
 * and which fail is the model's answer, pinned with every other figure by tests/reference/palmar_dynamic.tsv
 * (make test-reference). The known answer: a cylinder out of reach (tests/scenes/palmar_out_of_reach.cfg) is
 * never touched, so it stays exactly where it stood, at rest from the start, with no grip and no success. */
static void test_palmar_dynamic(void **state)
{
    (void)state;
    run_scene("palmar_dynamic");
    static const char *const q[] = {"success", "X", "Y", "grip", "residual_moment", "settle_time"};
    int succeeded = 0;
    for (int c = 1; c <= 8; c++) {
        char cn[8];
        snprintf(cn, sizeof cn, "%d", c);
        for (int k = 0; k < 6; k++) assert_non_null(find(cn, q[k]));
        if (get(cn, "success") == 1) {
            succeeded++;
            assert_true(get(cn, "settle_time") < 2.0);
        }
    }
    assert_true(succeeded > 0 && succeeded < 8); /* the scene shows both outcomes */
    check_common(100);

    run_scene("tests/scenes/palmar_out_of_reach.cfg");
    assert_float_equal(get("out_of_reach", "success"), 0, 0);
    assert_float_equal(get("out_of_reach", "grip"), 0, 0);
    assert_float_equal(get("out_of_reach", "X"), 30.0, 1e-4);
    assert_float_equal(get("out_of_reach", "Y"), 4.8, 1e-4);
    assert_float_equal(get("out_of_reach", "settle_time"), 0, 0);
    check_common(100);
}

static void test_darling_cole(void **state)
{
    (void)state;
    run_scene("darling_cole");
    /* The interaction-torque effect as the experiment states it: while the PIP flexes (by tens of degrees in
     * the first 100 ms), the MCP first moves below its starting angle, early (within the first 50 ms). The
     * dip's size depends on the passive damping, an estimate (scenes/hand/passive.md): asserted only as
     * "below the start". */
    double mcp0 = get("FDS_step", "MCP_start"), pip0 = get("FDS_step", "PIP_start");
    assert_true(get("FDS_step", "PIP_max") > pip0 + 30);
    assert_true(get("FDS_step", "MCP_min") < mcp0 - 1e-3);
    assert_true(get("FDS_step", "MCP_min_time") > 0 && get("FDS_step", "MCP_min_time") < 0.05);
    assert_true(get("FDS_step", "MCP_max") > mcp0 + 30); /* then the FDS flexes the MCP too */
    assert_int_equal(nrows, 7);
    check_common(100);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_isometric),    cmocka_unit_test(test_sensitivity),
        cmocka_unit_test(test_finger),       cmocka_unit_test(test_lateral_pinch),
        cmocka_unit_test(test_palmar_fixed), cmocka_unit_test(test_palmar_dynamic),
        cmocka_unit_test(test_darling_cole),
    };
    return cmocka_run_group_tests_name("experiments", tests, setup, teardown);
}
