/* test_implicit.c: the joint-space implicit solve in halves (implicit.h), as the step's Newton iteration
 * calls it: its solves find the velocities only, and the forces are made once from the last.
 *   outputs      implicit_solve_velocity + implicit_outputs are implicit_solve, bit for bit, with a locked
 *                DoF, the free object's rows, a pad the active set drops and anisotropic friction;
 *   chord        the chord step (implicit_solve_chord, the Newton iteration's step on an earlier solve's
 *                factor): on the factor of the same coefficients, from any u_p, it is the solve itself
 *                (u_p + M^-1 (b - M u_p) = M^-1 b), so its residual, built from the Jacobians and the
 *                contacts' forces rather than from the assembled matrix, is the assembly's to round-off;
 *                on the factor of other coefficients its steps converge to the same solve, the first of
 *                them away from it;
 *   halves       linalg_cholesky_envelope + linalg_cholesky_solve_envelope are linalg_solve_spd_envelope,
 *                bit for bit. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "hand_fixture.h"
#include "implicit.h"
#include "kin.h"
#include "linalg.h"
#include <math.h>

static const double Q_DEG[DOF_COUNT] = {-20, 20, 40, 20, 50, 5, 40, 20};
static const double QD[DOF_COUNT] = {0.3, -0.2, 0.5, 0.4, -0.3, 0.2, 0.6, -0.5};
static const int LOCKED[DOF_COUNT] = {0, 0, 0, 1, 0, 0, 0, 0}; /* thumb IP held */

/* A free object touched by the thumb's and the index's distal pads (points and normals need only be
 * plausible: the test is of the algebra), prepared at Q_DEG. */
static void prepare(struct implicit_system *sys, struct implicit_contact ic[2])
{
    double q[DOF_COUNT], G[DOF_COUNT];
    for (int d = 0; d < DOF_COUNT; d++) q[d] = Q_DEG[d] * HS_DEG;
    struct hand_pose p;
    kin_forward(&M, q, &p);
    kin_gravity_moments(&M, &p, G);
    memset(ic, 0, 2 * sizeof *ic);
    const int seg[2] = {SEG_THUMB_DP, SEG_INDEX_DP};
    for (int k = 0; k < 2; k++) {
        const double tip[3] = {M.seg[seg[k]].length_m, 0, 0};
        kin_point(&p, seg[k], tip, ic[k].point_m);
        ic[k].seg = seg[k], ic[k].other_seg = -1;
        const double n[3] = {k ? 0.6 : -0.6, k ? -0.8 : 0.8, 0};
        memcpy(ic[k].normal, n, sizeof n);
    }
    struct object_state obj = {0};
    obj.centre_m[0] = 0.5 * (ic[0].point_m[0] + ic[1].point_m[0]);
    obj.centre_m[1] = 0.5 * (ic[0].point_m[1] + ic[1].point_m[1]);
    obj.centre_m[2] = ic[0].point_m[2];
    obj.vel_m_s[0] = 0.01, obj.vel_m_s[1] = -0.02, obj.omega_rad_s[2] = 0.3;
    assert_int_equal(implicit_prepare(&M, &p, QD, G, &obj, NULL, 0.9, 0.03, 2, ic, sys), 0);
    assert_int_equal(sys->n, DOF_COUNT + 3);
}

/* Coefficients: scale multiplies the DoFs' and the pads' stiffness (another linearisation). */
static void coefficients(double scale, double Q0[IMPLICIT_NU], double K[IMPLICIT_NU], struct implicit_contact ic[2])
{
    for (int i = 0; i < IMPLICIT_NU; i++) {
        Q0[i] = 0.05 * sin(1.0 + i);
        K[i] = scale * (i < DOF_COUNT ? 0.02 + 0.01 * i : 5.0);
    }
    for (int k = 0; k < 2; k++) {
        ic[k].F0_N = 3.0 + k, ic[k].k_N_s_per_m = scale * (40.0 + 10 * k);
        ic[k].friction_c_N_s_per_m = scale * 20.0;
        /* a slip direction in the tangent plane: the anisotropic part of the friction tangent */
        const double *n = ic[k].normal, t[3] = {-n[1], n[0], 0};
        memcpy(ic[k].friction_dir, t, sizeof t);
        ic[k].friction_c_dir_N_s_per_m = -scale * 12.0, ic[k].friction_off_N = 0.4;
    }
}

static void test_solve_halves_are_the_solve(void **state)
{
    (void)state;
    struct implicit_system sys;
    struct implicit_contact ic[2];
    prepare(&sys, ic);
    double Q0[IMPLICIT_NU], K[IMPLICIT_NU];
    coefficients(1, Q0, K, ic);
    ic[1].F0_N = -50; /* a pad that would pull: the active set drops it, and its force is zero */
    struct implicit_out whole, halves;
    memset(&whole, 0, sizeof whole), memset(&halves, 0, sizeof halves);
    assert_int_equal(implicit_solve(&sys, Q0, K, LOCKED, ic, 1e-3, 1, &whole), 0);
    assert_int_equal(implicit_solve_velocity(&sys, Q0, K, LOCKED, ic, 1e-3, 1, &halves), 0);
    implicit_outputs(&sys, Q0, K, ic, &halves);
    assert_true(whole.active[0] && !whole.active[1] && whole.force_N[1][0] == 0 && whole.normal_N[0] > 0);
    assert_memory_equal(&whole, &halves, sizeof whole);
}

static double max_diff(const double *a, const double *b, int n)
{
    double m = 0;
    for (int i = 0; i < n; i++) m = fmax(m, fabs(a[i] - b[i]));
    return m;
}

