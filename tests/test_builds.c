/* test_builds.c: results do not depend on the optimisation level. The same three scenes run by the
 * normal build (-O2, $HANDSIM or ./build/handsim) and by a build at -O0 ($HANDSIM_O0; when unset,
 * built here into build-O0/ as `make test` does) give byte-identical
 * results.tsv, table.md, stamp and trajectory files. The Makefile compiles with -ffp-contract=off
 * so that no fused multiply-add appears at one level and not the other; a reordering of floating
 * point operations, an uninitialised read that the optimiser turns into another value, or a
 * computation in extended precision would show here. Scenes: scenes/isometric.cfg (static),
 * scenes/darling_cole.cfg (a dynamic run from rest), tests/scenes/fault_hand_small.cfg (a grasp of a
 * free cylinder: contacts and friction). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include "handsim_run.h"
#include <dirent.h>
#include <sys/stat.h>

#define WATCHDOG_S 300.0 /* -O0 is several times slower */

static char g_o0[1024]; /* the -O0 binary */

static int setup_o0(void **state)
{
    (void)state;
    const char *e = getenv("HANDSIM_O0");
    if (e && e[0]) {
        snprintf(g_o0, sizeof g_o0, "%s", e);
        return 0;
    }
    snprintf(g_o0, sizeof g_o0, "./build-O0/handsim");
    /* the normal build's tree, at -O0, in its own folder (the same flags otherwise) */
    int rc = system("make -s --no-print-directory BUILD=build-O0 OPT='-O0 -g' WARN='-Wall -Wextra' build-O0/handsim "
                    ">/dev/null");
    return rc == 0 && access(g_o0, X_OK) == 0 ? 0 : -1;
}

static void run_ok(const char *bin, const char *scene, const char *dir, const char *errp)
{
    const char *args[] = {"run", scene, "-o", dir, "-q", NULL};
    int rc = handsim_run_bin(bin, args, errp, WATCHDOG_S);
    if (rc != 0) {
        char *msg = read_all(errp, NULL);
        print_error("%s %s: exit %d: %s\n", bin, scene, rc, msg ? msg : "");
        free(msg);
    }
    assert_int_equal(rc, 0);
}

/* The stamps of folders a and b the same, less the record of run.cfg: run.cfg names the git revision each
 * binary was built at, which an incremental -O0 build may not have caught up with. Every other record
 * (results.tsv's checksum, table.md's, each trajectory's) must match byte for byte. */
static void same_stamps(const char *a, const char *b)
{
    char pa[800], pb[800];
    snprintf(pa, sizeof pa, "%s/.handsim", a);
    snprintf(pb, sizeof pb, "%s/.handsim", b);
    char *x = read_all(pa, NULL), *y = read_all(pb, NULL);
    assert_non_null(x);
    assert_non_null(y);
    char *both[2] = {x, y};
    for (int k = 0; k < 2; k++) {
        char *r = strstr(both[k], "\trun.cfg\n");
        assert_non_null(r);
        char *bol = r;
        while (bol > both[k] && bol[-1] != '\n') bol--;
        memmove(bol, r + 9, strlen(r + 9) + 1);
    }
    if (strcmp(x, y) != 0) fail_msg("the stamps differ between -O2 and -O0:\n%s\n---\n%s", x, y);
    free(x);
    free(y);
}

static void both_builds(const char *scene)
{
    char tmp[512], a[700], b[700], errp[700];
    assert_non_null(make_tmp(tmp, sizeof tmp, "builds"));
    snprintf(a, sizeof a, "%s/O2", tmp);
    snprintf(b, sizeof b, "%s/O0", tmp);
    snprintf(errp, sizeof errp, "%s/stderr", tmp);
    run_ok(handsim_bin(), scene, a, errp);
    run_ok(g_o0, scene, b, errp);
    int ntraj = same_outputs(a, b, "between -O2 and -O0");
    same_stamps(a, b);
    print_message("  %s: results.tsv, table.md, the stamp and %d trajectory files identical at -O2 and -O0\n", scene,
                  ntraj);
    remove_tree(tmp);
}

static void test_isometric(void **state)
{
    (void)state;
    both_builds("scenes/isometric.cfg");
}
static void test_darling_cole(void **state)
{
    (void)state;
    both_builds("scenes/darling_cole.cfg");
}
static void test_free_cylinder_grasp(void **state)
{
    (void)state;
    both_builds("tests/scenes/fault_hand_small.cfg");
}

int main(void)
{
    (void)handsim_run; /* the header's runner of $HANDSIM: this test names both binaries */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_isometric),
        cmocka_unit_test(test_darling_cole),
        cmocka_unit_test(test_free_cylinder_grasp),
    };
    return cmocka_run_group_tests_name("builds", tests, setup_o0, NULL);
}
