/* test_integrator.c: the second-order step (SIM_SECOND_ORDER, src/step/scheme2.c; docs/model.md,
 * "Second-order step") against backward Euler (SIM_JOINT_SPACE) on darling_cole's full-activation
 * FDS flexion from rest, and in a held grasp:
 *   order     the error against a fine reference at h, h/2, h/4 falls by about 4 per halving for
 *             the second-order step and about 2 for backward Euler;
 *   accuracy  at 1 ms the second-order step keeps MCP and PIP within 1 deg of 0.05 ms references
 *             (of either scheme) over the first 100 ms, which backward Euler at 1 ms does not;
 *   stability palmar_dynamic's grasp of the 6 cm, 0.9 kg cylinder (as bench/bench_step.c sets it up)
 *             stays bounded and settles with the second-order step at 1 ms.
 * Every reference is computed here. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "hand_fixture.h"
#include "sim.h"
#include "statics.h"
#include <math.h>
#include <string.h>

#define SAMPLES 100 /* MCP and PIP every 1 ms over the first 100 ms */

/* darling_cole's run: from the rest posture with every muscle off, FDS steps to full input at t = 0.
 * angle_deg[i] = (MCP, PIP) flexion at t = (i + 1) ms. */
static void fds_flexion(enum sim_integrator ig, double dt_s, double angle_deg[SAMPLES][2])
{
    struct environment none = environment_default();
    double q0_rad[DOF_COUNT] = {0}, act[MUS_COUNT] = {0};
    struct static_result sr;
    struct hs_error err = {0};
    assert_int_equal(statics_solve(&M, &none, act, q0_rad, &sr, &err), HS_OK);
    struct sim sim;
    assert_int_equal(sim_init(&sim, &M, &none, sr.q_rad, act, &err), HS_OK);
    sim.integrator = ig;
    sim.s.alpha[MUS_FDS] = 1;
    const long per_sample = lround(1e-3 / dt_s);
    for (long i = 1; i <= SAMPLES * per_sample; i++) {
        assert_int_equal(sim_step(&sim, dt_s, &err), HS_OK);
        if (i % per_sample) continue;
        angle_deg[i / per_sample - 1][0] = sim.s.q_rad[DOF_MCP_FLEX] / HS_DEG;
        angle_deg[i / per_sample - 1][1] = sim.s.q_rad[DOF_PIP_FLEX] / HS_DEG;
    }
    sim_free(&sim);
}

/* max over the samples and both joints of |a - b| (deg) */
static double max_error_deg(const double a[SAMPLES][2], const double b[SAMPLES][2])
{
    double e = 0;
    for (int i = 0; i < SAMPLES; i++)
        for (int j = 0; j < 2; j++) e = fmax(e, fabs(a[i][j] - b[i][j]));
    return e;
}

static double ref_second_order[SAMPLES][2], ref_euler[SAMPLES][2];

static int setup(void **state)
{
    if (setup_model(state)) return -1;
    /* the references: both schemes at 0.05 ms (the second-order one is the finer: its error there is
     * about (0.05)^2 of its error at 1 ms, backward Euler's about 0.05 of its own) */
    fds_flexion(SIM_SECOND_ORDER, 0.05e-3, ref_second_order);
    fds_flexion(SIM_JOINT_SPACE, 0.05e-3, ref_euler);
    return 0;
}

/* The error at h, h/2, h/4 (h = 1 ms) against the second-order reference, and the ratios of
 * successive errors: about 2^order. */
static void ratios(enum sim_integrator ig, double ratio[2], double *error_1ms_deg)
{
    static double run[SAMPLES][2];
    double e[3];
    for (int k = 0; k < 3; k++) {
        fds_flexion(ig, 1e-3 / (1 << k), run);
        e[k] = max_error_deg(run, ref_second_order);
    }
    ratio[0] = e[0] / e[1], ratio[1] = e[1] / e[2];
    *error_1ms_deg = e[0];
    print_message("%s: error %.4f, %.4f, %.4f deg at 1, 0.5, 0.25 ms; ratios %.2f, %.2f\n",
                  ig == SIM_SECOND_ORDER ? "second order" : "backward Euler", e[0], e[1], e[2], ratio[0], ratio[1]);
}

