/* test_publish.c: a run's output folder as it is published (output.h, publish.c): staging and the atomic
 * publication, never deleting a foreign folder or a project folder's own results.tsv, out_validate,
 * out_path's refusal of an escaping name, the SIGINT/SIGTERM/SIGHUP/SIGQUIT cleanup by the command
 * line's handler (in a forked child), a killed run's staging folder reclaimed, concurrent publications
 * into one folder, and the library's installing no handler. Every test works in its own mkdtemp folder
 * under /tmp, removed afterwards (output_fixture.h). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include "output.h"
#include "output_fixture.h"

/* ---- staging, publication, foreign folders ------------------------------------------------------ */

static void test_abort_leaves_nothing(void **state)
{
    struct fixture *f = *state;
    struct hs_error err = {0};
    struct out *o = out_begin(f->dir, "darling_cole", &err);
    assert_non_null(o);
    char staging[512];
    find_staging(f->dir, staging, sizeof staging);
    assert_true(exists(staging));
    assert_false(exists(f->dir)); /* dir appears only when published */
    assert_int_equal(out_record(o, "experiment = \"darling_cole\";\n", "0.1.0", "abc123", &err), 0);
    const char *names[1] = {"MCP_flex"};
    const enum traj_kind kinds[1] = {TRAJ_ANGLE_RAD};
    struct traj *t = traj_begin(o, "", 1, names, kinds, &err);
    assert_non_null(t);
    double v = 0.1;
    assert_int_equal(traj_row(t, 0.0, &v, &err), 0);
    assert_int_equal(traj_end(t, &err), 0);
    char p[512];
    assert_non_null(out_path(o, "frames/0001.png", p, sizeof p));
    write_file(staging, "frames/0001.png", "png");
    assert_true(exists_in(staging, "trajectory.mot"));
    out_abort(o);
    assert_false(exists(staging));
    assert_false(exists(f->dir));
    assert_no_leftovers(f);
    out_abort(NULL); /* accepted */
}

static void test_commit_replaces_old_entirely(void **state)
{
    struct fixture *f = *state;
    struct hs_error err = {0};
    /* an earlier handsim run: results.tsv and a frames/ subfolder, both its own (its stamp lists them) */
    char sub[256];
    snprintf(sub, sizeof sub, "%s/sub", f->root);
    struct out *o = out_begin(f->dir, "old", &err);
    assert_non_null(o);
    assert_int_equal(out_result(o, "1", "x", 1, "N", &err), 0);
    char op[512];
    const char *opath = out_path(o, "frames/0001.png", op, sizeof op);
    assert_non_null(opath);
    FILE *ofp = fopen(opath, "w");
    assert_non_null(ofp);
    fputs("old frame", ofp);
    fclose(ofp);
    opath = out_path(o, "stray.txt", op, sizeof op); /* any file the run itself put there */
    assert_non_null(opath);
    ofp = fopen(opath, "w");
    assert_non_null(ofp);
    fputs("the run's", ofp);
    fclose(ofp);
    assert_int_equal(out_commit(o, &err), 0);
    assert_true(exists_in(f->dir, ".handsim"));
    /* a file a user adds afterwards is not the run's: the next run is refused, naming it */
    write_file(f->dir, "added.txt", "the user's");
    assert_null(out_begin(f->dir, "isometric", &err));
    assert_non_null(strstr(err.msg, "'added.txt'"));
    char added[512];
    snprintf(added, sizeof added, "%s/added.txt", f->dir);
    assert_int_equal(unlink(added), 0);

    o = out_begin(f->dir, "isometric", &err);
    assert_non_null(o);
    assert_int_equal(out_result(o, "FDP", "force", 60.6, "N", &err), 0);
    char p[512];
    const char *path = out_path(o, "frames/0007.png", p, sizeof p);
    assert_non_null(path);
    FILE *fp = fopen(path, "w");
    assert_non_null(fp);
    fputs("new frame", fp);
    fclose(fp);
    /* the old outputs stay in place, whole, until the commit */
    assert_true(exists_in(f->dir, "stray.txt"));
    assert_int_equal(out_commit(o, &err), 0);

    assert_false(exists_in(f->dir, "stray.txt"));
    assert_false(exists_in(f->dir, "frames/0001.png"));
    assert_true(exists_in(f->dir, "frames/0007.png"));
    char *text = slurp(f->dir, "results.tsv");
    assert_null(strstr(text, "old"));
    assert_non_null(strstr(text, "isometric\tFDP\tforce\t60.6\tN\n"));
    free(text);
    assert_no_leftovers(f);

    /* a folder that holds a run.cfg but no stamp is somebody else's: refused */
    rm_rf(f->dir);
    assert_int_equal(mkdir(f->dir, 0777), 0);
    write_file(f->dir, "run.cfg", "# handsim\n");
    assert_null(out_begin(f->dir, "isometric", &err));
    assert_int_equal(err.status, HS_EINPUT);
    assert_true(exists_in(f->dir, "run.cfg"));
    /* and so is one whose .handsim is not the stamp (a link to one, or another file of that name) */
    write_file(f->dir, ".handsim", "my notes\n");
    assert_null(out_begin(f->dir, "isometric", &err));
    assert_no_leftovers(f);
}

