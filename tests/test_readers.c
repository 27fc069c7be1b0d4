/* test_readers.c: what the readers make of what other programs and careless hands write, each case
 * one that 757eac2 got wrong. Whole numbers beyond 32 bits in scenes, sweeps and plans are read as
 * written (libconfig 1.5 wraps 4294967297 to 1) and held to their key's bounds at file:line:key; a
 * number beyond 64 bits is refused there; strings, comments and line numbers are untouched. A UTF-8
 * byte-order mark (Excel's "CSV UTF-8") is skipped by the excitation, table and passive-loop readers;
 * OpenSim 4's "/forceset/FDS" labels name their muscle. The bytes of an input that reach a message are
 * escaped (no ESC reaches the terminal; invalid UTF-8 and C1 controls as \xNN, valid UTF-8 kept).
 * A write that fails (a full disk: /dev/full, a full tmpfs) names the file. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "excitation.h"
#include "handsim_run.h"
#include "output.h"
#include "output_internal.h"
#include "scene.h"
#include "scene_ints.h"
#include "table.h"
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <unistd.h>

static char dir[160];

static int setup(void **state)
{
    (void)state;
    (void)handsim_run; /* handsim_run.h's other runner, not needed here */
    return make_tmp(dir, sizeof dir, "readers") ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    remove_tree(dir);
    return 0;
}

static const char *file_with(const char *name, const char *text, size_t len)
{
    static char path[400];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(text, 1, len, f), len);
    fclose(f);
    return path;
}
#define FILE_WITH(name, text) file_with((name), (text), sizeof(text) - 1)

/* `handsim ARGS` with stderr into buf (raw bytes); the exit status. */
static int cli(const char *args, char *buf, size_t n)
{
    char log[400];
    snprintf(log, sizeof log, "%s/stderr.txt", dir);
    return handsim_shell(args, log, buf, n);
}

/* ---- whole numbers ------------------------------------------------------------------------------- */

static void check_scene(const char *scene_text, size_t len, int status, const char *part)
{
    const char *p = file_with("ints.cfg", scene_text, len);
    char cmd[600], err[2000];
    snprintf(cmd, sizeof cmd, "check '%s'", p);
    int rc = cli(cmd, err, sizeof err);
    if (rc != status || !strstr(err, part))
        fail_msg("status %d (expected %d), stderr '%s', expected '%s'", rc, status, err, part);
}
#define CHECK_SCENE(text, status, part) check_scene((text), sizeof(text) - 1, (status), (part))

static void test_wide_integers_in_scenes(void **state)
{
    (void)state;
    /* 757eac2: ok, a run of 1 s */
    CHECK_SCENE("experiment = \"simulate\";\n@include \"hand/default.cfg\"\nduration_s = 4294967297;\n", 2,
                "ints.cfg:3: duration_s: 4294967297 is out of range (expected 0 to 3600)");
    CHECK_SCENE("experiment = \"simulate\";\n@include \"hand/default.cfg\"\n\n\nduration_s = -4294967295;\n", 2,
                "ints.cfg:5: duration_s: -4294967295 is out of range");
    CHECK_SCENE("experiment = \"simulate\";\n@include \"hand/default.cfg\"\nduration_s = 0x100000002;\n", 2,
                "ints.cfg:3: duration_s: 4294967298 is out of range");
    CHECK_SCENE(
        "experiment = \"simulate\";\n@include \"hand/default.cfg\"\nobject = { kind = \"fixed_cylinder\";\n"
        "  diameter_cm = 99999999999999999999; };\n",
        2, "ints.cfg:4: object.diameter_cm: 99999999999999999999 is too large for a whole number (at most 64 bits)");
    /* the seed of an optimization: 3000000000 is a valid unsigned seed (757eac2: read as -1294967296) */
#define PINCH                                                                                                    \
    "experiment = \"lateral_pinch\";\n@include \"hand/default.cfg\"\nobject = { kind = \"plane\"; x_cm = 12.0; " \
    "y_cm = 2.0; z_cm = 3.03; normal = [0.0, 0.0, 1.0]; pads = [\"TDP\"]; lateral_pad = true; };\n"
    CHECK_SCENE(PINCH "seed = 8589934593;\n", 2,
                "ints.cfg:4: seed: 8589934593 is out of range (expected 0 to 4294967295)");
    CHECK_SCENE(PINCH "seed = 3000000000;\n", 0, "");
    /* a scene saved as "UTF-8 with BOM" (757eac2: "ints.cfg:1: syntax error", the mark invisible) */
    CHECK_SCENE("\xEF\xBB\xBF"
                "experiment = \"simulate\";\n@include \"hand/default.cfg\"\nduration_s = 1.0;\n",
                0, "");
}

