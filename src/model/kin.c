/* kin.c: forward kinematics (see kin.h for the equations). */
#include "kin.h"
#include <math.h>
#include <string.h>

static void matmul(const double A[9], const double B[9], double C[9])
{
    double T[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) T[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
    memcpy(C, T, sizeof T);
}

static void rot_z(double q, double R[9])
{
    double c = cos(q), s = sin(q);
    double T[9] = {c, -s, 0, s, c, 0, 0, 0, 1};
    memcpy(R, T, sizeof T);
}

static void rot_y(double q, double R[9])
{
    double c = cos(q), s = sin(q);
    double T[9] = {c, 0, s, 0, 1, 0, -s, 0, c};
    memcpy(R, T, sizeof T);
}

static void column(const double R[9], int j, double out[3])
{
    out[0] = R[j];
    out[1] = R[3 + j];
    out[2] = R[6 + j];
}

/* c = a x b; c must not be a or b (no caller's is) */
static inline void cross(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

void kin_forward(const struct hand_model *m, const double q[DOF_COUNT], struct hand_pose *out)
{
    for (int d = 0; d < DIGIT_COUNT; d++) {
        const int s0 = d == DIGIT_THUMB ? SEG_THUMB_MC : SEG_INDEX_PP;
        const int q0 = d == DIGIT_THUMB ? DOF_CMC_FLEX : DOF_MCP_FLEX;
        const struct digit_base *b = &m->base[d];
        double Rf[9], Ra[9], R[9];
        rot_z(q[q0], Rf);
        rot_y(q[q0 + 1], Ra);
        /* the flexion axis is fixed in the palm; the adduction axis is the segment's y after flexion */
        column(b->R0, 2, out->axis[q0]);
        matmul(b->R0, Rf, R);
        column(R, 1, out->axis[q0 + 1]);
        matmul(R, Ra, R);
        memcpy(out->centre_m[q0], b->origin_m, sizeof b->origin_m);
        memcpy(out->centre_m[q0 + 1], b->origin_m, sizeof b->origin_m);
        memcpy(out->seg[s0].R, R, sizeof R);
        memcpy(out->seg[s0].origin_m, b->origin_m, sizeof b->origin_m);
        for (int k = 1; k < 3; k++) {
            const struct seg_pose *prev = &out->seg[s0 + k - 1];
            struct seg_pose *cur = &out->seg[s0 + k];
            double L = m->seg[s0 + k - 1].length_m;
            for (int i = 0; i < 3; i++) cur->origin_m[i] = prev->origin_m[i] + L * prev->R[3 * i];
            const int dof = q0 + 1 + k; /* MP/IP or PIP/DIP */
            column(prev->R, 2, out->axis[dof]);
            memcpy(out->centre_m[dof], cur->origin_m, sizeof cur->origin_m);
            double Rk[9];
            rot_z(q[dof], Rk);
            matmul(prev->R, Rk, cur->R);
        }
        const struct seg_pose *dist = &out->seg[s0 + 2];
        for (int i = 0; i < 3; i++) out->tip_m[d][i] = dist->origin_m[i] + m->seg[s0 + 2].length_m * dist->R[3 * i];
    }
}

void kin_force_to_moments(const struct hand_pose *p, enum hs_segment s, const double x[3], const double F[3],
                          double Q[DOF_COUNT])
{
    for (int d = kin_dof_first(s); d < kin_dof_end(s); d++) {
        double r[3] = {x[0] - p->centre_m[d][0], x[1] - p->centre_m[d][1], x[2] - p->centre_m[d][2]}, t[3];
        cross(r, F, t);
        Q[d] += t[0] * p->axis[d][0] + t[1] * p->axis[d][1] + t[2] * p->axis[d][2];
    }
}

void kin_gravity_moments(const struct hand_model *m, const struct hand_pose *p, double Q[DOF_COUNT])
{
    memset(Q, 0, DOF_COUNT * sizeof *Q);
    for (int s = 0; s < SEG_COUNT; s++) {
        double com[3], F[3];
        kin_com(m, p, (enum hs_segment)s, com);
        for (int i = 0; i < 3; i++) F[i] = m->seg[s].mass_kg * m->gravity_m_per_s2[i];
        kin_force_to_moments(p, (enum hs_segment)s, com, F, Q);
    }
}

void kin_point_velocity(const struct hand_pose *p, enum hs_segment s, const double x[3], const double qd[DOF_COUNT],
                        double v[3])
{
    v[0] = v[1] = v[2] = 0;
    for (int d = kin_dof_first(s); d < kin_dof_end(s); d++) {
        double r[3] = {x[0] - p->centre_m[d][0], x[1] - p->centre_m[d][1], x[2] - p->centre_m[d][2]}, w[3];
        cross(p->axis[d], r, w);
        for (int i = 0; i < 3; i++) v[i] += qd[d] * w[i];
    }
}
