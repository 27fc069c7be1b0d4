/* test_passive.c: passive joint moments (src/laws/passive.c) and their data (scenes/hand/passive.tsv,
 * src/model/passive_load.c). Sign convention: flexion positive, so above the rest angle the tissues extend
 * the joint (M < 0) and below it they flex it (M > 0). Run from the repository root. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include "passive.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define DATA "scenes/hand/passive.tsv"

static void load_data(struct passive_params p[PASSIVE_LEVEL_COUNT][DOF_COUNT],
                      struct passive_range rom[PASSIVE_LEVEL_COUNT][DOF_COUNT])
{
    struct hs_error err;
    memset(&err, 0, sizeof err);
    int rc = passive_load_ranges(DATA, p, rom, &err);
    if (rc) {
        char buf[1400];
        hs_error_format(&err, buf, sizeof buf);
        fail_msg("%s", buf);
    }
}

/* A hand-sized parameter set: rest 0.5 rad, loading flex side stiffer, unloading ext side stiffer. */
static struct passive_params hand_params(void)
{
    struct passive_params p = {
        .rest_rad = 0.5,
        .load = {.k_flex_Nm = 0.01, .q_flex_per_rad = 3.0, .k_ext_Nm = 0.02, .q_ext_per_rad = 2.0},
        .unload = {.k_flex_Nm = 0.005, .q_flex_per_rad = 3.0, .k_ext_Nm = 0.03, .q_ext_per_rad = 2.0},
        .rate = {.r = 0.1, .v_unit = 1.0, .v_lin = 0.05},
    };
    return p;
}

/* ---- the law itself ---------------------------------------------------------------------------- */

static void test_zero_at_rest(void **state)
{
    (void)state;
    struct passive_params p[PASSIVE_LEVEL_COUNT][DOF_COUNT];
    struct passive_range rom[PASSIVE_LEVEL_COUNT][DOF_COUNT];
    load_data(p, rom);
    for (int l = 0; l < PASSIVE_LEVEL_COUNT; l++)
        for (int d = 0; d < DOF_COUNT; d++)
            assert_true(passive_moment(&p[l][d], p[l][d].rest_rad, 0.0).moment_Nm == 0.0);
    struct passive_params h = hand_params();
    assert_true(passive_moment(&h, 0.5, 0.0).moment_Nm == 0.0);
}

/* Above rest every branch extends, below rest every branch flexes: at omega = 0 (the mean) and at
 * omega = +-v_unit, where g = +-1 selects exactly the loading or the unloading branch. */
static void test_sign(void **state)
{
    (void)state;
    struct passive_params p[PASSIVE_LEVEL_COUNT][DOF_COUNT];
    struct passive_range rom[PASSIVE_LEVEL_COUNT][DOF_COUNT];
    load_data(p, rom);
    for (int l = 0; l < PASSIVE_LEVEL_COUNT; l++)
        for (int d = 0; d < DOF_COUNT; d++) {
            /* the branches themselves: without the viscous term B omega, which is the only moment at
             * the rest angle (both branches vanish there) and opposes the motion */
            struct passive_params qq = p[l][d];
            const struct passive_params *q = &qq;
            qq.viscous_Nm_s_per_rad = 0;
            double B = p[l][d].viscous_Nm_s_per_rad;
            assert_true(B > 0);
            assert_float_equal(passive_moment(&p[l][d], q->rest_rad, q->rate.v_unit).moment_Nm, -B * q->rate.v_unit,
                               1e-15);
            assert_float_equal(passive_moment(&p[l][d], q->rest_rad, -q->rate.v_unit).moment_Nm, B * q->rate.v_unit,
                               1e-15);
            assert_float_equal(passive_moment(&p[l][d], q->rest_rad, 0.3).dM_domega_Nm_s_per_rad, -B, 1e-15);
            for (double th = rom[PASSIVE_NORMAL][d].min_rad; th <= rom[PASSIVE_NORMAL][d].max_rad; th += 0.2 * HS_DEG) {
                if (fabs(th - q->rest_rad) < 1e-9) continue;
                double s = th > q->rest_rad ? -1.0 : 1.0;
                for (int k = -1; k <= 1; k++) {
                    double m = passive_moment(q, th, k * q->rate.v_unit).moment_Nm;
                    assert_true(s * m > 0.0);
                }
            }
        }
}

