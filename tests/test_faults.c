/* test_faults.c: numerical-fault scenes (tests/scenes/fault_*.cfg): absurd but well-formed values (a
 * free cylinder of zero, tiny or huge mass, a 1 s step, schedules that slam the joints into their stops,
 * objects placed inside the finger or through the hand, hands at the ends of their size range, a run
 * longer than its wall-clock limit). Each runs through the handsim binary ($HANDSIM, default
 * ./build/handsim) under a wall-clock limit and a watchdog, and must
 *   - exit with the one status its "# expect:" line names, for the reason given beside it (0 done, 2
 *     out of the documented range, 3 a numerical failure), never hang, crash or exit otherwise;
 *     a failing scene also names, in a "# says:" line, the words its diagnostic must hold (so that
 *     exit 3 for a start inside the hand is not taken for exit 3 of a diverging step);
 *   - on 0: publish results.tsv, with no NaN or infinity in it or in any trajectory file, and every
 *     reported joint angle within the joint's hard stops (a margin of STOP_MARGIN_DEG); a scene whose
 *     "# lax: stops" line says the posture check is known to fail only warns (see its comment);
 *   - on 2 or 3: print a diagnostic ("handsim: ...") on stderr and publish no output folder. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include "handsim_run.h"
#include "hand.h"
#include "model.h"
#include <ctype.h>
#include <dirent.h>
#include <math.h>

#define MAX_SCENES 64
#define WALL_LIMIT "20" /* s, handed to --wall-limit unless the scene sets its own */
#define WATCHDOG_S 60.0 /* s, beyond which the run counts as a hang */
#define STOP_MARGIN_DEG 2.0

static char scene_path[MAX_SCENES][1024];
static char scene_test_name[MAX_SCENES][128];

/* Every numeric field (tab, comma or space separated) of a file is finite. */
static int file_all_finite(const char *path, char *bad, size_t n)
{
    char *text = read_all(path, NULL);
    if (!text) return 1; /* absent file: nothing to check */
    int ok = 1, line = 1;
    for (char *p = text; *p && ok;) {
        while (*p == '\t' || *p == ',' || *p == ' ' || *p == '\n' || *p == '\r') {
            if (*p == '\n') line++;
            p++;
        }
        char *start = p;
        while (*p && *p != '\t' && *p != ',' && *p != ' ' && *p != '\n' && *p != '\r') p++;
        if (p == start) continue;
        char save = *p;
        *p = '\0';
        char *end;
        double v = strtod(start, &end);
        if (end != start && *end == '\0' && !isfinite(v)) {
            snprintf(bad, n, "%.600s:%d: '%.40s'", path, line, start);
            ok = 0;
        }
        *p = save;
    }
    free(text);
    return ok;
}

/* Every file of the output folder with numbers in it. */
static void check_outputs_finite(const char *dir)
{
    DIR *d = opendir(dir);
    assert_non_null(d);
    struct dirent *e;
    char bad[700] = "";
    int ok = 1;
    while (ok && (e = readdir(d))) {
        size_t L = strlen(e->d_name);
        if (L < 4) continue;
        const char *x = e->d_name + L - 4;
        if (strcmp(x, ".tsv") && strcmp(x, ".csv") && strcmp(x, ".mot") && strcmp(x, ".sto") && strcmp(x, "e.md"))
            continue;
        char path[1400];
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        ok = file_all_finite(path, bad, sizeof bad);
    }
    closedir(d);
    if (!ok) print_error("non-finite value in an output: %s\n", bad);
    assert_true(ok);
}

/* Reported joint angles (results.tsv rows with unit deg named by a DoF) within the hard stops of
 * the default joint table. Returns the number of violations (printed). */
static int check_within_stops(const char *results)
{
    static struct hand_model m;
    struct hs_error err = {0};
    const char *dd = getenv("HANDSIM_DATA");
    assert_int_equal(model_load_geometry(&m, dd && dd[0] ? dd : ".", 0.19, 0.09, &err), HS_OK);
    char *text = read_all(results, NULL);
    assert_non_null(text);
    int bad = 0;
    for (char *line = strtok(text, "\n"); line; line = strtok(NULL, "\n")) {
        char exp[64], cs[64], q[64], unit[32];
        double v;
        if (sscanf(line, "%63[^\t]\t%63[^\t]\t%63[^\t]\t%lf\t%31s", exp, cs, q, &v, unit) != 5) continue;
        int d = hs_dof_from_name(q);
        if (d < 0 || strcmp(unit, "deg")) continue;
        double lo = m.stop_min_rad[d] / HS_DEG - STOP_MARGIN_DEG, hi = m.stop_max_rad[d] / HS_DEG + STOP_MARGIN_DEG;
        if (!(v >= lo && v <= hi)) {
            print_message("  case %s: %s = %g deg is outside the stops [%g, %g]\n", cs, q, v, lo + STOP_MARGIN_DEG,
                          hi - STOP_MARGIN_DEG);
            bad++;
        }
    }
    free(text);
    return bad;
}

