/* test_sweep_run.c: running a sweep, the whole program ($HANDSIM, default ./build/handsim): the aggregate matches
 * every variant's results.tsv, a rerun skips finished variants (their results.tsv keep their mtime), a failed
 * variant is reported and sets the exit status, a lost case keeps the others, signals reach the variants, and
 * the generated Slurm array script runs its chunk when given SLURM_ARRAY_TASK_ID, after which collect.sh
 * aggregates. The sweep file and its expansion are test_sweep.c. Every test works in its own mkdtemp folder. */
#define _XOPEN_SOURCE 700 /* mkdtemp, realpath */

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include "sweep_fixture.h"

static double fdp_force(const char *runs_out, int v)
{
    char path[300];
    snprintf(path, sizeof path, "%s/runs/%04d/out/results.tsv", runs_out, v);
    char *t = fs_read_whole_file(path, NULL);
    assert_non_null(t);
    const char *r = strstr(t, "\tFDP\tforce\t");
    assert_non_null(r);
    double x = strtod(r + strlen("\tFDP\tforce\t"), NULL);
    free(t);
    return x;
}

/* Every "force" row of every variant's results.tsv is in sweep.tsv with its variant's values. */
static void check_aggregate(const char *out, int nvariants)
{
    char path[300];
    snprintf(path, sizeof path, "%s/sweep.tsv", out);
    char *agg = fs_read_whole_file(path, NULL);
    assert_non_null(agg);
    assert_true(
        strncmp(agg, "variant\tstatus\thand.strength\thand.hand_length_cm\texperiment\tcase\tquantity\tvalue\tunit\n",
                84) == 0);
    int rows = 0;
    for (const char *s = strchr(agg, '\n') + 1; *s; s = strchr(s, '\n') + 1) rows++;
    int expected = 0;
    for (int v = 0; v < nvariants; v++) {
        char vp[300];
        snprintf(vp, sizeof vp, "%s/runs/%04d/variant.tsv", out, v);
        char *vt = fs_read_whole_file(vp, NULL), s[32], l[32];
        assert_non_null(vt);
        assert_int_equal(sscanf(vt, "parameter\tvalue\nhand.strength\t%31s\nhand.hand_length_cm\t%31s", s, l), 2);
        free(vt);
        snprintf(vp, sizeof vp, "%s/runs/%04d/out/results.tsv", out, v);
        char *res = fs_read_whole_file(vp, NULL);
        assert_non_null(res);
        char *save = NULL;
        for (char *line = strtok_r(res, "\n", &save); line; line = strtok_r(NULL, "\n", &save)) {
            char e[64], c[64], q[64], val[64], u[64];
            if (sscanf(line, "%63[^\t]\t%63[^\t]\t%63[^\t]\t%63[^\t]\t%63s", e, c, q, val, u) != 5) continue;
            if (strcmp(q, "force") != 0) continue;
            char row[512];
            snprintf(row, sizeof row, "\n%04d\tok\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n", v, s, l, e, c, q, val, u);
            if (!strstr(agg, row)) fprintf(stderr, "missing row:%s", row);
            assert_non_null(strstr(agg, row));
            expected++;
        }
        free(res);
    }
    assert_int_equal(rows, expected);
    assert_int_equal(expected, nvariants * 16); /* isometric: 15 muscles and "extensor" */
    free(agg);
}