/* Hand calculation with hand_params at theta = 0.8 rad (delta = 0.3):
 *   e^{0.9} - 1 = 1.45960311116, e^{-0.6} - 1 = -0.45118836391
 *   M_l = 0.02 (-0.45118836391) - 0.01 (1.45960311116)  = -0.02361979839
 *   M_u = 0.03 (-0.45118836391) - 0.005 (1.45960311116) = -0.02083366647
 *   mean = -0.02222673243, half = -0.00139306596
 *   omega = 0.5: g = 0.5^0.1 = 0.93303299154, M = mean + half g = -0.02352650893
 *   dM/dtheta of a branch: -k_e q_e e^{-0.6} - k_f q_f e^{0.9}, e^{-0.6} = 0.54881163609,
 *   e^{0.9} = 2.45960311116: load -0.02195246544 - 0.07378809333 = -0.09574055878,
 *   unload -0.03292869817 - 0.03689404667 = -0.06982274483; at omega = 0.5:
 *   mean -0.08278165181 + half (-0.01295890697) g = -0.09487273955
 *   dM/domega = half r g / omega = -0.00139306596 (0.1)(0.93303299154)/0.5 = -0.00025995530 */
static void test_hand_value(void **state)
{
    (void)state;
    struct passive_params p = hand_params();
    struct passive_eval e = passive_moment(&p, 0.8, 1.0);
    assert_float_equal(e.moment_Nm, -0.02361979839, 1e-10);
    e = passive_moment(&p, 0.8, -1.0);
    assert_float_equal(e.moment_Nm, -0.02083366647, 1e-10);
    e = passive_moment(&p, 0.8, 0.0);
    assert_float_equal(e.moment_Nm, -0.02222673243, 1e-10);
    e = passive_moment(&p, 0.8, 0.5);
    assert_float_equal(e.moment_Nm, -0.02352650893, 1e-10);
    assert_float_equal(e.dM_dtheta_Nm_per_rad, -0.09487273955, 1e-10);
    assert_float_equal(e.dM_domega_Nm_s_per_rad, -0.00025995530, 1e-10);
}

static void test_derivatives(void **state)
{
    (void)state;
    struct passive_params p[PASSIVE_LEVEL_COUNT][DOF_COUNT];
    struct passive_range rom[PASSIVE_LEVEL_COUNT][DOF_COUNT];
    load_data(p, rom);
    /* Rates away from the kink of g at |omega| = v_lin = 0.05 rad/s (g is C0 there, not C1). */
    const double omegas[] = {-2.0, -0.3, -0.02, 0.0, 0.01, 0.04, 0.2, 1.5};
    const double h = 1e-6;
    for (int l = 0; l < PASSIVE_LEVEL_COUNT; l++)
        for (int d = 0; d < DOF_COUNT; d++) {
            const struct passive_params *q = &p[l][d];
            double lo = rom[l][d].min_rad, hi = rom[l][d].max_rad;
            for (int i = 0; i <= 6; i++) {
                double th = lo + (hi - lo) * i / 6.0;
                for (size_t k = 0; k < sizeof omegas / sizeof omegas[0]; k++) {
                    double w = omegas[k];
                    struct passive_eval e = passive_moment(q, th, w);
                    double fd_th = (passive_moment(q, th + h, w).moment_Nm - passive_moment(q, th - h, w).moment_Nm) /
                                   (2 * h);
                    double fd_w = (passive_moment(q, th, w + h).moment_Nm - passive_moment(q, th, w - h).moment_Nm) /
                                  (2 * h);
                    assert_float_equal(e.dM_dtheta_Nm_per_rad, fd_th, 1e-6 * (1 + fabs(fd_th)));
                    assert_float_equal(e.dM_domega_Nm_s_per_rad, fd_w, 1e-6 * (1 + fabs(fd_w)));
                }
            }
        }
}

