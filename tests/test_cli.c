/* test_cli.c: the handsim command: every class of bad input exits 2 with one line
 * "file:line: key: ..." naming the right line; a minimal scene runs and its results.tsv has the
 * contract's header; an interrupted run leaves no results; the .mot file is valid and has as many
 * rows as the trajectory; --dt and --case do what they say. The binary is $HANDSIM (tests/run-all
 * sets it) or ./build/handsim. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include "handsim_run.h"

static char tmpdir[256];
static const char *bin(void) { return handsim_bin(); }

static int setup(void **state)
{
    (void)state;
    (void)handsim_run; /* the header's argv runner: this test runs handsim through the shell */
    return make_tmp(tmpdir, sizeof tmpdir, "cli") ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    remove_tree(tmpdir);
    return 0;
}

static void write_file(const char *name, const char *text)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s", tmpdir, name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

/* Run handsim with args; capture stderr into buf; return the exit status. */
static int run(const char *args, char *err, size_t n)
{
    char errpath[512];
    snprintf(errpath, sizeof errpath, "%s/stderr.txt", tmpdir);
    return handsim_shell(args, errpath, err, n);
}

/* A scene that must fail with exit 2 and a message containing want (e.g. "bad.cfg:4: hand.passive"). */
static void expect_bad(const char *name, const char *text, const char *want)
{
    write_file(name, text);
    char args[600], err[4096];
    snprintf(args, sizeof args, "check %s/%s", tmpdir, name);
    int st = run(args, err, sizeof err);
    if (st != 2 || !strstr(err, want))
        fail_msg("%s: exit %d, stderr '%s', expected exit 2 and '%s'", name, st, err, want);
    /* exactly one line */
    const char *nl = strchr(err, '\n');
    assert_true(nl && nl[1] == '\0');
}

#define HEAD "experiment = \"isometric\";\n"
static void read_text(const char *path, char *buf, size_t n);
#define SIM "experiment = \"simulate\";\n"
#define ACT "activations = ( { muscle = \"FDS\"; t_s = [0.0]; value = [0.3]; } );\n"

/* As expect_bad, and `handsim run` of the same scene refuses it with the same line, before any step
 * (exit 2, nothing published): check validates all that run validates. */
static void expect_bad_both(const char *name, const char *text, const char *want)
{
    expect_bad(name, text, want);
    char args[1200], err[4096], out[600];
    snprintf(out, sizeof out, "%s/%s.out", tmpdir, name);
    snprintf(args, sizeof args, "run %s/%s -o %s -q", tmpdir, name, out);
    int st = run(args, err, sizeof err);
    if (st != 2 || !strstr(err, want))
        fail_msg("run %s: exit %d, stderr '%s', expected exit 2 and '%s'", name, st, err, want);
    assert_int_not_equal(access(out, F_OK), 0);
}

/* Errors that broke the one-line "file:line: key: message" format: a surgery the model refuses
 * (named no file), an @include of a folder (libconfig's scanner printed its own fatal message and
 * exited), and a scene folder path longer than 511 characters (cut, so its includes failed). */
