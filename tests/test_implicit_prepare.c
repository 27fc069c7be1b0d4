/* test_implicit_prepare.c: what implicit_prepare builds (implicit.h), against references that do not share its
 * algebra:
 *   mass_matrix   H = sum over segments of m Jv^T Jv + Jw^T (R diag(Ia, It, It) R^T) Jw, with Jv and Jw from
 *                 central differences of kin_forward (the centre of mass and the rotation matrix) and the inertia
 *                 as the full matrix product, on random postures;
 *   kinetic       u^T H u / 2 against ODE's own kinetic energy of the bodies placed at (q, qd) (dynamics.h:
 *                 its masses are ODE's dMassSetCylinderTotal, not the model's formulas);
 *   jacobians     each contact row against the finite-difference velocity of its point, relative to the object;
 *   env rates     the held grasp's contacts' rates from env_contacts against the same and against the rows. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "dynamics.h"
#include "hand_fixture.h"
#include "implicit.h"
#include "kin.h"
#include <math.h>

#define FD_STEP_RAD 1e-6

/* a reproducible posture in the joints' ranges, and joint rates up to 2 rad/s (a linear congruential draw) */
static double draw(uint64_t *x)
{
    *x = *x * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(*x >> 11) / 9007199254740992.0;
}

static void random_state(uint64_t *seed, double q[DOF_COUNT], double qd[DOF_COUNT])
{
    for (int d = 0; d < DOF_COUNT; d++) {
        q[d] = M.stop_min_rad[d] + draw(seed) * (M.stop_max_rad[d] - M.stop_min_rad[d]);
        qd[d] = 4 * draw(seed) - 2;
    }
}

static void prepare_at(const double q[DOF_COUNT], const double qd[DOF_COUNT], int nc, const struct implicit_contact *c,
                       const struct object_state *obj, struct implicit_system *sys)
{
    struct hand_pose p;
    double G[DOF_COUNT];
    kin_forward(&M, q, &p);
    kin_gravity_moments(&M, &p, G);
    assert_int_equal(implicit_prepare(&M, &p, qd, G, obj, NULL, 0.9, 0.03, nc, c, sys), 0);
}

/* H from finite differences: column d of segment s's Jv is d com / d q_d, of Jw the axial vector of
 * (dR/dq_d) R^T (central differences, error of order FD_STEP_RAD^2) */
static void mass_matrix_fd(const double q[DOF_COUNT], double H[DOF_COUNT][DOF_COUNT])
{
    double Jv[SEG_COUNT][DOF_COUNT][3], Jw[SEG_COUNT][DOF_COUNT][3];
    struct hand_pose p0, pp, pm;
    kin_forward(&M, q, &p0);
    for (int d = 0; d < DOF_COUNT; d++) {
        double qp[DOF_COUNT], qm[DOF_COUNT];
        memcpy(qp, q, sizeof qp), memcpy(qm, q, sizeof qm);
        qp[d] += FD_STEP_RAD, qm[d] -= FD_STEP_RAD;
        kin_forward(&M, qp, &pp), kin_forward(&M, qm, &pm);
        for (int s = 0; s < SEG_COUNT; s++) {
            double cp[3], cm[3], dR[9], W[9];
            kin_com(&M, &pp, (enum hs_segment)s, cp), kin_com(&M, &pm, (enum hs_segment)s, cm);
            for (int i = 0; i < 3; i++) Jv[s][d][i] = (cp[i] - cm[i]) / (2 * FD_STEP_RAD);
            for (int i = 0; i < 9; i++) dR[i] = (pp.seg[s].R[i] - pm.seg[s].R[i]) / (2 * FD_STEP_RAD);
            const double *R = p0.seg[s].R;
            for (int i = 0; i < 3; i++) /* W = dR R^T = [w]x */
                for (int j = 0; j < 3; j++)
                    W[3 * i + j] = dR[3 * i] * R[3 * j] + dR[3 * i + 1] * R[3 * j + 1] + dR[3 * i + 2] * R[3 * j + 2];
            Jw[s][d][0] = W[7], Jw[s][d][1] = W[2], Jw[s][d][2] = W[3];
        }
    }
    memset(H, 0, sizeof(double) * DOF_COUNT * DOF_COUNT);
    for (int s = 0; s < SEG_COUNT; s++) {
        const double *R = p0.seg[s].R;
        const double Ib[3] = {M.seg[s].inertia_axial_kg_m2, M.seg[s].inertia_trans_kg_m2, M.seg[s].inertia_trans_kg_m2};
        double I[3][3];
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                I[i][j] = 0;
                for (int k = 0; k < 3; k++) I[i][j] += R[3 * i + k] * Ib[k] * R[3 * j + k];
            }
        for (int x = 0; x < DOF_COUNT; x++)
            for (int y = 0; y < DOF_COUNT; y++) {
                double v = 0;
                for (int i = 0; i < 3; i++) {
                    v += M.seg[s].mass_kg * Jv[s][x][i] * Jv[s][y][i];
                    for (int j = 0; j < 3; j++) v += Jw[s][x][i] * I[i][j] * Jw[s][y][j];
                }
                H[x][y] += v;
            }
    }
}