static void test_run_aggregates_and_resumes(void **state)
{
    struct fx *f = *state;
    write_grid(f, "0.5, 1.0, 2.0");
    assert_int_equal(sh(NULL, "$H sweep %s -o %s --jobs 2 -q", f->sweep, f->out), 0);
    check_aggregate(f->out, 9);
    /* physics through the sweep: isometric force is proportional to strength */
    assert_double_equal(fdp_force(f->out, 7), 2 * fdp_force(f->out, 4), 1e-3);
    assert_double_equal(fdp_force(f->out, 1), 0.5 * fdp_force(f->out, 4), 1e-3);
    /* the summary's mean of FDP force: the mean of the nine */
    double mean = 0;
    for (int v = 0; v < 9; v++) mean += fdp_force(f->out, v) / 9;
    char path[300], want[128];
    snprintf(path, sizeof path, "%s/summary.md", f->out);
    char *sum = fs_read_whole_file(path, NULL);
    snprintf(want, sizeof want, "| FDP | force | N | 9 | %.6g |", mean);
    assert_non_null(sum);
    if (!strstr(sum, want)) fprintf(stderr, "%s\nwanted %s\n", sum, want);
    assert_non_null(strstr(sum, want));
    assert_non_null(strstr(sum, "9 ok, 0 failed, 0 not run"));
    free(sum);

    /* resume: remove one variant's results; a rerun runs that one only */
    struct stat st[9];
    for (int v = 0; v < 9; v++) {
        snprintf(path, sizeof path, "%s/runs/%04d/out/results.tsv", f->out, v);
        assert_int_equal(stat(path, &st[v]), 0);
    }
    snprintf(path, sizeof path, "%s/runs/0004/out", f->out);
    rm_rf(path);
    nanosleep(&(struct timespec){0, 20000000}, NULL);
    char errf[160];
    snprintf(errf, sizeof errf, "%s/err.txt", f->root);
    assert_int_equal(sh(errf, "$H sweep %s -o %s --jobs 2", f->sweep, f->out), 0);
    char *e = fs_read_whole_file(errf, NULL);
    assert_non_null(strstr(e, "ran 1 variant in"));
    assert_non_null(strstr(e, "(8 already done)"));
    free(e);
    for (int v = 0; v < 9; v++) {
        struct stat now;
        snprintf(path, sizeof path, "%s/runs/%04d/out/results.tsv", f->out, v);
        assert_int_equal(stat(path, &now), 0);
        int same = now.st_mtim.tv_sec == st[v].st_mtim.tv_sec && now.st_mtim.tv_nsec == st[v].st_mtim.tv_nsec;
        assert_int_equal(same, v != 4);
    }
    check_aggregate(f->out, 9);

    /* a changed value makes those variants stale: rerun with strength 3 instead of 2 */
    write_grid(f, "0.5, 1.0, 3.0");
    assert_int_equal(sh(errf, "$H sweep %s -o %s --jobs 2", f->sweep, f->out), 0);
    e = fs_read_whole_file(errf, NULL);
    assert_non_null(strstr(e, "ran 3 variants in"));
    free(e);
    assert_double_equal(fdp_force(f->out, 7), 3 * fdp_force(f->out, 4), 1e-3);
    check_aggregate(f->out, 9);
}

static void test_failed_variant_is_reported(void **state)
{
    struct fx *f = *state;
    write_grid(f, "1.0, 50.0, 2.0"); /* strength 50 is out of the scene's range: variants 3..5 fail */
    char errf[160], path[300];
    snprintf(errf, sizeof errf, "%s/err.txt", f->root);
    assert_int_equal(sh(errf, "$H sweep %s -o %s -q", f->sweep, f->out), 1);
    for (int v = 0; v < 9; v++) {
        snprintf(path, sizeof path, "%s/runs/%04d/error.txt", f->out, v);
        char *e = fs_read_whole_file(path, NULL);
        if (v >= 3 && v <= 5) {
            assert_non_null(e);
            assert_non_null(strstr(e, "hand.strength: 50 is out of range"));
            assert_non_null(strstr(e, "exited with status 2"));
        } else assert_null(e);
        free(e);
    }
    snprintf(path, sizeof path, "%s/sweep.tsv", f->out);
    char *t = fs_read_whole_file(path, NULL);
    assert_non_null(strstr(t, "\n0004\tfailed\t50\t19\t\t\t\t\t\n"));
    assert_non_null(strstr(t, "\n0006\tok\t2\t17\tisometric\tFDP\tforce\t"));
    free(t);
    snprintf(path, sizeof path, "%s/summary.md", f->out);
    char *s = fs_read_whole_file(path, NULL);
    assert_non_null(strstr(s, "6 ok, 3 failed"));
    assert_non_null(strstr(s, "| 0005 | hand.strength = 50, hand.hand_length_cm = 21 |"));
    assert_non_null(strstr(s, "| FDP | force | N | 6 |"));
    free(s);
    /* a rerun tries the failed ones again, and they fail again */
    assert_int_equal(sh(errf, "$H sweep %s -o %s", f->sweep, f->out), 1);
    char *e = fs_read_whole_file(errf, NULL);
    assert_non_null(strstr(e, "ran 3 variants in"));
    assert_non_null(strstr(e, "variant 0003 failed"));
    free(e);
}