/* A user's project folder that happens to hold a results.tsv and a run.cfg is never replaced:
 * thesis.tex and src/ stay, at out_begin and at out_commit. */
static void test_project_folder_with_results_tsv_kept(void **state)
{
    struct fixture *f = *state;
    struct hs_error err = {0};
    char sub[256], src[256];
    snprintf(sub, sizeof sub, "%s/sub", f->root);
    snprintf(src, sizeof src, "%s/src", f->dir);
    assert_int_equal(mkdir(sub, 0777), 0);
    assert_int_equal(mkdir(f->dir, 0777), 0);
    assert_int_equal(mkdir(src, 0777), 0);
    write_file(f->dir, "results.tsv", "experiment\tcase\tquantity\tvalue\tunit\n");
    write_file(f->dir, "run.cfg", "# mine\n");
    write_file(f->dir, "thesis.tex", "years of work");
    write_file(src, "a.py", "print(1)");
    assert_null(out_begin(f->dir, "finger", &err));
    assert_int_equal(err.status, HS_EINPUT);
    assert_non_null(strstr(err.msg, "'results.tsv', which is not handsim's"));
    /* the folder appears with those files while a run is under way */
    char moved[256];
    snprintf(moved, sizeof moved, "%s/keep", f->root);
    assert_int_equal(rename(f->dir, moved), 0);
    struct out *o = out_begin(f->dir, "finger", &err);
    assert_non_null(o);
    assert_int_equal(out_result(o, "1", "MCP", 10, "deg", &err), 0);
    assert_int_equal(rename(moved, f->dir), 0);
    assert_int_equal(out_commit(o, &err), HS_EINPUT);
    assert_true(exists_in(f->dir, "thesis.tex"));
    assert_true(exists_in(f->dir, "src/a.py"));
    char *text = slurp(f->dir, "run.cfg");
    assert_string_equal(text, "# mine\n");
    free(text);
    assert_no_leftovers(f);
}

/* out_validate: a published run is whole; a header-only, a dropped row, a nan, an empty or a
 * garbage results.tsv is not, and neither is a folder without the stamp. */
