/* test_reference.c: the reference comparison (scripts/reference check, make test-reference) can fail,
 * and says which figure moved and which data file it hangs on.
 *
 * A copy of the data folder (muscles/ and scenes/) in a temporary folder, used through HANDSIM_DATA:
 *  - unchanged, the lateral pinch's reference holds (exit 0): the copy itself moves no figure;
 *  - with FPL's F0 in muscles/muscles.tsv raised by 1 % (through table.c's table_set and table_write, so
 *    every other byte of the table is the original's), the comparison fails (exit 1) naming the scene,
 *    the case that FPL drives (the pinch with the IP fused at 0 deg), its force with the reference's
 *    value and the new one, and muscles/muscles.tsv as a file that figure depends on and that changed
 *    since the reference was made.
 * And the figures the docs quote from the references (scripts/reference docs): a right one passes, a
 * wrong one fails naming the doc's line and the reference's value. And the case tolerances
 * (tests/reference/case_tolerances.tsv) that replace a unit's for the optimized pinch cases.
 * The binary is $HANDSIM's handsim-core beside it (tests/run-all sets HANDSIM), else build/handsim-core. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "handsim_run.h"
#include "table.h"

static char tmpdir[256];

static int setup(void **state)
{
    (void)state;
    (void)handsim_run; /* the comparison runs through the shell */
    if (!make_tmp(tmpdir, sizeof tmpdir, "reference")) return -1;
    char cmd[1024];
    snprintf(cmd, sizeof cmd, "mkdir -p '%s/data' && cp -R muscles scenes '%s/data/'", tmpdir, tmpdir);
    return system(cmd) == 0 ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    remove_tree(tmpdir);
    return 0;
}

/* scripts/reference check NAME with HANDSIM_DATA = the copy; its output into out[n]; the exit status. */
static int check_reference(const char *name, char *out, size_t n)
{
    char bin[600], cmd[2048], outpath[512];
    const char *h = getenv("HANDSIM");
    snprintf(bin, sizeof bin, "%s-core", h && h[0] ? h : "./build/handsim");
    snprintf(outpath, sizeof outpath, "%s/check.txt", tmpdir);
    snprintf(cmd, sizeof cmd, "HANDSIM_DATA='%s/data' BIN='%s' bash scripts/reference check %s >'%s' 2>&1", tmpdir, bin,
             name, outpath);
    return shell_capture(cmd, outpath, out, n);
}

/* The value cell of (case, quantity) in tests/reference/NAME.tsv, as text (a static buffer). */
static const char *reference_value(const char *name, const char *cas, const char *quantity)
{
    static char value[64];
    char path[256], line[512], c[64], q[64], v[64];
    snprintf(path, sizeof path, "tests/reference/%s.tsv", name);
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    value[0] = '\0';
    while (fgets(line, sizeof line, f))
        if (sscanf(line, "%*[^\t]\t%63[^\t]\t%63[^\t]\t%63[^\t]", c, q, v) == 3 && !strcmp(c, cas) &&
            !strcmp(q, quantity))
            snprintf(value, sizeof value, "%s", v);
    fclose(f);
    if (!value[0]) fail_msg("%s has no case %s, quantity %s", path, cas, quantity);
    return value;
}

/* Multiply muscle abbr's F0_N in the copy's muscles/muscles.tsv by factor. */
static void scale_f0(const char *abbr, double factor)
{
    char path[512];
    snprintf(path, sizeof path, "%s/data/muscles/muscles.tsv", tmpdir);
    struct table *t = NULL;
    struct hs_error err = {0};
    assert_int_equal(table_load(path, &t, &err), HS_OK);
    int ca = table_col(t, "abbr", &err), cf = table_col(t, "F0_N", &err);
    assert_true(ca >= 0 && cf >= 0);
    int r = table_find(t, ca, abbr);
    assert_true(r >= 0);
    double f0 = 0;
    assert_int_equal(table_double(t, r, cf, &f0, &err), HS_OK);
    char cell[64];
    snprintf(cell, sizeof cell, "%.10g", f0 * factor);
    assert_int_equal(table_set(t, r, cf, cell, &err), HS_OK);
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(table_write(t, f), 0);
    assert_int_equal(fclose(f), 0);
    table_free(t);
}