static void test_slurm_tasks_and_collect(void **state)
{
    struct fx *f = *state;
    write_grid(f, "0.5, 1.0, 2.0");
    assert_int_equal(sh(NULL, "$H sweep %s -o %s --slurm --chunk 4", f->sweep, f->out), 0);
    char path[300];
    snprintf(path, sizeof path, "%s/sweep.sbatch", f->out);
    char *script = fs_read_whole_file(path, NULL);
    assert_non_null(script);
    assert_non_null(strstr(script, "\n#SBATCH --array=0-2\n")); /* 9 variants in chunks of 4 */
    assert_non_null(strstr(script, "--task \"${SLURM_ARRAY_TASK_ID"));
    assert_non_null(strstr(script, "--chunk 4"));
    free(script);
    assert_int_equal(sh(NULL, "true"), 0);
    /* nothing ran yet */
    snprintf(path, sizeof path, "%s/runs/0000/out/results.tsv", f->out);
    assert_int_not_equal(access(path, F_OK), 0);
    /* the array task 1 runs variants 4..7, and only those */
    assert_int_equal(sh(NULL, "cd / && SLURM_ARRAY_TASK_ID=1 bash %s/sweep.sbatch", f->out), 0);
    for (int v = 0; v < 9; v++) {
        snprintf(path, sizeof path, "%s/runs/%04d/out/results.tsv", f->out, v);
        assert_int_equal(access(path, F_OK) == 0, v >= 4 && v <= 7);
    }
    /* collecting now: five variants missing, said so, exit 1 */
    assert_int_equal(sh(NULL, "bash %s/collect.sh", f->out), 1);
    snprintf(path, sizeof path, "%s/sweep.tsv", f->out);
    char *t = fs_read_whole_file(path, NULL);
    assert_non_null(strstr(t, "\n0000\tmissing\t0.5\t17\t"));
    assert_non_null(strstr(t, "\n0005\tok\t1\t21\tisometric\t"));
    free(t);
    /* without SLURM_ARRAY_TASK_ID the script refuses */
    assert_int_not_equal(sh(NULL, "env -u SLURM_ARRAY_TASK_ID bash %s/sweep.sbatch", f->out), 0);
    assert_int_equal(sh(NULL,
                        "SLURM_ARRAY_TASK_ID=0 bash %s/sweep.sbatch && SLURM_ARRAY_TASK_ID=2 bash %s/sweep.sbatch",
                        f->out, f->out),
                     0);
    assert_int_equal(sh(NULL, "bash %s/collect.sh", f->out), 0);
    check_aggregate(f->out, 9);
    /* a task past the end is an input error */
    assert_int_equal(sh(NULL, "SLURM_ARRAY_TASK_ID=3 bash %s/sweep.sbatch", f->out), 2);
}