/* The text libconfig is given: the suffix on the wide numbers only; strings, comments, names, floats,
 * suffixed numbers and the lines untouched. */
static void test_widening_touches_only_wide_numbers(void **state)
{
    (void)state;
    static const char in[] = "a = 4294967297; # 4294967297 in a comment\n"
                             "b = \"4294967297 \\\" 4294967297\";\n"
                             "key2_4294967297 = 12; c = [1, -2147483649, 2147483647, -2147483648];\n"
                             "/* 9999999999 */ d = 4294967297L; e = 1.5e300; f = 0xFFFFFFFF; g = 0x7fffffff;\n"
                             "h : { i = 2147483648; };\n";
    static const char want[] = "a = 4294967297L; # 4294967297 in a comment\n"
                               "b = \"4294967297 \\\" 4294967297\";\n"
                               "key2_4294967297 = 12; c = [1, -2147483649L, 2147483647, -2147483648];\n"
                               "/* 9999999999 */ d = 4294967297L; e = 1.5e300; f = 0xFFFFFFFFL; g = 0x7fffffff;\n"
                               "h : { i = 2147483648L; };\n";
    char *out = NULL;
    struct scene_int_error e;
    assert_int_equal(scene_widen_ints(in, &out, &e), 0);
    assert_string_equal(out, want);
    free(out);
    assert_int_equal(scene_widen_ints("x = -0x10; y = 0x;\n", &out, &e), 0); /* no libconfig numbers: copied */
    assert_string_equal(out, "x = -0x10; y = 0x;\n");
    free(out);
    assert_int_equal(scene_widen_ints("x = 1;\ng : {\n  h = 123456789012345678901234;\n};\n", &out, &e), -1);
    assert_int_equal(e.line, 3);
    assert_string_equal(e.key, "g.h");
    /* groups nested 20 deep (the fuzzer's find: the name stack of 16 was indexed past its end) */
    char deep[600] = "";
    for (int i = 0; i < 20; i++) snprintf(deep + strlen(deep), sizeof deep - strlen(deep), "g%d = {\n", i);
    strcat(deep, "h = 123456789012345678901234;\n");
    assert_int_equal(scene_widen_ints(deep, &out, &e), -1);
    assert_int_equal(e.line, 21);
    assert_string_equal(e.key, "g15.h"); /* named by the 16th group, the deepest the stack keeps */
}

