/* test_object_keys.c: no object key is silently ignored (experiment.c, check_object_keys). For every
 * experiment, a scene whose object carries a key that the experiment does not read is refused by
 * `handsim check` with exit 2 at that key's line ("file:line: object.KEY: EXP does not use this key");
 * and palmar_fixed honours the keys it reads (its pads, which it once replaced by all six). Runs the
 * built binary ($HANDSIM, default ./build/handsim). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include "handsim_run.h"
#include <math.h>

static char tmp[256];

static int setup(void **state)
{
    (void)state;
    return make_tmp(tmp, sizeof tmp, "objkeys") ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    remove_tree(tmp);
    return 0;
}

/* `handsim check` of text: exit 2, and stderr names line `line` and `key` with "EXP does not use". */
static void refused_at(const char *name, const char *text, int line, const char *key, const char *exp)
{
    char scene[400], err[400], want[700];
    snprintf(scene, sizeof scene, "%s/%s.cfg", tmp, name);
    snprintf(err, sizeof err, "%s/%s.err", tmp, name);
    write_text_or_fail(scene, text);
    const char *args[] = {"check", scene, NULL};
    int rc = handsim_run(args, err, 120);
    char *e = read_all(err, NULL);
    snprintf(want, sizeof want, "%s:%d: %s: %s does not use this key", scene, line, key, exp);
    if (rc != 2 || !e || !strstr(e, want))
        print_error("%s: exit %d, wanted \"%s\", got: %s\n", name, rc, want, e ? e : "");
    assert_int_equal(rc, 2);
    assert_non_null(e);
    assert_non_null(strstr(e, want));
    free(e);
}

#define HAND "@include \"hand/default.cfg\"\n"

static void test_experiments_without_an_object_refuse_one(void **state)
{
    (void)state;
    refused_at("iso",
               "experiment = \"isometric\";\n" HAND "object = { kind = \"fixed_cylinder\";\n"
               "  diameter_cm = 4.0; length_cm = 12.0; };\n",
               3, "object.kind", "isometric");
    refused_at("sens", "experiment = \"sensitivity\";\n" HAND "object = {\n  diameter_cm = 4.0; };\n", 4,
               "object.diameter_cm", "sensitivity");
    refused_at("dc", "experiment = \"darling_cole\";\n" HAND "object = { mass_kg = 0.3; };\n", 3, "object.mass_kg",
               "darling_cole");
    refused_at("finger",
               "experiment = \"finger\";\n" HAND
               "cases = ( { name = \"tip\"; muscles = [\"FDS\", \"EI\"]; target_deg = { MCP = 45.0; };\n"
               "  object = { x_cm = 3.0; }; } );\n",
               4, "object.x_cm", "finger");
}

static void test_palmar_fixed_refuses_a_placement(void **state)
{
    (void)state;
    /* it places the cylinder against the thumb and the web space itself: x_cm, y_cm are not read */
    refused_at("pf",
               "experiment = \"palmar_fixed\";\n" HAND
               "object = { kind = \"fixed_cylinder\"; length_cm = 12.0; z_cm = 2.0; };\n"
               "cases = ( { name = \"a\"; object = { diameter_cm = 4.0; mass_kg = 0.3;\n"
               "    x_cm = 9.5; }; } );\n",
               5, "object.x_cm", "palmar_fixed");
    refused_at("pf_lat",
               "experiment = \"palmar_fixed\";\n" HAND
               "object = { kind = \"fixed_cylinder\"; length_cm = 12.0; lateral_pad = true; };\n"
               "cases = ( { name = \"a\"; object = { diameter_cm = 4.0; mass_kg = 0.3; }; } );\n",
               3, "object.lateral_pad", "palmar_fixed");
}