static void test_mass_matrix(void **state)
{
    (void)state;
    uint64_t seed = 30;
    for (int trial = 0; trial < 20; trial++) {
        double q[DOF_COUNT], qd[DOF_COUNT], H[DOF_COUNT][DOF_COUNT], scale = 0;
        random_state(&seed, q, qd);
        struct implicit_system sys;
        prepare_at(q, qd, 0, NULL, NULL, &sys);
        mass_matrix_fd(q, H);
        for (int d = 0; d < DOF_COUNT; d++) scale = fmax(scale, H[d][d]);
        for (int x = 0; x < DOF_COUNT; x++)
            for (int y = 0; y < DOF_COUNT; y++) {
                /* finite differences of angles of order 1: 1e-12 rad^2 of truncation, 1e-10 of round-off */
                if (fabs(sys.H[x][y] - H[x][y]) > 1e-8 * scale)
                    fail_msg("trial %d H[%d][%d] = %.12g, finite differences %.12g", trial, x, y, sys.H[x][y], H[x][y]);
                assert_true(sys.H[x][y] == sys.H[y][x]); /* symmetric to the bit: the solve reads one triangle */
            }
        /* the thumb and the index do not couple */
        for (int x = 0; x < DOFS_PER_DIGIT; x++)
            for (int y = DOFS_PER_DIGIT; y < DOF_COUNT; y++) assert_true(sys.H[x][y] == 0 && H[x][y] == 0);
    }
}

static void test_kinetic_energy_is_odes(void **state)
{
    (void)state;
    struct hs_error err = {0};
    struct dyn *d = dyn_create(&M, NULL, &err);
    assert_non_null(d);
    uint64_t seed = 7;
    const double still[DOF_COUNT] = {0};
    for (int trial = 0; trial < 20; trial++) {
        double q[DOF_COUNT], qd[DOF_COUNT];
        random_state(&seed, q, qd);
        struct implicit_system sys;
        prepare_at(q, qd, 0, NULL, NULL, &sys);
        double T = 0;
        for (int x = 0; x < DOF_COUNT; x++)
            for (int y = 0; y < DOF_COUNT; y++) T += 0.5 * qd[x] * sys.H[x][y] * qd[y];
        /* ODE's energy is kinetic less the work of gravity: the posture at rest leaves the second */
        dyn_set_posture(d, q, qd);
        const double E = dyn_energy(d);
        dyn_set_posture(d, q, still);
        const double T_ode = E - dyn_energy(d);
        if (!(fabs(T - T_ode) <= 1e-9 * T_ode))
            fail_msg("trial %d: u^T H u / 2 = %.15g J, ODE's kinetic energy %.15g J", trial, T, T_ode);
    }
    dyn_destroy(d);
}

/* each contact row: J_n u = -n . v_rel and J_t u the tangential v_rel, v_rel the point's velocity on its
 * segment (finite differences of kin_point along qd) less the object's material point's (v + w x r) */