static void test_error_format_holds(void **state)
{
    (void)state;
    static char cmd[8192];
    expect_bad_both("fusion.cfg",
                    HEAD "hand = {\n  surgeries = (\n    { kind = \"fusion\"; dof = \"PIP_flex\";\n"
                         "      angle_deg = 119.0; }\n  );\n};\n",
                    "fusion.cfg:5: surgeries[0].angle_deg: fusion angle 119.0 deg is outside the PIP_flex stops");
    expect_bad_both("transfer.cfg",
                    HEAD "hand = { surgeries = (\n  { kind = \"zancolli_lasso\"; },\n"
                         "  { kind = \"transfer\"; muscle = \"AdPt\"; arms_cm = { MP_flex = 1.0; }; }\n); };\n",
                    "transfer.cfg:4: surgeries[1].muscle: AdPt is a geometric muscle");
    snprintf(cmd, sizeof cmd, "mkdir -p %s/incdir", tmpdir);
    assert_int_equal(system(cmd), 0);
    expect_bad("incfolder.cfg", HEAD "@include \"incdir\"\n", "incfolder.cfg:2: @include: 'incdir' is a folder");
    /* a folder path of 600 characters: the scene and its include load */
    char deep[1200];
    int n = snprintf(deep, sizeof deep, "%s", tmpdir);
    for (int i = 0; i < 3; i++) n += snprintf(deep + n, sizeof deep - (size_t)n, "/%0200d", i);
    snprintf(cmd, sizeof cmd,
             "mkdir -p %s && printf 'hand = { strength = 1.0; };\\n' > %s/h.cfg && "
             "printf 'experiment = \"isometric\";\\n@include \"h.cfg\"\\n' > %s/s.cfg",
             deep, deep, deep);
    assert_int_equal(system(cmd), 0);
    char args[1400], err[4096];
    snprintf(args, sizeof args, "check %.1200s/s.cfg", deep);
    assert_int_equal(run(args, err, sizeof err), 0);
}

/* Smaller gaps of the command line: render -o over a document, --case on a scene without cases,
 * pose with nan/inf, --size with trailing characters: each exit 2, with the file untouched. */
static void test_command_line_gaps(void **state)
{
    (void)state;
    char args[1400], err[4096], path[600];
    write_file("thesis.tex", "years of work");
    snprintf(args, sizeof args, "render scenes/isometric.cfg --at 0 -o %s/thesis.tex -q", tmpdir);
    assert_int_equal(run(args, err, sizeof err), 2);
    assert_non_null(strstr(err, "thesis.tex: -o: exists and is not a PNG image"));
    snprintf(path, sizeof path, "%s/thesis.tex", tmpdir);
    read_text(path, err, sizeof err);
    assert_string_equal(err, "years of work");
    write_file("nocases.cfg", SIM "duration_s = 0.02;\n" ACT);
    snprintf(args, sizeof args, "run %s/nocases.cfg --case 3 -o %s/nocases_out -q", tmpdir, tmpdir);
    assert_int_equal(run(args, err, sizeof err), 2);
    assert_non_null(strstr(err, "--case: the simulate experiment has no case named '3'"));
    snprintf(path, sizeof path, "%s/nocases_out", tmpdir);
    assert_int_not_equal(access(path, F_OK), 0);
    static const char *const pose_bad[] = {"pose MCP_flex=nan", "pose MCP_flex=inf", "pose PIP_flex=-inf",
                                           "pose --hand-length-cm nan", "pose MCP_flex=1e300"};
    for (size_t i = 0; i < sizeof pose_bad / sizeof pose_bad[0]; i++) {
        assert_int_equal(run(pose_bad[i], err, sizeof err), 2);
        assert_non_null(strstr(err, "handsim: "));
    }
    assert_int_equal(run("pose MCP_flex=45", err, sizeof err), 0);
    static const char *const size_bad[] = {"16x16x", "640x480 ", "x480", "640", "+640x480", "640x480x2"};
    for (size_t i = 0; i < sizeof size_bad / sizeof size_bad[0]; i++) {
        snprintf(args, sizeof args, "run %s/nocases.cfg --size '%s' -o %s/size_out -q", tmpdir, size_bad[i], tmpdir);
        assert_int_equal(run(args, err, sizeof err), 2);
        assert_non_null(strstr(err, "--size"));
        snprintf(args, sizeof args, "render scenes/isometric.cfg --at 0 --size '%s' -o %s/s.png -q", size_bad[i],
                 tmpdir);
        assert_int_equal(run(args, err, sizeof err), 2);
    }
    expect_bad("outsize.cfg", SIM "outputs = { size = \"64x64x\"; };\n" ACT,
               "outsize.cfg:2: outputs.size: '64x64x' is not WIDTHxHEIGHT");
}