static void test_palmar_dynamic_and_lateral_and_simulate_refuse_other_kinds_keys(void **state)
{
    (void)state;
    refused_at(
        "pd",
        "experiment = \"palmar_dynamic\";\n" HAND
        "object = { kind = \"free_cylinder\"; length_cm = 12.0; z_cm = 2.0;\n  normal = [0.0, 0.0, 1.0]; };\n"
        "cases = ( { name = \"1\"; object = { diameter_cm = 4.0; mass_kg = 0.3; x_cm = 9.5; y_cm = 3.8; }; } );\n",
        4, "object.normal", "palmar_dynamic");
    refused_at("lp",
               "experiment = \"lateral_pinch\";\n" HAND
               "object = { kind = \"plane\"; z_cm = 3.03; normal = [0.0, 0.0, 1.0]; lateral_pad = true;\n"
               "  diameter_cm = 4.0; };\n",
               4, "object.diameter_cm", "lateral_pinch");
    /* a fixed cylinder has no mass in simulate (only a free one moves) */
    refused_at("sim",
               "experiment = \"simulate\";\n" HAND "duration_s = 0.01;\n"
               "object = { kind = \"fixed_cylinder\"; diameter_cm = 4.0; length_cm = 12.0;\n"
               "  x_cm = 14.0; y_cm = 6.0; z_cm = 2.0; mass_kg = 0.3; };\n",
               5, "object.mass_kg", "simulate");
}

/* The FDS activation of palmar_fixed's case d6_m0.9_lim100 with the scene's pads, or with the web
 * index's distal pad left out of object.pads. */
static double fds_with(const char *name, const char *pads)
{
    char scene[400], out[400], err[400], res[500];
    snprintf(scene, sizeof scene, "%s/%s.cfg", tmp, name);
    snprintf(out, sizeof out, "%s/%s", tmp, name);
    snprintf(err, sizeof err, "%s/%s.err", tmp, name);
    char text[1200];
    snprintf(
        text, sizeof text,
        "experiment = \"palmar_fixed\";\n" HAND
        "object = { kind = \"fixed_cylinder\"; length_cm = 12.0; z_cm = 2.0; pads = [%s]; };\n"
        "cases = ( { name = \"d6_m0.9_lim100\"; object = { diameter_cm = 6.0; mass_kg = 0.9; }; act_max = 1.0; } );\n",
        pads);
    write_text_or_fail(scene, text);
    const char *args[] = {"run", scene, "-o", out, "-q", NULL};
    assert_int_equal(handsim_run(args, err, 300), 0);
    snprintf(res, sizeof res, "%s/results.tsv", out);
    char *t = read_all(res, NULL);
    assert_non_null(t);
    const char *p = strstr(t, "d6_m0.9_lim100\tFDS\t");
    assert_non_null(p);
    double v = strtod(p + strlen("d6_m0.9_lim100\tFDS\t"), NULL);
    free(t);
    return v;
}

static void test_palmar_fixed_honours_its_pads(void **state)
{
    (void)state;
    double all = fds_with("all", "\"web\", \"TPP\", \"TDP\", \"IPP\", \"IMP\", \"IDP\"");
    double no_idp = fds_with("no_idp", "\"web\", \"TPP\", \"TDP\", \"IPP\", \"IMP\"");
    /* 39.37 % with every pad (the shipped scene's figure); without the index's distal pad the grip
     * must come from the proximal and middle pads alone and the FDS needed changes (40.08 %, against
     * a bisection precision of 0.01 %): the key reaches the solve (it was replaced by all six before) */
    assert_true(fabs(all - 39.37) < 0.05);
    assert_true(isfinite(no_idp));
    assert_true(fabs(no_idp - all) > 0.1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_experiments_without_an_object_refuse_one, setup, teardown),
        cmocka_unit_test_setup_teardown(test_palmar_fixed_refuses_a_placement, setup, teardown),
        cmocka_unit_test_setup_teardown(test_palmar_dynamic_and_lateral_and_simulate_refuse_other_kinds_keys, setup,
                                        teardown),
        cmocka_unit_test_setup_teardown(test_palmar_fixed_honours_its_pads, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