static void test_one_percent_of_one_muscle_fails_the_reference(void **state)
{
    (void)state;
    char out[16384];
    int st = check_reference("lateral_pinch", out, sizeof out);
    if (st != 0) fail_msg("the unchanged copy of the data does not hold the reference (exit %d):\n%s", st, out);

    scale_f0("FPL", 1.01);
    st = check_reference("lateral_pinch", out, sizeof out);
    if (st != 1) fail_msg("FPL's F0 1 %% higher: exit %d, expected 1:\n%s", st, out);
    /* the figure: the scene, the pinch that FPL drives with the IP fused at 0 deg, its force, and the
     * reference's value of it (read from the reference itself) */
    char want[256];
    snprintf(want, sizeof want, "lateral_pinch: case fused_FPL_0, force: %s N in the reference, ",
             reference_value("lateral_pinch", "fused_FPL_0", "force"));
    if (!strstr(out, want)) fail_msg("no line '%s...':\n%s", want, out);
    if (!strstr(out, " N now (")) fail_msg("the new value is not named with its unit:\n%s", out);
    /* and the data file, marked as the one that moved */
    if (!strstr(out, "muscles/muscles.tsv (changed since the reference)"))
        fail_msg("muscles/muscles.tsv is not named as a changed file the figure depends on:\n%s", out);
    if (strstr(out, "muscles/tendons.tsv (changed")) fail_msg("an unchanged table is called changed:\n%s", out);
}

/* scripts/reference docs FILE: its output into out[n]; the exit status. */
static int check_doc(const char *doc, char *out, size_t n)
{
    char cmd[2048], outpath[512];
    snprintf(outpath, sizeof outpath, "%s/docs.txt", tmpdir);
    snprintf(cmd, sizeof cmd, "bash scripts/reference docs '%s' >'%s' 2>&1", doc, outpath);
    return shell_capture(cmd, outpath, out, n);
}

/* A figure a doc quotes with a ref marker must be the reference's value to the digits quoted: the
 * optimized lateral pinch's force, rounded to 0.1 N, passes; the same figure 1 % higher fails, naming the
 * doc's line and the reference's value; so does a marker naming a row the reference does not have. */
static void test_quoted_figures_are_checked(void **state)
{
    (void)state;
    const char *v = reference_value("lateral_pinch", "optimized", "force");
    double ref = strtod(v, NULL);
    char doc[512], text[512], out[4096];
    snprintf(doc, sizeof doc, "%s/quote.md", tmpdir);
    snprintf(text, sizeof text, "# a doc\n\nThe pinch settles at %.1f N<!-- ref lateral_pinch optimized force -->.\n",
             ref);
    write_text_or_fail(doc, text);
    if (check_doc(doc, out, sizeof out) != 0) fail_msg("a right figure is refused:\n%s", out);
    snprintf(text, sizeof text, "# a doc\n\nThe pinch settles at %.1f N<!-- ref lateral_pinch optimized force -->.\n",
             ref * 1.01);
    write_text_or_fail(doc, text);
    assert_int_equal(check_doc(doc, out, sizeof out), 1);
    char want[600];
    snprintf(want, sizeof want, "%s:3: %.1f quotes lateral_pinch case optimized force, which is %s N", doc, ref * 1.01,
             v);
    if (!strstr(out, want)) fail_msg("expected '%s' in:\n%s", want, out);
    write_text_or_fail(doc, "x 1.0 N<!-- ref lateral_pinch no_such_case force -->\n");
    assert_int_equal(check_doc(doc, out, sizeof out), 1);
    assert_non_null(strstr(out, "does not have"));
}

/* compare.awk on a reference of two rows and a table made now, with the shipped tolerances.tsv and
 * case_tolerances.tsv: its exit status, its output into out[n]. */
