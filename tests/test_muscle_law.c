/* test_muscle_law.c: the muscle-tendon unit (src/laws/muscle.c) against hand calculations: its derived
 * parameters, the isometric force and its calibration, the implicit equation of its step and its limits
 * (no pushing, the static limit), and the activation dynamics. The muscle data files (the muscles/
 * tables) and the geometric muscles' moment arms are tested in test_muscle.c. Run from the repository
 * root (make runs it there). */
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

#include "hand.h"
#include "model.h"
#include "kin.h"
#include "muscle.h"
#include "path.h"
#include "table.h"

static void assert_close(double got, double want, double rel_tol, const char *what)
{
    double tol = rel_tol * fmax(fabs(want), 1e-300);
    if (!(fabs(got - want) <= tol)) {
        print_error("%s: got %.12g, want %.12g (rel tol %g)\n", what, got, want, rel_tol);
        fail();
    }
}

/* FDS, seed paper Table 2 (muscles/muscles.tsv) with L_ts of Gonzalez et al. 1997 (tendons.tsv),
 * converted to SI by hand: b = 1.054 /(cm s) = 105.4 /(m s); C = 0.014 s/cm = 1.4 s/m; L_ts = 0.338 m. */
static struct muscle_params fds(void)
{
    struct muscle_params p = {0};
    p.F0_N = 72.0;
    p.Fiso_N = 60.9;
    p.a_per_s = 0.1;
    p.b_per_m_s = 105.4;
    p.C_s_per_m = 1.4;
    p.firing_period_s = 0.080;
    p.tendon_slack_m = 0.338;
    p.tendon_strain = 0.033;
    p.activation_tau_s = 0.033;
    assert_int_equal(muscle_params_derive(&p), 0);
    return p;
}

/* A unit with round numbers for quadratics solved by hand: Km 1000 N/m, Kt 4000 N/m, C 1 s/m. */
static struct muscle_params round_unit(void)
{
    struct muscle_params p = {0};
    p.Km_N_per_m = 1000.0;
    p.Kt_N_per_m = 4000.0;
    p.C_s_per_m = 1.0;
    return p;
}

/* ---- derive ---- */

static void test_derive_fds_by_hand(void **state)
{
    (void)state;
    struct muscle_params p = fds();
    /* Km = 72 N * 105.4 /(m s) * 0.080 s = 607.104 N/m */
    assert_close(p.Km_N_per_m, 607.104, 1e-12, "Km");
    /* Kt = 72 / (0.033 * 0.338 m) = 72 / 0.011154 = 6455.0834 N/m */
    assert_close(p.Kt_N_per_m, 6455.08337816, 1e-9, "Kt");
    /* e0 = 60.9 (1/607.104 + 1/6455.0834) = 60.9 * 0.00180208 = 0.10974673 m */
    assert_close(p.e0_m, 0.109746727, 1e-8, "e0");
}

static void test_derive_rejects_bad_parameters(void **state)
{
    (void)state;
    const double bad[] = {0.0, -1.0, NAN, INFINITY};
    for (int field = 0; field < 8; field++) {
        for (int k = 0; k < 4; k++) {
            struct muscle_params p = fds();
            double *f = field == 0   ? &p.F0_N
                        : field == 1 ? &p.Fiso_N
                        : field == 2 ? &p.b_per_m_s
                        : field == 3 ? &p.firing_period_s
                        : field == 4 ? &p.tendon_slack_m
                        : field == 5 ? &p.tendon_strain
                        : field == 6 ? &p.activation_tau_s
                                     : &p.C_s_per_m;
            *f = bad[k];
            int want_ok = (field == 7 && k == 0); /* C = 0 is legal: no force-velocity effect */
            assert_int_equal(muscle_params_derive(&p), want_ok ? 0 : -1);
        }
    }
    struct muscle_params p = fds();
    p.a_per_s = NAN;
    assert_int_equal(muscle_params_derive(&p), -1);
    assert_int_equal(muscle_params_derive(NULL), -1);
}

/* ---- calibration and static force ---- */

static void test_fiso_static(void **state)
{
    (void)state;
    struct muscle_params p = fds();
    double k;
    double F = muscle_force_static(&p, 1.0, p.e0_m, &k);
    assert_close(F, p.Fiso_N, 0.005, "F(A=1, e0) within 0.5%");
    assert_close(F, p.Fiso_N, 1e-12, "F(A=1, e0) exactly");
    /* K = Km Kt/(Km + Kt) = 607.104 * 6455.0834 / 7062.1874 = 554.91404 N/m */
    assert_close(k, 554.914041, 1e-8, "K");
    assert_close(muscle_xm_static(&p, 1.0, p.e0_m) * p.Km_N_per_m, F, 1e-12, "x_m = F/Km");
    assert_close(muscle_force_static(&p, 1.0, p.e0_m, NULL), F, 0.0, "NULL dF_de accepted");
}

