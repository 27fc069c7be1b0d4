/* test_parallel.c: position optimization says where its answer is not unique (exp_optim.c,
 * parallel_split) and offers the seed paper's own objective (Eq. 3, position error only).
 *  - finger case 4 (EI, EDC and PI1 toward MCP 20, PIP 25, DIP 15 deg): EI_EDC_total is the sum of the
 *    reported EI and EDC, the reported EI lies in [EI_min, EI_max], and because the two act almost in
 *    parallel the split can move over at least half of the total at the same objective;
 *  - the same case with objective = "position" (no effort term, no minimum-effort stage) reaches a
 *    position error no worse than the default's beyond quality_tol (1 deg^2): the effort tie-break
 *    only chooses among solutions of the best quality;
 *  - an objective that is not one of the two is refused at its line.
 * Runs the built binary ($HANDSIM, default ./build/handsim). */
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
    return make_tmp(tmp, sizeof tmp, "parallel") ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    remove_tree(tmp);
    return 0;
}

#define CASE4                                                                                          \
    "cases = ( { name = \"4\"; target_deg = { MCP = 20.0; PIP = 25.0; DIP = 15.0; }; act_max = 1.0;\n" \
    "  muscles = [\"EI\", \"EDC\", \"PI1\"]; } );\n"

static char *run_finger(const char *name, const char *extra, int want_rc)
{
    char scene[400], out[400], err[400], res[500], text[1000];
    snprintf(scene, sizeof scene, "%s/%s.cfg", tmp, name);
    snprintf(out, sizeof out, "%s/%s", tmp, name);
    snprintf(err, sizeof err, "%s/%s.err", tmp, name);
    snprintf(text, sizeof text, "experiment = \"finger\";\n@include \"hand/default.cfg\"\n%s" CASE4, extra);
    write_text_or_fail(scene, text);
    const char *args[] = {"run", scene, "-o", out, "-q", NULL};
    int rc = handsim_run(args, err, 300);
    if (rc != want_rc) {
        char *e = read_all(err, NULL);
        print_error("%s: exit %d: %s\n", name, rc, e ? e : "");
        free(e);
    }
    assert_int_equal(rc, want_rc);
    snprintf(res, sizeof res, "%s", want_rc == 0 ? out : err);
    if (want_rc == 0) strncat(res, "/results.tsv", sizeof res - strlen(res) - 1);
    char *t = read_all(res, NULL);
    assert_non_null(t);
    return t;
}

static double value(const char *tsv, const char *q)
{
    char key[80];
    snprintf(key, sizeof key, "\t4\t%s\t", q);
    const char *p = strstr(tsv, key);
    if (!p) print_error("no %s\n", q);
    assert_non_null(p);
    return strtod(p + strlen(key), NULL);
}

static void test_split_range_and_eq3(void **state)
{
    (void)state;
    char *d = run_finger("default", "", 0);
    double ei = value(d, "EI"), edc = value(d, "EDC"), total = value(d, "EI_EDC_total");
    double lo = value(d, "EI_min"), hi = value(d, "EI_max");
    assert_float_equal(total, ei + edc, 2e-3);
    assert_true(lo <= ei + 1e-9 && ei <= hi + 1e-9);
    assert_true(total > 1);              /* the extensors do work in this case */
    assert_true(hi - lo >= 0.5 * total); /* nearly parallel: the split is largely free */
    char *p = run_finger("eq3", "objective = \"position\";\n", 0);
    assert_true(value(p, "objective") <= value(d, "objective") + 1.0);
    char *bad = run_finger("bad", "objective = \"effort\";\n", 2);
    assert_non_null(strstr(bad, ":3: objective:"));
    free(d);
    free(p);
    free(bad);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_split_range_and_eq3, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