static void test_validate_results(void **state)
{
    struct fixture *f = *state;
    struct hs_error err = {0};
    struct out *o = out_begin(f->dir, "lateral_pinch", &err);
    assert_non_null(o);
    assert_int_equal(out_result(o, "fused", "force", 10.5, "N", &err), 0);
    assert_int_equal(out_result(o, "fused", "friction", 2.25, "N", &err), 0);
    assert_int_equal(out_result(o, "alt", "force", 9, "N", &err), 0);
    assert_int_equal(out_commit(o, &err), 0);
    assert_int_equal(out_validate(f->dir, &err), 0);
    static const char *const bad[] = {
        "experiment\tcase\tquantity\tvalue\tunit\n",
        "experiment\tcase\tquantity\tvalue\tunit\nlateral_pinch\tfused\tforce\t10.5\tN\n"
        "lateral_pinch\talt\tforce\t9\tN\n",
        "experiment\tcase\tquantity\tvalue\tunit\nlateral_pinch\tfused\tforce\tnan\tN\n"
        "lateral_pinch\tfused\tfriction\t2.25\tN\nlateral_pinch\talt\tforce\t9\tN\n",
        "",
        "\x01\x02garbage",
    };
    char *orig = slurp(f->dir, "results.tsv");
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        write_file(f->dir, "results.tsv", bad[i]);
        memset(&err, 0, sizeof err);
        assert_int_equal(out_validate(f->dir, &err), HS_EINPUT);
        assert_non_null(strstr(err.file, "results.tsv"));
    }
    write_file(f->dir, "results.tsv", orig);
    assert_int_equal(out_validate(f->dir, &err), 0);
    free(orig);
    char stamp[512];
    snprintf(stamp, sizeof stamp, "%s/.handsim", f->dir);
    assert_int_equal(unlink(stamp), 0);
    assert_int_equal(out_validate(f->dir, &err), HS_EINPUT);
    assert_non_null(strstr(err.msg, "stamp"));
}

static void test_foreign_folder_never_deleted(void **state)
{
    struct fixture *f = *state;
    struct hs_error err = {0};
    char sub[256];
    snprintf(sub, sizeof sub, "%s/sub", f->root);
    assert_int_equal(mkdir(sub, 0777), 0);
    assert_int_equal(mkdir(f->dir, 0777), 0);
    write_file(f->dir, "thesis.tex", "years of work");

    /* refused at out_begin, before any time is spent */
    struct out *o = out_begin(f->dir, "finger", &err);
    assert_null(o);
    assert_int_equal(err.status, HS_EINPUT);
    assert_string_equal(err.file, f->dir);
    assert_non_null(strstr(err.msg, "holds 'thesis.tex', which is not handsim's"));
    assert_true(exists_in(f->dir, "thesis.tex"));
    assert_no_leftovers(f);

    /* and at out_commit, if the folder appeared during the run */
    rm_rf(f->dir);
    o = out_begin(f->dir, "finger", &err);
    assert_non_null(o);
    assert_int_equal(out_result(o, "1", "MCP", 10, "deg", &err), 0);
    assert_int_equal(mkdir(f->dir, 0777), 0);
    write_file(f->dir, "thesis.tex", "years of work");
    assert_int_equal(out_commit(o, &err), HS_EINPUT);
    assert_string_equal(err.file, f->dir);
    char *text = slurp(f->dir, "thesis.tex");
    assert_string_equal(text, "years of work");
    free(text);
    assert_false(exists_in(f->dir, "results.tsv"));
    assert_no_leftovers(f);

    /* a plain file at the output path is not replaced either */
    rm_rf(f->dir);
    write_file(sub, "out", "a file");
    assert_null(out_begin(f->dir, "finger", &err));
    assert_int_equal(err.status, HS_EINPUT);
    assert_true(exists(f->dir));
}

static void test_out_path_refuses_escape(void **state)
{
    struct fixture *f = *state;
    struct hs_error err = {0};
    struct out *o = out_begin(f->dir, "finger", &err);
    assert_non_null(o);
    char p[512];
    assert_null(out_path(o, "../evil", p, sizeof p));
    assert_null(out_path(o, "/etc/passwd", p, sizeof p));
    assert_null(out_path(o, "frames/../../x", p, sizeof p));
    assert_null(out_path(o, "", p, sizeof p));
    char tiny[8];
    assert_null(out_path(o, "frames/0001.png", tiny, sizeof tiny));
    assert_non_null(out_path(o, "notes.txt", p, sizeof p));
    char want[600], staging[512];
    find_staging(f->dir, staging, sizeof staging);
    snprintf(want, sizeof want, "%s/notes.txt", staging);
    assert_string_equal(p, want);
    out_abort(o);
    assert_no_leftovers(f);
}

