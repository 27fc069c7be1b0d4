/* test_sim_state.c: a run's state as a value. A run saved after N steps and restored (into the same
 * run or a fresh one) continues exactly as the saved run does; a reset run repeats its first steps;
 * runs in threads (one per integrator) give what they give one after the other, bit for bit. Also the pieces
 * the step is built from: the gravity moments against the potential energy they derive from, the
 * pad law's split against the law, the table's friction under the model's gravity, and the
 * environment's defaults. Links -pthread (this test only). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "hand_fixture.h"
#include "kin.h"
#include "pad.h"
#include "sim.h"
#include <math.h>
#include <pthread.h>
#include <string.h>

#define DT 1e-3

/* The index finger flexing into a free 2 cm cylinder: contacts, friction and the object's own body
 * all carry state from step to step. */
static void start(struct sim *sim, enum sim_integrator ig, double fds)
{
    struct environment env = cylinder_in_the_way(ENV_FREE_CYLINDER);
    double q0[DOF_COUNT] = {0};
    struct hs_error err = {0};
    assert_int_equal(sim_init(sim, &M, &env, q0, NULL, &err), HS_OK);
    sim->integrator = ig;
    sim->s.alpha[MUS_FDS] = fds;
}

static int run(struct sim *sim, int n)
{
    struct hs_error err = {0};
    for (int i = 0; i < n; i++)
        if (sim_step(sim, DT, &err) != HS_OK) return -1;
    return 0;
}

static void test_save_and_resume(void **state)
{
    (void)state;
    for (int ig = SIM_JOINT_SPACE; ig <= SIM_SECOND_ORDER; ig++) {
        struct sim a, b;
        struct sim_saved saved;
        start(&a, (enum sim_integrator)ig, 0.3);
        assert_int_equal(run(&a, 60), 0);
        assert_true(sim_index_grip_N(&a.s) > 0 && fabs(a.s.obj.vel_m_s[0]) > 0.1); /* in contact, the object moving */
        sim_get_state(&a, &saved);
        assert_int_equal(run(&a, 120), 0);
        struct hand_state after = a.s;
        /* restored into the same run */
        sim_set_state(&a, &saved);
        assert_int_equal(run(&a, 120), 0);
        assert_memory_equal(&a.s, &after, sizeof after);
        /* and into a fresh one, started elsewhere */
        start(&b, (enum sim_integrator)ig, 0.0);
        sim_set_state(&b, &saved);
        assert_int_equal(run(&b, 120), 0);
        assert_memory_equal(&b.s, &after, sizeof after);
        assert_true(after.t_s > saved.s.t_s);
        sim_free(&a);
        sim_free(&b);
    }
}

static void test_reset_repeats_the_run(void **state)
{
    (void)state;
    struct sim a;
    start(&a, SIM_JOINT_SPACE, 0.3);
    assert_int_equal(run(&a, 120), 0);
    struct hand_state first = a.s;
    double q0[DOF_COUNT] = {0};
    struct hs_error err = {0};
    assert_int_equal(sim_reset(&a, q0, NULL, &err), HS_OK);
    assert_int_equal(a.integrator, SIM_JOINT_SPACE);
    assert_true(a.s.t_s == 0 && a.s.obj.centre_m[0] == 0.14);
    a.s.alpha[MUS_FDS] = 0.3;
    assert_int_equal(run(&a, 120), 0);
    assert_memory_equal(&a.s, &first, sizeof first);
    sim_free(&a);
}

struct job {
    enum sim_integrator ig;
    double fds;
    int rc;
    struct hand_state end;
};

static void *job_run(void *arg)
{
    struct job *j = arg;
    struct sim s;
    struct environment env = cylinder_in_the_way(ENV_FREE_CYLINDER);
    double q0[DOF_COUNT] = {0};
    struct hs_error err = {0};
    j->rc = sim_init(&s, &M, &env, q0, NULL, &err);
    if (j->rc) return NULL;
    s.integrator = j->ig;
    s.s.alpha[MUS_FDS] = j->fds;
    j->rc = run(&s, 200);
    j->end = s.s;
    sim_free(&s);
    return NULL;
}

