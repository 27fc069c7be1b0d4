/* test_pad.c: pad force law, STEP, smoothed friction, and the pad/friction loaders (pad.h).
 * Expected values are hand calculations from the seed paper's Table 4 (IDP row: a_l 0.0503 N,
 * b_l 15.029 /cm, a_u 0.0094 N, b_u 17.330 /cm, r = 0.1, rates in units of 1 cm/s). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "pad.h"

#define CM 0.01 /* m per cm */

/* IDP in SI, converted by hand (b per m = 100 b per cm; v_unit 1 cm/s; v_lin 0.01 cm/s). */
static struct pad_params idp(void)
{
    struct pad_params p;
    p.a_l_N = 0.0503;
    p.b_l_per_m = 1502.9;
    p.a_u_N = 0.0094;
    p.b_u_per_m = 1733.0;
    p.rate.r = 0.1;
    p.rate.v_unit = 0.01;
    p.rate.v_lin = 1e-4;
    return p;
}

static void assert_close(double got, double want, double rel)
{
    double tol = rel * fmax(fabs(want), 1e-300);
    if (!(fabs(got - want) <= tol)) fail_msg("got %.17g, want %.17g (rel tol %g)", got, want, rel);
}

static void test_hand_value_idp(void **state)
{
    (void)state;
    struct pad_params p = idp();
    /* d = 0.2 cm pressing at 1 cm/s: g = 1, F = f1 + f2 = f_l = a_l exp(b_l 0.2). */
    struct pad_eval e = pad_force(&p, 0.2 * CM, 1.0 * CM);
    assert_close(e.force_N, 0.0503 * exp(15.029 * 0.2), 1e-12);
    assert_close(e.force_N, 1.0164, 1e-3); /* 0.0503 e^3.0058 */
    /* Withdrawing at 1 cm/s: g = -1, F = f_u = a_u exp(b_u 0.2). */
    e = pad_force(&p, 0.2 * CM, -1.0 * CM);
    assert_close(e.force_N, 0.0094 * exp(17.330 * 0.2), 1e-12);
    /* Pressing at 2 cm/s: g = 2^0.1. */
    double fl = 0.0503 * exp(3.0058), fu = 0.0094 * exp(3.466);
    e = pad_force(&p, 0.2 * CM, 2.0 * CM);
    assert_close(e.force_N, 0.5 * (fl + fu) + 0.5 * (fl - fu) * pow(2.0, 0.1), 1e-12);
    /* Inside the linear core, half of v_lin: g = 0.5 (v_lin / v_unit)^r = 0.5 * 0.01^0.1. */
    e = pad_force(&p, 0.2 * CM, 0.5e-4);
    assert_close(e.force_N, 0.5 * (fl + fu) + 0.5 * (fl - fu) * 0.5 * pow(0.01, 0.1), 1e-12);
}

static void test_rest_is_branch_mean(void **state)
{
    (void)state;
    struct pad_params p = idp();
    for (double d_cm = 0.05; d_cm < 0.5; d_cm += 0.05) {
        double fl = 0.0503 * exp(15.029 * d_cm), fu = 0.0094 * exp(17.330 * d_cm);
        assert_close(pad_force(&p, d_cm * CM, 0.0).force_N, 0.5 * (fl + fu), 1e-12);
    }
}

static void test_loading_above_unloading(void **state)
{
    (void)state;
    struct pad_params p = idp();
    const double rates_cm_s[] = {0.001, 0.01, 0.1, 1.0, 10.0};
    for (double d_cm = 0.02; d_cm <= 0.5; d_cm += 0.04)
        for (size_t i = 0; i < sizeof rates_cm_s / sizeof *rates_cm_s; i++) {
            double v = rates_cm_s[i] * CM;
            double up = pad_force(&p, d_cm * CM, v).force_N;
            double rest = pad_force(&p, d_cm * CM, 0.0).force_N;
            double down = pad_force(&p, d_cm * CM, -v).force_N;
            assert_true(up > rest);
            assert_true(rest > down);
        }
}