static void test_chord_with_its_own_factor_is_the_solve(void **state)
{
    (void)state;
    struct implicit_system sys;
    struct implicit_contact ic[2];
    prepare(&sys, ic);
    double Q0[IMPLICIT_NU], K[IMPLICIT_NU];
    coefficients(1, Q0, K, ic);
    struct implicit_out solved, chord;
    memset(&solved, 0, sizeof solved);
    assert_int_equal(implicit_solve(&sys, Q0, K, LOCKED, ic, 1e-3, 0, &solved), 0);
    const double zero[IMPLICIT_NU] = {0}, scale_u = fmax(1e-3, max_diff(solved.u_new, zero, sys.n));
    const double u_p[IMPLICIT_NU] = {0.1, -0.3, 0.2, 0.7, 0.5, -0.1, 0.05, 0.4, 0.02, -0.01, 0.2};
    chord = solved; /* its factor */
    double rate[2], vt[2][3], u_l[IMPLICIT_NU];
    memcpy(u_l, u_p, sizeof u_l);
    u_l[3] = 0; /* the rates at u_p as the iteration has them: its iterates hold the locked DoF at zero */
    implicit_contact_rates(&sys, u_l, rate, vt);
    implicit_solve_chord(&sys, Q0, K, LOCKED, ic, 1e-3, u_p, rate, (const double(*)[3])vt, &chord);
    implicit_outputs(&sys, Q0, K, ic, &chord);
    if (!(max_diff(chord.u_new, solved.u_new, sys.n) <= 1e-10 * scale_u))
        fail_msg("chord and solve differ by %.3g (rad/s)", max_diff(chord.u_new, solved.u_new, sys.n));
    assert_true(chord.u_new[3] == 0 && solved.u_new[3] == 0); /* the locked DoF, though u_p moves it */
    assert_true(max_diff(chord.joint_moment_Nm, solved.joint_moment_Nm, DOF_COUNT) <= 1e-10);
    for (int k = 0; k < 2; k++) {
        assert_true(fabs(solved.normal_N[k]) > 0.1);
        assert_true(max_diff(chord.force_N[k], solved.force_N[k], 3) <= 1e-9 * fabs(solved.normal_N[k]));
    }
}

static void test_chord_converges_on_another_factor(void **state)
{
    (void)state;
    struct implicit_system sys;
    struct implicit_contact ic[2], icb[2];
    prepare(&sys, ic);
    double Q0[IMPLICIT_NU], K[IMPLICIT_NU], Q0b[IMPLICIT_NU], Kb[IMPLICIT_NU];
    struct implicit_out target, it;
    coefficients(1, Q0, K, ic);
    assert_int_equal(implicit_solve(&sys, Q0, K, LOCKED, ic, 1e-3, 0, &target), 0);
    memcpy(icb, ic, sizeof icb);
    coefficients(1.5, Q0b, Kb, icb);
    assert_int_equal(implicit_solve(&sys, Q0b, Kb, LOCKED, icb, 1e-3, 0, &it), 0); /* the factor kept */
    double u[IMPLICIT_NU] = {0}, first_diff = -1;
    for (int n = 0; n < 200; n++) {
        double rate[2], vt[2][3];
        implicit_contact_rates(&sys, u, rate, vt);
        implicit_solve_chord(&sys, Q0, K, LOCKED, ic, 1e-3, u, rate, (const double(*)[3])vt, &it);
        memcpy(u, it.u_new, sizeof u);
        if (n == 0) first_diff = max_diff(u, target.u_new, sys.n);
    }
    const double zero[IMPLICIT_NU] = {0}, scale_u = fmax(1e-3, max_diff(target.u_new, zero, sys.n));
    assert_true(first_diff > 1e-6 * scale_u); /* the other factor's first step is not the solve */
    if (!(max_diff(u, target.u_new, sys.n) <= 1e-10 * scale_u))
        fail_msg("chord steps end %.3g from the solve (first step %.3g)", max_diff(u, target.u_new, sys.n), first_diff);
}

static void test_cholesky_halves_are_the_solve(void **state)
{
    (void)state;
    enum { N = 7 };
    const int first[N] = {0, 0, 2, 2, 0, 4, 0};
    double A[N][N] = {{0}}, B[N][N], b[N], b2[N], x[N], x2[N];
    for (int i = 0; i < N; i++) {
        for (int j = first[i]; j < i; j++) A[i][j] = A[j][i] = 0.3 * sin(1.0 + i * N + j);
        A[i][i] = 3 + i;
        b[i] = cos(2.0 * i);
    }
    memcpy(B, A, sizeof B);
    memcpy(b2, b, sizeof b2);
    assert_int_equal(linalg_solve_spd_envelope(N, N, &A[0][0], b, x, first), 0);
    assert_int_equal(linalg_cholesky_envelope(N, N, &B[0][0], first), 0);
    linalg_cholesky_solve_envelope(N, N, &B[0][0], b2, x2, first);
    assert_memory_equal(x, x2, sizeof x);
    double neg[2][2] = {{1, 0}, {0, -1}};
    assert_int_equal(linalg_cholesky_envelope(2, 2, &neg[0][0], NULL), -1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_solve_halves_are_the_solve),
        cmocka_unit_test(test_chord_with_its_own_factor_is_the_solve),
        cmocka_unit_test(test_chord_converges_on_another_factor),
        cmocka_unit_test(test_cholesky_halves_are_the_solve),
    };
    return cmocka_run_group_tests(tests, setup_model, NULL);
}