static void test_fiso_after_many_steps(void **state)
{
    (void)state;
    struct muscle_params p = fds();
    double x = p.e0_m; /* starts slack-tendoned, as after a long rest at A = 0 */
    struct muscle_eval r = {0};
    for (int i = 0; i < 20000; i++) { /* 20 s at 1 ms */
        r = muscle_step(&p, 1.0, p.e0_m, x, 1e-3);
        x = r.xm_m;
    }
    assert_close(r.force_N, p.Fiso_N, 0.005, "F_iso within 0.5% after stepping");
    assert_close(r.force_N, p.Fiso_N, 1e-9, "F_iso converged");
    assert_true(fabs(r.vm_m_per_s) < 1e-9);
}

static void test_flexed_posture_by_hand(void **state)
{
    (void)state;
    struct muscle_params p = fds();
    /* MCP flexed 30 deg, FDS moment arm 1.19 cm (moment_arms.tsv): e = e0 - r theta
     *   = 0.10974673 - 0.0119 * 0.52359878 = 0.10351590 m;  F = K e = 554.91404 * 0.10351590 = 57.44243 N */
    double e = p.e0_m - 0.0119 * (30.0 * HS_DEG);
    assert_close(e, 0.1035159019, 1e-9, "e at 30 deg");
    assert_close(muscle_force_static(&p, 1.0, e, NULL), 57.4424275, 1e-8, "F at 30 deg");
    double x = muscle_xm_static(&p, 1.0, e);
    struct muscle_eval r = muscle_step(&p, 1.0, e, x, 1e-3); /* at rest: the step keeps it */
    assert_close(r.force_N, 57.4424275, 1e-8, "step at rest = static");
    assert_close(r.xm_m, x, 1e-12, "x_m unchanged at rest");
}

/* ---- the implicit step ---- */

static void test_shortening_by_hand(void **state)
{
    (void)state;
    struct muscle_params p = round_unit();
    /* A = 1, dt = 0.01 s: q = 1000, c = C/dt = 100 /m; x0 = 0.035 m, e = 0.030 m. Quadratic
     *   q c x^2 + (q + Kt - q c x0) x - Kt e = 1e5 x^2 + 1500 x - 120 = 0
     *   x = (-1500 + sqrt(1500^2 + 4 * 1e5 * 120)) / 2e5 = (-1500 + sqrt(5.025e7)) / 2e5 */
    double x_hand = (-1500.0 + sqrt(5.025e7)) / 2e5;
    assert_close(x_hand, 0.0279436, 1e-5, "hand root");
    struct muscle_eval r = muscle_step(&p, 1.0, 0.030, 0.035, 0.01);
    assert_close(r.xm_m, x_hand, 1e-12, "x_m");
    assert_close(r.force_N, 4000.0 * (0.030 - x_hand), 1e-10, "F = Kt (e - x)");
    assert_close(r.vm_m_per_s, (x_hand - 0.035) / 0.01, 1e-10, "v = (x - x0)/dt");
    assert_true(r.vm_m_per_s < 0.0); /* shortening, so less than the static 24 N */
    assert_true(r.force_N < muscle_force_static(&p, 1.0, 0.030, NULL));
    /* the muscle side of item 2 gives the same force: q x (1 + C v) */
    assert_close(r.force_N, 1000.0 * r.xm_m * (1.0 + 1.0 * r.vm_m_per_s), 1e-9, "F_m = F_t");
}

static void test_negative_B_branch_residual(void **state)
{
    (void)state;
    struct muscle_params p = round_unit();
    /* x0 = 0.06 makes B = 1000 + 4000 - 1e5 * 0.06 = -1000 < 0; e = 0.055 keeps s = 0.5 > 0.
     * x = (1000 + sqrt(1e6 + 4 * 1e5 * 4000 * 0.055)) / 2e5 = (1000 + sqrt(8.9e7)) / 2e5 */
    double x_hand = (1000.0 + sqrt(8.9e7)) / 2e5;
    struct muscle_eval r = muscle_step(&p, 1.0, 0.055, 0.06, 0.01);
    assert_close(r.xm_m, x_hand, 1e-12, "x_m, B < 0");
    double res = 4000.0 * (0.055 - r.xm_m) - 1000.0 * r.xm_m * (1.0 + 100.0 * (r.xm_m - 0.06));
    assert_true(fabs(res) < 1e-9 * r.force_N + 1e-12);
}