/* The file at path holds a, and b unless b is NULL (what a command said on stderr). */
static void test_slurm_scripts_refuse_injection(void **state)
{
    struct fx *f = *state;
    write_grid(f, "1.0");
    char pwned[160], path[400];
    snprintf(pwned, sizeof pwned, "%s/PWNED", f->root);
    assert_int_equal(sh(NULL, "$H sweep %s -o \"%s/x\"$'\\n'\"touch %s #\" --slurm", f->sweep, f->root, pwned), 2);
    assert_int_equal(sh(NULL, "$H sweep %s -o '%s/y$(touch %s)' --slurm", f->sweep, f->root, pwned), 2);
    assert_int_equal(sh(NULL, "$H sweep %s -o '%s/z`touch %s`' --slurm", f->sweep, f->root, pwned), 2);
    assert_int_equal(sh(NULL, "$H sweep %s -o '%s/q\"' --slurm", f->sweep, f->root), 2);
    assert_int_not_equal(access(pwned, F_OK), 0);
    /* nothing was created for the refused folders: only s.cfg in the test's folder */
    DIR *d = opendir(f->root);
    int n = 0;
    for (struct dirent *e; (e = readdir(d));) n += e->d_name[0] != '.';
    closedir(d);
    assert_int_equal(n, 1);
    /* a space: the scripts run and collect as usual */
    assert_int_equal(sh(NULL, "$H sweep %s -o '%s/a b' --slurm --chunk 4", f->sweep, f->root), 0);
    snprintf(path, sizeof path, "%s/a b/sweep.sbatch", f->root);
    char *script = fs_read_whole_file(path, NULL);
    assert_non_null(script);
    char want[400];
    snprintf(want, sizeof want, "\n#SBATCH --output=\"%s/a b/slurm/task_%%a.log\"\n", f->root);
    assert_non_null(strstr(script, want));
    free(script);
    assert_int_equal(
        sh(NULL, "SLURM_ARRAY_TASK_ID=0 bash '%s/a b/sweep.sbatch' && bash '%s/a b/collect.sh'", f->root, f->root), 0);
    snprintf(path, sizeof path, "%s/a b/sweep.tsv", f->root);
    assert_int_equal(access(path, F_OK), 0);
    assert_int_not_equal(access(pwned, F_OK), 0);
}

/* SIGHUP to the sweep process alone (a closed session): passed on to the running variants, which
 * remove their staging folders; the sweep exits 129 and leaves no variant process behind. */
static void test_sighup_forwarded_to_variants(void **state)
{
    struct fx *f = *state;
    char base[200], text[1024];
    snprintf(base, sizeof base, "%s/long.cfg", f->root);
    write_file(base, "experiment = \"simulate\";\nduration_s = 600.0;\nhand = { strength = 1.0; };\n"
                     "activations = ( { muscle = \"FDS\"; t_s = [0.0]; value = [0.3]; } );\n");
    snprintf(text, sizeof text,
             "base = \"long.cfg\";\nparameters = ( { key = \"hand.strength\"; values = [0.9, 1.0]; } );\n");
    write_file(f->sweep, text);
    fflush(NULL);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        if (!freopen("/dev/null", "w", stderr)) _exit(126);
        signal(SIGHUP, SIG_DFL); /* a session that hangs up: under nohup the test inherits SIGHUP ignored, kept so */
        execl(bin(), bin(), "sweep", f->sweep, "-o", f->out, "--jobs", "2", "-q", (char *)NULL);
        _exit(127);
    }
    /* wait until both variants have their staging folders */
    char cmd[600];
    snprintf(cmd, sizeof cmd, "test $(ls -d %s/runs/*/out.staging-* 2>/dev/null | wc -l) -eq 2", f->out);
    for (int i = 0; i < 200 && system(cmd) != 0; i++) nanosleep(&(struct timespec){0, 50000000}, NULL);
    assert_int_equal(system(cmd), 0);
    kill(pid, SIGHUP);
    int st = 0;
    assert_int_equal(waitpid(pid, &st, 0), pid);
    assert_true(WIFEXITED(st));
    assert_int_equal(WEXITSTATUS(st), 129);
    snprintf(cmd, sizeof cmd, "ls -d %s/runs/*/out.staging-* >/dev/null 2>&1", f->out);
    assert_int_not_equal(system(cmd), 0);
    snprintf(cmd, sizeof cmd, "pgrep -f '%s/[r]uns/' >/dev/null", f->out); /* [r]: not this shell itself */
    assert_int_not_equal(system(cmd), 0);
}