/* ---- signals ------------------------------------------------------------------------------------- */

/* The command line's handler (main.c), which the library leaves to its program: the registered
 * staging files go (out_signal_cleanup), then the process ends 128 + signal. */
static void cli_like_handler(int sig)
{
    out_signal_cleanup();
    _exit(128 + sig);
}

/* The child builds a run with files in staging, then raises sig. Exit codes below 100 tell what
 * went wrong before the signal. */
static void child_run_then_raise(const char *dir, int sig)
{
    struct hs_error err = {0};
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = cli_like_handler;
    sigemptyset(&sa.sa_mask);
    sigaction(sig, &sa, NULL);
    struct out *o = out_begin(dir, "darling_cole", &err);
    if (!o) _exit(10);
    if (out_result(o, "1", "MCP_min", -1.5, "deg", &err)) _exit(11);
    if (out_record(o, "experiment = \"darling_cole\";\n", "0.1.0", "abc", &err)) _exit(12);
    const char *names[2] = {"MCP_flex", "act_FDS"};
    const enum traj_kind kinds[2] = {TRAJ_ANGLE_RAD, TRAJ_OTHER};
    struct traj *t = traj_begin(o, "1", 2, names, kinds, &err);
    double v[2] = {0.1, 1.0};
    if (!t || traj_row(t, 0.0, v, &err) || traj_end(t, &err)) _exit(13);
    char p[512];
    const char *path = out_path(o, "frames/0001.png", p, sizeof p);
    FILE *fp = path ? fopen(path, "w") : NULL;
    if (!fp) _exit(14);
    fputs("frame", fp);
    fclose(fp);
    char staging[512];
    find_staging(dir, staging, sizeof staging);
    struct stat st;
    if (stat(staging, &st) != 0 || !exists_in(staging, "run.cfg") || !exists_in(staging, "trajectory_1.mot")) _exit(15);
    raise(sig);
    _exit(16); /* the handler should have ended the process */
}

static void check_signal_cleanup(const struct fixture *f, int sig, int want_status)
{
    fflush(NULL);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) child_run_then_raise(f->dir, sig);
    int status = 0;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    assert_true(WIFEXITED(status));
    assert_int_equal(WEXITSTATUS(status), want_status);
    assert_false(exists(f->dir));
    assert_no_leftovers(f);
}

static void test_sigint_removes_staging(void **state) { check_signal_cleanup(*state, SIGINT, 130); }

static void test_sigterm_removes_staging(void **state) { check_signal_cleanup(*state, SIGTERM, 143); }

static void test_sighup_removes_staging(void **state)
{
    check_signal_cleanup(*state, SIGHUP, 129); /* the terminal closed, or the ssh session dropped */
}

static void test_sigquit_removes_staging(void **state) { check_signal_cleanup(*state, SIGQUIT, 131); }

/* A run killed outright (SIGKILL: no handler runs) leaves its staging folder; the next run on the
 * same folder removes it, because nobody holds its lock any more. A live run's staging folder is
 * never touched. */
