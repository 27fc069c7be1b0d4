/* test_sto.c: a run's trajectory.sto is an OpenSim states file that says the truth about itself: its
 * labels are the exported model's state names (/jointset/<joint>/<coordinate>/value and /speed, every
 * joint and coordinate of them present in `handsim export --osim`), inDegrees=no holds (values in rad,
 * speeds in rad/s: each value is the .csv's degrees times pi/180, and the speed column integrates to
 * the value column over the rows, which a speed in deg/s would miss by 57.3 times), and its row count is its header's. The motion is a real one: FDS at 50 % flexing the
 * index for 0.2 s. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>

#include "handsim_run.h"

#define NDOF 8
#define PI_ 3.14159265358979323846
static char tmp[256];

static int setup(void **state)
{
    (void)state;
    (void)handsim_shell;
    return make_tmp(tmp, sizeof tmp, "sto") ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    remove_tree(tmp);
    return 0;
}

/* The next line of *p (NUL-terminated in place); NULL at the end. */
static char *next_line(char **p)
{
    if (!*p || !**p) return NULL;
    char *l = *p, *nl = strchr(l, '\n');
    if (nl) *nl = '\0', *p = nl + 1;
    else *p = l + strlen(l);
    return l;
}

/* Up to max fields of line split at sep, in place. */
static int fields(char *line, char sep, char **f, int max)
{
    int n = 0;
    for (char *s = line; n < max;) {
        f[n++] = s;
        char *c = strchr(s, sep);
        if (!c) break;
        *c = '\0';
        s = c + 1;
    }
    return n;
}

