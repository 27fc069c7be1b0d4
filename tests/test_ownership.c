#define _XOPEN_SOURCE 700 /* realpath */
/* test_ownership.c: handsim replaces only what it wrote (docs/outputs.md, "Which folders handsim
 * replaces"), plans are refused up front at their own lines, variants die with their sweep, two
 * sweeps into one folder do not race, published modes follow the umask, and data-table errors name
 * the table and line that hold the bad value. Every case runs the real binary ($HANDSIM). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "handsim_run.h"
#include <errno.h>
#include <limits.h>
#include <sys/stat.h>

static char tmp[256];
static char scene[PATH_MAX + 64]; /* a quick scene (flex_demo, absolute) */

static int setup(void **state)
{
    (void)state;
    char cwd[PATH_MAX];
    if (!getcwd(cwd, sizeof cwd)) return -1;
    snprintf(scene, sizeof scene, "%s/scenes/flex_demo.cfg", cwd);
    return make_tmp(tmp, sizeof tmp, "own") ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    remove_tree(tmp);
    return 0;
}

static char *path_in(char *buf, size_t n, const char *rel)
{
    snprintf(buf, n, "%s/%s", tmp, rel);
    return buf;
}

/* `handsim run SCENE -o DIR -q`: the exit status, stderr in err[n] */
static int run_into(const char *dir, char *err, size_t n)
{
    char log[600];
    path_in(log, sizeof log, "run.log");
    const char *args[] = {"run", scene, "-o", dir, "-q", NULL};
    int rc = handsim_run(args, log, 120);
    char *e = read_all(log, NULL);
    snprintf(err, n, "%s", e ? e : "");
    free(e);
    return rc;
}

static void expect_text(const char *path, const char *want)
{
    char *got = read_all(path, NULL);
    if (!got || strcmp(got, want) != 0) fail_msg("%s holds '%s', expected '%s'", path, got ? got : "(nothing)", want);
    free(got);
}

static void expect_in(const char *text, const char *want)
{
    if (!strstr(text, want)) fail_msg("expected '%s' in: %s", want, text);
}

/* A user's file added to a published run folder: the rerun is refused naming it, and it survives;
 * without it the rerun replaces the folder. */
static void test_rerun_keeps_a_users_file(void **state)
{
    (void)state;
    char dir[600], note[700], err[2048];
    path_in(dir, sizeof dir, "run1");
    assert_int_equal(run_into(dir, err, sizeof err), 0);
    snprintf(note, sizeof note, "%s/main.py", dir);
    write_text_or_fail(note, "print('mine')\n");
    assert_int_equal(run_into(dir, err, sizeof err), 2);
    expect_in(err, "'main.py'");
    expect_text(note, "print('mine')\n");
    assert_int_equal(remove(note), 0);
    assert_int_equal(run_into(dir, err, sizeof err), 0);
}

/* A user's folder holding only a folder named like the stamp is not stamped: refused, untouched. */
static void test_a_folder_named_like_the_stamp(void **state)
{
    (void)state;
    char dir[600], f[700], err[2048];
    path_in(dir, sizeof dir, "fake_stamp");
    snprintf(f, sizeof f, "%s/.handsim", dir);
    assert_int_equal(mkdir(dir, 0777), 0);
    assert_int_equal(mkdir(f, 0777), 0);
    snprintf(f, sizeof f, "%s/.handsim/data", dir);
    write_text_or_fail(f, "precious\n");
    assert_int_equal(run_into(dir, err, sizeof err), 2);
    expect_in(err, "'.handsim'");
    expect_text(f, "precious\n");
}

/* A copy of a run folder, stamp included: unchanged it may be replaced (nothing in it is anybody's),
 * with a notebook added or a file edited it is refused naming that entry. */
