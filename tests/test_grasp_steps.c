/* test_grasp_steps.c: a free object's grasp converges in the time step. palmar_dynamic cases 4 and
 * 7 (the 6 cm, 0.9 kg cylinder at full and at 40% activation) run at the default 1 ms and at
 * 0.25 ms; the index's grip and the object's final position must agree within 1% and 0.05 cm.
 * Why this test: the joint-space prediction of the pad forces once left out the table's friction
 * on the object, which ODE applies in the same step; the prediction then saw the object sliding
 * and spinning each step while ODE held it, and at 1 ms the grip came out 7% (case 4) and 23%
 * (case 7) above its step-converged value. The prediction now solves the table's law with the
 * pads' (ratestep.c). The same defect showed against the reference integrator, which hands the pads
 * to ODE as contact rows that ODE solves together with the table's friction rows: on a held free
 * cylinder the default's grip was 12% above the reference's and its PIP 10 deg away; they must now
 * agree (grip within 1%, every index angle within 1 deg). Also: the table's friction limits by
 * hand (env_table_friction). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "hand_fixture.h"
#include "scene_fixture.h"
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

struct last {
    double grip_N, x_m, y_m, t_s;
};

static int record(void *ctx, const struct sim *sim, const char *case_name, int index, char *err, size_t n)
{
    (void)case_name, (void)index, (void)err, (void)n;
    struct last *l = ctx;
    l->grip_N = sim_index_grip_N(&sim->s);
    l->x_m = sim->s.obj.centre_m[0], l->y_m = sim->s.obj.centre_m[1], l->t_s = sim->s.t_s;
    return 0;
}

/* The grip and the object's place at the end of one case of palmar_dynamic at step dt. */
static struct last run_case(const char *case_name, double dt)
{
    struct last l = {0};
    run_case_every_step("scenes/palmar_dynamic.cfg", case_name, dt, record, &l);
    assert_true(l.t_s > 1.9); /* the whole 2 s ran */
    return l;
}

static void check_case(const char *case_name)
{
    struct last a = run_case(case_name, 1e-3), b = run_case(case_name, 2.5e-4);
    print_message("case %s: grip %.4f N at 1 ms, %.4f N at 0.25 ms; object (%.3f, %.3f) and (%.3f, %.3f) cm\n",
                  case_name, a.grip_N, b.grip_N, 100 * a.x_m, 100 * a.y_m, 100 * b.x_m, 100 * b.y_m);
    assert_true(b.grip_N > 1); /* held */
    assert_true(fabs(a.grip_N - b.grip_N) < 0.01 * b.grip_N);
    assert_true(fabs(a.x_m - b.x_m) < 5e-4);
    assert_true(fabs(a.y_m - b.y_m) < 5e-4);
}

static void test_case4_converged_at_1ms(void **state)
{
    (void)state;
    check_case("4");
}

static void test_case7_converged_at_1ms(void **state)
{
    (void)state;
    check_case("7");
}

/* The grip averaged over the last 0.5 of 2 s of the benchmark's held grasp (hand_fixture.h), and the
 * posture at the end. */
static void held_cylinder(enum sim_integrator integ, double *grip_N, double q_rad[DOF_COUNT])
{
    struct sim s;
    struct hs_error err = {0};
    held_grasp_start(&s, integ);
    double sum = 0;
    int n = 0;
    for (int i = 0; i < 2000; i++) {
        assert_int_equal(sim_step(&s, 1e-3, &err), HS_OK);
        if (i >= 1500) sum += sim_index_grip_N(&s.s), n++;
    }
    *grip_N = sum / n;
    memcpy(q_rad, s.s.q_rad, sizeof s.s.q_rad);
    sim_free(&s);
}

static void test_integrators_agree_on_a_free_object(void **state)
{
    (void)state;
    double ga, gb, qa[DOF_COUNT], qb[DOF_COUNT];
    held_cylinder(SIM_JOINT_SPACE, &ga, qa);
    held_cylinder(SIM_ODE_ROWS, &gb, qb);
    print_message("grip %.4f N (default), %.4f N (ODE rows); MCP %.2f / %.2f, PIP %.2f / %.2f deg\n", ga, gb,
                  qa[DOF_MCP_FLEX] / HS_DEG, qb[DOF_MCP_FLEX] / HS_DEG, qa[DOF_PIP_FLEX] / HS_DEG,
                  qb[DOF_PIP_FLEX] / HS_DEG);
    assert_true(gb > 1);
    assert_true(fabs(ga - gb) < 0.01 * gb);
    for (int d = DOF_MCP_FLEX; d < DOF_COUNT; d++) assert_true(fabs(qa[d] - qb[d]) < 1.0 * HS_DEG);
}

/* 0.9 kg, R = 3 cm, mu 0.5, v_th 1 cm/s, g = 9.80665: F_max = 0.5 x 0.9 x 9.80665 = 4.4130 N,
 * c = 441.30 N s/m; T_max = 2/3 x 4.4130 x 0.03 = 0.088259 N m, c_yaw = T_max x 0.03 / 0.01 =
 * 0.26478 N m s/rad. The laws reach their bounds at F_max / c = v_th = 0.01 m/s and T_max / c_yaw =
 * v_th / R = 0.3333 rad/s; with no ramp (v_th = 0) there is no width (a pure bound, no linear part). */
static void test_table_friction_by_hand(void **state)
{
    (void)state;
    struct hand_model m;
    memset(&m, 0, sizeof m);
    m.gravity_m_per_s2[2] = -9.80665;
    struct table_friction t = env_table_friction(&m, 0.5, 0.01, 0.9, 0.03);
    assert_float_equal(t.F_max_N, 4.41299, 1e-5);
    assert_float_equal(t.c_N_s_per_m, 441.299, 1e-3);
    assert_float_equal(t.T_max_Nm, 0.0882599, 1e-7);
    assert_float_equal(t.c_yaw_Nm_s_per_rad, 0.264780, 1e-6);
    assert_float_equal(t.width_m_per_s, 0.01, 1e-12);
    assert_float_equal(t.width_yaw_rad_per_s, 0.01 / 0.03, 1e-12);
    t = env_table_friction(&m, 0.5, 0, 0.9, 0.03); /* no ramp: no damper slope (a pure bound) */
    assert_float_equal(t.c_N_s_per_m, 0, 0);
    assert_float_equal(t.width_m_per_s, 0, 0);
    assert_float_equal(t.width_yaw_rad_per_s, 0, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_table_friction_by_hand),
        cmocka_unit_test(test_integrators_agree_on_a_free_object),
        cmocka_unit_test(test_case4_converged_at_1ms),
        cmocka_unit_test(test_case7_converged_at_1ms),
    };
    return cmocka_run_group_tests_name("grasp_steps", tests, setup_model, NULL);
}