/* A sweep's draws and a plan's draws and seed (757eac2: 2 draws, and seed 1's draws). */
static void test_wide_integers_in_sweeps_and_plans(void **state)
{
    (void)state;
    char cwd[300], text[6000], cmd[1200], err[2000];
    assert_non_null(getcwd(cwd, sizeof cwd));
    snprintf(text, sizeof text,
             "base = \"%s/scenes/flex_demo.cfg\";\nmode = \"random\";\ndraws = 4294967298; seed = 1;\n"
             "parameters = ( { key = \"hand.strength\"; distribution = \"uniform\"; min = 0.8; max = 1.2; } );\n",
             cwd);
    const char *sw = file_with("sweep.cfg", text, strlen(text));
    snprintf(cmd, sizeof cmd, "sweep '%s' -o '%s/sweep_out' --quiet", sw, dir);
    assert_int_equal(cli(cmd, err, sizeof err), 2);
    if (!strstr(err, "sweep.cfg:3: draws:")) fail_msg("%s", err);
    snprintf(cmd, sizeof cmd, "%s/sweep_out", dir);
    assert_int_equal(access(cmd, F_OK), -1);
    char *plan = read_all("scenes/plans/plan_tetraplegic_high.cfg", NULL);
    assert_non_null(plan);
    static const char *const edits[][3] = {{"draws = 64;", "draws = 4294967298;", "draws: 4294967298 is out of range"},
                                           {"seed = 1;", "seed = 8589934593;", "seed: 8589934593 is out of range"}};
    for (int k = 0; k < 2; k++) {
        char *at = strstr(plan, edits[k][0]);
        assert_non_null(at);
        snprintf(text, sizeof text, "%.*s%s%s", (int)(at - plan), plan, edits[k][1], at + strlen(edits[k][0]));
        const char *pf = file_with("plan.cfg", text, strlen(text));
        snprintf(cmd, sizeof cmd, "plan scenes/plans/tetraplegic_high.cfg '%s' -o '%s/plan_out' --quiet", pf, dir);
        assert_int_equal(cli(cmd, err, sizeof err), 2);
        if (!strstr(err, edits[k][2])) fail_msg("%s", err);
    }
    free(plan);
}

/* ---- byte-order marks and OpenSim 4 labels ------------------------------------------------------------ */

static void test_bom_and_opensim4_labels(void **state)
{
    (void)state;
    struct excitation e;
    struct hs_error err = {0};
    const char *p = FILE_WITH("bom.csv", "\xEF\xBB\xBFtime_s,FDS\n0,0.2\n1,0.4\n");
    if (excitation_load(p, 1.0, &e, &err)) fail_msg("%s: %s", err.key, err.msg);
    double a[MUS_COUNT] = {0};
    excitation_eval(&e, 0.5, a);
    assert_float_equal(a[MUS_FDS], 0.3, 1e-12);
    excitation_free(&e);
    p = FILE_WITH("bom.sto",
                  "\xEF\xBB\xBF"
                  "controls\nversion=1\nendheader\ntime\t/forceset/FDP\t/forceset/APB\n0\t0.2\t0\n1\t0.6\t0.4\n");
    if (excitation_load(p, 1.0, &e, &err)) fail_msg("%s: %s", err.key, err.msg);
    assert_int_equal(e.muscle[0], MUS_FDP);
    assert_int_equal(e.muscle[1], MUS_APB);
    excitation_free(&e);
    p = FILE_WITH("bad4.sto", "endheader\ntime\t/forceset/XYZ\n0\t0.2\n");
    assert_int_equal(excitation_load(p, 1.0, &e, &err), HS_EINPUT);
    assert_string_equal(err.key, "/forceset/XYZ");
    assert_int_equal(err.line, 2);
    /* a data table with a mark: the first column's name is the name */
    struct table *t = NULL;
    static const char tsv[] = "\xEF\xBB\xBFmuscle\tF0_N\nFDS\t1.5\n";
    assert_int_equal(table_load_text(tsv, sizeof tsv - 1, "bom.tsv", &t, &err), HS_OK);
    assert_int_equal(table_col(t, "muscle", &err), 0);
    table_free(t);
    /* a passive loop for fit-passive, as Excel writes it */
    char csv[8000] = "\xEF\xBB\xBFtime_s,angle_deg,moment_Nm\n";
    for (int i = 0; i < 200; i++) {
        double th = 40 + 30 * sin(2 * 3.14159265358979 * i / 100.0);
        snprintf(csv + strlen(csv), sizeof csv - strlen(csv), "%g,%g,%g\n", 0.02 * i, th, 0.01 * (th - 40));
    }
    p = file_with("loop.csv", csv, strlen(csv));
    char cmd[700], out[2000];
    snprintf(cmd, sizeof cmd, "fit-passive '%s' -o '%s/row.tsv' --no-plot", p, dir);
    int rc = cli(cmd, out, sizeof out);
    assert_false(strstr(out, "time_s") && strstr(out, "not a number")); /* the header is the header */
    assert_true(rc == 0 || rc == 3); /* read; whether this loop fits the law is not the point */
}