static void test_copied_run_folder(void **state)
{
    (void)state;
    char a[600], b[600], cmd[16384], err[2048], f[700];
    path_in(a, sizeof a, "orig");
    path_in(b, sizeof b, "copy");
    assert_int_equal(run_into(a, err, sizeof err), 0);
    snprintf(cmd, sizeof cmd, "cp -a '%s' '%s'", a, b);
    assert_int_equal(system(cmd), 0);
    assert_int_equal(run_into(b, err, sizeof err), 0);
    snprintf(cmd, sizeof cmd, "rm -rf '%s' && cp -a '%s' '%s' && mkdir '%s/notes' && echo x > '%s/notes/n.md'", b, a, b,
             b, b);
    assert_int_equal(system(cmd), 0);
    assert_int_equal(run_into(b, err, sizeof err), 2);
    expect_in(err, "'notes'");
    snprintf(f, sizeof f, "%s/notes/n.md", b);
    expect_text(f, "x\n");
    /* the same length, one byte changed: still the user's */
    snprintf(cmd, sizeof cmd, "rm -rf '%s' && cp -a '%s' '%s' && sed -i '1s/./X/' '%s/table.md'", b, a, b, b);
    assert_int_equal(system(cmd), 0);
    assert_int_equal(run_into(b, err, sizeof err), 2);
    expect_in(err, "'table.md'");
    expect_in(err, "changed since handsim wrote it");
}

/* A user's folder holding entries with a sweep's names is not a sweep folder: refused, untouched. */
static void test_sweep_names_are_not_a_stamp(void **state)
{
    (void)state;
    char dir[600], sw[600], f[700], log[700], text[16384];
    path_in(dir, sizeof dir, "project");
    assert_int_equal(mkdir(dir, 0777), 0);
    static const char *const names[] = {"summary.md", "sweep.tsv", "collect.sh"};
    for (int i = 0; i < 3; i++) {
        snprintf(f, sizeof f, "%s/%s", dir, names[i]);
        write_text_or_fail(f, "the user's\n");
    }
    snprintf(f, sizeof f, "%s/runs", dir);
    assert_int_equal(mkdir(f, 0777), 0);
    snprintf(f, sizeof f, "%s/plots", dir);
    assert_int_equal(mkdir(f, 0777), 0);
    path_in(sw, sizeof sw, "tiny_sweep.cfg");
    snprintf(text, sizeof text, "base = \"%s\";\nparameters = ( { key = \"hand.strength\"; values = [0.9, 1.0]; } );\n",
             scene);
    write_text_or_fail(sw, text);
    path_in(log, sizeof log, "sweep.log");
    const char *args[] = {"sweep", sw, "-o", dir, "-q", NULL};
    assert_int_equal(handsim_run(args, log, 120), 2);
    char *e = read_all(log, NULL);
    assert_non_null(e);
    expect_in(e, "'collect.sh'"); /* the first entry in name order */
    free(e);
    for (int i = 0; i < 3; i++) {
        snprintf(f, sizeof f, "%s/%s", dir, names[i]);
        expect_text(f, "the user's\n");
    }
    snprintf(f, sizeof f, "%s/.handsim-sweep", dir);
    assert_int_equal(access(f, F_OK), -1); /* nothing written into it */
}

/* A sweep folder that a user added to, or whose summary the user edited, is refused; restored, it runs. */
static void test_sweep_folder_with_a_users_file(void **state)
{
    (void)state;
    char dir[600], sw[600], f[700], log[700], text[16384];
    path_in(dir, sizeof dir, "sweep1");
    path_in(sw, sizeof sw, "tiny_sweep2.cfg");
    snprintf(text, sizeof text, "base = \"%s\";\nparameters = ( { key = \"hand.strength\"; values = [0.9, 1.0]; } );\n",
             scene);
    write_text_or_fail(sw, text);
    path_in(log, sizeof log, "sweep.log");
    const char *args[] = {"sweep", sw, "-o", dir, "-q", NULL};
    assert_int_equal(handsim_run(args, log, 120), 0);
    snprintf(f, sizeof f, "%s/runs/0001/notebook.ipynb", dir);
    write_text_or_fail(f, "{}\n");
    assert_int_equal(handsim_run(args, log, 120), 2);
    char *e = read_all(log, NULL);
    assert_non_null(e);
    expect_in(e, "'runs/0001/notebook.ipynb'");
    free(e);
    assert_int_equal(remove(f), 0);
    snprintf(f, sizeof f, "%s/summary.md", dir);
    char *was = read_all(f, NULL);
    assert_non_null(was);
    write_text_or_fail(f, "my own summary\n");
    assert_int_equal(handsim_run(args, log, 120), 2);
    expect_text(f, "my own summary\n");
    write_text_or_fail(f, was);
    free(was);
    assert_int_equal(handsim_run(args, log, 120), 0);
}

