/* test_output.c: the output contract's files (docs/experiments.md, output.h): results.tsv and table.md
 * contents, refusal of non-finite values and bad names, run.cfg, and the OpenSim trajectory files
 * (.mot, .sto, .csv) per case. The folder's staging, publication and signal cleanup are tested in
 * test_publish.c, the progress bar in test_progress.c. Every test works in its own mkdtemp folder under
 * /tmp, removed afterwards (output_fixture.h). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/types.h>
#include <sys/wait.h>

#include "output.h"
#include "output_fixture.h"

#define PI 3.14159265358979323846

/* ---- results.tsv ------------------------------------------------------------------------------- */

static void test_results_tsv_contract(void **state)
{
    struct fixture *f = *state;
    struct hs_error err = {0};
    struct out *o = out_begin(f->dir, "finger", &err);
    assert_non_null(o);
    assert_int_equal(out_result(o, "3", "MCP", 12.3, "deg", &err), 0);
    assert_int_equal(out_result(o, "3", "FDS", 41.25, "pct", &err), 0);
    assert_int_equal(out_result(o, "4", "MCP", -0.0, "deg", &err), 0);
    assert_int_equal(out_result(o, "4", "objective", 1.234567891e-7, "deg^2", &err), 0);
    assert_int_equal(out_result_count(o), 4);
    const char *c, *q, *u;
    double v;
    assert_int_equal(out_result_get(o, 1, &c, &q, &v, &u), 0);
    assert_string_equal(c, "3");
    assert_string_equal(q, "FDS");
    assert_true(v == 41.25);
    assert_string_equal(u, "pct");
    assert_int_equal(out_result_get(o, 4, &c, &q, &v, &u), -1);
    assert_int_equal(out_commit(o, &err), 0);

    char *text = slurp(f->dir, "results.tsv");
    char *lines[16];
    int n = split_lines(text, lines, 16);
    assert_int_equal(n, 5);
    assert_string_equal(lines[0], "experiment\tcase\tquantity\tvalue\tunit");
    static const char *const want_case[4] = {"3", "3", "4", "4"};
    static const char *const want_q[4] = {"MCP", "FDS", "MCP", "objective"};
    static const char *const want_u[4] = {"deg", "pct", "deg", "deg^2"};
    static const double want_v[4] = {12.3, 41.25, 0.0, 1.234567891e-7};
    for (int i = 0; i < 4; i++) {
        char *fl[8];
        assert_int_equal(split_fields(lines[i + 1], '\t', fl, 8), 5);
        assert_string_equal(fl[0], "finger");
        assert_string_equal(fl[1], want_case[i]);
        assert_string_equal(fl[2], want_q[i]);
        char *end;
        double got = strtod(fl[3], &end);
        assert_true(*end == '\0');
        assert_true(fabs(got - want_v[i]) <= 5e-6 * fabs(want_v[i])); /* %.6g: half a unit in the 6th digit */
        assert_string_equal(fl[4], want_u[i]);
    }
    free(text);
    text = slurp(f->dir, "results.tsv");
    assert_non_null(strstr(text, "finger\t4\tMCP\t0\tdeg\n")); /* -0 reads as 0 */
    assert_non_null(strstr(text, "finger\t4\tobjective\t1.23457e-07\tdeg^2\n"));
    free(text);
    assert_true(exists_in(f->dir, "table.md"));
    assert_no_leftovers(f);
}

static void test_bad_names_refused(void **state)
{
    struct fixture *f = *state;
    struct hs_error err = {0};
    struct out *o = out_begin(f->dir, "finger", &err);
    assert_non_null(o);
    assert_int_equal(out_result(o, "a\tb", "MCP", 1, "deg", &err), HS_EINPUT);
    assert_int_equal(out_result(o, "a", "MC\nP", 1, "deg", &err), HS_EINPUT);
    assert_int_equal(out_result(o, "a", "MCP", 1, "de\rg", &err), HS_EINPUT);
    assert_int_equal(out_result(o, "a", "", 1, "deg", &err), HS_EINPUT);
    assert_int_equal(out_result_count(o), 0);
    /* the same figure twice, and one quantity in two units, would make the table ambiguous */
    assert_int_equal(out_result(o, "a", "MCP", 1, "deg", &err), 0);
    assert_int_equal(out_result(o, "a", "MCP", 2, "deg", &err), HS_EINPUT);
    assert_int_equal(out_result(o, "b", "MCP", 2, "rad", &err), HS_EINPUT);
    assert_int_equal(out_result_count(o), 1);
    out_abort(o);
    assert_false(exists(f->dir));
    assert_no_leftovers(f);
}