/* ---- messages ----------------------------------------------------------------------------------------- */

static void test_control_bytes_escaped(void **state)
{
    (void)state;
    struct hs_error e = {0};
    hs_fail(&e, HS_EINPUT, "f\x1b[2J.csv", 3, "F\x1b]0;pwn\x07",
            "cell '\xff\xfe' \xC2\x9B"
            "31m tab\there, caf\xC3\xA9");
    char buf[600];
    hs_error_format(&e, buf, sizeof buf);
    assert_string_equal(buf,
                        "f\\x1b[2J.csv:3: F\\x1b]0;pwn\\x07: cell '\\xff\\xfe' \\xc2\\x9b31m tab\\there, caf\xC3\xA9");
    assert_string_equal(e.key, "F\x1b]0;pwn\x07"); /* the record keeps the raw bytes */
    /* invisible and reordering characters: a byte-order mark inside a cell, a right-to-left override */
    hs_fail(&e, HS_EINPUT, "", 0, "F\xE2\x80\xAESD",
            "cell '\xEF\xBB\xBF"
            "1'");
    hs_error_format(&e, buf, sizeof buf);
    assert_string_equal(buf, "F\\u202eSD: cell '\\ufeff1'");
    /* end to end: a binary replay file's bytes in a column label */
    const char *x = FILE_WITH("bin.csv", "time_s,FD\x1b[31mS\x9b\n0,0.1\n");
    char scene[600];
    int n = snprintf(scene, sizeof scene,
                     "experiment = \"simulate\";\n@include \"hand/default.cfg\"\nduration_s = 0.1;\n"
                     "excitation_file = \"%s\";\n",
                     x);
    const char *sp = file_with("bin.cfg", scene, (size_t)n);
    char cmd[600], err[2000];
    snprintf(cmd, sizeof cmd, "check '%s'", sp);
    assert_int_equal(cli(cmd, err, sizeof err), 2);
    assert_null(strchr(err, 0x1b));
    assert_null(strchr(err, (char)0x9b));
    assert_non_null(strstr(err, "FD\\x1b[31mS\\x9b"));
}

/* ---- write errors --------------------------------------------------------------------------------------- */

/* A staged file on a full disk (/dev/full: every write fails with ENOSPC) is reported against its path. */
static void test_full_disk_names_the_file(void **state)
{
    (void)state;
    FILE *f = fopen("/dev/full", "w");
    assert_non_null(f);
    for (int i = 0; i < 2000; i++) fprintf(f, "row %d\n", i); /* more than a buffer: the writes fail */
    struct hs_error err = {0};
    assert_int_equal(out_close_staged(f, "/dev/full", &err), HS_EINTERNAL);
    assert_string_equal(err.file, "/dev/full");
    assert_non_null(strstr(err.msg, "No space left"));
    /* a whole run into a full file system (a 64 KiB tmpfs, mounted here when we may) */
    char mnt[300];
    snprintf(mnt, sizeof mnt, "%s/full", dir);
    assert_int_equal(mkdir(mnt, 0700), 0);
    if (mount("tmpfs", mnt, "tmpfs", 0, "size=64k") != 0) {
        print_message("(no tmpfs: %s; the run and export onto a full disk were not tried)\n", strerror(errno));
        return;
    }
    char cmd[800], out[2000];
    snprintf(cmd, sizeof cmd, "run scenes/flex_demo.cfg -o '%s/out' --quiet", mnt);
    int rc = cli(cmd, out, sizeof out);
    char listing[1000];
    snprintf(listing, sizeof listing, "ls -A '%s' | wc -l > '%s/count.txt'", mnt, dir);
    int ls = system(listing);
    snprintf(listing, sizeof listing, "%s/count.txt", dir);
    char *count = read_all(listing, NULL);
    /* the export of a model onto the full disk */
    char fill[400];
    snprintf(fill, sizeof fill, "dd if=/dev/zero of='%s/fill' bs=1k count=200 2>/dev/null; true", mnt);
    assert_int_equal(system(fill), 0);
    snprintf(cmd, sizeof cmd, "export --mjcf '%s/hand.xml'", mnt);
    char out2[2000];
    int rc2 = cli(cmd, out2, sizeof out2);
    umount(mnt);
    assert_int_equal(ls, 0);
    assert_int_equal(rc, 4);
    if (!strstr(out, mnt) || !strstr(out, "trajectory.csv: write failed: No space left on device")) fail_msg("%s", out);
    assert_non_null(count);
    assert_int_equal(atoi(count), 0); /* no staging folder, no out/ */
    free(count);
    assert_int_equal(rc2, 4);
    if (!strstr(out2, "hand.xml.tmp: write failed: No space left on device")) fail_msg("%s", out2);
}