/* A registry sweep (make uncertainty's) writes bands.tsv and bands.md and links its variant 0's data: its
 * stamp records them, so a rerun into its own folder replaces it (exit 0), and a user's edit of bands.md is
 * refused naming it. */
static void test_registry_sweep_reruns_its_own_folder(void **state)
{
    (void)state;
    char dir[600], sw[PATH_MAX + 64], f[700], log[700], cwd[PATH_MAX];
    assert_non_null(getcwd(cwd, sizeof cwd));
    snprintf(sw, sizeof sw, "%s/scenes/sweeps/uncertainty/isometric.cfg", cwd);
    path_in(dir, sizeof dir, "registry1");
    path_in(log, sizeof log, "registry.log");
    const char *args[] = {"sweep", sw, "-o", dir, "--draws", "4", "-q", NULL};
    assert_int_equal(handsim_run(args, log, 300), 0);
    assert_int_equal(handsim_run(args, log, 300), 0);
    snprintf(f, sizeof f, "%s/bands.md", dir);
    write_text_or_fail(f, "my own notes\n");
    assert_int_equal(handsim_run(args, log, 300), 2);
    char *e = read_all(log, NULL);
    assert_non_null(e);
    expect_in(e, "'bands.md'");
    free(e);
    expect_text(f, "my own notes\n");
}

/* Four sweeps started at once into one new folder: one runs, the others exit 2 "in use by PID N" naming
 * that one (never "No such file or directory"). The variants run for minutes, so the four overlap
 * however loaded the machine is; the winner is stopped by SIGTERM once the others are done. */
static void test_concurrent_sweeps(void **state)
{
    (void)state;
    char dir[600], sw[600], text[16384], base[700], errs[4][700];
    path_in(dir, sizeof dir, "race/new");
    path_in(base, sizeof base, "race_long.cfg");
    write_text_or_fail(base, "experiment = \"simulate\";\nduration_s = 600.0;\nhand = { strength = 1.0; };\n"
                             "activations = ( { muscle = \"FDS\"; t_s = [0.0]; value = [0.3]; } );\n");
    path_in(sw, sizeof sw, "race_sweep.cfg");
    snprintf(text, sizeof text, "base = \"%s\";\nparameters = ( { key = \"hand.strength\"; values = [0.8, 0.9]; } );\n",
             base);
    write_text_or_fail(sw, text);
    pid_t pid[4];
    for (int i = 0; i < 4; i++) {
        snprintf(errs[i], sizeof errs[i], "%s/race_err%d", tmp, i);
        pid[i] = fork();
        assert_true(pid[i] >= 0);
        if (pid[i] == 0) {
            int e = open(errs[i], O_WRONLY | O_CREAT | O_TRUNC, 0600), nul = open("/dev/null", O_RDWR);
            dup2(nul, 1), dup2(e, 2);
            execl(handsim_bin(), handsim_bin(), "sweep", sw, "-o", dir, "-q", "--jobs", "1", (char *)NULL);
            _exit(127);
        }
    }
    int done[4] = {0}, status[4] = {0}, ndone = 0;
    for (int t = 0; t < 1200 && ndone < 3; t++) { /* at most a minute for the three to give up */
        for (int i = 0; i < 4; i++)
            if (!done[i] && waitpid(pid[i], &status[i], WNOHANG) == pid[i]) done[i] = 1, ndone++;
        nanosleep(&(struct timespec){0, 50000000}, NULL);
    }
    int winner = -1;
    for (int i = 0; i < 4; i++)
        if (!done[i]) winner = i;
    for (int i = 0; i < 4; i++)
        if (!done[i]) kill(pid[i], SIGTERM), waitpid(pid[i], &status[i], 0);
    if (ndone != 3 || winner < 0) fail_msg("expected three sweeps to give up while one ran; %d ended", ndone);
    char want[64];
    snprintf(want, sizeof want, "in use by PID %ld ", (long)pid[winner]);
    for (int i = 0; i < 4; i++) {
        if (i == winner) continue;
        char *e = read_all(errs[i], NULL);
        assert_non_null(e);
        if (!(WIFEXITED(status[i]) && WEXITSTATUS(status[i]) == 2) || !strstr(e, want) || strstr(e, "No such file"))
            fail_msg("sweep %d: status %d, said: %s (expected exit 2 and '%s')", i, status[i], e, want);
        free(e);
    }
}