static void test_contact_jacobians(void **state)
{
    (void)state;
    uint64_t seed = 11;
    for (int trial = 0; trial < 10; trial++) {
        double q[DOF_COUNT], qd[DOF_COUNT];
        random_state(&seed, q, qd);
        struct hand_pose p;
        kin_forward(&M, q, &p);
        struct implicit_contact c[2];
        memset(c, 0, sizeof c);
        const int seg[2] = {SEG_THUMB_DP, SEG_INDEX_MP};
        double local[2][3];
        for (int k = 0; k < 2; k++) {
            local[k][0] = 0.6 * M.seg[seg[k]].length_m, local[k][1] = 0.004, local[k][2] = -0.002;
            kin_point(&p, seg[k], local[k], c[k].point_m);
            c[k].seg = seg[k], c[k].other_seg = -1;
            const double a = 2 * HS_PI * draw(&seed), b = HS_PI * (draw(&seed) - 0.5);
            c[k].normal[0] = cos(a) * cos(b), c[k].normal[1] = sin(a) * cos(b), c[k].normal[2] = sin(b);
        }
        struct object_state obj = {0};
        obj.centre_m[0] = 0.1, obj.centre_m[1] = 0.05, obj.centre_m[2] = 0.02;
        obj.vel_m_s[0] = 0.03, obj.vel_m_s[1] = -0.01, obj.omega_rad_s[2] = 0.7;
        struct implicit_system sys;
        prepare_at(q, qd, 2, c, &obj, &sys);
        double rate[2], vt[2][3];
        implicit_contact_rates(&sys, sys.u, rate, vt);
        for (int k = 0; k < 2; k++) {
            double qp[DOF_COUNT], qm[DOF_COUNT], xp[3], xm[3], v[3];
            struct hand_pose pp, pm;
            for (int d = 0; d < DOF_COUNT; d++) qp[d] = q[d] + FD_STEP_RAD * qd[d], qm[d] = q[d] - FD_STEP_RAD * qd[d];
            kin_forward(&M, qp, &pp), kin_forward(&M, qm, &pm);
            kin_point(&pp, seg[k], local[k], xp), kin_point(&pm, seg[k], local[k], xm);
            const double r[3] = {c[k].point_m[0] - obj.centre_m[0], c[k].point_m[1] - obj.centre_m[1], 0};
            const double vo[3] = {obj.vel_m_s[0] - obj.omega_rad_s[2] * r[1],
                                  obj.vel_m_s[1] + obj.omega_rad_s[2] * r[0], 0};
            for (int i = 0; i < 3; i++) v[i] = (xp[i] - xm[i]) / (2 * FD_STEP_RAD) - vo[i];
            const double *n = c[k].normal, vn = v[0] * n[0] + v[1] * n[1] + v[2] * n[2];
            /* 1e-9 m/s: the differences' truncation and round-off are 1e-11 of speeds of 0.1 m/s */
            if (!(fabs(rate[k] + vn) <= 1e-9))
                fail_msg("trial %d contact %d rate %.12g, -n . v %.12g", trial, k, rate[k], -vn);
            for (int i = 0; i < 3; i++)
                if (!(fabs(vt[k][i] - (v[i] - vn * n[i])) <= 1e-9))
                    fail_msg("trial %d contact %d v_t[%d] %.12g, differences %.12g", trial, k, i, vt[k][i],
                             v[i] - vn * n[i]);
        }
    }
}

/* The held grasp's pad contacts (bench_step's, after 100 steps): the penetration rate and tangential velocity
 * env_contacts gives each (from kin_point_velocity at the contact point, env.c) are the velocity of the segment's
 * material point there, by central differences of kin_forward along the joint rates, less the object's point's
 * (v + w x r), and what the implicit system's rows give at the same velocities. */
