/* test_digit_contact.c: contact between the thumb and the index (env.h digit_contact; docs/model.md,
 * "Contact between the digits").
 *   kinematics  the contact's penetration rate, from env_contacts (each body's rigid motion) and from the
 *               implicit solve's relative Jacobian, is the time derivative of the depth found by moving
 *               the posture along qd and measuring the depth again (central differences): for two
 *               capsules the derivative of their distance is exactly n . (relative velocity);
 *   reaction    the default step applies the index's reaction itself (+F on the thumb, -F on the index at
 *               one point); the reference step hands the contact to ODE as a contact joint between the
 *               two bodies, which applies equal and opposite forces by construction of the joint. Over
 *               100 ms of a pinch the two agree, and a step that left out the reaction on the index
 *               (or applied it at another point) would not.
 * Postures: found by scanning the joint ranges for a thumb distal pad touching the index 0.5-2 mm deep. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "hand_fixture.h"
#include "implicit.h"
#include "kin.h"
#include <math.h>

static const double KEY_DEG[DOF_COUNT] = {-20, 20, 50, 20, 60, 0, 0, 0}; /* TDP on the index middle phalanx */
static const double TIP_DEG[DOF_COUNT] = {-10, 0, 40, 20, 60, 0, 30, 0}; /* TDP on the index distal pad */

static void to_rad(const double deg[DOF_COUNT], double q[DOF_COUNT])
{
    for (int d = 0; d < DOF_COUNT; d++) q[d] = deg[d] * HS_DEG;
}

static struct environment digits_only(void)
{
    struct environment e = environment_default();
    e.digit_contact = 1; /* no object: ENV_NONE */
    return e;
}

/* The depth of the digit contact between pads (tp, ip) at posture q (-1 when not touching). */
static double digit_depth(const struct environment *e, const double q[DOF_COUNT], int tp, int ip)
{
    struct hand_pose p;
    struct pad_contact pc[ENV_MAX_CONTACTS];
    kin_forward(&M, q, &p);
    int n = env_contacts(&M, e, &p, NULL, NULL, pc);
    for (int k = 0; k < n; k++)
        if (pc[k].pad == tp && pc[k].other_pad == ip) return pc[k].geom.depth_m;
    return -1;
}

static void check_rates(const double deg[DOF_COUNT], int want_index_pad)
{
    const struct environment e = digits_only();
    const double qd[DOF_COUNT] = {0.3, -0.2, 0.5, 0.4, -0.3, 0.2, 0.6, -0.5}; /* rad/s, every DoF moving */
    double q[DOF_COUNT];
    to_rad(deg, q);
    struct hand_pose p;
    struct pad_contact pc[ENV_MAX_CONTACTS];
    kin_forward(&M, q, &p);
    int n = env_contacts(&M, &e, &p, qd, NULL, pc), k = -1;
    for (int i = 0; i < n; i++)
        if (pc[i].pad == PAD_TDP && pc[i].other_pad == want_index_pad) k = i;
    if (k < 0) fail_msg("no TDP-%s contact at this posture", hs_pad_name[want_index_pad]);
    assert_true(pc[k].seg == SEG_THUMB_DP && pc[k].other_seg == env_pad_segment((enum hs_pad)want_index_pad));
    assert_true(pc[k].geom.depth_m > 4e-4 && pc[k].geom.depth_m < 2e-3);
    /* the depth's derivative along qd, by central differences (h = 1 us: truncation ~h^2, rounding ~1e-16/h) */
    const double h = 1e-6;
    double qp[DOF_COUNT], qm[DOF_COUNT];
    for (int d = 0; d < DOF_COUNT; d++) qp[d] = q[d] + h * qd[d], qm[d] = q[d] - h * qd[d];
    double rate_fd = (digit_depth(&e, qp, PAD_TDP, want_index_pad) - digit_depth(&e, qm, PAD_TDP, want_index_pad)) /
                     (2 * h);
    assert_true(fabs(rate_fd) > 1e-3); /* the motion changes the depth: the comparison means something */
    if (!(fabs(pc[k].rate_m_per_s - rate_fd) <= 1e-6 * fabs(rate_fd) + 1e-9))
        fail_msg("env rate %.12g m/s, depth derivative %.12g m/s", pc[k].rate_m_per_s, rate_fd);
    /* the implicit solve's Jacobian row, J_n qd, and its tangential rows against env's tangential velocity */
    struct implicit_contact ic = {0};
    ic.seg = pc[k].seg, ic.other_seg = pc[k].other_seg;
    memcpy(ic.point_m, pc[k].geom.point, sizeof ic.point_m);
    memcpy(ic.normal, pc[k].geom.normal, sizeof ic.normal);
    double G[DOF_COUNT], u[IMPLICIT_NU] = {0}, rate, vt[1][3];
    kin_gravity_moments(&M, &p, G);
    struct implicit_system sys;
    assert_int_equal(implicit_prepare(&M, &p, qd, G, NULL, NULL, 0, 0, 1, &ic, &sys), 0);
    memcpy(u, qd, sizeof qd);
    implicit_contact_rates(&sys, u, &rate, vt);
    if (!(fabs(rate - rate_fd) <= 1e-6 * fabs(rate_fd) + 1e-9))
        fail_msg("implicit rate %.12g m/s, depth derivative %.12g m/s", rate, rate_fd);
    for (int i = 0; i < 3; i++) assert_true(fabs(vt[0][i] - pc[k].v_t_m_per_s[i]) <= 1e-12);
}