static void test_fault_scene(void **state)
{
    const char *scene = *state;
    char *text = read_all(scene, NULL);
    assert_non_null(text);
    int expect[8], nexpect = 0, lax_stops = strstr(text, "# lax: stops") != NULL;
    char says[256] = "";
    const char *sy = strstr(text, "\n# says: ");
    if (sy) sscanf(sy + 9, "%255[^\n]", says);
    int own_limit = strstr(text, "wall_limit_s") != NULL;
    const char *ex = strstr(text, "# expect:");
    assert_non_null(ex); /* every fault scene states what it expects */
    for (const char *p = ex + 9; *p && *p != '\n' && *p != '(' && nexpect < 8;) {
        while (*p == ' ') p++;
        if (!isdigit((unsigned char)*p)) break;
        char *end;
        expect[nexpect++] = (int)strtol(p, &end, 10);
        p = end;
    }
    free(text);
    assert_int_equal(nexpect, 1); /* one outcome, not a choice of them */

    char tmp[512], out[700], errp[700];
    assert_non_null(make_tmp(tmp, sizeof tmp, "fault"));
    snprintf(out, sizeof out, "%s/out", tmp);
    snprintf(errp, sizeof errp, "%s/stderr", tmp);
    const char *args_limit[] = {"run", scene, "-o", out, "-q", "--wall-limit", WALL_LIMIT, NULL};
    const char *args_own[] = {"run", scene, "-o", out, "-q", NULL};
    int rc = handsim_run(own_limit ? args_own : args_limit, errp, WATCHDOG_S);
    char msg[2048] = ""; /* copied, so that a failing assertion (a longjmp) leaks nothing */
    char *m = read_all(errp, NULL);
    if (m) snprintf(msg, sizeof msg, "%s", m);
    free(m);
    print_message("  %s: exit %d%s%.300s", scene, rc, msg[0] ? ": " : "\n", msg);
    if (rc == -1) print_error("%s: still running after %g s: a hang\n", scene, WATCHDOG_S);
    int ok = 0;
    for (int i = 0; i < nexpect; i++) ok |= rc == expect[i];
    if (!ok) print_error("%s: exit status %d is not one the scene expects\n", scene, rc);
    assert_true(ok);
    char results[800];
    snprintf(results, sizeof results, "%s/results.tsv", out);
    if (rc == 0) {
        assert_int_equal(access(results, R_OK), 0);
        check_outputs_finite(out);
        int bad = check_within_stops(results);
        if (bad && lax_stops) print_message("  warning: %d angle(s) beyond the stops (known, see the scene)\n", bad);
        else assert_int_equal(bad, 0);
    } else {
        assert_true(strncmp(msg, "handsim: ", 9) == 0 && strlen(msg) > 12); /* a diagnostic */
        if (!says[0]) print_error("%s: a failing scene names its diagnostic in a \"# says:\" line\n", scene);
        assert_true(says[0] != '\0');
        if (!strstr(msg, says)) print_error("%s: the diagnostic does not say '%s'\n", scene, says);
        assert_non_null(strstr(msg, says));
        assert_int_not_equal(access(out, F_OK), 0); /* nothing published */
    }
    remove_tree(tmp);
}

static int by_name(const void *a, const void *b) { return strcmp(a, b); }

int main(void)
{
    const char *dd = getenv("HANDSIM_DATA");
    char dir[512];
    snprintf(dir, sizeof dir, "%s/tests/scenes", dd && dd[0] ? dd : ".");
    DIR *d = opendir(dir);
    int n = 0;
    if (d) {
        struct dirent *e;
        while ((e = readdir(d)) && n < MAX_SCENES)
            if (strncmp(e->d_name, "fault_", 6) == 0 && strstr(e->d_name, ".cfg"))
                snprintf(scene_path[n++], sizeof scene_path[0], "%s/%s", dir, e->d_name);
        closedir(d);
    }
    qsort(scene_path, (size_t)n, sizeof scene_path[0], by_name);
    struct CMUnitTest tests[MAX_SCENES];
    for (int i = 0; i < n; i++) {
        const char *b = strrchr(scene_path[i], '/') + 1;
        snprintf(scene_test_name[i], sizeof scene_test_name[i], "%.*s", (int)(strlen(b) - 4), b);
        tests[i] = (struct CMUnitTest){scene_test_name[i], test_fault_scene, NULL, NULL, scene_path[i]};
    }
    if (n < 10) {
        fprintf(stderr, "test_faults: only %d fault scenes in %s\n", n, dir);
        return 1;
    }
    return _cmocka_run_group_tests("test_faults", tests, (size_t)n, NULL, NULL);
}