/* A sweep's Slurm tasks write side by side into one folder, each checking at its start that the folder
 * holds nothing but the sweep's own entries while the others are already writing there. Every entry is
 * recorded before it appears, so no task takes a sibling's file for a user's (seen before: a task
 * refused at 'runs/0005/scene.cfg, which is not this sweep's', its variants left not run). Four tasks
 * of eight variants each, each writing its eight folders at its start, started at once or 1-4 ms apart
 * as sbatch starts them, five times over; every variant must be run. */
static void test_slurm_tasks_side_by_side(void **state)
{
    (void)state;
    char base[700], sw[700], text[4096];
    path_in(base, sizeof base, "tasks_base.cfg");
    write_text_or_fail(base, "experiment = \"simulate\";\nduration_s = 0.05;\nhand = { strength = 1.0; };\n"
                             "activations = ( { muscle = \"FDS\"; t_s = [0.0]; value = [0.3]; } );\n");
    path_in(sw, sizeof sw, "tasks_sweep.cfg");
    snprintf(text, sizeof text,
             "base = \"%s\";\nparameters = ( { key = \"hand.strength\"; "
             "range = [0.6, 1.4]; steps = 32; } );\n",
             base);
    write_text_or_fail(sw, text);
    for (int round = 0; round < 5; round++) {
        char dir[700], errs[4][700], log[700];
        snprintf(dir, sizeof dir, "%s/tasks%d", tmp, round);
        pid_t pid[4];
        for (int i = 0; i < 4; i++) {
            snprintf(errs[i], sizeof errs[i], "%s/tasks%d_err%d", tmp, round, i);
            if (round) nanosleep(&(struct timespec){0, 1000000L * round}, NULL);
            pid[i] = fork();
            assert_true(pid[i] >= 0);
            if (pid[i] == 0) {
                int e = open(errs[i], O_WRONLY | O_CREAT | O_TRUNC, 0600), nul = open("/dev/null", O_RDWR);
                dup2(nul, 1), dup2(e, 2);
                char task[8];
                snprintf(task, sizeof task, "%d", i);
                execl(handsim_bin(), handsim_bin(), "sweep", sw, "-o", dir, "--task", task, "--chunk", "8", "--jobs",
                      "1", "--quiet", (char *)NULL);
                _exit(127);
            }
        }
        for (int i = 0; i < 4; i++) {
            int st = 0;
            assert_int_equal(waitpid(pid[i], &st, 0), pid[i]);
            char *e = read_all(errs[i], NULL);
            if (!WIFEXITED(st) || WEXITSTATUS(st) != 0)
                fail_msg("round %d, task %d: status %d, said: %s", round, i, st, e ? e : "");
            free(e);
        }
        snprintf(log, sizeof log, "%s/tasks%d_collect", tmp, round);
        const char *args[] = {"sweep", sw, "-o", dir, "--collect", NULL};
        int rc = handsim_run(args, log, 120);
        char *e = read_all(log, NULL);
        if (rc != 0 || !e || !strstr(e, "(32 variants: 0 failed, 0 not run)"))
            fail_msg("round %d: collect exited %d and said: %s", round, rc, e ? e : "");
        free(e);
    }
}