static void test_fds_shortening_residual(void **state)
{
    (void)state;
    struct muscle_params p = fds();
    /* the path shortens at 0.2 m/s from rest at e0, A = 0.7: the implicit equation must hold */
    double A = 0.7, dt = 1e-3, x = muscle_xm_static(&p, A, p.e0_m), e = p.e0_m;
    for (int i = 0; i < 50; i++) {
        e -= 0.2 * dt;
        struct muscle_eval r = muscle_step(&p, A, e, x, dt);
        double Ft = p.Kt_N_per_m * (e - r.xm_m);
        double Fm = A * p.Km_N_per_m * r.xm_m * (1.0 + p.C_s_per_m * (r.xm_m - x) / dt);
        assert_close(r.force_N, Ft, 1e-9, "F = F_t");
        assert_close(r.force_N, Fm, 1e-9, "F = F_m");
        assert_true(r.force_N < muscle_force_static(&p, A, e, NULL));
        x = r.xm_m;
    }
}

static void test_no_pushing(void **state)
{
    (void)state;
    struct muscle_params p = fds();
    struct muscle_eval r;
    r = muscle_step(&p, 1.0, -0.01, 0.0, 1e-3); /* path shorter than slack */
    assert_true(r.force_N == 0.0 && r.xm_m == -0.01 && r.dF_de_N_per_m == 0.0);
    r = muscle_step(&p, 0.0, p.e0_m, 0.05, 1e-3); /* no activation */
    assert_true(r.force_N == 0.0 && r.xm_m == p.e0_m && r.dF_de_N_per_m == 0.0);
    /* shortening so fast that 1 + C v <= 0 even with the tendon slack: v = -1/C = -0.714 m/s,
     * here e - x0 = -1 mm in 1 ms = -1 m/s */
    r = muscle_step(&p, 1.0, 0.05, 0.051, 1e-3);
    assert_true(r.force_N == 0.0 && r.xm_m == 0.05 && r.dF_de_N_per_m == 0.0);
    assert_close(r.vm_m_per_s, -1.0, 1e-9, "slack-unit velocity");
    /* just below that limit the unit pulls, weakly */
    r = muscle_step(&p, 1.0, 0.05, 0.0507, 1e-3);
    assert_true(r.force_N > 0.0 && r.force_N < 1.0);
    /* the boundary of the round unit: s = 1 + 100 (0.03 - 0.04) = 0 exactly gives 0 */
    struct muscle_params u = round_unit();
    r = muscle_step(&u, 1.0, 0.03, 0.04, 0.01);
    assert_true(r.force_N == 0.0);
    assert_true(muscle_force_static(&p, 1.0, -0.02, NULL) == 0.0);
    assert_true(muscle_force_static(&p, 0.0, 0.02, NULL) == 0.0);
    assert_true(muscle_xm_static(&p, 0.0, 0.02) == 0.02);
}

static void test_dF_de_finite_difference(void **state)
{
    (void)state;
    struct muscle_params p = fds();
    const double cases[][3] = {/* A, e, x0 : at rest, lengthening, shortening */
                               {1.0, 0.1097, 0.1003},
                               {0.5, 0.10, 0.08},
                               {0.8, 0.09, 0.0905},
                               {0.05, 0.02, 0.0199}};
    for (int i = 0; i < 4; i++) {
        double A = cases[i][0], e = cases[i][1], x0 = cases[i][2], h = 1e-7, dt = 1e-3;
        double fp = muscle_step(&p, A, e + h, x0, dt).force_N;
        double fm = muscle_step(&p, A, e - h, x0, dt).force_N;
        double k = muscle_step(&p, A, e, x0, dt).dF_de_N_per_m;
        assert_true(k > 0.0);
        assert_close(k, (fp - fm) / (2.0 * h), 1e-6, "dF/de vs central difference");
    }
    double k;
    muscle_force_static(&p, 0.6, 0.05, &k);
    double fd = (muscle_force_static(&p, 0.6, 0.05 + 1e-6, NULL) - muscle_force_static(&p, 0.6, 0.05 - 1e-6, NULL)) /
                2e-6;
    assert_close(k, fd, 1e-8, "static dF/de");
}