/* Implausible geometry in the data tables: an attachment point 1e9 cm from its body, a moment arm
 * of 1e9 cm: exit 2 naming the table, line and column, instead of a model built on them. An empty
 * case name: refused. */
static void test_implausible_data_refused(void **state)
{
    (void)state;
    static char cmd[4096];
    char err[4096];
    struct {
        const char *table, *col, *want;
    } t[] = {
        {"muscles/geometric.tsv", "3", "geometric.tsv:"},
        {"muscles/moment_arms.tsv", "2", "moment_arms.tsv:"},
    };
    for (int i = 0; i < 2; i++) {
        snprintf(cmd, sizeof cmd,
                 "rm -rf %s/data && mkdir -p %s/data && cp -r muscles scenes %s/data/ && "
                 "awk -v k=%s 'BEGIN{FS=OFS=\"\\t\"} !/^#/ && NF {n++; if(n==2) $k=1e5} {print}' %s > %s/data/%s && "
                 "HANDSIM_DATA=%s/data %s check scenes/isometric.cfg >/dev/null 2>%s/err.txt",
                 tmpdir, tmpdir, tmpdir, t[i].col, t[i].table, tmpdir, t[i].table, tmpdir, bin(), tmpdir);
        int st = system(cmd);
        assert_true(WIFEXITED(st));
        assert_int_equal(WEXITSTATUS(st), 2);
        char path[600];
        snprintf(path, sizeof path, "%s/err.txt", tmpdir);
        read_text(path, err, sizeof err);
        if (!strstr(err, t[i].want) || !strstr(err, "100000 cm")) fail_msg("%s: '%s'", t[i].table, err);
    }
    expect_bad_both("emptycase.cfg", SIM "duration_s = 0.05;\n" ACT "cases = (\n  { name = \"\"; }\n);\n",
                    "emptycase.cfg:5: cases[0].name: empty: a case needs a name");
}

/* A step longer than the duration took no step and reported the starting posture; duration 0
 * silently meant the default; a case named ".." and a start beyond the stops passed check. */
static void test_bad_durations_names_postures(void **state)
{
    (void)state;
    expect_bad_both("step.cfg", SIM "duration_s = 0.3;\ntime_step_ms = 1000.0;\n" ACT,
                    "step.cfg:3: time_step_ms: a step of 1000 ms is longer than the run's duration of 0.3 s");
    expect_bad_both("zero.cfg", SIM "duration_s = 0;\n" ACT,
                    "zero.cfg:2: duration_s: 0 s: a run needs a duration above 0");
    expect_bad_both("case_zero.cfg", SIM ACT "cases = (\n  { name = \"a\"; duration_s = 0.0; }\n);\n",
                    "case_zero.cfg:4: duration_s: 0 s");
    expect_bad_both("dots.cfg", SIM "duration_s = 0.05;\n" ACT "cases = (\n  { name = \"..\"; }\n);\n",
                    "dots.cfg:5: cases[0].name: '..': a case name may not start with '.'");
    expect_bad_both("stops.cfg", SIM "duration_s = 0.05;\ninitial_deg = { PIP_flex = 170.0; };\n" ACT,
                    "stops.cfg:3: initial_deg.PIP_flex: starting angle 170 deg is outside the joint's stops");
    /* --dt longer than the scene's duration: refused by run as well */
    write_file("short.cfg", SIM "duration_s = 0.05;\n" ACT);
    char args[1200], err[4096];
    snprintf(args, sizeof args, "run %s/short.cfg --dt 0.1 -o %s/short_out -q", tmpdir, tmpdir);
    assert_int_equal(run(args, err, sizeof err), 2);
    assert_non_null(strstr(err, "a step of 100 ms is longer than the run's duration of 0.05 s"));
}