static void test_nan_refused_nothing_published(void **state)
{
    struct fixture *f = *state;
    struct hs_error err = {0};
    struct out *o = out_begin(f->dir, "palmar_fixed", &err);
    assert_non_null(o);
    assert_int_equal(out_result(o, "d6_m0.9_lim40", "FDS", 30.0, "pct", &err), 0);
    assert_int_equal(out_result(o, "d6_m0.9_lim40", "force", NAN, "N", &err), HS_ENUMERIC);
    assert_int_equal(err.status, HS_ENUMERIC);
    assert_non_null(strstr(err.msg, "d6_m0.9_lim40"));
    assert_non_null(strstr(err.msg, "force"));
    assert_non_null(strstr(err.file, "results.tsv"));
    assert_int_equal(out_result(o, "d4_m0.3_lim100", "FDS", INFINITY, "pct", &err), HS_ENUMERIC);
    assert_int_equal(out_result(o, "d4_m0.3_lim100", "FDS", -INFINITY, "pct", &err), HS_ENUMERIC);
    assert_int_equal(out_result_count(o), 1);
    /* the caller ends a failed run with out_abort: nothing is published */
    out_abort(o);
    assert_false(exists(f->dir));
    assert_no_leftovers(f);
}

/* ---- table.md ------------------------------------------------------------------------------------ */

static void test_table_layout_2x2(void **state)
{
    struct fixture *f = *state;
    struct hs_error err = {0};
    struct out *o = out_begin(f->dir, "palmar_dynamic", &err);
    assert_non_null(o);
    out_set_table_text(o, "Palmar grasp", "Grip force of the index finger.");
    assert_int_equal(out_result(o, "5", "grip", 4.56789, "N", &err), 0);
    assert_int_equal(out_result(o, "5", "X", -1.25, "cm", &err), 0);
    assert_int_equal(out_result(o, "6", "grip", 12345.678, "N", &err), 0);
    assert_int_equal(out_result(o, "6", "X", 0.001234567, "cm", &err), 0);
    const char *want = "# Palmar grasp\n"
                       "\n"
                       "| case | grip (N) | X (cm) |\n"
                       "|---|---|---|\n"
                       "| 5 | 4.568 | -1.25 |\n"
                       "| 6 | 1.235e+04 | 0.001235 |\n"
                       "\n"
                       "Grip force of the index finger.\n";
    char *mem = NULL;
    size_t memn = 0;
    FILE *ms = open_memstream(&mem, &memn);
    assert_non_null(ms);
    out_print_table(o, ms);
    fclose(ms);
    assert_string_equal(mem, want);
    free(mem);
    assert_int_equal(out_commit(o, &err), 0);
    char *text = slurp(f->dir, "table.md");
    assert_string_equal(text, want); /* the file and the terminal show the same text */
    free(text);
}

static void test_table_missing_cell_and_order(void **state)
{
    struct fixture *f = *state;
    struct hs_error err = {0};
    struct out *o = out_begin(f->dir, "lateral_pinch", &err);
    assert_non_null(o);
    /* no title: the experiment's name heads the table; no note: nothing below it */
    assert_int_equal(out_result(o, "fused_AdP_0", "force", 10, "N", &err), 0);
    assert_int_equal(out_result(o, "optimized", "ip_stable", 1, "bool", &err), 0);
    assert_int_equal(out_result(o, "optimized", "force", 20, "N", &err), 0);
    assert_int_equal(out_result(o, "fused_AdP_0", "rank", 2, "", &err), 0);
    assert_int_equal(out_commit(o, &err), 0);
    char *text = slurp(f->dir, "table.md");
    assert_string_equal(text, "# lateral_pinch\n"
                              "\n"
                              "| case | force (N) | ip_stable (bool) | rank |\n"
                              "|---|---|---|---|\n"
                              "| fused_AdP_0 | 10 |  | 2 |\n"
                              "| optimized | 20 | 1 |  |\n");
    free(text);
}

