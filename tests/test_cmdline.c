/* test_cmdline.c: the command line as getopt_long reads it (src/io/cliopt.c): --opt=value means what
 * --opt value means, -h answers for every command that `handsim --help` lists and the man page has a
 * section for each of them, a refused value is told with the range that is accepted, `check` counts
 * the cases its run makes, and a mixed int/float array names its key and the fix. The binary is
 * $HANDSIM (tests/run-all sets it) or ./build/handsim. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "handsim_run.h"

static char tmp[256];

static int setup(void **state)
{
    (void)state;
    (void)handsim_run;
    return make_tmp(tmp, sizeof tmp, "cmdline") ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    remove_tree(tmp);
    return 0;
}

/* `handsim ARGS`, its stderr into err; the exit status. */
static int sh(const char *args, char *err, size_t n)
{
    char path[400];
    snprintf(path, sizeof path, "%s/stderr.txt", tmp);
    return handsim_shell(args, path, err, n);
}

/* `handsim ARGS` with stdout into a malloc'd string (freed by the caller); the status in *st. */
static char *out_of(const char *args, int *st)
{
    char cmd[2048], path[400];
    snprintf(path, sizeof path, "%s/stdout.txt", tmp);
    snprintf(cmd, sizeof cmd, "%s %s > '%s' 2>/dev/null", handsim_bin(), args, path);
    int s = system(cmd);
    *st = WIFEXITED(s) ? WEXITSTATUS(s) : -1;
    char *text = read_all(path, NULL);
    assert_non_null(text);
    return text;
}

/* The commands `handsim --help` lists: the words indented by exactly two spaces under "commands:". */
static int listed_commands(char names[16][32])
{
    int st, n = 0;
    char *help = out_of("--help", &st);
    assert_int_equal(st, 0);
    const char *p = strstr(help, "commands:\n");
    assert_non_null(p);
    for (p = strchr(p, '\n') + 1; *p && n < 16; p = strchr(p, '\n') ? strchr(p, '\n') + 1 : p + strlen(p)) {
        if (p[0] != ' ' || p[1] != ' ' || p[2] < 'a' || p[2] > 'z') continue;
        int k = 0;
        while (k < 31 && ((p[2 + k] >= 'a' && p[2 + k] <= 'z') || p[2 + k] == '-')) names[n][k] = p[2 + k], k++;
        names[n++][k] = '\0';
    }
    free(help);
    return n;
}

static void test_every_command_answers_h_and_has_a_man_section(void **state)
{
    (void)state;
    char names[16][32];
    int n = listed_commands(names);
    assert_true(n >= 9); /* run check list sweep plan render pose fit-passive export, at least */
    char *man = read_all("docs/handsim.1", NULL);
    assert_non_null(man);
    const char *cmds = strstr(man, "\n.SH COMMANDS\n"), *end = cmds ? strstr(cmds + 1, "\n.SH ") : NULL;
    assert_true(cmds && end);
    int saw_fit = 0;
    for (int i = 0; i < n; i++) {
        saw_fit |= strcmp(names[i], "fit-passive") == 0;
        int st;
        char args[80], want[80];
        snprintf(args, sizeof args, "%.31s -h", names[i]);
        char *u = out_of(args, &st);
        snprintf(want, sizeof want, "usage: handsim %.31s", names[i]);
        if (st != 0 || strncmp(u, want, strlen(want)) != 0) fail_msg("%s -h: exit %d, printed %.200s", names[i], st, u);
        free(u);
        /* its item in COMMANDS: ".TP" then ".B name" (a '-' written \- as troff wants it) */
        char item[80], esc[64];
        size_t k = 0;
        for (const char *c = names[i]; *c && k < sizeof esc - 2; c++) {
            if (*c == '-') esc[k++] = '\\';
            esc[k++] = *c;
        }
        esc[k] = '\0';
        snprintf(item, sizeof item, "\n.TP\n.B %s\n", esc);
        const char *at = strstr(cmds, item);
        if (!at || at > end) fail_msg("docs/handsim.1 has no COMMANDS item for %s", names[i]);
    }
    assert_true(saw_fit);
    free(man);
}