static void test_bad_inputs(void **state)
{
    (void)state;
    expect_bad("unknown_key.cfg", HEAD "hand = {\n  passive = \"normal\";\n  pasive = \"high\";\n};\n",
               "unknown_key.cfg:4: hand.pasive: unknown key");
    expect_bad("wrong_type.cfg", HEAD "\nhand = { hand_length_cm = \"long\"; };\n",
               "wrong_type.cfg:3: hand.hand_length_cm: wrong type");
    expect_bad("range.cfg", HEAD "time_step_ms = 1.0;\nhand = {\n  strength = 50.0;\n};\n",
               "range.cfg:4: hand.strength: 50 is out of range");
    expect_bad("level.cfg", HEAD "hand = { passive = \"severe\"; };\n",
               "level.cfg:2: hand.passive: 'severe' is not one of normal");
    expect_bad("muscle.cfg",
               "experiment = \"simulate\";\nactivations = (\n  { muscle = \"FDX\"; t_s = [0.0]; value = [0.5]; }\n);\n",
               "muscle.cfg:3");
    expect_bad("surgery.cfg", HEAD "hand = { surgeries = (\n  { kind = \"amputation\"; }\n); };\n",
               "surgery.cfg:3: surgeries[0].kind: 'amputation'");
    expect_bad("include.cfg", HEAD "@include \"no/such/file.cfg\"\n",
               "include.cfg:2: @include: cannot open 'no/such/file.cfg' (looked for ");
    expect_bad("truncated.cfg", HEAD "hand = { passive = \"normal\";\n", "truncated.cfg:");
    write_file("binary.cfg", "experiment = \"isometric\";\n");
    {
        char path[512];
        snprintf(path, sizeof path, "%s/binary.cfg", tmpdir);
        FILE *f = fopen(path, "ab");
        fputc(0, f);
        fputs("\x01\x02garbage", f);
        fclose(f);
        char args[600], err[4096];
        snprintf(args, sizeof args, "check %s", path);
        assert_int_equal(run(args, err, sizeof err), 2);
        assert_non_null(strstr(err, "binary"));
    }
    {
        char err[4096];
        assert_int_equal(run("check /no/such/scene.cfg", err, sizeof err), 2);
        assert_non_null(strstr(err, "/no/such/scene.cfg"));
        assert_int_equal(run("run --dt banana", err, sizeof err), 2);
        assert_non_null(strstr(err, "--dt"));
    }
}

static void read_text(const char *path, char *buf, size_t n)
{
    FILE *f = fopen(path, "r");
    if (!f) fail_msg("cannot open %s", path);
    size_t k = fread(buf, 1, n - 1, f);
    buf[k] = '\0';
    fclose(f);
}

static int count_lines(const char *text)
{
    int n = 0;
    for (const char *p = text; *p; p++) n += *p == '\n';
    return n;
}