/* Published folders and files are as open as the umask says (0750/0640 under 027), not 0700. */
static void test_modes_follow_the_umask(void **state)
{
    (void)state;
    char dir[600], cmd[16384];
    path_in(dir, sizeof dir, "modes");
    snprintf(cmd, sizeof cmd,
             "umask 027 && '%s' run '%s' -o '%s' -q 2>/dev/null && umask 002 && '%s' run '%s' -o '%s/g' -q "
             "2>/dev/null",
             handsim_bin(), scene, dir, handsim_bin(), scene, dir);
    assert_int_equal(system(cmd), 0);
    struct stat st;
    char f[700];
    assert_int_equal(stat(dir, &st), 0);
    assert_int_equal(st.st_mode & 0777, 0750);
    snprintf(f, sizeof f, "%s/results.tsv", dir);
    assert_int_equal(stat(f, &st), 0);
    assert_int_equal(st.st_mode & 0777, 0640);
    snprintf(f, sizeof f, "%s/g", dir);
    assert_int_equal(stat(f, &st), 0);
    assert_int_equal(st.st_mode & 0777, 0775);
}

/* The number of live processes whose command line holds pattern (a variant's: its scene's path). */
static int count_children_of(const char *pattern)
{
    char cmd[16384];
    /* the first character in brackets: the shell running pgrep holds the pattern, not its match */
    snprintf(cmd, sizeof cmd, "pgrep -f -- '[%c]%s' | wc -l", pattern[0], pattern + 1);
    FILE *p = popen(cmd, "r");
    int n = -1;
    if (p && fscanf(p, "%d", &n) != 1) n = -1;
    if (p) pclose(p);
    return n;
}

/* SIGKILL to a sweep's parent: its variants end too (within a second or two), leaving no staging. */
static void test_variants_die_with_their_parent(void **state)
{
    (void)state;
    char dir[600], sw[600], text[16384];
    path_in(dir, sizeof dir, "killed");
    path_in(sw, sizeof sw, "slow_sweep.cfg");
    /* variants that would run for ten simulated minutes */
    char base[700];
    path_in(base, sizeof base, "long.cfg");
    write_text_or_fail(base, "experiment = \"simulate\";\nduration_s = 600.0;\nhand = { strength = 1.0; };\n"
                             "activations = ( { muscle = \"FDS\"; t_s = [0.0]; value = [0.3]; } );\n");
    snprintf(text, sizeof text, "base = \"%s\";\nparameters = ( { key = \"hand.strength\"; values = [0.8, 0.9]; } );\n",
             base);
    write_text_or_fail(sw, text);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        int nul = open("/dev/null", O_RDWR);
        dup2(nul, 1), dup2(nul, 2);
        execl(handsim_bin(), handsim_bin(), "sweep", sw, "-o", dir, "-q", "--jobs", "2", (char *)NULL);
        _exit(127);
    }
    int n = 0;
    char pat[700];
    snprintf(pat, sizeof pat, "%s/runs/", dir);
    for (int i = 0; i < 200 && (n = count_children_of(pat)) < 1; i++) nanosleep(&(struct timespec){0, 50000000}, NULL);
    assert_true(n >= 1);
    kill(pid, SIGKILL);
    waitpid(pid, NULL, 0);
    for (int i = 0; i < 100 && (n = count_children_of(pat)) > 0; i++) nanosleep(&(struct timespec){0, 50000000}, NULL);
    if (n != 0) fail_msg("%d variant processes outlived their sweep's SIGKILL", n);
    char cmd[16384];
    snprintf(cmd, sizeof cmd, "test -z \"$(find '%s' -name '*.staging-*')\"", dir);
    assert_int_equal(system(cmd), 0);
}

