/* kin.c: forward kinematics (see kin.h for the equations). */
#include "kin.h"
#include <math.h>
#include <string.h>

/* C = A Rz(q) and C = A Ry(q) for c = cos q, s = sin q, over the rotations' non-zero entries only: row i of A
 * times Rz's columns (c, s, 0), (-s, c, 0), (0, 0, 1) and Ry's (c, 0, -s), (0, 1, 0), (s, 0, c). Each entry is the
 * full product a0 b0 + a1 b1 + a2 b2 with its terms at an exact zero left out, which adds nothing to a sum (it can
 * change only the sign of a sum that is zero). C may be A. */
static void mul_rz(const double A[9], double c, double s, double C[9])
{
    for (int i = 0; i < 3; i++) {
        const double a0 = A[3 * i], a1 = A[3 * i + 1];
        C[3 * i] = a0 * c + a1 * s;
        C[3 * i + 1] = a0 * -s + a1 * c;
        C[3 * i + 2] = A[3 * i + 2];
    }
}

static void mul_ry(const double A[9], double c, double s, double C[9])
{
    for (int i = 0; i < 3; i++) {
        const double a0 = A[3 * i], a2 = A[3 * i + 2];
        C[3 * i] = a0 * c + a2 * -s;
        C[3 * i + 1] = A[3 * i + 1];
        C[3 * i + 2] = a0 * s + a2 * c;
    }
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
        double R[9];
        /* the flexion axis is fixed in the palm; the adduction axis is the segment's y after flexion */
        column(b->R0, 2, out->axis[q0]);
        mul_rz(b->R0, cos(q[q0]), sin(q[q0]), R);
        column(R, 1, out->axis[q0 + 1]);
        mul_ry(R, cos(q[q0 + 1]), sin(q[q0 + 1]), R);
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
            mul_rz(prev->R, cos(q[dof]), sin(q[dof]), cur->R);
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
    double v0 = 0, v1 = 0, v2 = 0; /* the sums in registers: v may be any caller's array */
    for (int d = kin_dof_first(s); d < kin_dof_end(s); d++) {
        double r[3] = {x[0] - p->centre_m[d][0], x[1] - p->centre_m[d][1], x[2] - p->centre_m[d][2]}, w[3];
        cross(p->axis[d], r, w);
        v0 += qd[d] * w[0], v1 += qd[d] * w[1], v2 += qd[d] * w[2];
    }
    v[0] = v0, v[1] = v1, v[2] = v2;
}