static void test_minimal_run_and_outputs(void **state)
{
    (void)state;
    write_file("mini.cfg", "experiment = \"simulate\";\nduration_s = 0.05;\n"
                           "activations = ( { muscle = \"FDS\"; t_s = [0.0]; value = [0.3]; } );\n");
    char args[600], err[4096];
    snprintf(args, sizeof args, "run %s/mini.cfg -o %s/mini_out -q", tmpdir, tmpdir);
    assert_int_equal(run(args, err, sizeof err), 0);
    static char text[1 << 20];
    char path[600];
    snprintf(path, sizeof path, "%s/mini_out/results.tsv", tmpdir);
    read_text(path, text, sizeof text);
    assert_memory_equal(text, "experiment\tcase\tquantity\tvalue\tunit\n", 36);
    assert_non_null(strstr(text, "simulate\trun\tMCP\t"));
    /* the trajectory at the default 200 Hz for 50 ms: 11 rows; .mot header consistent with it; the
     * columns' units in their names (deg, deg/s, cm) */
    snprintf(path, sizeof path, "%s/mini_out/trajectory.csv", tmpdir);
    read_text(path, text, sizeof text);
    int csv_rows = count_lines(text) - 1;
    assert_int_equal(csv_rows, 11);
    assert_non_null(strstr(text, ",MCP_flex_deg,"));
    assert_non_null(strstr(text, ",MCP_flex_rate_deg_s,"));
    assert_non_null(strstr(text, ",object_x_cm,"));
    assert_null(strstr(text, "_rad"));
    snprintf(path, sizeof path, "%s/mini_out/trajectory.sto", tmpdir);
    assert_int_equal(access(path, F_OK), -1); /* the default formats: csv and mot */
    snprintf(path, sizeof path, "%s/mini_out/trajectory.mot", tmpdir);
    read_text(path, text, sizeof text);
    assert_non_null(strstr(text, "version=1\n"));
    assert_non_null(strstr(text, "inDegrees=yes\n"));
    const char *nr = strstr(text, "nRows=");
    assert_non_null(nr);
    assert_int_equal(atoi(nr + 6), csv_rows);
    const char *eh = strstr(text, "endheader\n");
    assert_non_null(eh);
    assert_int_equal(count_lines(eh) - 2, csv_rows); /* endheader line, column header line */
    /* --dt: a 10 ms step, longer than the 5 ms row interval, gives a row every step */
    snprintf(args, sizeof args, "run %s/mini.cfg -o %s/mini_dt --dt 0.01 -q", tmpdir, tmpdir);
    assert_int_equal(run(args, err, sizeof err), 0);
    snprintf(path, sizeof path, "%s/mini_dt/trajectory.csv", tmpdir);
    read_text(path, text, sizeof text);
    assert_int_equal(count_lines(text) - 1, 6);
    /* outputs: 1 kHz rows, only the .sto; and a format that does not exist */
    write_file("rate.cfg", "experiment = \"simulate\";\nduration_s = 0.05;\n"
                           "outputs = { trajectory_rate_hz = 1000.0; formats = [\"sto\"]; };\n");
    snprintf(args, sizeof args, "run %s/rate.cfg -o %s/rate_out -q", tmpdir, tmpdir);
    assert_int_equal(run(args, err, sizeof err), 0);
    snprintf(path, sizeof path, "%s/rate_out/trajectory.sto", tmpdir);
    read_text(path, text, sizeof text);
    assert_int_equal(count_lines(strstr(text, "endheader\n")) - 2, 51);
    snprintf(path, sizeof path, "%s/rate_out/trajectory.csv", tmpdir);
    assert_int_equal(access(path, F_OK), -1);
    write_file("fmt.cfg",
               "experiment = \"simulate\";\nduration_s = 0.05;\noutputs = { formats = [\"csv\", \"c3d\"]; };\n");
    snprintf(args, sizeof args, "check %s/fmt.cfg", tmpdir);
    assert_int_equal(run(args, err, sizeof err), 2);
    assert_non_null(strstr(err, "fmt.cfg:3: outputs.formats: 'c3d' is not a trajectory format"));
    /* --results-only: no trajectory whatever the scene says */
    snprintf(args, sizeof args, "run %s/mini.cfg -o %s/mini_ro --results-only -q", tmpdir, tmpdir);
    assert_int_equal(run(args, err, sizeof err), 0);
    snprintf(path, sizeof path, "%s/mini_ro/trajectory.csv", tmpdir);
    assert_int_equal(access(path, F_OK), -1);
}

static void test_case_option(void **state)
{
    (void)state;
    char args[600], err[4096];
    snprintf(args, sizeof args, "run scenes/isometric.cfg --case FDS -o %s/iso_one -q", tmpdir);
    assert_int_equal(run(args, err, sizeof err), 0);
    static char text[1 << 16];
    char path[600];
    snprintf(path, sizeof path, "%s/iso_one/results.tsv", tmpdir);
    read_text(path, text, sizeof text);
    assert_int_equal(count_lines(text), 2); /* header and FDS only */
    assert_non_null(strstr(text, "isometric\tFDS\tforce\t60.9\tN\n"));
    snprintf(args, sizeof args, "run scenes/isometric.cfg --case nosuch -o %s/iso_none -q", tmpdir);
    assert_int_equal(run(args, err, sizeof err), 2);
}