static void test_sto_states_in_si(void **state)
{
    (void)state;
    char scene[400], out[400], osim[400], log[400], path[600];
    snprintf(scene, sizeof scene, "%s/flex.cfg", tmp);
    snprintf(out, sizeof out, "%s/out", tmp);
    snprintf(osim, sizeof osim, "%s/hand.osim", tmp);
    snprintf(log, sizeof log, "%s/log", tmp);
    write_text_or_fail(scene, "experiment = \"simulate\";\nduration_s = 0.2;\n"
                              "outputs = { formats = [\"csv\", \"sto\"]; trajectory_rate_hz = 1000.0; };\n"
                              "activations = ( { muscle = \"FDS\"; t_s = [0.0]; value = [0.5]; } );\n");
    const char *run[] = {"run", scene, "-o", out, "-q", NULL};
    assert_int_equal(handsim_run(run, log, 60), 0);
    const char *exp[] = {"export", "--osim", osim, NULL};
    assert_int_equal(handsim_run(exp, log, 60), 0);
    char *model = read_all(osim, NULL);
    assert_non_null(model);

    snprintf(path, sizeof path, "%s/trajectory.sto", out);
    char *sto = read_all(path, NULL), *p = sto;
    assert_non_null(sto);
    char *l;
    int nrows = -1, ncols = -1, in_deg = -1;
    while ((l = next_line(&p)) && strcmp(l, "endheader") != 0) {
        sscanf(l, "nRows=%d", &nrows);
        sscanf(l, "nColumns=%d", &ncols);
        if (strncmp(l, "inDegrees=", 10) == 0) in_deg = strcmp(l + 10, "yes") == 0;
    }
    assert_non_null(l);
    assert_int_equal(in_deg, 0);
    assert_int_equal(ncols, 1 + 2 * NDOF);
    char *lab[1 + 2 * NDOF];
    assert_int_equal(fields(next_line(&p), '\t', lab, 1 + 2 * NDOF), ncols);
    assert_string_equal(lab[0], "time");
    /* /jointset/<joint>/<coordinate>/value for the 8 DoFs, then /speed: each joint and coordinate named in
     * the exported model, the coordinate inside its joint */
    for (int c = 1; c < ncols; c++) {
        char joint[32], coord[32], what[16];
        if (sscanf(lab[c], "/jointset/%31[^/]/%31[^/]/%15s", joint, coord, what) != 3)
            fail_msg("column %d: '%s' is not an OpenSim state name", c, lab[c]);
        assert_string_equal(what, c <= NDOF ? "value" : "speed");
        if (c > NDOF) assert_true(strncmp(lab[c], lab[c - NDOF], strlen(lab[c]) - 6) == 0);
        char jtag[80], ctag[80];
        snprintf(jtag, sizeof jtag, "Joint name=\"%s\">", joint);
        snprintf(ctag, sizeof ctag, "<Coordinate name=\"%s\">", coord);
        const char *j = strstr(model, jtag), *k = j ? strstr(j, ctag) : NULL,
                   *jend = j ? strstr(j, "</coordinates>") : NULL;
        if (!j || !k || k > jend)
            fail_msg("%s: no joint %s holding coordinate %s in the exported model", lab[c], joint, coord);
    }
    /* the rows: SI values against the .csv's degrees, and the speed as the derivative of the value */
    snprintf(path, sizeof path, "%s/trajectory.csv", out);
    char *csv = read_all(path, NULL), *q = csv;
    assert_non_null(csv);
    char *h = next_line(&q);
    assert_non_null(strstr(h, "time_s,CMC_flex_deg,"));
    static double t[400], v[400][NDOF], w[400][NDOF];
    int n = 0;
    char *row;
    while ((row = next_line(&p)) && n < 400) {
        char *f[1 + 2 * NDOF], *cf[64];
        assert_int_equal(fields(row, '\t', f, 1 + 2 * NDOF), ncols);
        char *crow = next_line(&q);
        assert_non_null(crow);
        assert_true(fields(crow, ',', cf, 64) > 1 + 2 * NDOF);
        t[n] = strtod(f[0], NULL);
        assert_true(fabs(t[n] - strtod(cf[0], NULL)) < 1e-12);
        for (int d = 0; d < NDOF; d++) {
            v[n][d] = strtod(f[1 + d], NULL);
            w[n][d] = strtod(f[1 + NDOF + d], NULL);
            double deg = strtod(cf[1 + d], NULL), rate = strtod(cf[1 + NDOF + d], NULL);
            assert_true(fabs(v[n][d] - deg * PI_ / 180) <= 1e-6 * fabs(v[n][d]) + 1e-9);
            assert_true(fabs(w[n][d] - rate * PI_ / 180) <= 1e-6 * fabs(w[n][d]) + 1e-9);
        }
        n++;
    }
    assert_int_equal(n, nrows);
    assert_int_equal(n, 201); /* 0.2 s at 1 kHz, t = 0 included */
    /* the index flexes: MCP_flex (column 5) moves by more than 0.05 rad */
    assert_true(fabs(v[n - 1][4] - v[0][4]) > 0.05);
    /* the speed integrates to the value: per DoF that moves, the least-squares slope of each row's change
     * of value against the mean speed of its two rows times the row interval is 1 within 10 % (a speed
     * written in deg/s would give 1/57.3; row by row, the start's large accelerations blur it) */
    int judged = 0;
    for (int d = 0; d < NDOF; d++) {
        double sxy = 0, sxx = 0;
        for (int i = 0; i + 1 < n; i++) {
            double x = 0.5 * (w[i][d] + w[i + 1][d]) * (t[i + 1] - t[i]), y = v[i + 1][d] - v[i][d];
            sxy += x * y, sxx += x * x;
        }
        if (fabs(v[n - 1][d] - v[0][d]) < 0.01) continue;
        judged++;
        double slope = sxy / sxx;
        if (fabs(slope - 1) > 0.1)
            fail_msg("%s: the value changes by %g times the integral of the speed", lab[1 + d], slope);
    }
    assert_true(judged >= 2);
    free(csv);
    free(sto);
    free(model);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sto_states_in_si),
    };
    return cmocka_run_group_tests_name("sto", tests, setup, teardown);
}
