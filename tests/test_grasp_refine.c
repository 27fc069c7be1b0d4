/* test_grasp_refine.c: a palmar_dynamic grasp that goes numerically wrong for its step after its start is
 * run again at half the step (exp_palmar.c, grasp_refined), not lost. The shipped scene at a 10 ms step
 * (--dt 0.01) pushes the index's middle pad past its fitted depth within a step in cases 4 and 7 (cases 1-3,
 * 5, 6 and 8 grasp at 10 ms); at 5 ms every case runs. So the 10 ms run must:
 *   - exit 0 with every case reported, and say in table.md that cases 4 and 7 ran at 5 ms;
 *   - give cases 4 and 7 exactly the rows of the run at --dt 0.005 (the same computation: the static
 *     solves they start from do not depend on the step), while case 1, which stayed at 10 ms, differs
 *     from it (so the equality is not the step failing to matter).
 * Without the retry the 10 ms run loses cases 4 and 7 ("case 4 lost: IMP: ... deep into the object"). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include "handsim_run.h"

static char tmpdir[512];

/* The rows of one case in a results.tsv ("palmar_dynamic\tCASE\t..."), concatenated. */
static void case_rows(const char *text, const char *cas, char *out, size_t n)
{
    char key[64];
    snprintf(key, sizeof key, "palmar_dynamic\t%s\t", cas);
    size_t used = 0;
    out[0] = '\0';
    for (const char *p = text; p && *p;) {
        const char *e = strchr(p, '\n');
        size_t L = e ? (size_t)(e - p) + 1 : strlen(p);
        if (strncmp(p, key, strlen(key)) == 0 && used + L < n) {
            memcpy(out + used, p, L);
            used += L;
            out[used] = '\0';
        }
        p = e ? e + 1 : NULL;
    }
}

static char *run_at(const char *dt, const char *name, char **table)
{
    char out[640], errp[640], path[700];
    snprintf(out, sizeof out, "%s/%s", tmpdir, name);
    snprintf(errp, sizeof errp, "%s/%s.err", tmpdir, name);
    const char *args[] = {"run", "scenes/palmar_dynamic.cfg", "-o", out, "-q", "--results-only", "--dt", dt, NULL};
    int rc = handsim_run(args, errp, 120);
    char *err = read_all(errp, NULL);
    if (rc != 0 || (err && strstr(err, " lost: "))) fprintf(stderr, "--dt %s: exit %d: %s\n", dt, rc, err ? err : "");
    assert_int_equal(rc, 0);
    assert_null(err && strstr(err, " lost: ") ? err : NULL); /* every case reported */
    free(err);
    snprintf(path, sizeof path, "%s/table.md", out);
    *table = read_all(path, NULL);
    snprintf(path, sizeof path, "%s/results.tsv", out);
    char *text = read_all(path, NULL);
    assert_non_null(text);
    assert_non_null(*table);
    return text;
}

static void test_a_step_failure_runs_at_half_the_step(void **state)
{
    (void)state;
    char *t10 = NULL, *t5 = NULL;
    char *coarse = run_at("0.01", "dt10", &t10), *fine = run_at("0.005", "dt5", &t5);
    assert_non_null(strstr(t10, "Case 4 at a 5 ms step (at 10 ms it went wrong)."));
    assert_non_null(strstr(t10, "Case 7 at a 5 ms step (at 10 ms it went wrong)."));
    assert_null(strstr(t10, "Case 1 at a"));  /* case 1 grasps at 10 ms */
    assert_null(strstr(t5, " ms step (at ")); /* at 5 ms nothing is retried */
    static char a[8192], b[8192];
    for (int k = 0; k < 2; k++) {
        const char *cas = k ? "7" : "4";
        case_rows(coarse, cas, a, sizeof a);
        case_rows(fine, cas, b, sizeof b);
        assert_true(strlen(a) > 0);
        assert_string_equal(a, b);
    }
    case_rows(coarse, "1", a, sizeof a);
    case_rows(fine, "1", b, sizeof b);
    assert_true(strlen(a) > 0);
    assert_string_not_equal(a, b);
    free(coarse);
    free(fine);
    free(t10);
    free(t5);
}

static int setup(void **state)
{
    (void)state;
    return make_tmp(tmpdir, sizeof tmpdir, "refine") ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    remove_tree(tmpdir);
    return 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_a_step_failure_runs_at_half_the_step)};
    return cmocka_run_group_tests(tests, setup, teardown);
}