static void test_record(void **state)
{
    struct fixture *f = *state;
    struct hs_error err = {0};
    struct out *o = out_begin(f->dir, "finger", &err);
    assert_non_null(o);
    assert_int_equal(out_record(o, "experiment = \"finger\";\ndt_s = 1e-4;", "0.1.0", "abc1234", &err), 0);
    assert_int_equal(out_commit(o, &err), 0);
    char *text = slurp(f->dir, "run.cfg");
    assert_true(strncmp(text, "# handsim 0.1.0 (git abc1234)\n", 30) == 0);
    assert_non_null(strstr(text, "experiment = \"finger\";\ndt_s = 1e-4;\n"));
    /* every line that is not the scene is a comment */
    char *lines[16];
    int n = split_lines(text, lines, 16);
    assert_int_equal(n, 4);
    assert_true(lines[0][0] == '#' && lines[1][0] == '#');
    free(text);
}

/* ---- trajectories -------------------------------------------------------------------------------- */

static void test_mot_sto_csv(void **state)
{
    struct fixture *f = *state;
    struct hs_error err = {0};
    struct out *o = out_begin(f->dir, "darling_cole", &err);
    assert_non_null(o);
    /* a known motion: MCP_flex = (pi/2 rad per ms) t, its speed pi/2 / 0.001 s = 1570.796 rad/s; PIP_flex
     * at -pi/6 rad at rest */
    const char *names[4] = {"MCP_flex", "force_FDS_N", "PIP_flex", "MCP_flex"};
    const enum traj_kind kinds[4] = {TRAJ_ANGLE_RAD, TRAJ_OTHER, TRAJ_ANGLE_RAD, TRAJ_SPEED_RAD_S};
    const char *states[4] = {"/jointset/MCP/MCP_flex", NULL, "/jointset/PIP/PIP_flex", "/jointset/MCP/MCP_flex"};
    struct traj *t = traj_begin_states(o, NULL, 4, names, kinds, states, TRAJ_ALL, &err);
    assert_non_null(t);
    const int nrows = 7;
    for (int i = 0; i < nrows; i++) {
        double v[4] = {PI / 2 * i, 10.0 * i, -PI / 6, PI / 2 / 0.001};
        assert_int_equal(traj_row(t, 0.001 * i, v, &err), 0);
    }
    assert_int_equal(traj_end(t, &err), 0);
    assert_int_equal(out_commit(o, &err), 0);

    char *text = slurp(f->dir, "trajectory.mot");
    char *lines[32];
    int n = split_lines(text, lines, 32);
    assert_int_equal(n, 7 + nrows);
    assert_string_equal(lines[0], "trajectory");
    assert_string_equal(lines[1], "version=1");
    int rows = -1, cols = -1;
    assert_int_equal(sscanf(lines[2], "nRows=%d", &rows), 1);
    assert_int_equal(sscanf(lines[3], "nColumns=%d", &cols), 1);
    assert_int_equal(rows, nrows);
    assert_int_equal(rows, n - 7); /* as many data rows as the header says */
    assert_string_equal(lines[4], "inDegrees=yes");
    assert_string_equal(lines[5], "endheader");
    char *fl[8];
    assert_int_equal(split_fields(lines[6], '\t', fl, 8), cols);
    assert_int_equal(cols, 3);
    assert_string_equal(fl[0], "time");
    assert_string_equal(fl[1], "MCP_flex");
    assert_string_equal(fl[2], "PIP_flex");
    for (int i = 0; i < nrows; i++) {
        assert_int_equal(split_fields(lines[7 + i], '\t', fl, 8), cols);
        assert_true(fabs(strtod(fl[0], NULL) - 0.001 * i) < 1e-12);
        assert_true(fabs(strtod(fl[1], NULL) - 90.0 * i) < 1e-6); /* degrees */
        assert_true(fabs(strtod(fl[2], NULL) - -30.0) < 1e-6);
    }
    free(text);

    /* the .sto: OpenSim states in SI (inDegrees=no is true of it): values in rad, speeds in rad/s, under
     * the state names; the force column is not a state and stays in the .csv */
    text = slurp(f->dir, "trajectory.sto");
    n = split_lines(text, lines, 32);
    assert_int_equal(n, 7 + nrows);
    assert_string_equal(lines[2], "nRows=7");
    assert_string_equal(lines[3], "nColumns=4");
    assert_string_equal(lines[4], "inDegrees=no");
    assert_string_equal(lines[5], "endheader");
    assert_string_equal(lines[6], "time\t/jointset/MCP/MCP_flex/value\t/jointset/PIP/PIP_flex/value\t"
                                  "/jointset/MCP/MCP_flex/speed");
    for (int i = 1; i < nrows; i++) {
        assert_int_equal(split_fields(lines[7 + i], '\t', fl, 8), 4);
        assert_true(fabs(strtod(fl[1], NULL) - PI / 2 * i) < 1e-6 * i); /* rad */
        assert_true(fabs(strtod(fl[2], NULL) - -PI / 6) < 1e-6);
        assert_true(fabs(strtod(fl[3], NULL) - 1570.796) < 1e-3); /* rad/s */
    }
    free(text);

    text = slurp(f->dir, "trajectory.csv");
    n = split_lines(text, lines, 32);
    assert_int_equal(n, 1 + nrows);
    assert_string_equal(lines[0], "time_s,MCP_flex_deg,force_FDS_N,PIP_flex_deg,MCP_flex_rate_deg_s");
    assert_int_equal(split_fields(lines[2], ',', fl, 8), 5);
    assert_true(fabs(strtod(fl[1], NULL) - 90.0) < 1e-6);
    assert_true(strtod(fl[2], NULL) == 10.0);
    assert_true(fabs(strtod(fl[4], NULL) - 90000.0) < 0.1); /* deg/s: 90 deg per ms */
    free(text);
}

