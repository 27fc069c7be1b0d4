/* test_sim.c: the model's physics assembled: F_iso at 0 deg through the model's paths,
 * a unit's force at a flexed posture by hand, the surgeries as model transformations, a fused
 * joint under full flexor load, static = dynamic settle, time-step convergence, and a free
 * cylinder pushed the right way. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "hand_fixture.h"
#include "kin.h"
#include "model.h"
#include "path.h"
#include "sim.h"
#include "statics.h"
#include <math.h>
#include <string.h>


static void test_fiso_all_muscles(void **state)
{
    (void)state;
    double q[DOF_COUNT] = {0};
    struct hand_pose p;
    struct path_eval pe;
    kin_forward(&M, q, &p);
    path_evaluate(&M, &p, q, &pe);
    static const double fiso[MUS_COUNT] = {57.9, 60.9, 13.7, 13.8, 19.2, 19.5, 81.9, 27.7,
                                           22.7, 19.9, 65.5, 17.3, 45.2, 17.1, 40.2}; /* Table 2 */
    for (int u = 0; u < MUS_COUNT; u++) {
        double F = muscle_force_static(&M.muscle[u], 1.0, pe.e_m[u], NULL);
        assert_float_equal(F, fiso[u], 0.005 * fiso[u]);
    }
}

/* FDS at MCP 30 deg, everything else 0: F = K (e0 - r_MCP theta), K = Km Kt / (Km + Kt),
 * Km = F0 b T_F = 72 N x 105.4 /(m s) x 0.08 s, Kt = 72 / (0.033 x 0.338 m), e0 = Fiso/K. */
static void test_unit_force_flexed(void **state)
{
    (void)state;
    double Km = 72 * 105.4 * 0.08, Kt = 72 / (0.033 * 0.338), K = Km * Kt / (Km + Kt);
    double e = 60.9 / K - 0.0119 * 30 * HS_DEG;
    double q[DOF_COUNT] = {0};
    q[DOF_MCP_FLEX] = 30 * HS_DEG;
    struct hand_pose p;
    struct path_eval pe;
    kin_forward(&M, q, &p);
    path_evaluate(&M, &p, q, &pe);
    assert_float_equal(pe.e_m[MUS_FDS], e, 1e-9);
    assert_float_equal(muscle_force_static(&M.muscle[MUS_FDS], 1.0, pe.e_m[MUS_FDS], NULL), K * e, 1e-9);
    assert_float_equal(K * e, 57.44, 0.01); /* by hand */
}

static void load_with(struct hand_model *m, const struct surgery *s)
{
    struct model_spec sp;
    model_spec_default(&sp);
    if (s) {
        sp.nsurgeries = 1;
        sp.surgery[0] = *s;
    }
    struct hs_error err = {0};
    assert_int_equal(model_load(m, &sp, &err), HS_OK);
}

static void test_zancolli_only_fds_pip(void **state)
{
    (void)state;
    static struct hand_model z;
    struct surgery s = {.kind = SURGERY_ZANCOLLI_LASSO};
    load_with(&z, &s);
    for (int u = 0; u < MUS_COUNT; u++)
        for (int d = 0; d < DOF_COUNT; d++) {
            double want = (u == MUS_FDS && d == DOF_PIP_FLEX) ? 0 : M.moment_arm_m[u][d];
            assert_float_equal(z.moment_arm_m[u][d], want, 0);
        }
    assert_true(M.moment_arm_m[MUS_FDS][DOF_PIP_FLEX] > 0);
}

static void test_intrinsicplasty_and_transfer(void **state)
{
    (void)state;
    static struct hand_model z;
    struct surgery s = {.kind = SURGERY_INTRINSICPLASTY};
    load_with(&z, &s);
    assert_float_equal(z.moment_arm_m[MUS_FDS][DOF_PIP_FLEX], M.moment_arm_m[MUS_EI][DOF_PIP_FLEX], 0);
    assert_float_equal(z.moment_arm_m[MUS_FDS][DOF_DIP_FLEX], M.moment_arm_m[MUS_EI][DOF_DIP_FLEX], 0);
    assert_float_equal(z.moment_arm_m[MUS_FDS][DOF_MCP_FLEX], M.moment_arm_m[MUS_FDS][DOF_MCP_FLEX], 0);
    struct surgery t = {.kind = SURGERY_TRANSFER, .muscle = MUS_EPL};
    t.set[DOF_IP_FLEX] = 1;
    t.arm_m[DOF_IP_FLEX] = 0.004;
    load_with(&z, &t);
    assert_float_equal(z.moment_arm_m[MUS_EPL][DOF_IP_FLEX], 0.004, 0);
    assert_float_equal(z.moment_arm_m[MUS_EPL][DOF_MP_FLEX], M.moment_arm_m[MUS_EPL][DOF_MP_FLEX], 0);
}

