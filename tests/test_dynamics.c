/* test_dynamics.c: the hand as an ODE multibody: masses and inertias, fingertip
 * positions by hand calculation, set-then-read of every DoF, the sign convention at every DoF,
 * a pendulum period, energy conservation of an undamped swing, the joint stops, and the joint
 * coordinates read back on random postures and after steps. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "dynamics.h"
#include "kin.h"
#include "model.h"
#include <math.h>
#include <string.h>

static struct hand_model M;

static int setup(void **state)
{
    (void)state;
    struct hs_error err = {0};
    int rc = model_load_geometry(&M, ".", HS_REFERENCE_HAND_LENGTH_M, HS_REFERENCE_HAND_BREADTH_M, &err);
    if (rc) print_error("%s:%d: %s: %s\n", err.file, err.line, err.key, err.msg);
    return rc;
}

static void test_masses_inertias(void **state)
{
    (void)state;
    /* index distal phalanx: L = 0.097 * 19 cm, d = 0.1755 * 9 cm, rho = 1.1 g/cm^3 */
    double L = 0.097 * 19, r = 0.5 * 0.1755 * 9; /* cm */
    double m_g = 1.1 * HS_PI * r * r * L;        /* g */
    assert_float_equal(M.seg[SEG_INDEX_DP].mass_kg, m_g / 1000, 1e-9);
    assert_float_equal(M.seg[SEG_INDEX_DP].mass_kg, 0.003972, 2e-6); /* 3.972 g by hand */
    double Ia = 0.5 * m_g * r * r * 1e-7;                            /* g cm^2 -> kg m^2 */
    double It = m_g * (3 * r * r + L * L) / 12 * 1e-7;
    assert_float_equal(M.seg[SEG_INDEX_DP].inertia_axial_kg_m2, Ia, 1e-12);
    assert_float_equal(M.seg[SEG_INDEX_DP].inertia_trans_kg_m2, It, 1e-12);
    /* every segment: m = rho pi r^2 L */
    for (int s = 0; s < SEG_COUNT; s++) {
        const struct segment_geom *g = &M.seg[s];
        assert_float_equal(g->mass_kg, 1100 * HS_PI * g->radius_m * g->radius_m * g->length_m, 1e-12);
    }
}

static void expect_vec(const double a[3], double x, double y, double z, double tol)
{
    assert_float_equal(a[0], x, tol);
    assert_float_equal(a[1], y, tol);
    assert_float_equal(a[2], z, tol);
}

static void test_fingertips(void **state)
{
    (void)state;
    double q[DOF_COUNT] = {0};
    struct hand_pose p;
    const double L = (0.265 + 0.143 + 0.097) * 0.19, mcp[3] = {0.091, 0, 0.02};
    /* straight: tip = MCP + L x */
    kin_forward(&M, q, &p);
    expect_vec(p.tip_m[DIGIT_INDEX], mcp[0] + L, 0, mcp[2], 1e-12);
    /* MCP 30, PIP 45: tip = MCP + L1 (cos 30, sin 30) + (L2 + L3)(cos 75, sin 75) */
    q[DOF_MCP_FLEX] = 30 * HS_DEG;
    q[DOF_PIP_FLEX] = 45 * HS_DEG;
    kin_forward(&M, q, &p);
    double L1 = 0.265 * 0.19, L23 = (0.143 + 0.097) * 0.19;
    expect_vec(p.tip_m[DIGIT_INDEX], mcp[0] + L1 * cos(30 * HS_DEG) + L23 * cos(75 * HS_DEG),
               L1 * sin(30 * HS_DEG) + L23 * sin(75 * HS_DEG), mcp[2], 1e-12);
    /* adduction 10 deg alone moves the straight finger toward -Z (ulnar) */
    memset(q, 0, sizeof q);
    q[DOF_MCP_ADD] = 10 * HS_DEG;
    kin_forward(&M, q, &p);
    expect_vec(p.tip_m[DIGIT_INDEX], mcp[0] + L * cos(10 * HS_DEG), 0, mcp[2] - L * sin(10 * HS_DEG), 1e-12);
    /* thumb straight: tip = CMC + L e_long */
    memset(q, 0, sizeof q);
    kin_forward(&M, q, &p);
    double Lt = (0.251 + 0.196 + 0.158) * 0.19;
    expect_vec(p.tip_m[DIGIT_THUMB], 0.025 + Lt * 0.71985, 0.015 + Lt * 0.60402, 0.03 + Lt * 0.34202, 1e-5);
}