static void test_rate_is_depth_derivative(void **state)
{
    (void)state;
    check_rates(KEY_DEG, PAD_IMP);
    check_rates(TIP_DEG, PAD_IDP);
}

/* A pinch from KEY_DEG: thumb FPL and AdPo against the index's FDS and DI1, 100 ms at 0.1 ms. */
static void pinch_run(enum sim_integrator ig, double q_deg[2][DOF_COUNT], double force_N[2])
{
    const struct environment e = digits_only();
    double q[DOF_COUNT], a0[MUS_COUNT] = {0};
    to_rad(KEY_DEG, q);
    struct sim sim;
    struct hs_error err = {0};
    assert_int_equal(sim_init(&sim, &M, &e, q, a0, &err), HS_OK);
    sim.integrator = ig;
    sim.s.alpha[MUS_FPL] = 0.3, sim.s.alpha[MUS_ADPO] = 0.3, sim.s.alpha[MUS_FDS] = 0.2, sim.s.alpha[MUS_DI1P] = 0.2;
    for (int i = 1; i <= 1000; i++) {
        int r = sim_step(&sim, 1e-4, &err);
        if (r) fail_msg("step %d: %s", i, err.msg);
        if (i % 500) continue;
        const double *F = sim.s.digit_force_N;
        force_N[i / 500 - 1] = sqrt(F[0] * F[0] + F[1] * F[1] + F[2] * F[2]);
        for (int d = 0; d < DOF_COUNT; d++) q_deg[i / 500 - 1][d] = sim.s.q_rad[d] / HS_DEG;
    }
    sim_free(&sim);
}

static void test_reaction_matches_ode_contact_joint(void **state)
{
    (void)state;
    double qj[2][DOF_COUNT], qo[2][DOF_COUNT], Fj[2], Fo[2];
    pinch_run(SIM_JOINT_SPACE, qj, Fj);
    pinch_run(SIM_ODE_ROWS, qo, Fo);
    for (int t = 0; t < 2; t++) {
        /* the digits press on each other: the comparison is of a loaded contact */
        if (!(Fj[t] > 0.4 && Fo[t] > 0.4)) fail_msg("t = %d ms: digit forces %g and %g N", 50 * (t + 1), Fj[t], Fo[t]);
        /* the two schemes differ in their rate terms (Newton at the end of the step against secants at its
         * start: docs/model.md), by up to 2 deg and 12% here; without the reaction the index is not pushed
         * back and the thumb meets no resistance (the difference is tens of degrees) */
        for (int d = 0; d < DOF_COUNT; d++)
            if (!(fabs(qj[t][d] - qo[t][d]) <= 3.0))
                fail_msg("t = %d ms, %s: %.2f deg (joint space) against %.2f (ODE contact joint)", 50 * (t + 1),
                         hs_dof_name[d], qj[t][d], qo[t][d]);
        if (!(fabs(Fj[t] - Fo[t]) <= 0.2 * Fo[t]))
            fail_msg("t = %d ms: digit force %.3f N (joint space) against %.3f N (ODE)", 50 * (t + 1), Fj[t], Fo[t]);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rate_is_depth_derivative),
        cmocka_unit_test(test_reaction_matches_ode_contact_joint),
    };
    return cmocka_run_group_tests(tests, setup_model, NULL);
}