/* A fused PIP (30 deg) holds its angle while FDS and FDP pull at full activation. */
static void test_fused_joint_holds(void **state)
{
    (void)state;
    static struct hand_model f;
    struct surgery s = {.kind = SURGERY_FUSION, .dof = DOF_PIP_FLEX, .angle_rad = 30 * HS_DEG};
    load_with(&f, &s);
    struct environment env;
    memset(&env, 0, sizeof env);
    double q0[DOF_COUNT] = {0}, alpha[MUS_COUNT] = {0};
    alpha[MUS_FDS] = alpha[MUS_FDP] = 1;
    struct sim sim;
    struct hs_error err = {0};
    assert_int_equal(sim_init(&sim, &f, &env, q0, NULL, &err), HS_OK);
    memcpy(sim.s.alpha, alpha, sizeof alpha);
    for (int i = 0; i < 500; i++) assert_int_equal(sim_step(&sim, 1e-3, &err), HS_OK);
    assert_float_equal(sim.s.q_rad[DOF_PIP_FLEX], 30 * HS_DEG, 0.5 * HS_DEG);
    assert_true(sim.s.q_rad[DOF_DIP_FLEX] > 20 * HS_DEG); /* the FDP still flexes the DIP */
    sim_free(&sim);
}

/* Settle a dynamic run from the straight posture for T seconds at constant activations. */
static enum sim_integrator integrator = SIM_JOINT_SPACE;
static void settle(const struct hand_model *m, const struct environment *env, const double act[MUS_COUNT], double dt,
                   double T, struct hand_state *out)
{
    double q0[DOF_COUNT] = {0};
    struct sim sim;
    struct hs_error err = {0};
    assert_int_equal(sim_init(&sim, m, env, q0, NULL, &err), HS_OK);
    sim.integrator = integrator;
    memcpy(sim.s.alpha, act, sizeof sim.s.alpha);
    int n = (int)lround(T / dt);
    for (int i = 0; i < n; i++) assert_int_equal(sim_step(&sim, dt, &err), HS_OK);
    *out = sim.s;
    sim_free(&sim);
}

static void test_static_equals_dynamic(void **state)
{
    (void)state;
    struct environment env;
    memset(&env, 0, sizeof env);
    double pats[3][MUS_COUNT] = {{0}};
    pats[0][MUS_FDS] = 0.3;
    pats[1][MUS_EI] = 0.5, pats[1][MUS_PI1] = 0.3, pats[1][MUS_APL] = 0.4;
    pats[2][MUS_FDP] = 0.2, pats[2][MUS_EDC] = 0.3, pats[2][MUS_FPL] = 0.3, pats[2][MUS_ADPO] = 0.3;
    for (int k = 0; k < 3; k++) {
        double q0[DOF_COUNT] = {0};
        struct static_result sr;
        struct hs_error err = {0};
        assert_int_equal(statics_solve(&M, &env, pats[k], q0, &sr, &err), HS_OK);
        assert_true(sr.converged);
        struct hand_state s;
        settle(&M, &env, pats[k], 1e-3, 12.0, &s);
        for (int d = 0; d < DOF_COUNT; d++) {
            if (fabs(s.q_rad[d] - sr.q_rad[d]) > 0.5 * HS_DEG)
                print_error("pattern %d %s: dynamic %.3f static %.3f deg\n", k, hs_dof_name[d], s.q_rad[d] / HS_DEG,
                            sr.q_rad[d] / HS_DEG);
            assert_float_equal(s.q_rad[d], sr.q_rad[d], 0.5 * HS_DEG);
        }
    }
}

/* Halving the step: settled posture within 0.2 deg, contact force within 1%. The contact is
 * frictionless here because a frictional settle is path-dependent (any tangential force within
 * mu F_n holds); the frictional case is the subject of test_free_cylinder_pushed. */
static void test_time_step_convergence(void **state)
{
    (void)state;
    static struct hand_model m;
    m = M;
    m.friction.mu_pad = 1e-6;
    struct environment env = cylinder_in_the_way(ENV_FIXED_CYLINDER);
    double act[MUS_COUNT] = {0};
    act[MUS_FDS] = 0.3;
    struct hand_state a, b;
    settle(&m, &env, act, 1e-3, 3.0, &a);
    settle(&m, &env, act, 5e-4, 3.0, &b);
    for (int d = DOF_MCP_FLEX; d < DOF_COUNT; d++) assert_float_equal(a.q_rad[d], b.q_rad[d], 0.2 * HS_DEG);
    double ga = sim_index_grip_N(&a), gb = sim_index_grip_N(&b);
    assert_true(ga > 1.0);
    assert_float_equal(ga, gb, 0.01 * gb);
    /* and the static solution agrees with the frictionless settle */
    struct static_result sr;
    struct hs_error err = {0};
    double q0[DOF_COUNT] = {0};
    assert_int_equal(statics_solve(&m, &env, act, q0, &sr, &err), HS_OK);
    for (int d = DOF_MCP_FLEX; d < DOF_COUNT; d++) assert_float_equal(a.q_rad[d], sr.q_rad[d], 0.5 * HS_DEG);
}