static void test_converges_to_static(void **state)
{
    (void)state;
    struct muscle_params p = fds();
    const double A[] = {0.1, 0.5, 1.0}, e[] = {0.03, 0.08, 0.12};
    for (int i = 0; i < 3; i++) {
        double x = 0.0; /* far from equilibrium: muscle at slack, tendon carrying all of e */
        struct muscle_eval r = {0};
        for (int k = 0; k < 40000; k++) {
            r = muscle_step(&p, A[i], e[i], x, 1e-3);
            x = r.xm_m;
        }
        double dk;
        assert_close(r.force_N, muscle_force_static(&p, A[i], e[i], &dk), 1e-9, "F -> static");
        assert_close(r.xm_m, muscle_xm_static(&p, A[i], e[i]), 1e-9, "x_m -> static");
        /* within a step a change of e is also a velocity, so at rest dF/de is not K but the
         * implicit-derivative value with x = x0: Kt q w/(Kt + q w), w = 1 + (C/dt) x */
        double q = A[i] * p.Km_N_per_m, w = 1.0 + p.C_s_per_m / 1e-3 * r.xm_m;
        assert_close(r.dF_de_N_per_m, p.Kt_N_per_m * q * w / (p.Kt_N_per_m + q * w), 1e-9, "dF/de at rest");
        assert_true(r.dF_de_N_per_m > dk);
    }
}

static void test_static_limits_C0_and_tiny_A(void **state)
{
    (void)state;
    struct muscle_params p = fds();
    p.C_s_per_m = 0.0; /* linear unit: any step is the static solution */
    struct muscle_eval r = muscle_step(&p, 0.7, 0.08, 0.0, 1e-3);
    assert_close(r.force_N, muscle_force_static(&p, 0.7, 0.08, NULL), 1e-14, "C = 0");
    r = muscle_step(&p, 0.7, 0.08, 0.0, 0.0); /* dt = 0 also has no velocity term */
    assert_close(r.force_N, muscle_force_static(&p, 0.7, 0.08, NULL), 1e-14, "dt = 0");
    /* A -> 0: F -> q e s (1 - O(q/Kt)), q = A Km. Computing Kt (e - x) would lose all digits
     * here (x = e to 1e-13); the result must keep its relative precision. */
    p = fds();
    double A = 1e-12, e = 0.1, x0 = 0.1 - 1e-4, dt = 1e-3;
    double s = 1.0 + p.C_s_per_m * (e - x0) / dt; /* 1 + 1.4 * 0.1 = 1.14 */
    r = muscle_step(&p, A, e, x0, dt);
    assert_close(r.force_N, A * p.Km_N_per_m * e * s, 1e-9, "tiny A");
    assert_close(r.dF_de_N_per_m, A * p.Km_N_per_m * (1.0 + p.C_s_per_m * (2 * e - x0) / dt), 1e-9, "tiny A stiffness");
    assert_true(isfinite(r.xm_m) && fabs(r.xm_m - e) < 1e-12);
}

/* ---- activation ---- */

static void test_activation_time_constant(void **state)
{
    (void)state;
    double A = 0.0;
    for (int i = 0; i < 33; i++) A = muscle_activation_step(A, 1.0, 0.033, 0.001);
    assert_close(A, 1.0 - exp(-1.0), 1e-12, "63.2% after 33 one-ms steps");
    assert_close(muscle_activation_step(0.0, 1.0, 0.033, 0.033), 0.6321205588, 1e-9, "one step");
    /* deactivation: 1 -> 0 falls to 36.8% */
    assert_close(muscle_activation_step(1.0, 0.0, 0.033, 0.033), exp(-1.0), 1e-12, "decay");
    assert_true(muscle_activation_step(0.4, 0.4, 0.033, 0.01) == 0.4); /* fixed point */
    assert_true(muscle_activation_step(0.2, 0.9, 0.033, 0.0) == 0.2);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_derive_fds_by_hand),
        cmocka_unit_test(test_derive_rejects_bad_parameters),
        cmocka_unit_test(test_fiso_static),
        cmocka_unit_test(test_fiso_after_many_steps),
        cmocka_unit_test(test_flexed_posture_by_hand),
        cmocka_unit_test(test_shortening_by_hand),
        cmocka_unit_test(test_negative_B_branch_residual),
        cmocka_unit_test(test_fds_shortening_residual),
        cmocka_unit_test(test_no_pushing),
        cmocka_unit_test(test_dF_de_finite_difference),
        cmocka_unit_test(test_converges_to_static),
        cmocka_unit_test(test_static_limits_C0_and_tiny_A),
        cmocka_unit_test(test_activation_time_constant),
    };
    return cmocka_run_group_tests_name("muscle_law", tests, NULL, NULL);
}