/* Work done on the joint over one cycle theta = theta_r + A sin(w t): W = -oint M dtheta, by the
 * midpoint rule on N steps. A conservative (mean-only) law gives W = 0; the loop must give W > 0. */
static double loop_work(const struct passive_params *p, double A, double w)
{
    const int N = 20000;
    double T = 2 * HS_PI / w, dt = T / N, W = 0.0;
    for (int i = 0; i < N; i++) {
        double t = (i + 0.5) * dt;
        double th = p->rest_rad + A * sin(w * t), om = A * w * cos(w * t);
        W -= passive_moment(p, th, om).moment_Nm * om * dt;
    }
    return W;
}

static void test_hysteresis_area(void **state)
{
    (void)state;
    struct passive_params p[PASSIVE_LEVEL_COUNT][DOF_COUNT];
    struct passive_range rom[PASSIVE_LEVEL_COUNT][DOF_COUNT];
    load_data(p, rom);
    const double w[] = {0.25, 0.5, 1.0, 2.0, 4.0, 8.0};
    for (int l = 0; l < PASSIVE_LEVEL_COUNT; l++)
        for (int d = 0; d < DOF_COUNT; d++) {
            const struct passive_params *q = &p[l][d];
            /* amplitude: 80% of the shorter way to the ends of this level's range */
            double A = 0.8 * fmin(q->rest_rad - rom[l][d].min_rad, rom[l][d].max_rad - q->rest_rad);
            double prev = 0.0;
            for (size_t k = 0; k < sizeof w / sizeof w[0]; k++) {
                double W = loop_work(q, A, w[k]);
                assert_true(W > prev);
                prev = W;
            }
            /* the elastic part alone does no net work over the cycle */
            struct passive_params el = *q;
            el.unload = el.load;
            el.viscous_Nm_s_per_rad = 0;
            assert_float_equal(loop_work(&el, A, 1.0), 0.0, 1e-9 * A * 1.0);
        }
}

/* ---- the data ----------------------------------------------------------------------------------- */

/* Levels ordered over the whole (normal) range, checked here independently of the loader's checker,
 * on a finer grid: stiffness at the same angle, |moment| at the same offset from each rest angle. */
static void test_levels_ordered(void **state)
{
    (void)state;
    struct passive_params p[PASSIVE_LEVEL_COUNT][DOF_COUNT];
    struct passive_range rom[PASSIVE_LEVEL_COUNT][DOF_COUNT];
    load_data(p, rom);
    const double step = 0.02 * HS_DEG;
    for (int d = 0; d < DOF_COUNT; d++) {
        double lo = rom[PASSIVE_NORMAL][d].min_rad, hi = rom[PASSIVE_NORMAL][d].max_rad;
        for (double th = lo; th <= hi + 1e-12; th += step)
            for (int l = 0; l + 1 < PASSIVE_LEVEL_COUNT; l++)
                assert_true(-passive_moment(&p[l][d], th, 0).dM_dtheta_Nm_per_rad <=
                            -passive_moment(&p[l + 1][d], th, 0).dM_dtheta_Nm_per_rad);
        double dlo = -1e9, dhi = 1e9;
        for (int l = 0; l < PASSIVE_LEVEL_COUNT; l++) {
            dlo = fmax(dlo, lo - p[l][d].rest_rad);
            dhi = fmin(dhi, hi - p[l][d].rest_rad);
        }
        assert_true(dlo < 0 && dhi > 0);
        for (double off = dlo; off <= dhi + 1e-12; off += step)
            for (int l = 0; l + 1 < PASSIVE_LEVEL_COUNT; l++)
                assert_true(fabs(passive_moment(&p[l][d], p[l][d].rest_rad + off, 0).moment_Nm) <=
                            fabs(passive_moment(&p[l + 1][d], p[l + 1][d].rest_rad + off, 0).moment_Nm) + 1e-12);
    }
    /* The checker must catch a swap: normal and high exchanged at the PIP. */
    struct passive_range range[DOF_COUNT];
    for (int d = 0; d < DOF_COUNT; d++) range[d] = rom[PASSIVE_NORMAL][d];
    struct passive_violation v;
    assert_int_equal(passive_order_violation((const struct passive_params(*)[DOF_COUNT])p, range, &v), 0);
    struct passive_params t = p[PASSIVE_NORMAL][DOF_PIP_FLEX];
    p[PASSIVE_NORMAL][DOF_PIP_FLEX] = p[PASSIVE_HIGH][DOF_PIP_FLEX];
    p[PASSIVE_HIGH][DOF_PIP_FLEX] = t;
    assert_int_equal(passive_order_violation((const struct passive_params(*)[DOF_COUNT])p, range, &v), 1);
    assert_int_equal(v.dof, DOF_PIP_FLEX);
}