/* ---- plans ---------------------------------------------------------------------------------------- */

static int plan_run(const char *plan_text, const char *out, const char *extra, char *err, size_t n)
{
    char plan[600], log[600], cmd[16384], cwd[PATH_MAX], bin[PATH_MAX];
    path_in(plan, sizeof plan, "plan.cfg");
    write_text_or_fail(plan, plan_text);
    path_in(log, sizeof log, "plan.log");
    if (!getcwd(cwd, sizeof cwd) || !realpath(handsim_bin(), bin)) return -1;
    snprintf(cmd, sizeof cmd,
             "cd '%s' && '%s' plan '%s/scenes/plans/tetraplegic_high.cfg' plan.cfg -o '%s' -q %s "
             ">/dev/null 2> '%s'",
             tmp, bin, cwd, out, extra, log);
    int st = system(cmd);
    char *e = read_all(log, NULL);
    snprintf(err, n, "%s", e ? e : "");
    free(e);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* nothing but the plan's own files in tmp */
static void expect_nothing_left(const char *name)
{
    char cmd[16384];
    snprintf(cmd, sizeof cmd, "cd '%s' && test -z \"$(ls -A | grep -- '^%s')\"", tmp, name);
    if (system(cmd) != 0) fail_msg("a refused plan left %s* behind", name);
    assert_int_equal(system("test -z \"$(ls -d ${TMPDIR:-/tmp}/handsim-plan-check-* 2>/dev/null)\""), 0);
}

static const char plan_head[] = "title = \"t\";\ndraws = 2;\nseed = 1;\ninterventions = ( { name = \"none\"; } );\n"
                                "tasks = ( { kind = \"lateral_pinch\"; } );\nparameters = (\n";

/* An unknown key and a range beyond its key's bounds: the plan file's line, before anything runs. */
static void test_plan_refused_at_its_lines(void **state)
{
    (void)state;
    char text[2048], err[4096];
    snprintf(text, sizeof text, "%s  { key = \"hand.hand_lenght_cm\"; range = [18.0, 20.0]; }\n);\n", plan_head);
    assert_int_equal(plan_run(text, "p_typo", "", err, sizeof err), 2);
    expect_in(err, "plan.cfg:7: hand.hand_lenght_cm: ");
    expect_in(err, "unknown key");
    expect_nothing_left("p_typo");
    snprintf(text, sizeof text, "%s  { key = \"hand.hand_length_cm\"; range = [18.0, 200.0]; }\n);\n", plan_head);
    assert_int_equal(plan_run(text, "p_range", "", err, sizeof err), 2);
    expect_in(err, "plan.cfg:7: hand.hand_length_cm: ");
    expect_in(err, "200 is out of range");
    expect_nothing_left("p_range");
    /* a data cell driven beyond any physical value: the plan's line of that target */
    snprintf(text, sizeof text,
             "%s  { key = \"hand.hand_length_cm\"; range = [18.0, 20.0];\n"
             "    with = ( { key = \"data:muscles/tendons.tsv:*:tendon_slack_cm\"; op = \"scale\"; gain = 1e300; } ); "
             "}\n);\n",
             plan_head);
    assert_int_equal(plan_run(text, "p_data", "", err, sizeof err), 2);
    expect_in(err, "plan.cfg:8: data:muscles/tendons.tsv:*:tendon_slack_cm: ");
    expect_in(err, "muscles/tendons.tsv");
    expect_nothing_left("p_data");
}

/* A published plan folder that a user added to: the rerun is refused naming the file, which stays. */
static void test_plan_rerun_keeps_a_users_file(void **state)
{
    (void)state;
    char text[2048], err[4096], f[700];
    snprintf(text, sizeof text, "%s  { key = \"hand.hand_length_cm\"; range = [18.0, 20.0]; }\n);\n", plan_head);
    assert_int_equal(plan_run(text, "p_pub", "", err, sizeof err), 0);
    path_in(f, sizeof f, "p_pub/notebook.ipynb");
    write_text_or_fail(f, "{}\n");
    assert_int_equal(plan_run(text, "p_pub", "", err, sizeof err), 2);
    expect_in(err, "'notebook.ipynb'");
    expect_text(f, "{}\n");
}

/* --slurm with a folder name its scripts cannot carry: refused, and nothing made. */
static void test_plan_slurm_name_leaves_nothing(void **state)
{
    (void)state;
    char text[2048], err[4096];
    snprintf(text, sizeof text, "%s  { key = \"hand.hand_length_cm\"; range = [18.0, 20.0]; }\n);\n", plan_head);
    assert_int_equal(mkdir(path_in((char[700]){0}, 700, "q\"x"), 0777), 0);
    assert_int_equal(plan_run(text, "q\"x/pl", "--slurm", err, sizeof err), 2);
    char cmd[16384];
    snprintf(cmd, sizeof cmd, "test -z \"$(ls -A '%s/q\"x')\"", tmp);
    if (system(cmd) != 0) fail_msg("a refused --slurm name left something in its folder");
    expect_in(err, "--slurm");
}

/* SIGTERM to a running plan: it says nothing is kept, and nothing is. */
static void test_plan_sigterm_says_what_is_kept(void **state)
{
    (void)state;
    char text[2048], plan[600], log[600], out[600], cwd[PATH_MAX], prof[PATH_MAX + 64];
    snprintf(text, sizeof text,
             "title = \"t\";\ndraws = 4;\nseed = 1;\ninterventions = ( { name = \"none\"; } );\n"
             "tasks = ( { kind = \"palmar_grasp\"; } );\nparameters = (\n"
             "  { key = \"hand.hand_length_cm\"; range = [18.0, 20.0]; }\n);\n");
    path_in(plan, sizeof plan, "slow_plan.cfg");
    write_text_or_fail(plan, text);
    path_in(log, sizeof log, "term.log");
    path_in(out, sizeof out, "p_term");
    assert_non_null(getcwd(cwd, sizeof cwd));
    snprintf(prof, sizeof prof, "%s/scenes/plans/tetraplegic_high.cfg", cwd);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        int e = open(log, O_WRONLY | O_CREAT | O_TRUNC, 0600), nul = open("/dev/null", O_RDWR);
        dup2(nul, 1), dup2(e, 2);
        execl(handsim_bin(), handsim_bin(), "plan", prof, plan, "-o", out, "-q", "--jobs", "1", (char *)NULL);
        _exit(127);
    }
    int n = 0;
    char pat[700];
    snprintf(pat, sizeof pat, "%s.staging-.*/runs/", out);
    for (int i = 0; i < 300 && (n = count_children_of(pat)) < 1; i++) nanosleep(&(struct timespec){0, 50000000}, NULL);
    assert_true(n >= 1);
    kill(pid, SIGTERM);
    int st;
    waitpid(pid, &st, 0);
    assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 143);
    char *e = read_all(log, NULL);
    assert_non_null(e);
    expect_in(e, "nothing is kept");
    if (strstr(e, "finished variants are kept")) fail_msg("the plan claimed its variants are kept: %s", e);
    free(e);
    expect_nothing_left("p_term");
}