static void test_traj_per_case_and_refusals(void **state)
{
    struct fixture *f = *state;
    struct hs_error err = {0};
    struct out *o = out_begin(f->dir, "palmar_dynamic", &err);
    assert_non_null(o);
    const char *names[2] = {"MCP_flex", "act_FDS"};
    const enum traj_kind kinds[2] = {TRAJ_ANGLE_RAD, TRAJ_OTHER};
    struct traj *t = traj_begin(o, "5", 2, names, kinds, &err);
    assert_non_null(t);
    double v[2] = {0.5, NAN};
    assert_int_equal(traj_row(t, 0.25, v, &err), HS_ENUMERIC);
    assert_string_equal(err.key, "act_FDS");
    assert_non_null(strstr(err.msg, "act_FDS"));
    assert_non_null(strstr(err.msg, "t=0.25"));
    v[1] = 0.3;
    assert_int_equal(traj_row(t, INFINITY, v, &err), HS_ENUMERIC);
    assert_string_equal(err.key, "time_s");
    assert_int_equal(traj_row(t, 0.25, v, &err), 0);
    assert_int_equal(traj_row(t, 0.1, v, &err), HS_EINTERNAL); /* time backwards */
    /* a second trajectory for the same case would overwrite the first */
    assert_null(traj_begin(o, "5", 2, names, kinds, &err));
    assert_int_equal(err.status, HS_EINPUT);
    assert_null(traj_begin(o, "a/b", 2, names, kinds, &err));
    const char *bad[2] = {"MCP flex", "x"};
    assert_null(traj_begin(o, "6", 2, bad, kinds, &err));
    const char *dup[2] = {"MCP_flex_deg", "MCP_flex"};
    const enum traj_kind dk[2] = {TRAJ_OTHER, TRAJ_ANGLE_RAD};
    assert_null(traj_begin(o, "7", 2, dup, dk, &err)); /* both would be MCP_flex_deg in the .csv */
    assert_int_equal(traj_end(t, &err), 0);
    assert_int_equal(out_commit(o, &err), 0);
    assert_true(exists_in(f->dir, "trajectory_5.csv"));
    assert_true(exists_in(f->dir, "trajectory_5.mot"));
    assert_true(exists_in(f->dir, "trajectory_5.sto"));
    assert_false(exists_in(f->dir, "trajectory.csv"));
    char *text = slurp(f->dir, "trajectory_5.mot");
    assert_true(strncmp(text, "trajectory_5\nversion=1\nnRows=1\nnColumns=2\n", 40) == 0);
    free(text);
}

/* A long trajectory is streamed to its files, not held in memory: 400 000 rows of 4 columns (16 MB
 * as doubles) raise the peak resident size of a child by less than 4 MB, and the files hold every
 * row (the .mot's nRows, the .csv's line count). */