/* Guard rail (docs/model.md and the task): physiological magnitudes, never huge. */
static void test_magnitudes(void **state)
{
    (void)state;
    struct passive_params p[PASSIVE_LEVEL_COUNT][DOF_COUNT];
    struct passive_range rom[PASSIVE_LEVEL_COUNT][DOF_COUNT];
    load_data(p, rom);
    const struct passive_range *mcp = &rom[PASSIVE_NORMAL][DOF_MCP_FLEX];
    for (int end = 0; end < 2; end++) {
        double th = end ? mcp->max_rad : mcp->min_rad;
        double mn = fabs(passive_moment(&p[PASSIVE_NORMAL][DOF_MCP_FLEX], th, 0).moment_Nm);
        double mh = fabs(passive_moment(&p[PASSIVE_HIGH][DOF_MCP_FLEX], th, 0).moment_Nm);
        assert_true(mn >= 0.01 && mn <= 0.5);
        assert_true(mh >= 1.5 * mn && mh <= 10.0 * mn); /* "a few times more" */
    }
    /* Over the normal range, at 1 rad/s: the index joints stay inside the 0.5 N m band of the reference
     * curve; the thumb's ends resist more (its CMC rows are three times the moment-arm scaling, so that
     * the relaxed thumb holds its rest posture against gravity: scenes/hand/passive.md), but never more
     * than 1 N m for the normal hand, and 3 N m for the tetraplegic levels. */
    for (int l = 0; l < PASSIVE_LEVEL_COUNT; l++)
        for (int d = 0; d < DOF_COUNT; d++) {
            int thumb = hs_dof_digit(d) == DIGIT_THUMB;
            double cap = l == PASSIVE_NORMAL ? (thumb ? 1.0 : 0.5) : (thumb ? 3.0 : 2.0);
            for (double th = rom[PASSIVE_NORMAL][d].min_rad; th <= rom[PASSIVE_NORMAL][d].max_rad; th += 0.5 * HS_DEG)
                for (int k = -1; k <= 1; k++) assert_true(fabs(passive_moment(&p[l][d], th, k * 1.0).moment_Nm) < cap);
        }
}