/* IDP's branches cross at d = ln(a_l/a_u)/(b_u - b_l) = ln(0.0503/0.0094)/(17.330 - 15.029) = 0.729 cm.
 * Below it the loop opens (f2 > 0); beyond it the printed law would push harder on withdrawal than on
 * loading, so the half-width is held at zero: the force is the mean branch at every rate. */
static void test_loop_never_turns_over(void **state)
{
    (void)state;
    struct pad_params p = idp();
    const double cross_cm = log(0.0503 / 0.0094) / (17.330 - 15.029);
    assert_close(cross_cm, 0.7289, 1e-3);
    assert_true(pad_split(&p, (cross_cm - 0.02) * CM).f2_N > 0);
    for (double d_cm = cross_cm + 0.01; d_cm < 1.2; d_cm += 0.1) {
        struct pad_split sp = pad_split(&p, d_cm * CM);
        assert_true(sp.f2_N == 0 && sp.df2_dd_N_per_m == 0);
        double fl = 0.0503 * exp(15.029 * d_cm), fu = 0.0094 * exp(17.330 * d_cm);
        for (double v_cm = -5; v_cm <= 5; v_cm += 2.5)
            assert_close(pad_force(&p, d_cm * CM, v_cm * CM).force_N, 0.5 * (fl + fu), 1e-12);
    }
}

static void test_no_force_without_penetration(void **state)
{
    (void)state;
    struct pad_params p = idp();
    const double depths[] = {0.0, -1e-9, -0.3 * CM};
    const double rates[] = {-0.05, 0.0, 0.05};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            struct pad_eval e = pad_force(&p, depths[i], rates[j]);
            assert_true(e.force_N == 0.0);
            assert_true(e.dF_dd_N_per_m == 0.0);
            assert_true(e.dF_drate_N_s_per_m == 0.0);
        }
}

static void test_never_pulls(void **state)
{
    (void)state;
    struct pad_params p = idp();
    /* d = 0.1 cm: f1 = 0.1396, f2 = 0.0865 N, so the printed law turns negative when g < -1.61,
     * i.e. withdrawing faster than 1.61^10 = 121 cm/s. At 2 m/s it is clipped to 0. */
    struct pad_eval e = pad_force(&p, 0.1 * CM, -2.0);
    assert_true(e.force_N == 0.0);
    assert_true(e.dF_dd_N_per_m == 0.0 && e.dF_drate_N_s_per_m == 0.0);
    for (double v = -5.0; v <= 5.0; v += 0.01) assert_true(pad_force(&p, 0.1 * CM, v).force_N >= 0.0);
}

static void test_derivatives_match_finite_differences(void **state)
{
    (void)state;
    struct pad_params p = idp();
    const double d_cm[] = {0.05, 0.2, 0.45};
    const double v_cm_s[] = {-3.0, -0.5, -0.004, 0.0, 0.006, 0.7, 4.0};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 7; j++) {
            double d = d_cm[i] * CM, v = v_cm_s[j] * CM;
            struct pad_eval e = pad_force(&p, d, v);
            double hd = 1e-8, hv = 1e-3 * fmax(fabs(v), 1e-4) * 1e-2;
            double fd = (pad_force(&p, d + hd, v).force_N - pad_force(&p, d - hd, v).force_N) / (2 * hd);
            double fv = (pad_force(&p, d, v + hv).force_N - pad_force(&p, d, v - hv).force_N) / (2 * hv);
            assert_close(e.dF_dd_N_per_m, fd, 1e-5);
            assert_close(e.dF_drate_N_s_per_m, fv, 1e-5);
        }
}