/* A 600 s run into out, sent sig while it runs; its wait status. */
static int run_long_then_signal(const char *out, int sig)
{
    write_file("long.cfg", "experiment = \"simulate\";\nduration_s = 600.0;\n"
                           "activations = ( { muscle = \"FDS\"; t_s = [0.0]; value = [0.3]; } );\n");
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        char scene[400];
        snprintf(scene, sizeof scene, "%s/long.cfg", tmpdir);
        if (!freopen("/dev/null", "w", stderr)) _exit(126);
        /* a caller that does not ignore the signal: a test started in the background of a non-interactive
         * shell (or under nohup) inherits SIGINT and SIGQUIT (SIGHUP) ignored, which handsim keeps ignored */
        for (int k = 0; k < 4; k++) signal((int[]){SIGINT, SIGTERM, SIGHUP, SIGQUIT}[k], SIG_DFL);
        execl(bin(), bin(), "run", scene, "-o", out, "-q", (char *)NULL);
        _exit(127);
    }
    /* signal it once it is running: when its staging folder exists (up to 20 s on a loaded machine,
     * where a fixed delay could land before the run has set its handlers), then 0.1 s more */
    char probe[600];
    snprintf(probe, sizeof probe, "ls -d %s.staging-* >/dev/null 2>&1", out);
    for (int i = 0; i < 400 && system(probe) != 0; i++) nanosleep(&(struct timespec){0, 50000000L}, NULL);
    nanosleep(&(struct timespec){0, 100000000L}, NULL);
    kill(pid, sig);
    int st;
    waitpid(pid, &st, 0);
    return st;
}

/* SIGINT, SIGTERM, SIGHUP and SIGQUIT during a run: no output folder, no staging folder, no results.tsv. */
static void interrupt_with(int sig, int want_status)
{
    char out[400];
    snprintf(out, sizeof out, "%s/long_out_%d", tmpdir, sig);
    int st = run_long_then_signal(out, sig);
    assert_true(WIFEXITED(st));
    assert_int_equal(WEXITSTATUS(st), want_status);
    struct stat sb;
    assert_int_not_equal(stat(out, &sb), 0);
    char cmd[600];
    snprintf(cmd, sizeof cmd, "ls -d %s.staging-* >/dev/null 2>&1", out);
    assert_int_not_equal(system(cmd), 0);
}

static void test_interrupted_run_leaves_nothing(void **state)
{
    (void)state;
    interrupt_with(SIGINT, 130);
    interrupt_with(SIGTERM, 143);
    interrupt_with(SIGHUP, 129);
    interrupt_with(SIGQUIT, 131);
}

/* SIGKILL leaves the staging folder (nothing can run); the next run on the same -o is not blocked
 * and removes it. */
static void test_killed_run_is_reclaimed(void **state)
{
    (void)state;
    write_file("short.cfg", "experiment = \"simulate\";\nduration_s = 0.02;\n"
                            "activations = ( { muscle = \"FDS\"; t_s = [0.0]; value = [0.3]; } );\n");
    char out[400], cmd[1400], err[4096], args[1000];
    snprintf(out, sizeof out, "%s/killed", tmpdir);
    int st = run_long_then_signal(out, SIGKILL);
    assert_true(WIFSIGNALED(st) && WTERMSIG(st) == SIGKILL);
    snprintf(cmd, sizeof cmd, "ls -d %s.staging-* >/dev/null 2>&1", out);
    assert_int_equal(system(cmd), 0); /* left behind */
    snprintf(args, sizeof args, "run %s/short.cfg -o %s -q", tmpdir, out);
    assert_int_equal(run(args, err, sizeof err), 0);
    assert_int_not_equal(system(cmd), 0); /* reclaimed */
}

/* A folder that merely holds a results.tsv (a user's project) is refused with exit 2, untouched;
 * a folder the same command published is replaced on the next run. */