/* One known row converted: normal MCP_flex (rest 30 deg, range 0..90 deg, v_lin 0.05 rad/s). */
static void test_unit_conversion(void **state)
{
    (void)state;
    struct passive_params p[PASSIVE_LEVEL_COUNT][DOF_COUNT];
    struct passive_range rom[PASSIVE_LEVEL_COUNT][DOF_COUNT];
    load_data(p, rom);
    const struct passive_params *m = &p[PASSIVE_NORMAL][DOF_MCP_FLEX];
    assert_float_equal(m->rest_rad, HS_PI / 6, 1e-15);
    assert_float_equal(rom[PASSIVE_NORMAL][DOF_MCP_FLEX].min_rad, 0.0, 1e-15);
    assert_float_equal(rom[PASSIVE_NORMAL][DOF_MCP_FLEX].max_rad, HS_PI / 2, 1e-15);
    assert_float_equal(m->rate.v_lin, 0.05, 1e-15);
    assert_float_equal(m->rate.r, 0.1, 1e-15);
    /* q_flex (90 - 30 deg) = 4 by the file's recipe, q_ext (30 - 0 deg) = 2.5 */
    assert_float_equal(m->load.q_flex_per_rad * (HS_PI / 3), 4.0, 1e-6);
    assert_float_equal(m->load.q_ext_per_rad * (HS_PI / 6), 2.5, 1e-6);
    /* the end conditions of the recipe: mean +0.10 N m at 0 deg, -0.30 N m at 90 deg */
    assert_float_equal(passive_moment(m, 0.0, 0).moment_Nm, 0.10, 1e-6);
    assert_float_equal(passive_moment(m, HS_PI / 2, 0).moment_Nm, -0.30, 1e-6);
}

/* ---- loader errors ------------------------------------------------------------------------------ */

/* Write the real file with one edit: line `lineno` (1-based) replaced by `repl` (NULL: dropped), or,
 * when col_from is given, that header column renamed. Returns the path. */
static char dir[64]; /* write_variant's folder, removed at the end of the loader test */

static const char *write_variant(const char *name, int lineno, const char *repl, const char *col_from,
                                 const char *col_to)
{
    static char path[256];
    /* a private folder, so the test does not depend on which build folder exists */
    if (!dir[0]) {
        snprintf(dir, sizeof dir, "/tmp/handsim_passive_XXXXXX");
        assert_non_null(mkdtemp(dir));
    }
    snprintf(path, sizeof path, "%s/%s.tsv", dir, name);
    FILE *in = fopen(DATA, "r"), *out = fopen(path, "w");
    assert_non_null(in);
    assert_non_null(out);
    char line[4096];
    int n = 0;
    while (fgets(line, sizeof line, in)) {
        n++;
        if (col_from && line[0] != '#' && strncmp(line, "level\t", 6) == 0) {
            char *at = strstr(line, col_from);
            assert_non_null(at);
            char buf[4096];
            snprintf(buf, sizeof buf, "%.*s%s%s", (int)(at - line), line, col_to, at + strlen(col_from));
            fputs(buf, out);
        } else if (n == lineno) {
            if (repl) fputs(repl, out);
        } else {
            fputs(line, out);
        }
    }
    fclose(in);
    fclose(out);
    return path;
}

/* Line number of the data row for level/dof in the real file. */
static int row_line(const char *level, const char *dof)
{
    FILE *in = fopen(DATA, "r");
    assert_non_null(in);
    char line[4096], want[64];
    snprintf(want, sizeof want, "%s\t%s\t", level, dof);
    int n = 0, found = 0;
    while (fgets(line, sizeof line, in)) {
        n++;
        if (strncmp(line, want, strlen(want)) == 0) {
            found = n;
            break;
        }
    }
    fclose(in);
    assert_true(found > 0);
    return found;
}

static void expect_error(const char *path, int line, const char *key, const char *msg_part)
{
    struct passive_params p[PASSIVE_LEVEL_COUNT][DOF_COUNT];
    struct hs_error err;
    memset(&err, 0, sizeof err);
    assert_int_equal(passive_load(path, p, &err), HS_EINPUT);
    char buf[1400];
    hs_error_format(&err, buf, sizeof buf);
    assert_string_equal(err.file, path);
    assert_int_equal(err.line, line);
    assert_string_equal(err.key, key);
    if (msg_part && !strstr(buf, msg_part)) fail_msg("'%s' not in '%s'", msg_part, buf);
}