/* Results that are not what the run published count for nothing: a header-only file, a dropped row,
 * a nan, an empty and a garbage file are each "invalid" (a row in sweep.tsv, named in summary.md,
 * exit 1); the next sweep refuses to replace them (they are not what it wrote) until they are moved
 * away, then reruns exactly those five and ends with all nine whole. */
static void test_collect_validates_and_reruns(void **state)
{
    struct fx *f = *state;
    write_grid(f, "0.5, 1.0, 2.0");
    assert_int_equal(sh(NULL, "$H sweep %s -o %s --jobs 2 -q", f->sweep, f->out), 0);
    char path[300];
    snprintf(path, sizeof path, "%s/runs/0002/out/results.tsv", f->out);
    char *orig = fs_read_whole_file(path, NULL);
    assert_non_null(orig);
    char *dropped = strdup(orig), *nan = strdup(orig);
    char *second = strchr(strchr(dropped, '\n') + 1, '\n') + 1;     /* after the header and first row */
    memmove(strchr(dropped, '\n') + 1, second, strlen(second) + 1); /* the first row dropped */
    char *tab = strstr(nan, "\tforce\t") + 7;                       /* the first value */
    memcpy(tab, "nan", 3);
    memmove(tab + 3, strchr(tab, '\t'), strlen(strchr(tab, '\t')) + 1);
    const char *bad[5] = {"experiment\tcase\tquantity\tvalue\tunit\n", dropped, nan, "", "\x7f\x01garbage\n"};
    for (int i = 0; i < 5; i++) {
        snprintf(path, sizeof path, "%s/runs/%04d/out/results.tsv", f->out, i + 1);
        write_file(path, bad[i]);
    }
    free(orig), free(dropped), free(nan);
    assert_int_equal(sh(NULL, "$H sweep %s -o %s --collect -q", f->sweep, f->out), 1);
    snprintf(path, sizeof path, "%s/sweep.tsv", f->out);
    char *t = fs_read_whole_file(path, NULL);
    for (int v = 1; v <= 5; v++) {
        char want[32];
        snprintf(want, sizeof want, "\n%04d\tinvalid\t", v);
        assert_non_null(strstr(t, want));
    }
    assert_null(strstr(t, "\tnan\t"));
    free(t);
    snprintf(path, sizeof path, "%s/summary.md", f->out);
    char *sm = fs_read_whole_file(path, NULL);
    assert_non_null(strstr(sm, "4 ok, 0 failed, 5 with invalid results"));
    assert_non_null(strstr(sm, "| FDP | force | N | 4 |"));
    free(sm);
    /* those files are not the ones the runs published: the sweep does not replace them (a user's edit
     * and a damaged copy look alike), it names the first; once they are moved away it reruns exactly those */
    char errf[160];
    snprintf(errf, sizeof errf, "%s/err.txt", f->root);
    assert_int_equal(sh(errf, "$H sweep %s -o %s --jobs 2", f->sweep, f->out), 2);
    file_has(errf, "'runs/0001/out/results.tsv'", "changed since handsim wrote it");
    assert_int_equal(sh(NULL, "rm -r %s/runs/000[1-5]/out", f->out), 0);
    assert_int_equal(sh(errf, "$H sweep %s -o %s --jobs 2", f->sweep, f->out), 0);
    file_has(errf, "ran 5 variants in", "(4 already done)");
    check_aggregate(f->out, 9);
}

/* The same sweep file named by another path (relative from its folder, absolute in a Slurm script)
 * finds its variants done; a change to a data table makes them stale. */