/* --case=NAME and --out=DIR are --case NAME and -o DIR: the run makes only that case, where said. */
static void test_equals_form(void **state)
{
    (void)state;
    char args[800], err[4096], path[600];
    snprintf(args, sizeof args, "run scenes/isometric.cfg --case=FDS --out=%s/eq -q", tmp);
    assert_int_equal(sh(args, err, sizeof err), 0);
    snprintf(path, sizeof path, "%s/eq/results.tsv", tmp);
    char *res = read_all(path, NULL);
    assert_non_null(res);
    int rows = 0;
    for (const char *l = strchr(res, '\n'); l && l[1]; l = strchr(l + 1, '\n')) {
        rows++;
        if (strncmp(l + 1, "isometric\tFDS\t", 14) != 0) fail_msg("a row of another case: %.80s", l + 1);
    }
    assert_true(rows >= 1);
    free(res);
    /* options after the operand, and a short option glued to its value */
    snprintf(args, sizeof args, "run -q -o%s/eq2 scenes/isometric.cfg --case FDP", tmp);
    assert_int_equal(sh(args, err, sizeof err), 0);
    snprintf(path, sizeof path, "%s/eq2/results.tsv", tmp);
    assert_int_equal(access(path, R_OK), 0);
}

/* Each refusal: exit 2, one line, naming the option and what would have been accepted. */
static void expect(const char *args, const char *want)
{
    char err[4096];
    int st = sh(args, err, sizeof err);
    if (st != 2 || !strstr(err, want))
        fail_msg("handsim %s: exit %d, stderr '%s'; expected 2 and '%s'", args, st, err, want);
    const char *nl = strchr(err, '\n');
    assert_true(nl && nl[1] == '\0');
}

static void test_refusals_say_what_is_accepted(void **state)
{
    (void)state;
    expect("run scenes/isometric.cfg --dt 1", "--dt: 1 s is too large: a time step from 1e-06 to 0.1 s is accepted");
    expect("run scenes/isometric.cfg --dt=0", "--dt: 0 s is too small: a time step from 1e-06 to 0.1 s is accepted");
    expect("run scenes/isometric.cfg --dt=fast", "--dt: 'fast' is not a number: a time step from 1e-06 to 0.1 s");
    expect("run scenes/isometric.cfg --dt", "--dt: needs a value (handsim run --help)");
    expect("run scenes/isometric.cfg --frames=2", "--frames: takes no value: write --frames alone");
    expect("run scenes/isometric.cfg --nosuch", "--nosuch: unknown option (handsim run --help lists them)");
    expect("run scenes/isometric.cfg --view top", "--view: 'top' is not a view: side, palmar or front is accepted");
    expect("render scenes/isometric.cfg --size=8x8",
           "--size: '8x8' is not WIDTHxHEIGHT: two whole numbers of pixels from 16 to 4096");
    expect("sweep scenes/sweeps/palmar_grasp_object.cfg --jobs=0",
           "--jobs: 0 is too small: a number of processes from 1 to 4096");
    expect("pose MCP_flex=200", "MCP_flex: 200 deg is too large: an angle from -180 to 180 deg is accepted");
    expect("pose --hand-length-cm=x", "--hand-length-cm: 'x' is not a number: a hand length from 1 to 100 cm");
    expect("list extra", "list: takes no arguments");
    char path[400], args[1200];
    snprintf(path, sizeof path, "%s/two.cfg", tmp);
    write_text_or_fail(path, "experiment = \"simulate\";\nduration_s = 0.01;\n"
                             "cases = ( { name = \"slow\"; }, { name = \"fast\"; } );\n");
    snprintf(args, sizeof args, "run %s --case=medium -q -o %s/two_out", path, tmp);
    expect(args, "--case: the scene has no case named 'medium'; its cases: slow, fast");
    expect("run a.cfg b.cfg", "b.cfg: only one scene per run");
}