static void test_two_threads(void **state)
{
    (void)state;
    /* the second-order step keeps its stages on the stack: a third run in a third thread */
    struct job seq[3], par[3];
    memset(seq, 0, sizeof seq);
    seq[0].ig = SIM_JOINT_SPACE, seq[0].fds = 0.3;
    seq[1].ig = SIM_ODE_ROWS, seq[1].fds = 0.4;
    seq[2].ig = SIM_SECOND_ORDER, seq[2].fds = 0.35;
    memcpy(par, seq, sizeof par);
    for (int k = 0; k < 3; k++) job_run(&seq[k]);
    pthread_t th[3];
    for (int k = 0; k < 3; k++) assert_int_equal(pthread_create(&th[k], NULL, job_run, &par[k]), 0);
    for (int k = 0; k < 3; k++) assert_int_equal(pthread_join(th[k], NULL), 0);
    for (int k = 0; k < 3; k++) {
        assert_int_equal(seq[k].rc, 0);
        assert_int_equal(par[k].rc, 0);
        assert_true(fabs(seq[k].end.obj.centre_m[0] - 0.14) > 0.01); /* the finger has pushed the object */
        assert_memory_equal(&par[k].end, &seq[k].end, sizeof seq[k].end);
    }
    /* the two runs differ, so the comparison sees which result went where */
    assert_true(memcmp(&seq[0].end, &seq[1].end, sizeof seq[0].end) != 0);
    assert_true(memcmp(&seq[0].end, &seq[2].end, sizeof seq[0].end) != 0);
}

/* Q_d = -dV/dq_d with V = -sum_s m_s g . com_s(q), by central differences at a flexed posture. */
static double potential(const double q[DOF_COUNT])
{
    struct hand_pose p;
    kin_forward(&M, q, &p);
    double V = 0;
    for (int s = 0; s < SEG_COUNT; s++) {
        double com[3];
        kin_com(&M, &p, (enum hs_segment)s, com);
        for (int i = 0; i < 3; i++) V -= M.seg[s].mass_kg * M.gravity_m_per_s2[i] * com[i];
    }
    return V;
}

static void test_gravity_moments_from_potential(void **state)
{
    (void)state;
    double q[DOF_COUNT] = {0.3, -0.1, 0.4, 0.5, 0.6, 0.05, 0.7, 0.4}, Q[DOF_COUNT], Qs[DOF_COUNT];
    struct hand_pose p;
    kin_forward(&M, q, &p);
    kin_gravity_moments(&M, &p, Q);
    sim_gravity_moments(&M, q, Qs);
    const double h = 1e-6;
    double biggest = 0;
    for (int d = 0; d < DOF_COUNT; d++) {
        double qp[DOF_COUNT], qm[DOF_COUNT];
        memcpy(qp, q, sizeof qp);
        memcpy(qm, q, sizeof qm);
        qp[d] += h, qm[d] -= h;
        double fd = -(potential(qp) - potential(qm)) / (2 * h);
        assert_float_equal(Q[d], fd, 1e-9);
        assert_true(Q[d] == Qs[d]);
        biggest = fmax(biggest, fabs(Q[d]));
    }
    /* a hand of ~50 g segments a few cm long: moments of a few mN m, not zero */
    assert_true(biggest > 1e-3 && biggest < 0.1);
}

/* pads.tsv's index distal pad, or any: f1 = (a_l e^(b_l d) + a_u e^(b_u d))/2 by hand; the law at
 * any rate rebuilt from the split is the law, bit for bit. */
