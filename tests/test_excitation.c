/* test_excitation.c: excitation files (src/io/excitation.h): both formats, interpolation by hand, every error
 * with its file, line and column, and the scene hook (experiment simulate, excitation_file) end to end. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "excitation.h"
#include "handsim_run.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char dir[128];

static const char *write_file(const char *name, const char *text)
{
    static char path[256];
    if (!dir[0]) assert_non_null(make_tmp(dir, sizeof dir, "excitation"));
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
    return path;
}

static void test_csv_interpolates_and_holds(void **state)
{
    (void)state;
    const char *p = write_file("a.csv", "# a comment\ntime_s,FDS,EI\n0.1,0.0,0.5\n0.3,0.4,0.1\n0.4,1.0,0.1\n");
    struct excitation e;
    struct hs_error err = {0};
    assert_int_equal(excitation_load(p, 1.0, &e, &err), HS_OK);
    assert_int_equal(e.nrows, 3);
    assert_int_equal(e.ncols, 2);
    assert_int_equal(e.muscle[0], MUS_FDS);
    assert_int_equal(e.muscle[1], MUS_EI);
    double a[MUS_COUNT];
    for (int u = 0; u < MUS_COUNT; u++) a[u] = -1;
    excitation_eval(&e, 0.0, a); /* before the first row: the first row */
    assert_float_equal(a[MUS_FDS], 0.0, 1e-15);
    assert_float_equal(a[MUS_EI], 0.5, 1e-15);
    assert_float_equal(a[MUS_FDP], -1, 0); /* a muscle the file does not name is left alone */
    excitation_eval(&e, 0.25, a);          /* 3/4 of the way from 0.1 to 0.3: 0.3 and 0.5 - 0.3 = 0.2 */
    assert_float_equal(a[MUS_FDS], 0.3, 1e-12);
    assert_float_equal(a[MUS_EI], 0.2, 1e-12);
    excitation_eval(&e, 0.35, a); /* half-way between the last two rows */
    assert_float_equal(a[MUS_FDS], 0.7, 1e-12);
    excitation_eval(&e, 0.4, a);
    assert_float_equal(a[MUS_FDS], 1.0, 1e-15);
    excitation_eval(&e, 9.0, a); /* held after the last row */
    assert_float_equal(a[MUS_FDS], 1.0, 1e-15);
    assert_float_equal(a[MUS_EI], 0.1, 1e-15);
    excitation_free(&e);
    excitation_free(&e); /* twice is harmless */
}

static void test_opensim_controls(void **state)
{
    (void)state;
    const char *p = write_file("c.sto", "controls\nversion=1\nnRows=2\nnColumns=3\ninDegrees=no\nendheader\n"
                                        "time\tFDP\t   APB\n0\t0.2\t0\n  1.0  \t0.6\t0.4\n");
    struct excitation e;
    struct hs_error err = {0};
    assert_int_equal(excitation_load(p, 1.0, &e, &err), HS_OK);
    assert_int_equal(e.nrows, 2);
    double a[MUS_COUNT] = {0};
    excitation_eval(&e, 0.5, a);
    assert_float_equal(a[MUS_FDP], 0.4, 1e-12);
    assert_float_equal(a[MUS_APB], 0.2, 1e-12);
    excitation_free(&e);
}

static void expect_error(const char *name, const char *text, double act_max, int line, const char *key,
                         const char *msg_part)
{
    const char *p = write_file(name, text);
    struct excitation e;
    struct hs_error err = {0};
    assert_int_equal(excitation_load(p, act_max, &e, &err), HS_EINPUT);
    char buf[1200];
    hs_error_format(&err, buf, sizeof buf);
    assert_string_equal(err.file, p);
    if (err.line != line) fail_msg("%s: line %d, expected %d (%s)", name, err.line, line, buf);
    assert_string_equal(err.key, key);
    if (!strstr(buf, msg_part)) fail_msg("'%s' not in '%s'", msg_part, buf);
    assert_null(e.t_s); /* nothing half-read is handed back */
}

