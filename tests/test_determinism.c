/* test_determinism.c: the same scene run twice gives byte-identical results.tsv and trajectory files
 * (STYLE.md: a determinism check; Box2D hashes a long run's final state, we compare the outputs
 * themselves). Runs the handsim binary ($HANDSIM, default ./build/handsim): scenes/isometric.cfg (a
 * static experiment), scenes/darling_cole.cfg (a dynamic run from rest) and case 4 of
 * scenes/palmar_dynamic.cfg (optimizer, then a grasp with contacts and friction on a free cylinder),
 * twice each into different folders. A run that depended on uninitialised memory, on the address of
 * an allocation, on the wall clock or on the output path would differ here. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include "handsim_run.h"
#include <dirent.h>

#define WATCHDOG_S 120.0

/* Run scene (with an optional --case) into dir; assert exit 0. */
static void run_into(const char *scene, const char *only_case, const char *dir, const char *errp)
{
    char path[600];
    const char *dd = getenv("HANDSIM_DATA");
    snprintf(path, sizeof path, "%s/%s", dd && dd[0] ? dd : ".", scene);
    const char *with_case[] = {"run", path, "-o", dir, "-q", "--case", only_case, NULL};
    const char *all[] = {"run", path, "-o", dir, "-q", NULL};
    int rc = handsim_run(only_case ? with_case : all, errp, WATCHDOG_S);
    if (rc != 0) {
        char *msg = read_all(errp, NULL);
        print_error("%s: exit %d: %s\n", scene, rc, msg ? msg : "");
        free(msg);
    }
    assert_int_equal(rc, 0);
}

static void twice(const char *scene, const char *only_case)
{
    char tmp[512], a[700], b[700], errp[700];
    assert_non_null(make_tmp(tmp, sizeof tmp, "determinism"));
    snprintf(a, sizeof a, "%s/first", tmp);
    snprintf(b, sizeof b, "%s/second_run_elsewhere", tmp);
    snprintf(errp, sizeof errp, "%s/stderr", tmp);
    run_into(scene, only_case, a, errp);
    run_into(scene, only_case, b, errp);
    int ntraj = same_outputs(a, b, "between two runs");
    print_message("  %s%s%s: results.tsv, table.md and %d trajectory files identical\n", scene,
                  only_case ? " --case " : "", only_case ? only_case : "", ntraj);
    remove_tree(tmp);
}

static void test_isometric_twice(void **state)
{
    (void)state;
    twice("scenes/isometric.cfg", NULL);
}
static void test_darling_cole_twice(void **state)
{
    (void)state;
    twice("scenes/darling_cole.cfg", NULL);
}
static void test_palmar_dynamic_case_twice(void **state)
{
    (void)state;
    twice("scenes/palmar_dynamic.cfg", "4");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_isometric_twice),
        cmocka_unit_test(test_darling_cole_twice),
        cmocka_unit_test(test_palmar_dynamic_case_twice),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