static void test_env_contact_rates(void **state)
{
    (void)state;
    struct sim sim;
    held_grasp_start(&sim, SIM_JOINT_SPACE);
    struct hs_error err = {0};
    for (int i = 0; i < 100; i++) assert_int_equal(sim_step(&sim, 1e-3, &err), HS_OK);
    const double *q = sim.s.q_rad, *qd = sim.s.qd_rad_s;
    const struct object_state *obj = &sim.s.obj;
    static struct hand_sources src;
    sim_sources_evaluate(&M, &sim.env, q, qd, obj, &src);
    assert_true(src.ncontacts >= 3);
    struct implicit_contact c[ENV_MAX_CONTACTS];
    memset(c, 0, sizeof c);
    for (int k = 0; k < src.ncontacts; k++) {
        c[k].seg = src.contact[k].seg, c[k].other_seg = src.contact[k].other_seg;
        memcpy(c[k].point_m, src.contact[k].geom.point, sizeof c[k].point_m);
        memcpy(c[k].normal, src.contact[k].geom.normal, sizeof c[k].normal);
    }
    struct implicit_system sys;
    assert_int_equal(implicit_prepare(&M, &src.pose, qd, src.gravity_Nm, obj, NULL, sim.env.mass_kg, sim.env.radius_m,
                                      src.ncontacts, c, &sys),
                     0);
    double rate[ENV_MAX_CONTACTS], vt[ENV_MAX_CONTACTS][3];
    implicit_contact_rates(&sys, sys.u, rate, vt);
    for (int k = 0; k < src.ncontacts; k++) {
        const struct pad_contact *pc = &src.contact[k];
        assert_true(pc->other_seg < 0);
        const double *R = src.pose.seg[pc->seg].R, *o = src.pose.seg[pc->seg].origin_m, *x = pc->geom.point;
        double local[3], qp[DOF_COUNT], qm[DOF_COUNT], xp[3], xm[3], v[3];
        for (int i = 0; i < 3; i++) /* R^T (x - o) */
            local[i] = R[i] * (x[0] - o[0]) + R[3 + i] * (x[1] - o[1]) + R[6 + i] * (x[2] - o[2]);
        for (int d = 0; d < DOF_COUNT; d++) qp[d] = q[d] + FD_STEP_RAD * qd[d], qm[d] = q[d] - FD_STEP_RAD * qd[d];
        struct hand_pose pp, pm;
        kin_forward(&M, qp, &pp), kin_forward(&M, qm, &pm);
        kin_point(&pp, pc->seg, local, xp), kin_point(&pm, pc->seg, local, xm);
        /* the object's material point: env_contacts takes its whole rigid motion, the implicit rows its three
         * velocities on the table (vx, vy, yaw rate: ODE holds the rest at zero to within its rows' error) */
        const double *c0 = obj->centre_m, *vc = obj->vel_m_s, *w = obj->omega_rad_s;
        const double r[3] = {x[0] - c0[0], x[1] - c0[1], x[2] - c0[2]};
        const double vo[3] = {vc[0] + w[1] * r[2] - w[2] * r[1], vc[1] + w[2] * r[0] - w[0] * r[2],
                              vc[2] + w[0] * r[1] - w[1] * r[0]};
        const double vplane[3] = {vc[0] - w[2] * r[1], vc[1] + w[2] * r[0], 0};
        double vrow[3];
        for (int i = 0; i < 3; i++) {
            const double vs = (xp[i] - xm[i]) / (2 * FD_STEP_RAD);
            v[i] = vs - vo[i], vrow[i] = vs - vplane[i];
        }
        const double *n = pc->geom.normal, vn = v[0] * n[0] + v[1] * n[1] + v[2] * n[2];
        const double vnrow = vrow[0] * n[0] + vrow[1] * n[1] + vrow[2] * n[2];
        /* speeds of mm/s in a held grasp: 1e-10 m/s is far above the differences' error and below any law's scale */
        if (!(fabs(pc->rate_m_per_s + vn) <= 1e-10 && fabs(rate[k] + vnrow) <= 1e-10))
            fail_msg("pad %d: rate %.12g (env; -n . v %.12g), %.12g (implicit rows; %.12g) m/s", pc->pad,
                     pc->rate_m_per_s, -vn, rate[k], -vnrow);
        for (int i = 0; i < 3; i++) {
            const double ref = v[i] - vn * n[i], refrow = vrow[i] - vnrow * n[i];
            if (!(fabs(pc->v_t_m_per_s[i] - ref) <= 1e-10 && fabs(vt[k][i] - refrow) <= 1e-10))
                fail_msg("pad %d v_t[%d]: %.12g (env; differences %.12g), %.12g (implicit rows; %.12g)", pc->pad, i,
                         pc->v_t_m_per_s[i], ref, vt[k][i], refrow);
        }
    }
    sim_free(&sim);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mass_matrix),
        cmocka_unit_test(test_kinetic_energy_is_odes),
        cmocka_unit_test(test_contact_jacobians),
        cmocka_unit_test(test_env_contact_rates),
    };
    return cmocka_run_group_tests(tests, setup_model, NULL);
}