/* ---- data tables -------------------------------------------------------------------------------- */

/* A copy of the data folder with one table's line replaced by sed expression expr; the run's status. */
static int run_with_table(const char *table, const char *expr, char *err, size_t n)
{
    char data[600], cmd[16384], log[600];
    path_in(data, sizeof data, "data");
    path_in(log, sizeof log, "data.log");
    snprintf(cmd, sizeof cmd,
             "rm -rf '%s' && mkdir '%s' && cp -r muscles scenes '%s/' && sed -i '%s' '%s/%s' && "
             "HANDSIM_DATA='%s' '%s' run '%s' -o '%s/dout' -q > /dev/null 2> '%s'",
             data, data, data, expr, data, table, data, handsim_bin(), scene, tmp, log);
    int st = system(cmd);
    char *e = read_all(log, NULL);
    snprintf(err, n, "%s", e ? e : "");
    free(e);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* 1e300 in a table: exit 2 at that table's line and column (not exit 3 from the solver). */
static void test_table_huge_value(void **state)
{
    (void)state;
    char err[2048], want[256];
    /* FDP's tendon_strain (tendons.tsv: abbr, tendon_slack_cm, tendon_strain, ...) */
    assert_int_equal(run_with_table("muscles/tendons.tsv", "s/^\\(FDP\t[^\t]*\\)\t[^\t]*/\\1\t1e300/", err, sizeof err),
                     2);
    FILE *p = popen("grep -n '^FDP\t' muscles/tendons.tsv | cut -d: -f1", "r");
    int line = 0;
    assert_true(p && fscanf(p, "%d", &line) == 1);
    pclose(p);
    snprintf(want, sizeof want, "muscles/tendons.tsv:%d: tendon_strain: 1e+300 is beyond", line);
    expect_in(err, want);
    /* and in another table: a pad's loading coefficient */
    assert_int_equal(
        run_with_table("scenes/hand/pads.tsv", "0,/^IDP\t/s/^\\(IDP\t\\)[^\t]*/\\11e300/", err, sizeof err), 2);
    expect_in(err, "scenes/hand/pads.tsv:");
    expect_in(err, "1e+300 is beyond");
}

/* A bad value of tendons.tsv is reported at tendons.tsv's line, not at muscles.tsv's. */
static void test_table_error_names_its_own_table(void **state)
{
    (void)state;
    char err[2048], want[256];
    assert_int_equal(run_with_table("muscles/tendons.tsv", "s/^\\(FDS\t\\)[^\t]*/\\1-3/", err, sizeof err), 2);
    FILE *p = popen("grep -n '^FDS\t' muscles/tendons.tsv | cut -d: -f1", "r");
    int line = 0;
    assert_true(p && fscanf(p, "%d", &line) == 1);
    pclose(p);
    snprintf(want, sizeof want, "muscles/tendons.tsv:%d: tendon_slack_cm: -3: must be above 0", line);
    expect_in(err, want);
    if (strstr(err, "muscles.tsv:")) fail_msg("reported against muscles.tsv: %s", err);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rerun_keeps_a_users_file),
        cmocka_unit_test(test_copied_run_folder),
        cmocka_unit_test(test_registry_sweep_reruns_its_own_folder),
        cmocka_unit_test(test_a_folder_named_like_the_stamp),
        cmocka_unit_test(test_sweep_names_are_not_a_stamp),
        cmocka_unit_test(test_sweep_folder_with_a_users_file),
        cmocka_unit_test(test_concurrent_sweeps),
        cmocka_unit_test(test_slurm_tasks_side_by_side),
        cmocka_unit_test(test_modes_follow_the_umask),
        cmocka_unit_test(test_variants_die_with_their_parent),
        cmocka_unit_test(test_plan_refused_at_its_lines),
        cmocka_unit_test(test_plan_rerun_keeps_a_users_file),
        cmocka_unit_test(test_plan_slurm_name_leaves_nothing),
        cmocka_unit_test(test_plan_sigterm_says_what_is_kept),
        cmocka_unit_test(test_table_huge_value),
        cmocka_unit_test(test_table_error_names_its_own_table),
    };
    return cmocka_run_group_tests_name("ownership", tests, setup, teardown);
}