static void test_set_then_read(void **state)
{
    (void)state;
    struct hs_error err = {0};
    struct dyn *d = dyn_create(&M, NULL, &err);
    assert_non_null(d);
    const double qs[DOF_COUNT] = {20, -15, 30, 40, 50, 10, 60, 35};
    double q[DOF_COUNT], qd[DOF_COUNT], rd[DOF_COUNT], r[DOF_COUNT];
    for (int k = 0; k < DOF_COUNT; k++) {
        q[k] = qs[k] * HS_DEG;
        qd[k] = 0.1 * (k + 1);
    }
    dyn_set_posture(d, q, qd);
    dyn_get_coords(d, r, rd);
    for (int k = 0; k < DOF_COUNT; k++) {
        assert_float_equal(r[k], q[k], 1e-9);
        assert_float_equal(rd[k], qd[k], 1e-9);
    }
    /* the ODE bodies sit where the kinematics put them */
    struct hand_pose p;
    kin_forward(&M, q, &p);
    for (int s = 0; s < SEG_COUNT; s++) {
        double o[3], R[9];
        dyn_segment_pose(d, (enum hs_segment)s, o, R);
        for (int i = 0; i < 3; i++) assert_float_equal(o[i], p.seg[s].origin_m[i], 1e-12);
        for (int i = 0; i < 9; i++) assert_float_equal(R[i], p.seg[s].R[i], 1e-9);
    }
    dyn_destroy(d);
}

/* A positive generalised moment at DoF k, alone, gravity off, from rest at a mid posture,
 * increases angle k (and it is the largest change). */
static void test_sign_convention(void **state)
{
    (void)state;
    struct hand_model m = M;
    m.gravity_m_per_s2[2] = 0;
    for (int k = 0; k < DOF_COUNT; k++) {
        struct hs_error err = {0};
        struct dyn *d = dyn_create(&m, NULL, &err);
        double q[DOF_COUNT] = {0}, qd[DOF_COUNT] = {0}, r[DOF_COUNT];
        for (int i = 0; i < DOF_COUNT; i++) q[i] = 0.5 * (m.rom_min_rad[i] + m.rom_max_rad[i]);
        dyn_set_posture(d, q, qd);
        struct dyn_inputs in;
        memset(&in, 0, sizeof in);
        in.Q0_Nm[k] = 1e-3;
        for (int n = 0; n < 20; n++) dyn_step(d, &in, 1e-3, NULL);
        dyn_get_coords(d, r, NULL);
        assert_true(r[k] > q[k] + 1e-4);
        /* the same with the moment handed to ODE as an implicit row (K > 0) */
        dyn_set_posture(d, q, qd);
        in.K_Nm_s_per_rad[k] = 1e-4;
        for (int n = 0; n < 20; n++) dyn_step(d, &in, 1e-3, NULL);
        dyn_get_coords(d, r, NULL);
        assert_true(r[k] > q[k] + 1e-4);
        dyn_destroy(d);
    }
}

/* The index distal phalanx swinging about the DIP under gravity, everything else locked (fused).
 * Gravity along -Z swings it in a plane containing Z only if the axis is horizontal: rotate the
 * problem by making gravity lie in the flexion plane (along -Y). Small-angle period of a
 * compound pendulum: T = 2 pi sqrt(I_pivot / (m g l)), l = L/2, I_pivot = I_trans + m l^2. */
static void test_pendulum_period(void **state)
{
    (void)state;
    struct hand_model m = M;
    m.gravity_m_per_s2[1] = -9.80665;
    m.gravity_m_per_s2[2] = 0;
    for (int k = 0; k < DOF_COUNT; k++)
        if (k != DOF_DIP_FLEX) {
            m.fused[k] = 1;
            m.fused_rad[k] = 0;
        }
    m.stop_min_rad[DOF_DIP_FLEX] = -170 * HS_DEG;
    m.stop_max_rad[DOF_DIP_FLEX] = 170 * HS_DEG;
    const struct segment_geom *g = &m.seg[SEG_INDEX_DP];
    double l = 0.5 * g->length_m, Ip = g->inertia_trans_kg_m2 + g->mass_kg * l * l;
    double T = 2 * HS_PI * sqrt(Ip / (g->mass_kg * 9.80665 * l));
    struct hs_error err = {0};
    struct dyn *d = dyn_create(&m, NULL, &err);
    /* hanging straight down along -Y is DIP = -90 deg; start 3 deg off */
    double q[DOF_COUNT] = {0}, qd[DOF_COUNT] = {0}, r[DOF_COUNT];
    q[DOF_DIP_FLEX] = -87 * HS_DEG;
    dyn_set_posture(d, q, qd);
    struct dyn_inputs in;
    memset(&in, 0, sizeof in);
    const double dt = 1e-4;
    double prev = q[DOF_DIP_FLEX] + 90 * HS_DEG, t = 0, crossings[3];
    int nc = 0;
    while (nc < 3 && t < 2) {
        dyn_step(d, &in, dt, NULL);
        t += dt;
        dyn_get_coords(d, r, NULL);
        double x = r[DOF_DIP_FLEX] + 90 * HS_DEG;
        if (prev > 0 && x <= 0) crossings[nc++] = t - dt * x / (x - prev); /* downward zero crossings */
        else if (prev < 0 && x >= 0) {
        }
        prev = x;
    }
    assert_int_equal(nc, 3);
    double period = 0.5 * (crossings[2] - crossings[0]);
    assert_float_equal(period, T, 0.01 * T);
    dyn_destroy(d);
}

