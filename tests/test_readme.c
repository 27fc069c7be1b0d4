/* test_readme.c: every command of the README's "Examples" section runs and exits 0, as a newcomer types it
 * from the checkout's top, here from a fresh folder holding only a `handsim` link to the binary under test
 * (scene and plan names are found in the data folder, HANDSIM_DATA), so nothing is written into the checkout.
 * The lines are read from README.md itself: an example added there is run here without an edit.
 * Two lines are held otherwise, and this test checks that they are still the commands those tests run:
 *  - the example plan: test_examples.c runs it (`make plan-example`'s command) and requires exit 0;
 *  - a line with --viewer: exit 0 when the viewer's template is built (make viewer), else exit 2 with
 *    a message that names `make viewer` (the documented refusal, never a half-written page). */
#define _DEFAULT_SOURCE
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "handsim_run.h"
#include <limits.h>
#include <sys/stat.h>

#define MAX_EXAMPLES 32

static char tmp[256];
static char top[PATH_MAX];

static int setup(void **state)
{
    (void)state;
    if (!getcwd(top, sizeof top)) return -1;
    return make_tmp(tmp, sizeof tmp, "readme") ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    remove_tree(tmp);
    return 0;
}

/* The example lines of README.md ("    ./handsim ..." under "## Examples", their comments cut), into
 * line[]; their count. */
static int example_lines(char line[][1024], int max)
{
    char *text = read_all("README.md", NULL);
    assert_non_null(text);
    char *sec = strstr(text, "\n## Examples\n");
    assert_non_null(sec);
    char *end = strstr(sec + 1, "\n## ");
    if (end) *end = '\0';
    int n = 0;
    for (char *l = strtok(sec, "\n"); l && n < max; l = strtok(NULL, "\n")) {
        if (strncmp(l, "    ./handsim ", 14) != 0) continue;
        char *hash = strstr(l, "  #");
        if (hash) *hash = '\0';
        size_t k = strlen(l);
        while (k > 0 && l[k - 1] == ' ') l[--k] = '\0';
        snprintf(line[n++], sizeof line[0], "%s", l + 4);
    }
    free(text);
    return n;
}

/* Run one example line through the shell in the fresh folder: its exit status; stderr in err[n]. */
static int run_line(const char *cmd, int k, char *err, size_t n)
{
    char errp[400], sh[8192];
    snprintf(errp, sizeof errp, "%s/err%d.txt", tmp, k);
    snprintf(sh, sizeof sh, "cd '%s' && HANDSIM_DATA='%s' %.1023s >/dev/null 2>'%s'", tmp, top, cmd, errp);
    int st = system(sh);
    char *e = read_all(errp, NULL);
    snprintf(err, n, "%s", e ? e : "");
    free(e);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static void test_every_example_exits_0(void **state)
{
    (void)state;
    char bin[PATH_MAX], link[400];
    assert_non_null(realpath(handsim_bin(), bin));
    (void)handsim_run; /* the header's runner: these lines go through the shell instead */
    snprintf(link, sizeof link, "%s/handsim", tmp);
    assert_int_equal(symlink(bin, link), 0);
    static char line[MAX_EXAMPLES][1024];
    int n = example_lines(line, MAX_EXAMPLES);
    assert_true(n >= 5); /* the section lists the commands of every kind: run, sweep, plan, export */
    char tpl[PATH_MAX + 64];
    snprintf(tpl, sizeof tpl, "%s/viewer/dist/view-template.html", top);
    struct stat st;
    const int viewer_built = stat(tpl, &st) == 0;
    int ran = 0;
    for (int k = 0; k < n; k++) {
        static const char plan[] =
            "./handsim plan scenes/plans/tetraplegic_high.cfg scenes/plans/plan_tetraplegic_high.cfg -o ";
        if (strncmp(line[k], "./handsim plan ", 15) == 0) {
            if (strncmp(line[k], plan, sizeof plan - 1) != 0)
                fail_msg("README's plan example is not the example plan that test_examples runs: %s", line[k]);
            continue;
        }
        char err[4096];
        int rc = run_line(line[k], k, err, sizeof err);
        if (strstr(line[k], "--viewer") && !viewer_built) {
            if (rc != 2 || !strstr(err, "make viewer"))
                fail_msg("without the viewer built, `%s` exited %d (expected 2 naming make viewer): %s", line[k], rc,
                         err);
            print_message("README example (viewer not built: refused as documented): %s\n", line[k]);
            continue;
        }
        if (rc != 0) fail_msg("README example `%s` exited %d: %s", line[k], rc, err);
        print_message("README example ok: %s\n", line[k]);
        ran++;
    }
    assert_true(ran >= 4);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_every_example_exits_0, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