static void test_killed_run_staging_reclaimed(void **state)
{
    struct fixture *f = *state;
    fflush(NULL);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) child_run_then_raise(f->dir, SIGKILL);
    int status = 0;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    assert_true(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
    char parent[128], dead[512];
    snprintf(parent, sizeof parent, "%s/sub", f->root);
    find_staging(f->dir, dead, sizeof dead); /* left behind, as SIGKILL allows nothing else */
    assert_true(exists_in(dead, "run.cfg"));

    /* a live run, waiting in a child, keeps its staging folder while another run starts */
    int go[2], ready[2];
    assert_int_equal(pipe(go), 0);
    assert_int_equal(pipe(ready), 0);
    pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        struct hs_error e = {0};
        char dirb[160];
        snprintf(dirb, sizeof dirb, "%s", f->dir);
        struct out *o = out_begin(dirb, "finger", &e);
        char c = o ? 'y' : 'n';
        if (write(ready[1], &c, 1) != 1 || read(go[0], &c, 1) != 1) _exit(20);
        _exit(o ? 0 : 21);
    }
    char c = 0;
    assert_int_equal(read(ready[0], &c, 1), 1);
    assert_int_equal(c, 'y');
    struct hs_error err = {0};
    struct out *o = out_begin(f->dir, "finger", &err);
    assert_non_null(o);
    assert_false(exists(dead));                                  /* the dead run's: removed */
    assert_int_equal(count_prefixed(parent, "out.staging-"), 2); /* the live child's and ours */
    assert_int_equal(out_result(o, "1", "MCP", 10, "deg", &err), 0);
    assert_int_equal(out_commit(o, &err), 0);
    assert_int_equal(count_prefixed(parent, "out.staging-"), 1); /* the child's, still live */
    assert_int_equal(write(go[1], "x", 1), 1);
    assert_int_equal(waitpid(pid, &status, 0), pid);
    assert_true(WIFEXITED(status) && WEXITSTATUS(status) == 0); /* it exited without cleaning up */
    /* now that one is dead too: the next run reclaims it */
    o = out_begin(f->dir, "finger", &err);
    assert_non_null(o);
    assert_int_equal(count_prefixed(parent, "out.staging-"), 1);
    out_abort(o);
    assert_no_leftovers(f);
    assert_int_equal(out_validate(f->dir, &err), 0);
    close(go[0]), close(go[1]), close(ready[0]), close(ready[1]);
}

/* Eight processes publishing into one folder over and over: every publication succeeds (they take
 * turns), the folder ends whole, and no staging or old folder is left. */