/* Undamped swing of the middle and distal phalanges (a double pendulum about PIP and DIP) under
 * gravity for 2 s at the default step (1 ms): total mechanical energy drifts by less than 1% of the
 * potential energy the swing exchanges. */
static void test_energy_drift(void **state)
{
    (void)state;
    struct hand_model m = M;
    m.gravity_m_per_s2[1] = -9.80665;
    m.gravity_m_per_s2[2] = 0;
    for (int k = 0; k < DOF_PIP_FLEX; k++) {
        m.fused[k] = 1;
        m.fused_rad[k] = 0;
    }
    for (int k = DOF_PIP_FLEX; k < DOF_COUNT; k++) {
        m.stop_min_rad[k] = -170 * HS_DEG;
        m.stop_max_rad[k] = 170 * HS_DEG;
    }
    struct hs_error err = {0};
    struct dyn *d = dyn_create(&m, NULL, &err);
    double q[DOF_COUNT] = {0}, qd[DOF_COUNT] = {0};
    q[DOF_PIP_FLEX] = -60 * HS_DEG; /* hanging is -90: a 30 deg swing */
    q[DOF_DIP_FLEX] = 10 * HS_DEG;
    dyn_set_posture(d, q, qd);
    double E0 = dyn_energy(d), Emax = 0, Emin = 0, first = 0, last = 0;
    /* energy scale: potential energy exchanged by the swing, m g l_com (1 - cos 30 deg) */
    double mass = m.seg[SEG_INDEX_MP].mass_kg + m.seg[SEG_INDEX_DP].mass_kg;
    double scale = mass * 9.80665 * 0.02 * (1 - cos(30 * HS_DEG));
    struct dyn_inputs in;
    memset(&in, 0, sizeof in);
    for (int n = 0; n < 2000; n++) {
        dyn_step(d, &in, 1e-3, NULL);
        double dE = dyn_energy(d) - E0;
        if (dE > Emax) Emax = dE;
        if (dE < Emin) Emin = dE;
        if (n < 300) first += dE / 300; /* means over the first and last 0.3 s (a few periods) */
        if (n >= 1700) last += dE / 300;
    }
    print_message("energy: drift %.3g J, fluctuation %.3g J, scale %.3g J\n", last - first, Emax - Emin, scale);
    /* drift is the secular change; semi-implicit Euler's bounded oscillation of O(h omega) ~ 2% is not */
    assert_true(fabs(last - first) < 0.01 * scale);
    assert_true(Emax - Emin < 0.05 * scale);
    dyn_destroy(d);
}

/* A large constant flexion moment drives the PIP into its stop; the stop holds. */
static void test_stops_hold(void **state)
{
    (void)state;
    struct hs_error err = {0};
    struct dyn *d = dyn_create(&M, NULL, &err);
    double q[DOF_COUNT] = {0}, qd[DOF_COUNT] = {0}, r[DOF_COUNT];
    dyn_set_posture(d, q, qd);
    struct dyn_inputs in;
    memset(&in, 0, sizeof in);
    in.Q0_Nm[DOF_PIP_FLEX] = 0.5;
    in.Q0_Nm[DOF_MCP_ADD] = -0.5;
    for (int n = 0; n < 1000; n++) dyn_step(d, &in, 1e-3, NULL);
    dyn_get_coords(d, r, NULL);
    assert_float_equal(r[DOF_PIP_FLEX], M.stop_max_rad[DOF_PIP_FLEX], 1 * HS_DEG);
    assert_float_equal(r[DOF_MCP_ADD], M.stop_min_rad[DOF_MCP_ADD], 1 * HS_DEG);
    dyn_destroy(d);
}