static void test_step_landmarks(void **state)
{
    (void)state;
    assert_true(pad_step(1.0, 1.0, 2.0, 3.0, 6.0) == 2.0);       /* at v0: h0 */
    assert_true(pad_step(3.0, 1.0, 2.0, 3.0, 6.0) == 6.0);       /* at v1: h1 */
    assert_true(pad_step(-9.0, 1.0, 2.0, 3.0, 6.0) == 2.0);      /* below: h0 */
    assert_true(pad_step(9.0, 1.0, 2.0, 3.0, 6.0) == 6.0);       /* above: h1 */
    assert_close(pad_step(2.0, 1.0, 2.0, 3.0, 6.0), 4.0, 1e-15); /* midpoint: mean */
    /* x = 0.25: x^2 (3 - 2x) = 0.0625 * 2.5 = 0.15625 -> 2 + 4 * 0.15625 = 2.625 */
    assert_close(pad_step(1.5, 1.0, 2.0, 3.0, 6.0), 2.625, 1e-15);
    /* flat at both ends (zero slope), so the step joins its constants smoothly */
    double h = 1e-6;
    assert_true(fabs(pad_step(1.0 + h, 1.0, 2.0, 3.0, 6.0) - 2.0) / h < 1e-4);
    assert_true(fabs(pad_step(3.0 - h, 1.0, 2.0, 3.0, 6.0) - 6.0) / h < 1e-4);
    /* decreasing steps work too, and a zero-width interval is the hard step */
    assert_close(pad_step(2.0, 1.0, 6.0, 3.0, 2.0), 4.0, 1e-15);
    assert_true(pad_step(0.9, 1.0, 0.0, 1.0, 1.0) == 0.0);
    assert_true(pad_step(1.0, 1.0, 0.0, 1.0, 1.0) == 1.0);
}

/* The rate term's potential (visco_g_integral) against closed forms: in the linear core
 * 1/2 slope v^2, slope = (v_lin/v_unit)^r / v_lin; beyond it the core's value plus
 * v_unit/(1+r) (|v/v_unit|^(1+r) - |v_lin/v_unit|^(1+r)); even in v; and its derivative is g. */
static void test_rate_potential(void **state)
{
    (void)state;
    struct pad_params p = idp();
    const struct visco_rate *r = &p.rate;
    double slope = pow(0.01, 0.1) / 1e-4; /* (1e-4 / 0.01)^0.1 / 1e-4 */
    assert_close(visco_g_integral(r, 5e-5), 0.5 * slope * 25e-10, 1e-12);
    double at_lin = 0.5 * slope * 1e-8;
    double want = at_lin + 0.01 / 1.1 * (pow(2.0, 1.1) - pow(0.01, 1.1)); /* v = 2 cm/s */
    assert_close(visco_g_integral(r, 0.02), want, 1e-12);
    assert_close(visco_g_integral(r, -0.02), want, 1e-15);
    for (double v = -0.03; v <= 0.03; v += 0.00137) {
        double h = 1e-7, fd = (visco_g_integral(r, v + h) - visco_g_integral(r, v - h)) / (2 * h);
        assert_close(fd, visco_g(r, v, NULL), 1e-5);
        /* the one-pass evaluation gives the same numbers */
        double dg, g = visco_g(r, v, &dg);
        struct visco_val e = visco_eval(r, visco_core_slope(r), v);
        assert_close(e.g, g, 1e-15);
        assert_close(e.dg_dv, dg, 1e-15);
        assert_close(e.integral, visco_g_integral(r, v), 1e-15);
    }
}