static int compare_rows(const char *ref_rows, const char *now_rows, char *out, size_t n)
{
    char ref[512], now[512], text[2048], cmd[2048], outpath[512];
    const char *head = "experiment\tcase\tquantity\tvalue\tunit\n";
    snprintf(ref, sizeof ref, "%s/ref.tsv", tmpdir);
    snprintf(now, sizeof now, "%s/now.tsv", tmpdir);
    snprintf(outpath, sizeof outpath, "%s/compare.txt", tmpdir);
    snprintf(text, sizeof text, "%s%s", head, ref_rows);
    write_text_or_fail(ref, text);
    snprintf(text, sizeof text, "%s%s", head, now_rows);
    write_text_or_fail(now, text);
    snprintf(cmd, sizeof cmd,
             "awk -F'\t' -v name=key_pinch -v deps= -v cases=tests/reference/case_tolerances.tsv "
             "-f tests/reference/compare.awk tests/reference/tolerances.tsv '%s' '%s' >'%s' 2>&1",
             ref, now, outpath);
    return shell_capture(cmd, outpath, out, n);
}

/* The key pinch's optimized case is pinned by case_tolerances.tsv: its force within 20 % (4.46 -> 5.3 N,
 * 15.8 % of the larger, passes; -> 5.6 N, 20.4 %, fails and names the file), its muscle split not at all
 * (AdPt 0.007 -> 41.8 % passes) but still as a number (nan fails), its certificate exactly (converged
 * 1 -> 0 fails). A named case keeps its unit's 1e-5 (the same force 4.46096 -> 4.4611 N, 3e-5, fails). */
static void test_case_tolerances(void **state)
{
    (void)state;
    char out[4096];
    const char *force = "key_pinch\toptimized\tpinch_force\t4.46096\tN\n";
    const char *split = "key_pinch\toptimized\tAdPt\t0.007\tpct\n";
    char ref[256];
    snprintf(ref, sizeof ref, "%s%s", force, split);
    if (compare_rows(ref, ref, out, sizeof out) != 0) fail_msg("the reference against itself:\n%s", out);
    if (compare_rows(ref, "key_pinch\toptimized\tpinch_force\t5.3\tN\nkey_pinch\toptimized\tAdPt\t41.8\tpct\n", out,
                     sizeof out) != 0)
        fail_msg("a force within 20 %% and an unpinned split refused:\n%s", out);
    assert_int_equal(compare_rows(ref,
                                  "key_pinch\toptimized\tpinch_force\t5.6\tN\nkey_pinch\toptimized\tAdPt\t0.007\tpct\n",
                                  out, sizeof out),
                     1);
    if (!strstr(out, "case optimized, pinch_force: 4.46096 N in the reference, 5.6 N now") ||
        !strstr(out, "tolerance 0.2 relative or 0 N, case_tolerances.tsv"))
        fail_msg("a force 20.4 %% off is not reported with its case tolerance:\n%s", out);
    assert_int_equal(
        compare_rows(ref, "key_pinch\toptimized\tpinch_force\t4.46096\tN\nkey_pinch\toptimized\tAdPt\tnan\tpct\n", out,
                     sizeof out),
        1);
    assert_non_null(strstr(out, "AdPt: column 'value' reads 'nan'"));
    assert_int_equal(compare_rows("key_pinch\toptimized\tconverged\t1\tbool\n",
                                  "key_pinch\toptimized\tconverged\t0\tbool\n", out, sizeof out),
                     1);
    assert_int_equal(compare_rows("key_pinch\tfused_AdP_0\tpinch_force\t4.46096\tN\n",
                                  "key_pinch\tfused_AdP_0\tpinch_force\t4.4611\tN\n", out, sizeof out),
                     1);
    assert_non_null(strstr(out, "tolerance 1e-05 relative or 1e-06 N)"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_one_percent_of_one_muscle_fails_the_reference, setup, teardown),
        cmocka_unit_test_setup_teardown(test_quoted_figures_are_checked, setup, teardown),
        cmocka_unit_test_setup_teardown(test_case_tolerances, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