/* The one TSV reader's options: a header naming a column twice is refused, unless TABLE_REPEATED_COLUMNS
 * (a sweep's table whose parameter is named like a fixed column), where table_col finds the first and
 * table_col_last the last; 65 columns are refused, unless TABLE_WIDE (a sweep with many parameters). */
static void test_table_repeated_and_wide_columns(void **state)
{
    (void)state;
    static const char rep[] = "variant\tstatus\tcase\texperiment\tcase\tvalue\n0000\tok\t2.5\tx\tc1\t7\n";
    struct table *t = NULL;
    struct hs_error err = {0};
    table_memory_set("rep.tsv", rep, sizeof rep - 1);
    assert_int_equal(table_load("rep.tsv", &t, &err), HS_EINPUT);
    assert_null(t);
    assert_int_equal(err.line, 1);
    assert_string_equal(err.key, "case");
    assert_non_null(strstr(err.msg, "duplicate column"));
    assert_int_equal(table_load_opt("rep.tsv", TABLE_REPEATED_COLUMNS, &t, &err), HS_OK);
    assert_int_equal(table_col(t, "case", NULL), 2);
    assert_int_equal(table_col_last(t, "case", NULL), 4);
    assert_string_equal(table_cell(t, 0, 2), "2.5");
    assert_string_equal(table_cell(t, 0, 4), "c1");
    assert_int_equal(table_col_last(t, "unit", &err), -1);
    assert_string_equal(err.key, "unit");
    table_free(t);
    char wide[2048];
    int n = 0;
    for (int c = 0; c < 65; c++) n += snprintf(wide + n, sizeof wide - (size_t)n, "%sc%d", c ? "\t" : "", c);
    for (int c = 0; c < 65; c++) n += snprintf(wide + n, sizeof wide - (size_t)n, "%s%d", c ? "\t" : "\n", c * 10);
    n += snprintf(wide + n, sizeof wide - (size_t)n, "\n");
    table_memory_set("wide.tsv", wide, (size_t)n);
    assert_int_equal(table_load("wide.tsv", &t, &err), HS_EINPUT);
    assert_non_null(strstr(err.msg, "more than 64 columns"));
    assert_int_equal(table_load_opt("wide.tsv", TABLE_WIDE, &t, &err), HS_OK);
    assert_int_equal(t->ncols, 65);
    assert_string_equal(table_cell(t, 0, 64), "640");
    table_free(t);
    table_memory_set(NULL, NULL, 0);
}

/* out_validate reads results.tsv through table.c: its row checks, reached when the stamp vouches for the
 * bytes (its checksum rewritten to the edited table's), refuse a row of 4 cells, a (case, quantity) twice, a
 * nan and a last row without its line end, each at its line; the table as written passes. */