static void test_run_never_replaces_a_users_folder(void **state)
{
    (void)state;
    char cmd[1400], err[4096], args[1000];
    snprintf(cmd, sizeof cmd, "mkdir -p %s/p/src && touch %s/p/results.tsv %s/p/thesis.tex %s/p/src/a.py", tmpdir,
             tmpdir, tmpdir, tmpdir);
    assert_int_equal(system(cmd), 0);
    snprintf(args, sizeof args, "run scenes/isometric.cfg --case FDS -o %s/p -q", tmpdir);
    assert_int_equal(run(args, err, sizeof err), 2);
    assert_non_null(strstr(err, "which is not handsim's"));
    snprintf(cmd, sizeof cmd, "test -f %s/p/thesis.tex && test -f %s/p/src/a.py && test ! -s %s/p/results.tsv", tmpdir,
             tmpdir, tmpdir);
    assert_int_equal(system(cmd), 0);
    snprintf(args, sizeof args, "run scenes/isometric.cfg --case FDS -o %s/mine -q", tmpdir);
    assert_int_equal(run(args, err, sizeof err), 0);
    assert_int_equal(run(args, err, sizeof err), 0);
    snprintf(cmd, sizeof cmd, "test -f %s/mine/.handsim && test -s %s/mine/results.tsv", tmpdir, tmpdir);
    assert_int_equal(system(cmd), 0);
}


/* handsim-core (beside the binary under test): the same results, byte for byte, for a dynamic scene with
 * a trajectory, and a clear refusal (exit 2) of anything that draws. */
static void test_core_binary_same_results_no_pictures(void **state)
{
    (void)state;
    char core[600], cmd[3000];
    snprintf(core, sizeof core, "%s-core", bin());
    if (access(core, X_OK) != 0) fail_msg("%s: not built (make builds it beside handsim)", core);
    snprintf(cmd, sizeof cmd,
             "%s run scenes/darling_cole.cfg -o %s/full -q && %s run scenes/darling_cole.cfg -o %s/core -q && "
             "cmp %s/full/results.tsv %s/core/results.tsv && cmp %s/full/trajectory.csv %s/core/trajectory.csv",
             bin(), tmpdir, core, tmpdir, tmpdir, tmpdir, tmpdir, tmpdir);
    assert_int_equal(system(cmd), 0);
    char err[4096];
    snprintf(cmd, sizeof cmd, "%s run scenes/flex_demo.cfg --frames -o %s/nof -q 2>%s/core.err", core, tmpdir, tmpdir);
    int st = system(cmd);
    assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 2);
    snprintf(cmd, sizeof cmd, "%s/core.err", tmpdir);
    FILE *f = fopen(cmd, "r");
    assert_non_null(f);
    size_t k = fread(err, 1, sizeof err - 1, f);
    err[k] = '\0';
    fclose(f);
    assert_non_null(strstr(err, "--frames: this is handsim-core, the binary without the renderer"));
    snprintf(cmd, sizeof cmd, "%s/nof", tmpdir);
    assert_int_not_equal(access(cmd, F_OK), 0); /* nothing published */
    snprintf(cmd, sizeof cmd, "%s render scenes/isometric.cfg -o %s/x.png 2>/dev/null", core, tmpdir);
    st = system(cmd);
    assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 2);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bad_inputs),
        cmocka_unit_test(test_bad_durations_names_postures),
        cmocka_unit_test(test_error_format_holds),
        cmocka_unit_test(test_command_line_gaps),
        cmocka_unit_test(test_implausible_data_refused),
        cmocka_unit_test(test_minimal_run_and_outputs),
        cmocka_unit_test(test_case_option),
        cmocka_unit_test(test_interrupted_run_leaves_nothing),
        cmocka_unit_test(test_killed_run_is_reclaimed),
        cmocka_unit_test(test_run_never_replaces_a_users_folder),
        cmocka_unit_test(test_core_binary_same_results_no_pictures),
    };
    return cmocka_run_group_tests_name("cli", tests, setup, teardown);
}