/* kin_dof_moves and its range (kin_dof_first, kin_dof_end) against what moving a DoF does: DoF d moves
 * segment s exactly when turning d alone by 0.1 rad, at a bent posture, changes s's frame. */
static void test_dof_moves_segments(void **state)
{
    (void)state;
    const double q0[DOF_COUNT] = {0.3, -0.2, 0.4, 0.5, 0.6, 0.1, 0.7, 0.4};
    struct hand_pose p0;
    kin_forward(&M, q0, &p0);
    int moving = 0;
    for (int d = 0; d < DOF_COUNT; d++) {
        double q[DOF_COUNT];
        memcpy(q, q0, sizeof q);
        q[d] += 0.1;
        struct hand_pose p;
        kin_forward(&M, q, &p);
        for (int s = 0; s < SEG_COUNT; s++) {
            double change = 0;
            for (int i = 0; i < 9; i++) change = fmax(change, fabs(p.seg[s].R[i] - p0.seg[s].R[i]));
            for (int i = 0; i < 3; i++) change = fmax(change, fabs(p.seg[s].origin_m[i] - p0.seg[s].origin_m[i]));
            const int moves = change > 1e-6;
            assert_int_equal(kin_dof_moves((enum hs_dof)d, (enum hs_segment)s), moves);
            assert_int_equal(d >= kin_dof_first((enum hs_segment)s) && d < kin_dof_end((enum hs_segment)s), moves);
            moving += moves;
        }
    }
    assert_int_equal(moving, 2 * (2 * 3 + 2 + 1)); /* per digit: 2 DoFs x 3 segments, 2, 1 */
}