static void test_validate_rows_behind_a_matching_stamp(void **state)
{
    (void)state;
    char pub[400], sp[420], rp[420];
    snprintf(pub, sizeof pub, "%s/published", dir);
    snprintf(sp, sizeof sp, "%s/.handsim", pub);
    snprintf(rp, sizeof rp, "%s/results.tsv", pub);
    struct hs_error err = {0};
    struct out *o = out_begin(pub, "lateral_pinch", &err);
    assert_non_null(o);
    assert_int_equal(out_result(o, "fused", "force", 10.5, "N", &err), 0);
    assert_int_equal(out_result(o, "alt", "force", 9, "N", &err), 0);
    assert_int_equal(out_commit(o, &err), 0);
    assert_int_equal(out_validate(pub, &err), 0);
    char *stamp = read_all(sp, NULL);
    assert_non_null(stamp);
    char *at = strstr(stamp, "\nresults_fnv1a64\t");
    assert_non_null(at);
    at += 17;
    static const char head[] = "experiment\tcase\tquantity\tvalue\tunit\n";
    static const struct {
        const char *rows;
        int line;
        const char *key, *says;
    } bad[] = {
        {"lateral_pinch\tfused\tforce\t10.5\tN\nlateral_pinch\talt\tforce\t9\n", 3, "", "4 cells"},
        {"lateral_pinch\tfused\tforce\t10.5\tN\nlateral_pinch\tfused\tforce\t9\tN\n", 3, "", "appears twice"},
        {"lateral_pinch\tfused\tforce\tnan\tN\nlateral_pinch\talt\tforce\t9\tN\n", 2, "value", "not a finite number"},
        {"lateral_pinch\tfused\tforce\t10.5\tN\nlateral_pinch\talt\tforce\t9\tN", 3, "", "no line end"},
        {"lateral_pinch\tfused\tforce\t10.5\tN\nlateral_pinch\talt\tforce\t9\tN\n", -1, "", NULL},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        char text[512], sum[17];
        snprintf(text, sizeof text, "%s%s", head, bad[i].rows);
        snprintf(sum, sizeof sum, "%016llx", (unsigned long long)out_fnv1a64(text, strlen(text)));
        memcpy(at, sum, 16);
        write_text_or_fail(rp, text);
        write_text_or_fail(sp, stamp);
        memset(&err, 0, sizeof err);
        if (bad[i].line < 0) {
            assert_int_equal(out_validate(pub, &err), 0);
            continue;
        }
        assert_int_equal(out_validate(pub, &err), HS_EINPUT);
        if (err.line != bad[i].line || strcmp(err.key, bad[i].key) != 0 || !strstr(err.msg, bad[i].says))
            fail_msg("case %zu: %s:%d: %s: %s", i, err.file, err.line, err.key, err.msg);
    }
    free(stamp);
}

/* Of two keys that both repeat, the check names the repeat that comes first in the file (line 4, case 'b'), as a
 * row-by-row scan does, though the repeats are found by sorting the keys (where 'a' sorts first). */
static void test_validate_names_the_first_repeat_in_file_order(void **state)
{
    (void)state;
    char pub[400], sp[420], rp[420];
    snprintf(pub, sizeof pub, "%s/published4", dir);
    snprintf(sp, sizeof sp, "%s/.handsim", pub);
    snprintf(rp, sizeof rp, "%s/results.tsv", pub);
    struct hs_error err = {0};
    struct out *o = out_begin(pub, "lateral_pinch", &err);
    assert_non_null(o);
    static const char *const cases[] = {"a", "b", "c", "d"};
    for (int i = 0; i < 4; i++) assert_int_equal(out_result(o, cases[i], "force", i, "N", &err), 0);
    assert_int_equal(out_commit(o, &err), 0);
    assert_int_equal(out_validate(pub, &err), 0);
    char *stamp = read_all(sp, NULL);
    assert_non_null(stamp);
    char *at = strstr(stamp, "\nresults_fnv1a64\t");
    assert_non_null(at);
    static const char text[] = "experiment\tcase\tquantity\tvalue\tunit\n"
                               "lateral_pinch\tb\tforce\t1\tN\nlateral_pinch\ta\tforce\t2\tN\n"
                               "lateral_pinch\tb\tforce\t3\tN\nlateral_pinch\ta\tforce\t4\tN\n";
    char sum[17];
    snprintf(sum, sizeof sum, "%016llx", (unsigned long long)out_fnv1a64(text, strlen(text)));
    memcpy(at + 17, sum, 16);
    write_text_or_fail(rp, text);
    write_text_or_fail(sp, stamp);
    assert_int_equal(out_validate(pub, &err), HS_EINPUT);
    if (err.line != 4 || !strstr(err.msg, "case 'b', quantity 'force' appears twice"))
        fail_msg("%s:%d: %s: %s", err.file, err.line, err.key, err.msg);
    free(stamp);
}

