/* handsim_run.h: run the handsim binary ($HANDSIM, default ./build/handsim) as a child process with
 * a watchdog, for the tests that check the whole program (test_faults.c, test_determinism.c).
 * Header-only: every function is used by both of them. */
#ifndef HANDSIM_TEST_RUN_H
#define HANDSIM_TEST_RUN_H

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static const char *handsim_bin(void)
{
    const char *h = getenv("HANDSIM");
    return h && h[0] ? h : "./build/handsim";
}

/* Run handsim with argv (NULL-terminated, without the program), stderr into err_path (stdout to
 * /dev/null). Returns the exit status, 128 + signal when killed, or -1 when it outlived
 * watchdog_s (it is killed then: a hang). */
static int handsim_run_bin(const char *bin, const char *const *args, const char *err_path, double watchdog_s);
static int handsim_run(const char *const *args, const char *err_path, double watchdog_s)
{
    return handsim_run_bin(handsim_bin(), args, err_path, watchdog_s);
}

/* The same with another handsim binary (test_builds.c: the -O0 build). */
static int handsim_run_bin(const char *bin, const char *const *args, const char *err_path, double watchdog_s)
{
    char *argv[32]; /* execv's type; the strings are not written (memcpy: no const cast) */
    int n = 0;
    memcpy(&argv[n++], &bin, sizeof bin);
    for (int i = 0; args[i] && n < 31; i++) memcpy(&argv[n++], &args[i], sizeof args[i]);
    argv[n] = NULL;
    pid_t pid = fork();
    if (pid < 0) return -2;
    if (pid == 0) {
        int out = open("/dev/null", O_WRONLY);
        int err = open(err_path, O_WRONLY | O_CREAT | O_TRUNC, 0600);
        if (out >= 0) dup2(out, 1);
        if (err >= 0) dup2(err, 2);
        execv(argv[0], argv);
        _exit(127);
    }
    struct timespec t0, t, nap = {0, 5000000};
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (;;) {
        int st;
        pid_t w = waitpid(pid, &st, WNOHANG);
        if (w == pid) return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
        clock_gettime(CLOCK_MONOTONIC, &t);
        if ((double)(t.tv_sec - t0.tv_sec) + 1e-9 * (double)(t.tv_nsec - t0.tv_nsec) > watchdog_s) {
            kill(pid, SIGKILL);
            waitpid(pid, &st, 0);
            return -1;
        }
        nanosleep(&nap, NULL);
    }
}

/* Whole file into a malloc'd NUL-terminated buffer (NULL when unreadable); *len its size. */
static char *read_all(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    size_t cap = 4096, n = 0;
    char *b = malloc(cap);
    while (b) {
        size_t got = fread(b + n, 1, cap - n - 1, f);
        n += got;
        if (got == 0) break;
        if (n + 1 == cap) {
            char *nb = realloc(b, cap *= 2);
            if (!nb) {
                free(b);
                b = NULL;
            } else b = nb;
        }
    }
    fclose(f);
    if (b) b[n] = '\0';
    if (len) *len = n;
    return b;
}

/* Write text to a new file; a test that cannot write its own input fails (inline: not every includer
 * uses it). */
static inline void write_text_or_fail(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (!f || fputs(text, f) < 0) {
        fprintf(stderr, "cannot write %s\n", path);
        exit(1);
    }
    fclose(f);
}

/* File name of folders a and b compared byte for byte (between: what a and b are, for the
 * message); 1 when it exists in a. For the tests that compare two runs' outputs (test_determinism.c,
 * test_builds.c). */
__attribute__((unused)) static int same_output_file(const char *a, const char *b, const char *name, const char *between)
{
    char pa[900], pb[900];
    snprintf(pa, sizeof pa, "%s/%s", a, name);
    snprintf(pb, sizeof pb, "%s/%s", b, name);
    size_t na = 0, nb = 0;
    char *x = read_all(pa, &na), *y = read_all(pb, &nb);
    if (!x) {
        free(y);
        return 0;
    }
    assert_non_null(y);
    int same = na == nb && memcmp(x, y, na) == 0;
    if (!same) {
        size_t i = 0;
        while (i < na && i < nb && x[i] == y[i]) i++;
        print_error("%s differs %s (sizes %zu, %zu; first difference at byte %zu)\n", name, between, na, nb, i);
    }
    free(x);
    free(y);
    assert_true(same);
    return 1;
}

/* results.tsv, table.md and every trajectory file of folders a and b identical (same_output_file);
 * the number of trajectory files. */
__attribute__((unused)) static int same_outputs(const char *a, const char *b, const char *between)
{
    assert_int_equal(same_output_file(a, b, "results.tsv", between), 1);
    assert_int_equal(same_output_file(a, b, "table.md", between), 1);
    DIR *d = opendir(a);
    assert_non_null(d);
    const struct dirent *e;
    int ntraj = 0;
    while ((e = readdir(d)))
        if (strncmp(e->d_name, "trajectory", 10) == 0) ntraj += same_output_file(a, b, e->d_name, between);
    closedir(d);
    return ntraj;
}

/* Run cmd through the shell, cmd itself writing what is to be read into out_path, and then that file
 * into out[n] (empty when it is missing); the exit status, or -1 when killed by a signal. */
static inline int shell_capture(const char *cmd, const char *out_path, char *out, size_t n)
{
    int st = system(cmd);
    FILE *f = fopen(out_path, "r");
    size_t k = f ? fread(out, 1, n - 1, f) : 0;
    out[k] = '\0';
    if (f) fclose(f);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* Run `handsim ARGS` through the shell (ARGS may quote, redirect, glob), stderr into err_path and then
 * into err[n]; the exit status, or -1 when killed by a signal. */
static inline int handsim_shell(const char *args, const char *err_path, char *err, size_t n)
{
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "%s %s >/dev/null 2>%s", handsim_bin(), args, err_path);
    return shell_capture(cmd, err_path, err, n);
}

/* A fresh private folder under $TMPDIR (or /tmp), into buf. */
static const char *make_tmp(char *buf, size_t n, const char *tag)
{
    const char *t = getenv("TMPDIR");
    snprintf(buf, n, "%s/handsim-%s-XXXXXX", t && t[0] ? t : "/tmp", tag);
    return mkdtemp(buf);
}

/* rm -rf of a folder the test made (paths we built ourselves; no shell quoting issues). */
static void remove_tree(const char *dir)
{
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd) != 0) fprintf(stderr, "could not remove %s\n", dir);
}

#endif