static void test_order_of_convergence(void **state)
{
    (void)state;
    double r[2], e1;
    ratios(SIM_SECOND_ORDER, r, &e1);
    for (int k = 0; k < 2; k++) assert_true(r[k] > 3 && r[k] < 5.5);
    ratios(SIM_JOINT_SPACE, r, &e1);
    for (int k = 0; k < 2; k++) assert_true(r[k] > 1.5 && r[k] < 2.6);
}

static void test_one_degree_at_1ms(void **state)
{
    (void)state;
    static double run[SAMPLES][2];
    fds_flexion(SIM_SECOND_ORDER, 1e-3, run);
    const double e_so = max_error_deg(run, ref_second_order), e_be = max_error_deg(run, ref_euler);
    /* the two references are one solution: they agree far within the criterion */
    assert_true(max_error_deg(ref_second_order, ref_euler) < 0.25);
    assert_true(e_so < 1 && e_be < 1);
    /* and the criterion is one backward Euler at 1 ms fails (darling_cole ran at 0.1 ms for it) */
    fds_flexion(SIM_JOINT_SPACE, 1e-3, run);
    const double e_euler = max_error_deg(run, ref_second_order);
    print_message("at 1 ms: second order %.3f / %.3f deg (against the second-order / backward-Euler reference), "
                  "backward Euler %.3f deg\n",
                  e_so, e_be, e_euler);
    assert_true(e_euler > 1);
}

/* palmar_dynamic case 4: the opened hand resting against a free 6 cm, 0.9 kg cylinder, then FDS
 * at 0.757 closes it into a grasp held by the stiff pads (bench/bench_step.c). 2 s at 1 ms. */
static void test_held_grasp_settles(void **state)
{
    (void)state;
    struct sim sim;
    struct hs_error err = {0};
    held_grasp_start(&sim, SIM_SECOND_ORDER);
    double pad_max_N = 0, grip_min_N = INFINITY, grip_max_N = 0, rate_max_rad_s = 0, speed_max_m_s = 0;
    for (int i = 0; i < 2000; i++) {
        assert_int_equal(sim_step(&sim, 1e-3, &err), HS_OK);
        double grip_N = 0;
        for (int p = 0; p < PAD_COUNT; p++) {
            pad_max_N = fmax(pad_max_N, sim.s.pad_normal_N[p]);
            grip_N += sim.s.pad_normal_N[p];
        }
        if (i < 1500) continue;
        /* the last 0.5 s: held, still */
        grip_min_N = fmin(grip_min_N, grip_N), grip_max_N = fmax(grip_max_N, grip_N);
        for (int d = 0; d < DOF_COUNT; d++) rate_max_rad_s = fmax(rate_max_rad_s, fabs(sim.s.qd_rad_s[d]));
        speed_max_m_s = fmax(speed_max_m_s, hypot(sim.s.obj.vel_m_s[0], sim.s.obj.vel_m_s[1]));
    }
    print_message("grasp: pads at most %.2f N; last 0.5 s: grip %.3f..%.3f N, rates < %.2e rad/s, object < %.2e m/s\n",
                  pad_max_N, grip_min_N, grip_max_N, rate_max_rad_s, speed_max_m_s);
    assert_true(pad_max_N < 100);
    assert_true(grip_min_N > 1);                              /* held */
    assert_true(grip_max_N - grip_min_N < 0.02 * grip_max_N); /* no ringing of the pads */
    assert_true(rate_max_rad_s < 0.1);
    assert_true(speed_max_m_s < 1e-3);
    sim_free(&sim);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_order_of_convergence),
        cmocka_unit_test(test_one_degree_at_1ms),
        cmocka_unit_test(test_held_grasp_settles),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