/* out_result's refusals, found through its sorted keys (results.c) as a scan of every earlier row would: 300
 * rows of 30 quantities in 10 cases reported in a scrambled order are taken, each again is "reported twice", a
 * quantity in another unit names the quantity's first case, and a repeat in another unit of that very case is
 * still a repeat; the rows come back in the order they were reported. */
static void test_result_refusals_in_log_n(void **state)
{
    (void)state;
    char pub[400];
    snprintf(pub, sizeof pub, "%s/published_rows", dir);
    struct hs_error err = {0};
    struct out *o = out_begin(pub, "sensitivity", &err);
    assert_non_null(o);
    char c[32], q[32];
    for (int i = 0; i < 300; i++) {
        const int k = (i * 7919) % 300; /* every k once, scrambled */
        snprintf(c, sizeof c, "case%d", k % 10);
        snprintf(q, sizeof q, "q%02d", (k / 10 * 13) % 30);
        if (out_result(o, c, q, k, k / 10 % 2 ? "deg" : "N", &err) != 0) fail_msg("row %d: %s", i, err.msg);
    }
    assert_int_equal(out_result_count(o), 300);
    for (int i = 0; i < 300; i += 37) {
        const int k = (i * 7919) % 300;
        snprintf(c, sizeof c, "case%d", k % 10);
        snprintf(q, sizeof q, "q%02d", (k / 10 * 13) % 30);
        assert_int_equal(out_result(o, c, q, 1, k / 10 % 2 ? "deg" : "N", &err), HS_EINPUT);
        assert_non_null(strstr(err.msg, "reported twice"));
        const char *rc, *rq;
        double v;
        assert_int_equal(out_result_get(o, i, &rc, &rq, &v, NULL), 0);
        assert_true(v == k);
        assert_string_equal(rc, c);
        assert_string_equal(rq, q);
    }
    /* q00's first row: k = 0, case0, in N; a new case in deg names case0, a repeat of case0 in deg is a repeat */
    assert_int_equal(out_result(o, "new", "q00", 1, "deg", &err), HS_EINPUT);
    assert_non_null(strstr(err.msg, "quantity 'q00' in unit 'deg' for case 'new' but 'N' for case 'case0'"));
    assert_int_equal(out_result(o, "case0", "q00", 1, "deg", &err), HS_EINPUT);
    assert_non_null(strstr(err.msg, "case 'case0', quantity 'q00' reported twice"));
    assert_int_equal(out_result(o, "new", "q00", 1, "N", &err), 0);
    assert_int_equal(out_result(o, "new", "q99", 1, "deg", &err), 0);
    assert_int_equal(out_result_count(o), 302);
    out_abort(o);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_wide_integers_in_scenes),
        cmocka_unit_test(test_widening_touches_only_wide_numbers),
        cmocka_unit_test(test_wide_integers_in_sweeps_and_plans),
        cmocka_unit_test(test_bom_and_opensim4_labels),
        cmocka_unit_test(test_control_bytes_escaped),
        cmocka_unit_test(test_full_disk_names_the_file),
        cmocka_unit_test(test_table_repeated_and_wide_columns),
        cmocka_unit_test(test_validate_rows_behind_a_matching_stamp),
        cmocka_unit_test(test_validate_names_the_first_repeat_in_file_order),
        cmocka_unit_test(test_result_refusals_in_log_n),
    };
    return cmocka_run_group_tests_name("readers", tests, setup, teardown);
}