static void test_pad_split(void **state)
{
    (void)state;
    const struct pad_params *pp = &M.pad[PAD_IDP];
    const double d = 0.002;
    struct pad_split sp = pad_split(pp, d);
    double fl = pp->a_l_N * exp(pp->b_l_per_m * d), fu = pp->a_u_N * exp(pp->b_u_per_m * d);
    assert_float_equal(sp.f1_N, 0.5 * (fl + fu), 1e-12);
    assert_float_equal(sp.f2_N, 0.5 * (fl - fu), 1e-12);
    assert_float_equal(sp.df1_dd_N_per_m, 0.5 * (pp->b_l_per_m * fl + pp->b_u_per_m * fu), 1e-9);
    assert_true(sp.f2_N >= 0);
    const double rates[] = {0, 1e-4, -1e-4, 0.01, -0.05, 0.2};
    for (unsigned i = 0; i < sizeof rates / sizeof *rates; i++) {
        struct pad_eval a = pad_force(pp, d, rates[i]), b = pad_force_split(pp, &sp, rates[i]);
        assert_true(a.force_N == b.force_N && a.dF_dd_N_per_m == b.dF_dd_N_per_m &&
                    a.dF_drate_N_s_per_m == b.dF_drate_N_s_per_m);
    }
    /* with the core slope given, as the step evaluates it: the same, in g's linear core and beyond it */
    const double v_lin = pp->rate.v_lin, at[] = {0, 0.5 * v_lin, -0.3 * v_lin, v_lin, 2 * v_lin, -0.05};
    for (unsigned i = 0; i < sizeof at / sizeof *at; i++) {
        struct pad_eval b = pad_force_split(pp, &sp, at[i]);
        struct pad_eval c = pad_force_split_core(pp, &sp, at[i], visco_core_slope(&pp->rate));
        assert_memory_equal(&c, &b, sizeof c);
    }
    assert_true(pad_force(pp, d, 0).force_N == sp.f1_N);                                     /* g(0) = 0 */
    assert_float_equal(pad_force(pp, d, pp->rate.v_unit).force_N, sp.f1_N + sp.f2_N, 1e-12); /* g(v_unit) = 1 */
    struct pad_split none = pad_split(pp, -0.001);
    assert_true(none.f1_N == 0 && none.f2_N == 0 && pad_force_split(pp, &none, 0.1).force_N == 0);
    assert_true(isnan(pad_split(pp, NAN).f1_N));
}

/* The table's friction on a free cylinder sliding alone (no pad enabled) faster than the friction
 * ramp: Coulomb's deceleration mu_table g, with g the model's. With the model's gravity set to
 * 4 m/s^2 it is 0.5 x 4 = 2 m/s^2, not 0.5 x 9.81. The velocity is given through a saved state. */
static void test_table_friction_uses_model_gravity(void **state)
{
    (void)state;
    static struct hand_model low;
    low = M;
    low.gravity_m_per_s2[2] = -4.0;
    struct environment env = cylinder_in_the_way(ENV_FREE_CYLINDER);
    for (int p = 0; p < PAD_COUNT; p++) env.pad_enabled[p] = 0;
    double q0[DOF_COUNT] = {0};
    struct hs_error err = {0};
    struct sim a;
    assert_int_equal(sim_init(&a, &low, &env, q0, NULL, &err), HS_OK);
    struct sim_saved sv;
    sim_get_state(&a, &sv);
    const double v0 = 0.3, T = 0.05; /* stays far above the 0.1 mm/s ramp: 0.3 - 2 x 0.05 = 0.2 m/s */
    sv.s.obj.vel_m_s[0] = v0;
    sv.bodies[13 * SEG_COUNT + 7] = v0; /* the object's linear velocity, x */
    sim_set_state(&a, &sv);
    assert_int_equal(run(&a, (int)lround(T / DT)), 0);
    double decel = (v0 - a.s.obj.vel_m_s[0]) / T;
    assert_float_equal(decel, low.friction.mu_table * 4.0, 0.01 * low.friction.mu_table * 4.0);
    assert_float_equal(a.s.obj.vel_m_s[1], 0, 1e-9);
    sim_free(&a);
}

static void test_environment_default(void **state)
{
    (void)state;
    struct environment e = environment_default();
    assert_int_equal(e.kind, ENV_NONE);
    for (int p = 0; p < PAD_COUNT; p++) assert_int_equal(e.pad_enabled[p], 1);
    assert_int_equal(e.lateral_pad, 0);
    assert_true(e.plane_normal[0] == 0 && e.plane_normal[1] == 0 && e.plane_normal[2] == 1);
    /* no object: no contacts, whatever the posture */
    struct hand_sources src;
    double q[DOF_COUNT] = {0};
    struct object_state obj = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    sim_sources_evaluate(&M, &e, q, NULL, &obj, &src);
    assert_int_equal(src.ncontacts, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_save_and_resume),     cmocka_unit_test(test_reset_repeats_the_run),
        cmocka_unit_test(test_two_threads),         cmocka_unit_test(test_gravity_moments_from_potential),
        cmocka_unit_test(test_pad_split),           cmocka_unit_test(test_table_friction_uses_model_gravity),
        cmocka_unit_test(test_environment_default),
    };
    return cmocka_run_group_tests(tests, setup_model, NULL);
}