static void test_resume_by_content_not_path(void **state)
{
    struct fx *f = *state;
    write_grid(f, "0.5, 1.0");
    assert_int_equal(sh(NULL, "H=$(realpath \"$H\") && cd %s && \"$H\" sweep s.cfg -o out -q", f->root), 0);
    char errf[160];
    snprintf(errf, sizeof errf, "%s/err.txt", f->root);
    assert_int_equal(sh(errf, "$H sweep %s/./s.cfg -o %s/../%s/out", f->root, f->root, strrchr(f->root, '/') + 1), 0);
    file_has(errf, "ran 0 variants in", "(6 already done)");
    /* moving the sweep file keeps its variants too */
    char moved[200];
    snprintf(moved, sizeof moved, "%s/sub", f->root);
    assert_int_equal(mkdir(moved, 0777), 0);
    assert_int_equal(sh(errf, "cp %s %s/s.cfg && $H sweep %s/s.cfg -o %s", f->sweep, moved, moved, f->out), 0);
    file_has(errf, "(6 already done)", NULL);
}

/* collect = ["forse"]: a name the experiment never reports is the sweep file's error (exit 2, its
 * line), not an empty sweep.tsv with exit 0. */
static void test_collect_typo_is_an_input_error(void **state)
{
    struct fx *f = *state;
    char text[1024];
    snprintf(text, sizeof text,
             "base = \"%s/scenes/isometric.cfg\";\nparameters = ( { key = \"hand.strength\"; values = [1.0]; } );\n"
             "collect = [\"forse\"];\n",
             g_repo);
    write_file(f->sweep, text);
    char errf[160];
    snprintf(errf, sizeof errf, "%s/err.txt", f->root);
    assert_int_equal(sh(errf, "$H sweep %s -o %s -q", f->sweep, f->out), 2);
    char *e = fs_read_whole_file(errf, NULL);
    char want[300];
    snprintf(want, sizeof want, "%s:3: collect: 'forse' matches no quantity the experiment reports (it reports: force)",
             f->sweep);
    if (!strstr(e, want)) fprintf(stderr, "%s\n", e);
    assert_non_null(strstr(e, want));
    free(e);
    char path[300];
    snprintf(path, sizeof path, "%s/sweep.tsv", f->out);
    assert_int_not_equal(access(path, F_OK), 0);
    /* a pattern that matches is fine */
    snprintf(text, sizeof text,
             "base = \"%s/scenes/isometric.cfg\";\nparameters = ( { key = \"hand.strength\"; values = [1.0]; } );\n"
             "collect = [\"for*\"];\n",
             g_repo);
    write_file(f->sweep, text);
    assert_int_equal(sh(NULL, "$H sweep %s -o %s -q", f->sweep, f->out), 0);
}

/* Sweep file errors that gave a misleading message or broke a variant's files: base naming the
 * sweep file itself, a tab or line break in a string value, a base scene whose @include is a folder
 * (libconfig's scanner exited with its own message). Each: exit 2, "file:line: key: ...". */