/* 3x3 row-major C = A B, the plain sum of three products per entry */
static void plain_product(const double A[9], const double B[9], double C[9])
{
    double T[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) T[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
    memcpy(C, T, sizeof T);
}

/* kin_forward's segment rotations are the plain products B Rz(q_flex) Ry(q_add) Rz(q_2) Rz(q_3) (kin.h) to the
 * bit, but for the sign of an entry that is zero (== compares -0 and +0 equal): kin.c skips the rotations' zero
 * entries and must lose nothing else by it. Postures with zero angles, where the entries of B's zeros stay zeros,
 * are where a skipped term could show. */
static void same_values(const double a[9], const double b[9])
{
    for (int i = 0; i < 9; i++)
        if (!(a[i] == b[i])) fail_msg("entry %d: %.17g, the plain product %.17g", i, a[i], b[i]);
}

static void test_rotations_bit_exact(void **state)
{
    (void)state;
    const double postures[4][DOF_COUNT] = {
        {0, 0, 0, 0, 0, 0, 0, 0},
        {0.3, -0.2, 0.4, 0.5, 0.6, 0.1, 0.7, 0.4},
        {0, 0.25, 0, -0.3, -0.1, 0, 0, 1.2},
        {-0.0, -0.0, 1e-300, -1e-300, HS_PI / 2, -HS_PI / 2, HS_PI, 0},
    };
    /* the model's bases, then bases with exact zeros (+-0) in them, where a term left out could show */
    static struct hand_model m;
    for (int k = 0; k < 12; k++) {
        const double *q = postures[k % 4];
        m = M;
        for (int d = 0; k >= 4 && d < DIGIT_COUNT; d++) {
            const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, J[9] = {-0.0, 1, -0.0, -1, -0.0, 0, -0.0, 0, 1};
            memcpy(m.base[d].R0, k < 8 ? I : J, sizeof I);
        }
        struct hand_pose p;
        kin_forward(&m, q, &p);
        for (int d = 0; d < DIGIT_COUNT; d++) {
            const int s0 = d == DIGIT_THUMB ? SEG_THUMB_MC : SEG_INDEX_PP, q0 = d * DOFS_PER_DIGIT;
            double R[9];
            const double cf = cos(q[q0]), sf = sin(q[q0]), ca = cos(q[q0 + 1]), sa = sin(q[q0 + 1]);
            const double Rz[9] = {cf, -sf, 0, sf, cf, 0, 0, 0, 1}, Ry[9] = {ca, 0, sa, 0, 1, 0, -sa, 0, ca};
            plain_product(m.base[d].R0, Rz, R);
            plain_product(R, Ry, R);
            same_values(p.seg[s0].R, R);
            for (int j = 1; j < 3; j++) {
                const double c = cos(q[q0 + 1 + j]), s = sin(q[q0 + 1 + j]);
                const double Rk[9] = {c, -s, 0, s, c, 0, 0, 0, 1};
                plain_product(R, Rk, R);
                same_values(p.seg[s0 + j].R, R);
            }
        }
    }
}

/* The joint angles read back from ODE (dyn_get_coords: a universal joint's two from one call, dynamics.c) on
 * random postures over the stops' whole range: the posture that was set, to round-off. Then, after steps under
 * random torques (the joints' rows now hold their axes only to within their error reduction), the angles from
 * the bodies' frames: R0^T R = Rz(q_flex) Ry(q_add) for a universal joint, R_prev^T R = Rz(q) for a hinge, which
 * ODE's angles (relative quaternions, cross frames) match to the joints' error, below 3e-5 rad here. */
static void frame_angles(const struct dyn *d, double q[DOF_COUNT])
{
    for (int g = 0; g < DIGIT_COUNT; g++) {
        const int s0 = g == DIGIT_THUMB ? SEG_THUMB_MC : SEG_INDEX_PP, q0 = g * DOFS_PER_DIGIT;
        double o[3], R[3][9], A[9];
        for (int k = 0; k < 3; k++) dyn_segment_pose(d, (enum hs_segment)(s0 + k), o, R[k]);
        for (int k = 0; k < 3; k++) {
            const double *P = k ? R[k - 1] : M.base[g].R0, *C = R[k];
            for (int i = 0; i < 3; i++) /* A = P^T C */
                for (int j = 0; j < 3; j++) A[3 * i + j] = P[i] * C[j] + P[3 + i] * C[3 + j] + P[6 + i] * C[6 + j];
            if (k == 0) {
                q[q0] = atan2(-A[1], A[4]);     /* Rz Ry's (0, 1) = -sin q_flex, (1, 1) = cos q_flex */
                q[q0 + 1] = atan2(-A[6], A[8]); /* (2, 0) = -sin q_add, (2, 2) = cos q_add */
            } else {
                q[q0 + 1 + k] = atan2(A[3], A[0]);
            }
        }
    }
}

static void test_coords_random_postures(void **state)
{
    (void)state;
    struct hs_error err = {0};
    struct dyn *d = dyn_create(&M, NULL, &err);
    assert_non_null(d);
    uint64_t x = 30;
    for (int trial = 0; trial < 40; trial++) {
        double q[DOF_COUNT], qd[DOF_COUNT], r[DOF_COUNT], rd[DOF_COUNT], f[DOF_COUNT], Q[DOF_COUNT];
        for (int k = 0; k < DOF_COUNT; k++) {
            x = x * 6364136223846793005ull + 1442695040888963407ull;
            const double u = (double)(x >> 11) / 9007199254740992.0;
            q[k] = M.stop_min_rad[k] + u * (M.stop_max_rad[k] - M.stop_min_rad[k]);
            qd[k] = 2 * u - 1, Q[k] = 2e-3 * (0.5 - u);
        }
        dyn_set_posture(d, q, qd);
        dyn_get_coords(d, r, rd);
        for (int k = 0; k < DOF_COUNT; k++)
            if (!(fabs(r[k] - q[k]) <= 1e-12 && fabs(rd[k] - qd[k]) <= 1e-12))
                fail_msg("trial %d DoF %d: set %.15g rad, %.15g rad/s; read %.15g, %.15g", trial, k, q[k], qd[k], r[k],
                         rd[k]);
        for (int n = 0; n < 50; n++) dyn_step_forces(d, Q, 0, NULL, 1e-3);
        dyn_get_coords(d, r, NULL);
        frame_angles(d, f);
        for (int k = 0; k < DOF_COUNT; k++)
            if (!(fabs(r[k] - f[k]) <= 1e-4)) /* three times that */
                fail_msg("trial %d DoF %d after steps: read %.12g rad, from the frames %.12g", trial, k, r[k], f[k]);
    }
    dyn_destroy(d);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_masses_inertias),     cmocka_unit_test(test_fingertips),
        cmocka_unit_test(test_set_then_read),       cmocka_unit_test(test_sign_convention),
        cmocka_unit_test(test_pendulum_period),     cmocka_unit_test(test_energy_drift),
        cmocka_unit_test(test_stops_hold),          cmocka_unit_test(test_dof_moves_segments),
        cmocka_unit_test(test_rotations_bit_exact), cmocka_unit_test(test_coords_random_postures),
    };
    return cmocka_run_group_tests_name("dynamics", tests, setup, NULL);
}