static double norm3(const double v[3]) { return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

/* The friction force the step applies at its linearisation point u = v_t: -(c v + c_dir e (e.v) + off e). */
static void friction_at(double mu_n, double vth, const double v[3], double F[3])
{
    double df, psi, s = norm3(v), f = pad_friction(s, vth, &df, &psi);
    struct pad_friction_lin fl;
    pad_friction_tangent(mu_n, vth, v, s, f, df, &fl);
    double ev = fl.dir[0] * v[0] + fl.dir[1] * v[1] + fl.dir[2] * v[2];
    for (int i = 0; i < 3; i++)
        F[i] = -(fl.c_N_s_per_m * v[i] + fl.c_dir_N_s_per_m * fl.dir[i] * ev + fl.off_N * fl.dir[i]);
}

/* The shape by hand, v_th = 0.01 cm/s = 1e-4 m/s:
 *   x = 0.2 (line): f = 0.2, f' = 1/v_th = 1e4 s/m, psi = v_th x^2/2 = 2e-6 m/s;
 *   x = 0.5 (the joint): f = 0.5 both ways, psi = 1.25e-5;
 *   x = 0.75 (STEP): f = 0.5625 * 1.5 = 0.84375, f' = 6 * 0.75 * 0.25 / v_th = 11250, psi = v_th (1/8 +
 *     (0.421875 - 0.158203125) - 0.09375) = v_th * 0.294921875;
 *   x = 3 (saturated): f = 1, f' = 0, psi = v_th (1/8 + (1 - 1/2) - 0.09375 + 2) = v_th * 2.53125. */
static void test_friction_shape_by_hand(void **state)
{
    (void)state;
    const double vth = 1e-4;
    const double x[] = {0.2, 0.5, 0.75, 1.0, 3.0};
    const double f_want[] = {0.2, 0.5, 0.84375, 1.0, 1.0};
    const double df_want[] = {1e4, 1e4, 11250, 0, 0};
    const double psi_want[] = {2e-6, 1.25e-5, 0.294921875e-4, 0.53125e-4, 2.53125e-4};
    for (int i = 0; i < 5; i++) {
        double df, psi, f = pad_friction(x[i] * vth, vth, &df, &psi);
        assert_close(f, f_want[i], 1e-13);
        if (df_want[i] == 0) assert_true(df == 0.0);
        else assert_close(df, df_want[i], 1e-13);
        assert_close(psi, psi_want[i], 1e-12);
    }
    double df, psi;
    assert_true(pad_friction(0.0, vth, &df, &psi) == 0.0 && psi == 0.0);
    /* psi is f's integral and f' its slope: central differences across each branch */
    for (double s = 0.03 * vth; s < 1.6 * vth; s += 0.0711 * vth) {
        double h = 1e-6 * vth, d1, p1, d2, p2, dfs, ps, fs = pad_friction(s, vth, &dfs, &ps);
        double fp = pad_friction(s + h, vth, &d1, &p1), fm = pad_friction(s - h, vth, &d2, &p2);
        assert_close((p1 - p2) / (2 * h), fs, 1e-6);
        if (fabs(s - 0.5 * vth) > 2 * h && fabs(s - vth) > 2 * h)
            assert_true(fabs((fp - fm) / (2 * h) - dfs) <= 1e-6 / vth);
    }
}

/* The force the step applies, against v_t, by hand: mu F_n = 1.5 N, v_th = 1e-4 m/s. */
static void test_friction_direction_by_hand(void **state)
{
    (void)state;
    const double mu_n = 0.5 * 3.0, vth = 1e-4;
    double F[3];
    /* far above the threshold, |v| = 5 mm/s along (0.6, -0.8, 0): F = -1.5 (0.6, -0.8, 0) */
    double v[3] = {0.003, -0.004, 0.0};
    friction_at(mu_n, vth, v, F);
    assert_close(F[0], -0.9, 1e-13);
    assert_close(F[1], 1.2, 1e-13);
    assert_true(fabs(F[2]) <= 1e-15);
    /* in the STEP part, |v| = 0.75 v_th along -z: F = +z 1.5 * 0.84375 = 1.265625 N */
    double w[3] = {0.0, 0.0, -0.75 * vth};
    friction_at(mu_n, vth, w, F);
    assert_close(F[2], 1.265625, 1e-12);
    assert_true(fabs(F[0]) <= 1e-15 && fabs(F[1]) <= 1e-15);
    /* below half the threshold, |v| = 0.2 v_th along (0, 0.6, 0.8): the damper mu_n / v_th, F = -1.5 * 0.2 e */
    double u[3] = {0.0, 0.6 * 0.2 * vth, 0.8 * 0.2 * vth};
    struct pad_friction_lin fl;
    double df, psi, f = pad_friction(norm3(u), vth, &df, &psi);
    pad_friction_tangent(mu_n, vth, u, norm3(u), f, df, &fl);
    assert_close(fl.c_N_s_per_m, 1.5e4, 1e-13);
    assert_true(fl.dir[0] == 0 && fl.dir[1] == 0 && fl.dir[2] == 0 && fl.off_N == 0 && fl.c_dir_N_s_per_m == 0);
    friction_at(mu_n, vth, u, F);
    assert_close(F[1], -0.18, 1e-12);
    assert_close(F[2], -0.24, 1e-12);
    /* no normal force, no friction */
    friction_at(0.0, vth, v, F);
    assert_true(F[0] == 0.0 && F[1] == 0.0 && F[2] == 0.0);
}

/* The tangent is the law's Jacobian: F_t(v + h) of the law against the linearisation about v, off the
 * kinks, in every direction of the plane (the step's Newton converges only if this holds). */
static void test_friction_tangent_is_jacobian(void **state)
{
    (void)state;
    const double mu_n = 1.0, vth = 1e-4;
    const double speeds[] = {0.3 * vth, 0.7 * vth, 0.9 * vth, 4 * vth};
    for (int i = 0; i < 4; i++) {
        double v[3] = {0.8 * speeds[i], 0.6 * speeds[i], 0}, F0[3];
        double df, psi, f = pad_friction(norm3(v), vth, &df, &psi);
        struct pad_friction_lin fl;
        pad_friction_tangent(mu_n, vth, v, norm3(v), f, df, &fl);
        friction_at(mu_n, vth, v, F0);
        for (int a = 0; a < 2; a++) {
            double h = 1e-7 * vth, vp[3] = {v[0], v[1], 0}, vm[3] = {v[0], v[1], 0}, Fp[3], Fm[3];
            vp[a] += h, vm[a] -= h;
            friction_at(mu_n, vth, vp, Fp);
            friction_at(mu_n, vth, vm, Fm);
            for (int b = 0; b < 2; b++) {
                double lin = -(fl.c_N_s_per_m * (a == b) + fl.c_dir_N_s_per_m * fl.dir[a] * fl.dir[b]);
                assert_true(fabs((Fp[b] - Fm[b]) / (2 * h) - lin) <= 1e-5 * mu_n / vth);
            }
        }
        /* the force is the law: |F| = mu_n f, against v */
        assert_close(norm3(F0), mu_n * f, 1e-12);
        assert_true(F0[0] * v[0] + F0[1] * v[1] < 0);
    }
}

static void test_load_scene_pads(void **state)
{
    (void)state;
    struct pad_params p[PAD_COUNT];
    double dmax[PAD_COUNT];
    struct hs_error err = {0};
    int rc = pad_load_range("scenes/hand/pads.tsv", p, dmax, &err);
    if (rc != HS_OK) fail_msg("%s:%d: %s: %s", err.file, err.line, err.key, err.msg);
    /* first row, web: a_l 0.06 N, b_l 7.0 /cm -> 700 /m */
    assert_close(p[PAD_WEB].a_l_N, 0.06, 1e-15);
    assert_close(p[PAD_WEB].b_l_per_m, 700.0, 1e-15);
    assert_close(p[PAD_IDP].b_u_per_m, 1733.0, 1e-13);
    assert_close(p[PAD_IMP].a_u_N, 0.0134, 1e-15);
    for (int k = 0; k < PAD_COUNT; k++) {
        assert_close(p[k].rate.r, 0.1, 1e-15);
        assert_close(p[k].rate.v_unit, 0.01, 1e-15);
        assert_close(p[k].rate.v_lin, 1e-4, 1e-12);
        /* dissipative over the whole documented range */
        for (double d = 0.0; d <= dmax[k]; d += dmax[k] / 50.0)
            assert_true(p[k].a_l_N * exp(p[k].b_l_per_m * d) >= p[k].a_u_N * exp(p[k].b_u_per_m * d));
    }
    assert_close(dmax[PAD_IDP], 0.005, 1e-12);
    /* the loaded IDP gives the hand value of test_hand_value_idp */
    assert_close(pad_force(&p[PAD_IDP], 0.2 * CM, 1.0 * CM).force_N, 0.0503 * exp(15.029 * 0.2), 1e-12);
    /* pad_load fills the same parameters */
    struct pad_params q[PAD_COUNT];
    assert_int_equal(pad_load("scenes/hand/pads.tsv", q, &err), HS_OK);
    assert_memory_equal(p, q, sizeof p);
}

/* Write text to a fresh temporary file; its path into path[64]. */
static void write_tmp(char path[64], const char *text)
{
    snprintf(path, 64, "/tmp/test_pad_XXXXXX");
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    size_t n = strlen(text);
    assert_true(write(fd, text, n) == (ssize_t)n);
    close(fd);
}

#define HDR "pad\ta_l_N\tb_l_per_cm\ta_u_N\tb_u_per_cm\tr\tv_lin_cm_s\td_max_cm\n"
#define ROW_WEB "web\t0.06\t7.0\t0.02\t8.0\t0.1\t0.01\t1.05\n"
#define ROW_TPP "TPP\t0.078\t9.225\t0.0231\t10.003\t0.1\t0.01\t0.77\n"
#define ROW_TDP "TDP\t0.0599\t8.395\t0.0218\t8.803\t0.1\t0.01\t0.88\n"
#define ROW_IPP "IPP\t0.0337\t10.247\t0.0030\t12.414\t0.1\t0.01\t0.78\n"
#define ROW_IMP "IMP\t0.0689\t12.217\t0.0134\t14.480\t0.1\t0.01\t0.59\n"
#define ROW_IDP "IDP\t0.0503\t15.029\t0.0094\t17.330\t0.1\t0.01\t0.50\n"

/* Load text that must fail; check the status, the file, the line and the column named. */
static void expect_error(const char *text, int line, const char *key, const char *msg_part)
{
    char path[64];
    write_tmp(path, text);
    struct pad_params p[PAD_COUNT];
    struct hs_error err = {0};
    int rc = pad_load(path, p, &err);
    unlink(path);
    assert_int_equal(rc, HS_EINPUT);
    assert_string_equal(err.file, path);
    assert_int_equal(err.line, line);
    assert_string_equal(err.key, key);
    if (!strstr(err.msg, msg_part)) fail_msg("message '%s' lacks '%s'", err.msg, msg_part);
}

static void test_load_good_fixture(void **state)
{
    (void)state;
    char path[64];
    /* comment line, then header on line 2, rows on lines 3..8 in a shuffled order */
    write_tmp(path, "# fixture\n" HDR ROW_IDP ROW_WEB ROW_TPP ROW_TDP ROW_IPP ROW_IMP);
    struct pad_params p[PAD_COUNT];
    struct hs_error err = {0};
    int rc = pad_load(path, p, &err);
    unlink(path);
    assert_int_equal(rc, HS_OK);
    assert_close(p[PAD_IDP].a_l_N, 0.0503, 1e-15); /* placed by name, not by row order */
    assert_close(p[PAD_WEB].a_l_N, 0.06, 1e-15);
}

static void test_load_errors(void **state)
{
    (void)state;
    const char *rest = ROW_TPP ROW_TDP ROW_IPP ROW_IMP ROW_IDP; /* lines 4..8 after HDR+web */
    char buf[2048];
    /* unknown pad name on line 3 */
    snprintf(buf, sizeof buf, "# c\n" HDR "thumbtip\t0.06\t7.0\t0.02\t8.0\t0.1\t0.01\t1.05\n%s", rest);
    expect_error(buf, 3, "pad", "unknown pad");
    /* a pad twice: the second web on line 9 */
    snprintf(buf, sizeof buf, "# c\n" HDR ROW_WEB "%s" ROW_WEB, rest);
    expect_error(buf, 9, "pad", "twice");
    /* a pad missing: no IDP */
    snprintf(buf, sizeof buf, "# c\n" HDR ROW_WEB ROW_TPP ROW_TDP ROW_IPP ROW_IMP);
    expect_error(buf, 0, "pad", "IDP");
    /* negative coefficient in b_u_per_cm on line 3 */
    snprintf(buf, sizeof buf, "# c\n" HDR "web\t0.06\t7.0\t0.02\t-8.0\t0.1\t0.01\t1.05\n%s", rest);
    expect_error(buf, 3, "b_u_per_cm", "positive");
    /* not a number in a_l_N */
    snprintf(buf, sizeof buf, "# c\n" HDR "web\t0.06x\t7.0\t0.02\t8.0\t0.1\t0.01\t1.05\n%s", rest);
    expect_error(buf, 3, "a_l_N", "not a finite number");
    /* exponent out of range */
    snprintf(buf, sizeof buf, "# c\n" HDR "web\t0.06\t7.0\t0.02\t8.0\t1.5\t0.01\t1.05\n%s", rest);
    expect_error(buf, 3, "r", "exponent");
    /* unloading above loading at rest (a_l < a_u) */
    snprintf(buf, sizeof buf, "# c\n" HDR "web\t0.01\t7.0\t0.02\t8.0\t0.1\t0.01\t1.05\n%s", rest);
    expect_error(buf, 3, "a_l_N", "loading branch");
    /* IDP checked beyond its crossing at 0.73 cm: f_l < f_u at d = 1 cm (line 8) */
    snprintf(buf, sizeof buf,
             "# c\n" HDR ROW_WEB ROW_TPP ROW_TDP ROW_IPP ROW_IMP
             "IDP\t0.0503\t15.029\t0.0094\t17.330\t0.1\t0.01\t1.0\n");
    expect_error(buf, 8, "d_max_cm", "loading branch");
    /* missing column */
    expect_error("pad\ta_l_N\n"
                 "web\t0.06\n",
                 0, "b_l_per_cm", "missing column");
}

static void test_load_friction(void **state)
{
    (void)state;
    struct friction_params f;
    struct hs_error err = {0};
    int rc = friction_load("scenes/hand/friction.tsv", &f, &err);
    if (rc != HS_OK) fail_msg("%s:%d: %s: %s", err.file, err.line, err.key, err.msg);
    assert_close(f.mu_pad, 0.5, 1e-15);
    assert_close(f.mu_table, 0.5, 1e-15);
    assert_close(f.v_threshold_m_per_s, 1e-4, 1e-12); /* 0.01 cm/s */
    char path[64];
    write_tmp(path, "# c\nmu_pad\tv_th_cm_s\tmu_table\n0.5\t0\t0.5\n");
    rc = friction_load(path, &f, &err);
    unlink(path);
    assert_int_equal(rc, HS_EINPUT);
    assert_int_equal(err.line, 3);
    assert_string_equal(err.key, "v_th_cm_s");
    write_tmp(path, "mu_pad\tv_th_cm_s\tmu_table\n0.5\t0.01\t-0.1\n");
    rc = friction_load(path, &f, &err);
    unlink(path);
    assert_int_equal(rc, HS_EINPUT);
    assert_int_equal(err.line, 2);
    assert_string_equal(err.key, "mu_table");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hand_value_idp),
        cmocka_unit_test(test_rest_is_branch_mean),
        cmocka_unit_test(test_loading_above_unloading),
        cmocka_unit_test(test_loop_never_turns_over),
        cmocka_unit_test(test_no_force_without_penetration),
        cmocka_unit_test(test_never_pulls),
        cmocka_unit_test(test_derivatives_match_finite_differences),
        cmocka_unit_test(test_step_landmarks),
        cmocka_unit_test(test_rate_potential),
        cmocka_unit_test(test_friction_shape_by_hand),
        cmocka_unit_test(test_friction_direction_by_hand),
        cmocka_unit_test(test_friction_tangent_is_jacobian),
        cmocka_unit_test(test_load_scene_pads),
        cmocka_unit_test(test_load_good_fixture),
        cmocka_unit_test(test_load_errors),
        cmocka_unit_test(test_load_friction),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