static void test_trajectory_streams(void **state)
{
    struct fixture *f = *state;
    enum { NROWS = 400000 };
    fflush(NULL);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        struct hs_error err = {0};
        struct out *o = out_begin(f->dir, "simulate", &err);
        const char *names[4] = {"MCP_flex", "PIP_flex", "act_FDS", "force_FDS_N"};
        const enum traj_kind kinds[4] = {TRAJ_ANGLE_RAD, TRAJ_ANGLE_RAD, TRAJ_OTHER, TRAJ_OTHER};
        struct traj *t = o ? traj_begin(o, "", 4, names, kinds, &err) : NULL;
        if (!t) _exit(40);
        struct rusage before, after;
        getrusage(RUSAGE_SELF, &before);
        for (int r = 0; r < NROWS; r++) {
            double v[4] = {0.001 * r, 0.5, 0.25, 10.0 + r};
            if (traj_row(t, 0.001 * r, v, &err)) _exit(41);
        }
        getrusage(RUSAGE_SELF, &after);
        if (traj_end(t, &err) || out_result(o, "run", "MCP", 1, "deg", &err) || out_commit(o, &err)) _exit(42);
        _exit(after.ru_maxrss - before.ru_maxrss < 4096 ? 0 : 43); /* kB */
    }
    int status = 0;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    assert_true(WIFEXITED(status));
    assert_int_equal(WEXITSTATUS(status), 0);
    char *mot = slurp(f->dir, "trajectory.mot"); /* its first megabyte */
    assert_non_null(strstr(mot, "\nnRows=400000\nnColumns=3\n"));
    free(mot);
    char path[512], tail[64] = "";
    snprintf(path, sizeof path, "%s/trajectory.mot", f->dir);
    FILE *fm = fopen(path, "r");
    assert_non_null(fm);
    assert_int_equal(fseek(fm, -32, SEEK_END), 0);
    assert_true(fread(tail, 1, 32, fm) == 32);
    fclose(fm);
    assert_non_null(strstr(tail, "\n399.999\t22918.25\t28.64789\n")); /* the last row, rad in degrees, 7 digits */
    snprintf(path, sizeof path, "%s/trajectory.csv", f->dir);
    FILE *fp = fopen(path, "r");
    assert_non_null(fp);
    int lines = 0;
    for (int c; (c = fgetc(fp)) != EOF;) lines += c == '\n';
    fclose(fp);
    assert_int_equal(lines, NROWS + 1);
    assert_false(exists_in(f->dir, "trajectory.mot.rows"));
    assert_false(exists_in(f->dir, "trajectory.sto.rows"));
}

static void test_commit_with_open_traj_fails_safely(void **state)
{
    struct fixture *f = *state;
    struct hs_error err = {0};
    struct out *o = out_begin(f->dir, "darling_cole", &err);
    assert_non_null(o);
    const char *names[1] = {"MCP_flex"};
    const enum traj_kind kinds[1] = {TRAJ_ANGLE_RAD};
    struct traj *t = traj_begin(o, "", 1, names, kinds, &err);
    assert_non_null(t);
    assert_int_equal(out_commit(o, &err), HS_EINTERNAL);
    assert_false(exists(f->dir));
    assert_no_leftovers(f);
    double v = 0;
    assert_int_equal(traj_row(t, 0, &v, &err), 0);     /* the orphan still holds its rows */
    assert_int_equal(traj_end(t, &err), HS_EINTERNAL); /* but has nowhere to write them */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_results_tsv_contract, setup, teardown),
        cmocka_unit_test_setup_teardown(test_bad_names_refused, setup, teardown),
        cmocka_unit_test_setup_teardown(test_nan_refused_nothing_published, setup, teardown),
        cmocka_unit_test_setup_teardown(test_table_layout_2x2, setup, teardown),
        cmocka_unit_test_setup_teardown(test_table_missing_cell_and_order, setup, teardown),
        cmocka_unit_test_setup_teardown(test_record, setup, teardown),
        cmocka_unit_test_setup_teardown(test_mot_sto_csv, setup, teardown),
        cmocka_unit_test_setup_teardown(test_traj_per_case_and_refusals, setup, teardown),
        cmocka_unit_test_setup_teardown(test_commit_with_open_traj_fails_safely, setup, teardown),
        cmocka_unit_test_setup_teardown(test_trajectory_streams, setup, teardown),
    };
    return cmocka_run_group_tests_name("output", tests, NULL, NULL);
}