/* The two integrators (joint-space implicit, the default, and the same laws as ODE constraint
 * rows) are independent implementations of the same scheme: a fast flexion's transient and a
 * contact settle agree between them. */
static void test_integrators_agree(void **state)
{
    (void)state;
    struct environment none;
    memset(&none, 0, sizeof none);
    double act[MUS_COUNT] = {0};
    act[MUS_FDS] = 1;
    struct hand_state a, b;
    /* a fast transient is a first-order scheme's hardest case: compare where both have converged */
    integrator = SIM_JOINT_SPACE;
    settle(&M, &none, act, 1e-4, 0.05, &a);
    integrator = SIM_ODE_ROWS;
    settle(&M, &none, act, 1e-4, 0.05, &b);
    for (int d = DOF_MCP_FLEX; d < DOF_COUNT; d++) assert_float_equal(a.q_rad[d], b.q_rad[d], 1.0 * HS_DEG);
    static struct hand_model m;
    m = M;
    m.friction.mu_pad = 1e-6;
    struct environment env = cylinder_in_the_way(ENV_FIXED_CYLINDER);
    act[MUS_FDS] = 0.3;
    integrator = SIM_JOINT_SPACE;
    settle(&m, &env, act, 1e-3, 3.0, &a);
    integrator = SIM_ODE_ROWS;
    settle(&m, &env, act, 1e-3, 3.0, &b);
    integrator = SIM_JOINT_SPACE;
    for (int d = DOF_MCP_FLEX; d < DOF_COUNT; d++) assert_float_equal(a.q_rad[d], b.q_rad[d], 0.3 * HS_DEG);
    assert_float_equal(sim_index_grip_N(&a), sim_index_grip_N(&b), 0.02 * sim_index_grip_N(&b));
}

/* A light free cylinder on the table in the path of the flexing finger: it moves along the
 * force the finger applies to it (the first 20 ms after contact), and friction with the table
 * brings it to rest afterwards. */
static void test_free_cylinder_pushed(void **state)
{
    (void)state;
    struct environment env = cylinder_in_the_way(ENV_FREE_CYLINDER);
    double q0[DOF_COUNT] = {0};
    struct sim sim;
    struct hs_error err = {0};
    assert_int_equal(sim_init(&sim, &M, &env, q0, NULL, &err), HS_OK);
    sim.s.alpha[MUS_FDS] = 0.3;
    double start[3], push[3] = {0, 0, 0};
    int touched = -1;
    for (int i = 0; i < 400; i++) {
        assert_int_equal(sim_step(&sim, 1e-3, &err), HS_OK);
        double F[3] = {0, 0, 0};
        for (int p = PAD_IPP; p <= PAD_IDP; p++)
            for (int k = 0; k < 3; k++) F[k] -= sim.s.pad_force_N[p][k]; /* force on the object */
        if (touched < 0 && sim_index_grip_N(&sim.s) > 0) {
            touched = i;
            memcpy(start, sim.s.obj.centre_m, sizeof start);
        }
        if (touched >= 0 && i < touched + 20)
            for (int k = 0; k < 3; k++) push[k] += F[k];
        if (touched >= 0 && i == touched + 20) {
            double dx[3] = {sim.s.obj.centre_m[0] - start[0], sim.s.obj.centre_m[1] - start[1], 0};
            double dot = dx[0] * push[0] + dx[1] * push[1];
            double cosang = dot / (sqrt(dx[0] * dx[0] + dx[1] * dx[1]) * sqrt(push[0] * push[0] + push[1] * push[1]));
            assert_true(cosang > 0.9);
            assert_float_equal(sim.s.obj.centre_m[2], env.centre_m[2], 1e-6); /* stays on the table */
        }
    }
    assert_true(touched >= 0);
    /* long after the push, the table's friction has stopped it */
    for (int i = 0; i < 1000; i++) assert_int_equal(sim_step(&sim, 1e-3, &err), HS_OK);
    assert_true(hypot(sim.s.obj.vel_m_s[0], sim.s.obj.vel_m_s[1]) < 1e-3);
    sim_free(&sim);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fiso_all_muscles),      cmocka_unit_test(test_unit_force_flexed),
        cmocka_unit_test(test_zancolli_only_fds_pip), cmocka_unit_test(test_intrinsicplasty_and_transfer),
        cmocka_unit_test(test_fused_joint_holds),     cmocka_unit_test(test_static_equals_dynamic),
        cmocka_unit_test(test_time_step_convergence), cmocka_unit_test(test_free_cylinder_pushed),
        cmocka_unit_test(test_integrators_agree),
    };
    return cmocka_run_group_tests_name("sim", tests, setup_model, NULL);
}