static void test_a_lost_case_keeps_the_others(void **state)
{
    struct fx *f = *state;
    char scene[160], text[2048], errf[160], path[300];
    static const char target[] = "task = \"tip_pinch_thin\"; target_deg = { MCP = 40.0; PIP = 45.0; DIP = 15.0; }; "
                                 "passive = \"normal\"; act_max = 1.0;";
    snprintf(scene, sizeof scene, "%s/lost.cfg", f->root);
    snprintf(text, sizeof text,
             "experiment = \"finger\";\ntitle = \"a lost case\";\nhand = { strength = 2.5; };\nthumb_apl_act = 1.0;\n"
             "starts = 2;\ncases = (\n  { name = \"thumb_on_stop\"; %s muscles = [\"FDS\", \"EI\", \"EDC\", \"PI1\", "
             "\"EPB\"]; },\n"
             "  { name = \"index_only\"; %s muscles = [\"FDS\", \"EI\", \"EDC\", \"PI1\"]; }\n);\n",
             target, target);
    write_file(scene, text);
    snprintf(errf, sizeof errf, "%s/err.txt", f->root);
    assert_int_equal(sh(errf, "$H run %s -o %s/run -q --results-only", scene, f->root), 0);
    char *e = fs_read_whole_file(errf, NULL);
    assert_non_null(e);
    assert_non_null(strstr(e, "handsim: case thumb_on_stop lost: "));
    assert_non_null(strstr(e, "feasible activation pattern"));
    free(e);
    snprintf(path, sizeof path, "%s/run/results.tsv", f->root);
    char *res = fs_read_whole_file(path, NULL);
    assert_non_null(res);
    assert_non_null(strstr(res, "finger\tindex_only\tFDS\t"));
    assert_null(strstr(res, "thumb_on_stop"));
    free(res);
    snprintf(path, sizeof path, "%s/run/table.md", f->root);
    char *md = fs_read_whole_file(path, NULL);
    assert_non_null(md);
    assert_non_null(strstr(md, "Lost (no figures): case thumb_on_stop"));
    free(md);
    /* a run whose every case is lost has nothing to say: a numerical failure (exit 3), nothing published */
    assert_int_equal(sh(errf, "$H run %s -o %s/one -q --results-only --case thumb_on_stop", scene, f->root), 3);
    snprintf(path, sizeof path, "%s/one", f->root);
    assert_int_equal(access(path, F_OK), -1);

    /* At APL 0.3 and the shipped strength the EPB case is solved; drawn stronger (specific_tension up to
     * x2.5), it is lost in some draws, and its figures' failed_why says why. */
    snprintf(text, sizeof text,
             "experiment = \"finger\";\ntitle = \"lost in some draws\";\nthumb_apl_act = 0.3;\nstarts = 2;\n"
             "cases = ( { name = \"with_epb\"; %s muscles = [\"FDS\", \"EI\", \"EDC\", \"PI1\", \"EPB\"]; } );\n",
             target);
    write_file(scene, text);
    snprintf(text, sizeof text, "base = \"%s\";\nmode = \"registry\";\ndraws = 8;\nrows = [\"specific_tension\"];\n",
             scene);
    write_file(f->sweep, text);
    assert_int_equal(sh(NULL, "HANDSIM_DATA='%s' $H sweep %s -o %s --jobs 2 -q", g_repo, f->sweep, f->out), 1);
    snprintf(path, sizeof path, "%s/bands.tsv", f->out);
    char *tsv = fs_read_whole_file(path, NULL);
    assert_non_null(tsv);
    assert_non_null(strstr(strtok(tsv, "\n"), "\tfailed\t"));
    assert_non_null(strstr(tsv, "\tnoise\tfailed_why"));
    int rows = 0;
    for (char *line = strtok(NULL, "\n"); line; line = strtok(NULL, "\n")) {
        if (strncmp(line, "finger\twith_epb\tFDS\t", 20) != 0) continue;
        rows++;
        const char *why = strrchr(line, '\t');
        assert_non_null(why);
        /* some draws lost, each for this reason, with its numbers as # */
        assert_non_null(strstr(why, " x optimization: optimization: none of # starts reached a feasible"));
        assert_true(atoi(why + 1) >= 1 && atoi(why + 1) < 8);
    }
    assert_int_equal(rows, 1);
    free(tsv);
}

int main(void)
{
    if (!getcwd(g_repo, sizeof g_repo)) return 1;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_run_aggregates_and_resumes, setup, teardown),
        cmocka_unit_test_setup_teardown(test_failed_variant_is_reported, setup, teardown),
        cmocka_unit_test_setup_teardown(test_slurm_tasks_and_collect, setup, teardown),
        cmocka_unit_test_setup_teardown(test_slurm_scripts_refuse_injection, setup, teardown),
        cmocka_unit_test_setup_teardown(test_sighup_forwarded_to_variants, setup, teardown),
        cmocka_unit_test_setup_teardown(test_collect_validates_and_reruns, setup, teardown),
        cmocka_unit_test_setup_teardown(test_resume_by_content_not_path, setup, teardown),
        cmocka_unit_test_setup_teardown(test_collect_typo_is_an_input_error, setup, teardown),
        cmocka_unit_test_setup_teardown(test_a_lost_case_keeps_the_others, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}