static void test_loader_errors(void **state)
{
    (void)state;
    int ln = row_line("normal", "PIP_flex");
    char bad[4096];
    /* missing column: the header no longer has v_lin_rad_s */
    expect_error(write_variant("passive_nocol", 0, NULL, "v_lin_rad_s", "vlin"), 0, "v_lin_rad_s", "missing column");
    /* bad number in load_q_flex_per_rad of normal PIP_flex */
    snprintf(
        bad, sizeof bad,
        "normal\tPIP_flex\t40\t0.005\t3.8x\t0.0048\t3.58\t0.0027\t3.8\t0.0073\t3.58\t0.1\t1\t0.05\t0.002\t0\t100\tx\n");
    expect_error(write_variant("passive_badnum", ln, bad, NULL, NULL), ln, "load_q_flex_per_rad", "3.8x");
    /* a zero rate */
    snprintf(
        bad, sizeof bad,
        "normal\tPIP_flex\t40\t0.005\t0\t0.0048\t3.58\t0.0027\t3.8\t0.0073\t3.58\t0.1\t1\t0.05\t0.002\t0\t100\tx\n");
    expect_error(write_variant("passive_zeroq", ln, bad, NULL, NULL), ln, "load_q_flex_per_rad", "outside");
    /* branches swapped: the loop would create energy */
    snprintf(
        bad, sizeof bad,
        "normal\tPIP_flex\t40\t0.0027\t3.8\t0.0073\t3.58\t0.005\t3.8\t0.0048\t3.58\t0.1\t1\t0.05\t0.002\t0\t100\tx\n");
    expect_error(write_variant("passive_energy", ln, bad, NULL, NULL), ln, "", "create energy");
    /* a row missing */
    expect_error(write_variant("passive_missing", ln, NULL, NULL, NULL), 0, "", "normal, DoF PIP_flex");
    /* a row twice: normal PIP_flex written again over the normal DIP_flex line */
    int ln2 = row_line("normal", "DIP_flex");
    FILE *in = fopen(DATA, "r");
    char line[4096];
    for (int n = 1; fgets(line, sizeof line, in) && n < ln; n++) {}
    fclose(in);
    expect_error(write_variant("passive_dup", ln2, line, NULL, NULL), ln2, "dof", "appears twice");
    /* levels out of order: normal PIP made stiffer than intermediate (x10 every k) */
    snprintf(bad, sizeof bad,
             "normal\tPIP_flex\t40\t0.05035574\t3.819719\t0.04802668\t3.580986\t0.02711463\t3.819719\t0.0728172\t3."
             "580986\t0.1\t1\t0.05\t0.002\t0\t100\tx\n");
    expect_error(write_variant("passive_order", ln, bad, NULL, NULL), ln, "", "not ordered at PIP_flex");
    /* a table for the earlier law (an angle-independent loop width) is refused, not half-read */
    expect_error(write_variant("passive_oldlaw", 0, NULL, "viscous_Nm_s_per_rad", "rest_half_width_Nm"), 0,
                 "rest_half_width_Nm", "earlier passive law");
    /* a negative viscous coefficient would feed energy in */
    snprintf(
        bad, sizeof bad,
        "normal\tPIP_flex\t40\t0.005\t3.8\t0.0048\t3.58\t0.0027\t3.8\t0.0073\t3.58\t0.1\t1\t0.05\t-0.001\t0\t100\tx\n");
    expect_error(write_variant("passive_negvisc", ln, bad, NULL, NULL), ln, "viscous_Nm_s_per_rad", "outside");
    /* unknown level name */
    snprintf(
        bad, sizeof bad,
        "severe\tPIP_flex\t40\t0.005\t3.8\t0.0048\t3.58\t0.0027\t3.8\t0.0073\t3.58\t0.1\t1\t0.05\t0.002\t0\t100\tx\n");
    expect_error(write_variant("passive_level", ln, bad, NULL, NULL), ln, "level", "severe");
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    assert_int_equal(system(cmd), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_zero_at_rest),    cmocka_unit_test(test_sign),
        cmocka_unit_test(test_hand_value),      cmocka_unit_test(test_derivatives),
        cmocka_unit_test(test_hysteresis_area), cmocka_unit_test(test_levels_ordered),
        cmocka_unit_test(test_magnitudes),      cmocka_unit_test(test_unit_conversion),
        cmocka_unit_test(test_loader_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
