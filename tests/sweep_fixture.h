/* sweep_fixture.h: what the sweep tests share (test_sweep.c: expansion and the sweep file; test_sweep_run.c:
 * running, resuming, collecting, Slurm): the handsim binary ($HANDSIM, default ./build/handsim) run through the
 * shell, each test's private mkdtemp folder (setup, teardown), the 3 x 3 grid over the isometric scene, and
 * small readers. Header-only; include after cmocka.h. */
#ifndef HANDSIM_TEST_SWEEP_FIXTURE_H
#define HANDSIM_TEST_SWEEP_FIXTURE_H

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <dirent.h>
#include <fcntl.h>
#include <libconfig.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "sweep.h"
#include "fsutil.h"

#define assert_double_equal(a, b, eps) assert_true(fabs((double)(a) - (double)(b)) <= (eps))

__attribute__((unused)) static char g_repo[512]; /* the repository root (the tests run from it) */

__attribute__((unused)) static const char *bin(void)
{
    const char *h = getenv("HANDSIM");
    return h && h[0] ? h : "./build/handsim";
}

/* Run a shell command line (the handsim binary as $H), stderr into err (may be NULL). Exit status. */
static int sh(const char *err, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
__attribute__((unused)) static int sh(const char *err, const char *fmt, ...)
{
    char cmd[4096];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cmd, sizeof cmd, fmt, ap);
    va_end(ap);
    char full[8192];
    snprintf(full, sizeof full, "H='%s'; (%s) >/dev/null 2>%s", bin(), cmd, err ? err : "/dev/null");
    int st = system(full);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

__attribute__((unused)) static void rm_rf(const char *path) { fs_remove_tree(path, NULL, 0); }

__attribute__((unused)) static void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

struct fx {
    char root[64];
    char sweep[128]; /* root/s.cfg */
    char out[128];   /* root/out */
};

__attribute__((unused)) static int setup(void **state)
{
    struct fx *f = calloc(1, sizeof *f);
    snprintf(f->root, sizeof f->root, "/tmp/test_sweep_XXXXXX");
    if (!f || !mkdtemp(f->root)) return -1;
    snprintf(f->sweep, sizeof f->sweep, "%s/s.cfg", f->root);
    snprintf(f->out, sizeof f->out, "%s/out", f->root);
    *state = f;
    return 0;
}

__attribute__((unused)) static int teardown(void **state)
{
    struct fx *f = *state;
    rm_rf(f->root);
    free(f);
    return 0;
}

/* The 3 x 3 grid over the isometric scene: strength x hand length. */
__attribute__((unused)) static void write_grid(const struct fx *f, const char *strengths)
{
    char text[4096];
    snprintf(text, sizeof text,
             "base = \"%s/scenes/isometric.cfg\";\n"
             "mode = \"grid\";\n"
             "parameters = (\n"
             "  { key = \"hand.strength\"; values = [%s]; },\n"
             "  { key = \"hand.hand_length_cm\"; range = [17.0, 21.0]; steps = 3; }\n"
             ");\n"
             "collect = [\"force\"];\n",
             g_repo, strengths);
    write_file(f->sweep, text);
}

__attribute__((unused)) static double cfg_num(const config_t *c, const char *path)
{
    const config_setting_t *s = config_lookup(c, path);
    assert_non_null(s);
    return config_setting_type(s) == CONFIG_TYPE_INT ? config_setting_get_int(s) : config_setting_get_float(s);
}

/* ---- expansion ------------------------------------------------------------------------------ */

__attribute__((unused)) static void file_has(const char *path, const char *a, const char *b)
{
    char *e = fs_read_whole_file(path, NULL);
    assert_non_null(e);
    if (!strstr(e, a) || (b && !strstr(e, b))) fprintf(stderr, "%s: %s\n", path, e);
    assert_non_null(strstr(e, a));
    if (b) assert_non_null(strstr(e, b));
    free(e);
}

/* An output folder whose name carries a line break and a command, or shell syntax, never reaches a
 * generated script: refused (exit 2) before anything is written, and nothing runs. A folder with a
 * space is fine: quoted where the shell reads it, double-quoted in the #SBATCH lines. */

#endif
