/* test_kin.c: the generalised forces of kin.h against virtual work, by central differences of kin_forward on
 * random postures:
 *   gravity   kin_gravity_moments = -dV/dq, V = -sum_s m_s g . com_s, for the model's gravity and a tilted one;
 *   force     kin_force_to_moments of a force F at a point x on a segment = F . dx/dq_d (zero for the DoFs
 *             that do not move the segment). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "hand_fixture.h"
#include "kin.h"
#include <math.h>

#define FD_STEP_RAD 1e-6

static double draw(uint64_t *x)
{
    *x = *x * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(*x >> 11) / 9007199254740992.0;
}

static void random_posture(uint64_t *seed, double q[DOF_COUNT])
{
    for (int d = 0; d < DOF_COUNT; d++) q[d] = M.stop_min_rad[d] + draw(seed) * (M.stop_max_rad[d] - M.stop_min_rad[d]);
}

static double potential_J(const struct hand_model *m, const double q[DOF_COUNT])
{
    struct hand_pose p;
    kin_forward(m, q, &p);
    double V = 0;
    for (int s = 0; s < SEG_COUNT; s++) {
        double c[3];
        kin_com(m, &p, (enum hs_segment)s, c);
        const double *g = m->gravity_m_per_s2;
        V -= m->seg[s].mass_kg * (g[0] * c[0] + g[1] * c[1] + g[2] * c[2]);
    }
    return V;
}

static void test_gravity_is_minus_dV(void **state)
{
    (void)state;
    static struct hand_model m;
    uint64_t seed = 3;
    for (int trial = 0; trial < 40; trial++) {
        m = M;
        if (trial % 2) { /* a hand tilted against gravity: every component of g non-zero */
            const double *g = M.gravity_m_per_s2, n = sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
            m.gravity_m_per_s2[0] = 0.48 * n, m.gravity_m_per_s2[1] = -0.6 * n, m.gravity_m_per_s2[2] = -0.64 * n;
        }
        double q[DOF_COUNT], Q[DOF_COUNT];
        random_posture(&seed, q);
        struct hand_pose p;
        kin_forward(&m, q, &p);
        kin_gravity_moments(&m, &p, Q);
        for (int d = 0; d < DOF_COUNT; d++) {
            double qp[DOF_COUNT], qm[DOF_COUNT];
            memcpy(qp, q, sizeof qp), memcpy(qm, q, sizeof qm);
            qp[d] += FD_STEP_RAD, qm[d] -= FD_STEP_RAD;
            const double ref = -(potential_J(&m, qp) - potential_J(&m, qm)) / (2 * FD_STEP_RAD);
            /* moments of order 1e-3 N m: the differences' truncation 1e-12, round-off 1e-11 */
            if (!(fabs(Q[d] - ref) <= 1e-9))
                fail_msg("trial %d DoF %d: gravity moment %.12g N m, -dV/dq %.12g", trial, d, Q[d], ref);
        }
    }
}

static void test_force_is_virtual_work(void **state)
{
    (void)state;
    uint64_t seed = 5;
    for (int trial = 0; trial < 40; trial++) {
        double q[DOF_COUNT], Q[DOF_COUNT] = {0}, x[3];
        random_posture(&seed, q);
        const int s = trial % SEG_COUNT;
        const double local[3] = {draw(&seed) * M.seg[s].length_m, 0.01 * (draw(&seed) - 0.5), 0.01 * draw(&seed)};
        const double F[3] = {4 * draw(&seed) - 2, 4 * draw(&seed) - 2, 4 * draw(&seed) - 2};
        struct hand_pose p;
        kin_forward(&M, q, &p);
        kin_point(&p, s, local, x);
        kin_force_to_moments(&p, (enum hs_segment)s, x, F, Q);
        for (int d = 0; d < DOF_COUNT; d++) {
            double qp[DOF_COUNT], qm[DOF_COUNT], xp[3], xm[3];
            struct hand_pose pp, pm;
            memcpy(qp, q, sizeof qp), memcpy(qm, q, sizeof qm);
            qp[d] += FD_STEP_RAD, qm[d] -= FD_STEP_RAD;
            kin_forward(&M, qp, &pp), kin_forward(&M, qm, &pm);
            kin_point(&pp, s, local, xp), kin_point(&pm, s, local, xm);
            double ref = 0;
            for (int i = 0; i < 3; i++) ref += F[i] * (xp[i] - xm[i]) / (2 * FD_STEP_RAD);
            if (!(fabs(Q[d] - ref) <= 1e-9))
                fail_msg("trial %d segment %d DoF %d: moment %.12g N m, F . dx/dq %.12g", trial, s, d, Q[d], ref);
            if (!kin_dof_moves((enum hs_dof)d, (enum hs_segment)s)) assert_true(Q[d] == 0);
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_gravity_is_minus_dV),
        cmocka_unit_test(test_force_is_virtual_work),
    };
    return cmocka_run_group_tests(tests, setup_model, NULL);
}