/* check counts the run's cases: lateral_pinch makes two fused patterns per fusion angle (the shipped
 * scene lists 5), the alternative and the optimized: 2 x 5 + 2 = 12; isometric's count is the number
 * of distinct cases its run writes into results.tsv. */
static void test_check_counts_the_runs_cases(void **state)
{
    (void)state;
    int st;
    char *said = out_of("check scenes/lateral_pinch.cfg", &st);
    assert_int_equal(st, 0);
    if (!strstr(said, "ok (lateral_pinch, 12 cases)")) fail_msg("check said: %s", said);
    free(said);
    said = out_of("check scenes/isometric.cfg", &st);
    assert_int_equal(st, 0);
    const char *c = strstr(said, "isometric, ");
    assert_non_null(c);
    int claimed = atoi(c + 11);
    free(said);
    char args[600], err[4096], path[600];
    snprintf(args, sizeof args, "run scenes/isometric.cfg -o %s/iso -q", tmp);
    assert_int_equal(sh(args, err, sizeof err), 0);
    snprintf(path, sizeof path, "%s/iso/results.tsv", tmp);
    char *res = read_all(path, NULL);
    assert_non_null(res);
    char seen[64][32];
    int n = 0;
    for (const char *l = strchr(res, '\n'); l && l[1]; l = strchr(l + 1, '\n')) {
        const char *t1 = strchr(l + 1, '\t'), *t2 = t1 ? strchr(t1 + 1, '\t') : NULL;
        if (!t2) continue;
        char cn[32];
        snprintf(cn, sizeof cn, "%.*s", (int)(t2 - t1 - 1), t1 + 1);
        int dup = 0;
        for (int k = 0; k < n; k++) dup |= strcmp(seen[k], cn) == 0;
        if (!dup && n < 64) snprintf(seen[n++], sizeof seen[0], "%s", cn);
    }
    free(res);
    assert_true(n > 1);
    assert_int_equal(claimed, n);
}

/* [0.0, 40, 40, 0.0]: libconfig's "mismatched element type in array" becomes file:line: key: the fix,
 * on the line of the array, also when the array runs over two lines. */
static void test_mixed_array_names_key_and_fix(void **state)
{
    (void)state;
    char path[400], args[600];
    snprintf(path, sizeof path, "%s/mixed.cfg", tmp);
    write_text_or_fail(path, "experiment = \"simulate\";\nduration_s = 0.2;\nactivations = (\n"
                             "  { muscle = \"FDS\"; t_s = [0.0, 0.1, 0.15, 0.2]; value = [0.0, 40, 40, 0.0]; }\n);\n");
    snprintf(args, sizeof args, "check %s", path);
    char want[600];
    snprintf(want, sizeof want,
             "%s:4: value: an array holds numbers of one kind, and this one mixes decimals with whole "
             "numbers: write 40.0 for 40",
             path);
    expect(args, want);
    snprintf(path, sizeof path, "%s/mixed2.cfg", tmp);
    write_text_or_fail(path, "experiment = \"lateral_pinch\";\n@include \"hand/default.cfg\"\nfusion_angles_deg = [\n"
                             "  10, 20.5 ];\n");
    snprintf(args, sizeof args, "check %s", path);
    snprintf(want, sizeof want,
             "%s:4: fusion_angles_deg: an array holds numbers of one kind, and this one mixes decimals "
             "with whole numbers: write 10.0 for 10",
             path);
    expect(args, want);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_every_command_answers_h_and_has_a_man_section),
        cmocka_unit_test(test_equals_form),
        cmocka_unit_test(test_refusals_say_what_is_accepted),
        cmocka_unit_test(test_check_counts_the_runs_cases),
        cmocka_unit_test(test_mixed_array_names_key_and_fix),
    };
    return cmocka_run_group_tests_name("cmdline", tests, setup, teardown);
}