static void test_errors_name_file_line_column(void **state)
{
    (void)state;
    expect_error("unknown.csv", "time_s,FDS,FOO\n0,0,0\n", 1.0, 1, "FOO", "is not a muscle");
    expect_error("twice.csv", "time_s,FDS,FDS\n0,0,0\n", 1.0, 1, "FDS", "appears twice");
    expect_error("notime.csv", "t,FDS\n0,0\n", 1.0, 1, "t", "first column must be time");
    expect_error("back.csv", "time_s,FDS\n0,0\n0.2,0.1\n0.1,0.2\n", 1.0, 4, "time", "must increase");
    expect_error("same.csv", "time_s,FDS\n0,0\n0,0.1\n", 1.0, 3, "time", "must increase");
    expect_error("high.csv", "time_s,FDS\n0,0\n0.1,1.2\n", 1.0, 3, "FDS", "outside 0..1");
    expect_error("bound.csv", "time_s,FDS\n0,0.5\n", 0.4, 2, "FDS", "outside 0..0.4");
    expect_error("neg.csv", "time_s,EI\n0,-0.1\n", 1.0, 2, "EI", "outside");
    expect_error("nan.csv", "time_s,EI\n0,nan\n", 1.0, 2, "EI", "not a finite number");
    expect_error("text.csv", "time_s,EI\n0,abc\n", 1.0, 2, "EI", "not a finite number");
    expect_error("cells.csv", "time_s,EI,FDS\n0,0.1\n", 1.0, 2, "", "wrong number of cells");
    expect_error("empty_cell.csv", "time_s,EI,FDS\n0,,0.1\n", 1.0, 2, "EI", "not a finite number");
    expect_error("norows.csv", "time_s,EI\n", 1.0, 1, "", "no rows");
    expect_error("empty.csv", "", 1.0, 0, "", "no header line");
    /* without "endheader" a storage file reads as CSV, whose first line must be the column header */
    expect_error("noend.sto", "controls\nendheade\ntime\tFDS\n", 1.0, 1, "controls", "first column must be time");
    expect_error("stoend.sto", "x\nendheader\n", 1.0, 2, "", "no header line");
}

/* The scene hook: the shipped example runs, and its errors point at the scene and at the file. */
static void test_scene_hook(void **state)
{
    (void)state;
    char out[200], log[200], path[300];
    write_file("x", "");
    snprintf(out, sizeof out, "%s/replay", dir);
    snprintf(log, sizeof log, "%s/replay.log", dir);
    const char *ok[] = {"run", "scenes/palmar_replay.cfg", "-o", out, "-q", NULL};
    assert_int_equal(handsim_run(ok, log, 60), 0);
    snprintf(path, sizeof path, "%s/results.tsv", out);
    assert_int_equal(access(path, R_OK), 0);
    /* a scene that drives FDS from the file and from activations too */
    const char *csv = write_file("p.csv", "time_s,FDS\n0,0.1\n");
    char scene[1024], cmd[1200];
    snprintf(scene, sizeof scene,
             "experiment = \"simulate\";\nduration_s = 0.05;\nexcitation_file = \"%s\";\n"
             "activations = ( { muscle = \"FDS\"; t_s = [0.0]; value = [0.2]; } );\n",
             csv);
    const char *sc = write_file("both.cfg", scene);
    snprintf(out, sizeof out, "%s/both", dir);
    snprintf(log, sizeof log, "%s/both.log", dir);
    const char *both[] = {"run", sc, "-o", out, "-q", NULL};
    assert_int_equal(handsim_run(both, log, 60), 2);
    snprintf(cmd, sizeof cmd, "grep -q 'both.cfg:3: excitation_file: FDS is driven by both' %s", log);
    assert_int_equal(system(cmd), 0);
    /* a bad value in the file, named relative to the scene: the scene's line, then the file's line and column */
    write_file("bad.csv", "time_s,FDS\n0,0.1\n0.5,7\n");
    sc = write_file("bad.cfg", "experiment = \"simulate\";\nduration_s = 0.05;\nexcitation_file = \"bad.csv\";\n");
    snprintf(out, sizeof out, "%s/bad", dir);
    snprintf(log, sizeof log, "%s/bad.log", dir);
    const char *bad[] = {"run", sc, "-o", out, "-q", NULL};
    assert_int_equal(handsim_run(bad, log, 60), 2);
    char *msg = read_all(log, NULL);
    assert_non_null(msg);
    if (!strstr(msg, "bad.cfg:3: excitation_file: ") || !strstr(msg, "bad.csv:3: FDS: excitation 7 outside"))
        fail_msg("unexpected message: %s", msg);
    free(msg);
    assert_int_equal(access(out, F_OK), -1); /* nothing half-written */
}

static int teardown(void **state)
{
    (void)state;
    if (dir[0]) remove_tree(dir);
    return 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_csv_interpolates_and_holds),
        cmocka_unit_test(test_opensim_controls),
        cmocka_unit_test(test_errors_name_file_line_column),
        cmocka_unit_test(test_scene_hook),
    };
    return cmocka_run_group_tests_name("excitation", tests, NULL, teardown);
}