static void test_concurrent_publication(void **state)
{
    struct fixture *f = *state;
    enum { NPROC = 8, NRUNS = 25 };
    pid_t pid[NPROC];
    fflush(NULL);
    for (int i = 0; i < NPROC; i++) {
        pid[i] = fork();
        assert_true(pid[i] >= 0);
        if (pid[i] == 0) {
            for (int k = 0; k < NRUNS; k++) {
                struct hs_error e = {0};
                struct out *o = out_begin(f->dir, "finger", &e);
                char msg[1400];
                if (!o) {
                    hs_error_format(&e, msg, sizeof msg);
                    fprintf(stderr, "process %d, run %d, begin: %s\n", i, k, msg);
                    _exit(30);
                }
                char cn[16];
                snprintf(cn, sizeof cn, "%d", i);
                if (out_result(o, cn, "run", k, "count", &e) || out_commit(o, &e) != 0) {
                    hs_error_format(&e, msg, sizeof msg);
                    fprintf(stderr, "process %d, run %d, commit: %s\n", i, k, msg); /* why, when it fails */
                    _exit(31);
                }
            }
            _exit(0);
        }
    }
    int failed = 0;
    for (int i = 0; i < NPROC; i++) {
        int status = 0;
        assert_int_equal(waitpid(pid[i], &status, 0), pid[i]);
        failed += !(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    }
    assert_int_equal(failed, 0);
    struct hs_error err = {0};
    assert_int_equal(out_validate(f->dir, &err), 0);
    char *text = slurp(f->dir, "results.tsv");
    assert_non_null(strstr(text, "\trun\t24\tcount\n")); /* the last publication is some process's last run */
    free(text);
    assert_no_leftovers(f);
}

/* The library installs no signal handler (the program's stay in place, during a run and after it). */
static void test_handlers_removed_after_commit(void **state)
{
    struct fixture *f = *state;
    struct hs_error err = {0};
    struct sigaction before, during, after;
    static const int sigs[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT};
    sigaction(SIGINT, NULL, &before);
    struct out *o = out_begin(f->dir, "finger", &err);
    assert_non_null(o);
    for (int i = 0; i < 4; i++) {
        sigaction(sigs[i], NULL, &during);
        assert_true(during.sa_handler == SIG_DFL || during.sa_handler == SIG_IGN); /* the test installs none */
    }
    assert_int_equal(out_commit(o, &err), 0);
    sigaction(SIGINT, NULL, &after);
    assert_true(before.sa_handler == after.sa_handler);
    /* and a second run in the same process is allowed once the first is over, and two at once (the
     * library's threads run so), each in a staging folder of its own */
    o = out_begin(f->dir, "finger", &err);
    assert_non_null(o);
    struct out *o2 = out_begin(f->dir, "finger", &err);
    assert_non_null(o2);
    char parent[128];
    snprintf(parent, sizeof parent, "%s/sub", f->root);
    assert_int_equal(count_prefixed(parent, "out.staging-"), 2);
    out_abort(o2);
    out_abort(o);
    assert_true(exists_in(f->dir, "results.tsv")); /* aborting both kept the first's outputs */
    assert_int_equal(count_prefixed(parent, "out.staging-"), 0);
}

/* Two runs active at once (into out and out2), then SIGTERM: the command line's handler removes both
 * staging folders, every file registered in each. */
static void test_signal_removes_every_active_run(void **state)
{
    struct fixture *f = *state;
    char dir2[160];
    snprintf(dir2, sizeof dir2, "%s2", f->dir);
    fflush(NULL);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        struct hs_error err = {0};
        struct sigaction sa;
        memset(&sa, 0, sizeof sa);
        sa.sa_handler = cli_like_handler;
        sigemptyset(&sa.sa_mask);
        sigaction(SIGTERM, &sa, NULL);
        struct out *a = out_begin(f->dir, "darling_cole", &err), *b = out_begin(dir2, "darling_cole", &err);
        if (!a || !b) _exit(10);
        if (out_record(a, "experiment = \"darling_cole\";\n", "0.1.0", "abc", &err) ||
            out_record(b, "experiment = \"darling_cole\";\n", "0.1.0", "abc", &err))
            _exit(11);
        raise(SIGTERM);
        _exit(16);
    }
    int status = 0;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    assert_true(WIFEXITED(status));
    assert_int_equal(WEXITSTATUS(status), 143);
    assert_false(exists(f->dir));
    assert_false(exists(dir2));
    char parent[128];
    snprintf(parent, sizeof parent, "%s/sub", f->root);
    assert_int_equal(count_prefixed(parent, "out"), 0); /* neither staging folder is left */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_abort_leaves_nothing, setup, teardown),
        cmocka_unit_test_setup_teardown(test_commit_replaces_old_entirely, setup, teardown),
        cmocka_unit_test_setup_teardown(test_foreign_folder_never_deleted, setup, teardown),
        cmocka_unit_test_setup_teardown(test_project_folder_with_results_tsv_kept, setup, teardown),
        cmocka_unit_test_setup_teardown(test_validate_results, setup, teardown),
        cmocka_unit_test_setup_teardown(test_out_path_refuses_escape, setup, teardown),
        cmocka_unit_test_setup_teardown(test_sigint_removes_staging, setup, teardown),
        cmocka_unit_test_setup_teardown(test_sigterm_removes_staging, setup, teardown),
        cmocka_unit_test_setup_teardown(test_sighup_removes_staging, setup, teardown),
        cmocka_unit_test_setup_teardown(test_sigquit_removes_staging, setup, teardown),
        cmocka_unit_test_setup_teardown(test_signal_removes_every_active_run, setup, teardown),
        cmocka_unit_test_setup_teardown(test_killed_run_staging_reclaimed, setup, teardown),
        cmocka_unit_test_setup_teardown(test_concurrent_publication, setup, teardown),
        cmocka_unit_test_setup_teardown(test_handlers_removed_after_commit, setup, teardown),
    };
    return cmocka_run_group_tests_name("publish", tests, NULL, NULL);
}
