/* export_osim_path.c: path points for the OpenSim muscles whose moment arms handsim takes as constant.
 *
 * handsim gives such a unit a constant arm r_d at each DoF it crosses (muscles/moment_arms.tsv); an
 * OpenSim GeometryPath is a polyline through points fixed in bodies, whose arm at a coordinate is
 * r = -dL/dq. For a straight piece from P (in the parent) to C (in the child) across a joint with centre
 * O, and unit direction t = (C - P)/|C - P|, turning the child by dq about the DoF's axis w moves C by
 * w x (C - O) dq, so dL/dq = t . (w x (C - O)) and
 *     r = w . (t x X),   X = (C - O) - ((C - O) . t) t   (the piece's offset from the centre).
 * At the rest posture (each DoF at its passive rest angle, the hand's resting posture) the piece is laid
 * along the child's long axis t, through O + X - a t and O + X + a t (a = OSIM_HALF_PIECE_M), with X
 * solving the one equation (a hinge: X = r (w x t)/|w x t|^2) or the two (a universal joint: X =
 * alpha (w_f x t) + beta (w_a x t)) that make r the unit's arms there. A piece inside one segment, from
 * its proximal point to its distal one, crosses no joint and changes no length. Away from the rest
 * posture the arm of a straight piece changes as the joint turns (the points swing about the centre),
 * where handsim's stays constant: docs/export.md gives the figures, from tests/test_export_osim.c. */
#include "export_internal.h"
#include "kin.h"
#include <math.h>
#include <string.h>

static void cross(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1], c[1] = a[2] * b[0] - a[0] * b[2], c[2] = a[0] * b[1] - a[1] * b[0];
}

static double dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/* world point x into the frame of segment s (-1: the palm, the world itself) at pose p */
static void to_local(const struct hand_pose *p, int s, const double x[3], double out[3])
{
    if (s < 0) {
        memcpy(out, x, 3 * sizeof *out);
        return;
    }
    const struct seg_pose *sp = &p->seg[s];
    for (int j = 0; j < 3; j++) {
        out[j] = 0;
        for (int i = 0; i < 3; i++) out[j] += sp->R[3 * i + j] * (x[i] - sp->origin_m[i]);
    }
}

int osim_path_points(const struct hand_model *m, int u, struct osim_path *out)
{
    out->n = 0;
    int first = -1, last = -1;
    for (int d = 0; d < DOF_COUNT; d++)
        if (m->moment_arm_m[u][d] != 0) {
            if (first < 0) first = d;
            last = d;
        }
    if (first < 0) return 0;
    double q[DOF_COUNT];
    for (int d = 0; d < DOF_COUNT; d++) q[d] = m->passive[d].rest_rad;
    struct hand_pose p;
    kin_forward(m, q, &p);
    const int j0 = (int)hs_dof_joint((enum hs_dof)first), j1 = (int)hs_dof_joint((enum hs_dof)last);
    for (int j = j0; j <= j1; j++) {
        const int s = (int)hs_joint_segment((enum hs_joint)j), d0 = (int)hs_joint_first_dof((enum hs_joint)j);
        const int universal = j == JOINT_CMC || j == JOINT_MCP;
        const int proximal = s == SEG_THUMB_MC || s == SEG_INDEX_PP;
        double t[3], O[3], X[3] = {0, 0, 0};
        for (int i = 0; i < 3; i++) t[i] = p.seg[s].R[3 * i], O[i] = p.seg[s].origin_m[i];
        const double *w0 = p.axis[d0];
        double e0[3], e1[3];
        cross(w0, t, e0);
        if (!universal) {
            double n2 = dot(e0, e0), r = m->moment_arm_m[u][d0];
            for (int i = 0; i < 3; i++) X[i] = r * e0[i] / n2;
        } else {
            const double *w1 = p.axis[d0 + 1];
            cross(w1, t, e1);
            /* r_k = w_k . (t x (alpha e0 + beta e1)), t x (w x t) = w - t (t . w) */
            double tw0 = dot(t, w0), tw1 = dot(t, w1), w01 = dot(w0, w1);
            double A[2][2] = {{1 - tw0 * tw0, w01 - tw0 * tw1}, {w01 - tw0 * tw1, 1 - tw1 * tw1}};
            double r0 = m->moment_arm_m[u][d0], r1 = m->moment_arm_m[u][d0 + 1];
            double det = A[0][0] * A[1][1] - A[0][1] * A[1][0];
            double al = (r0 * A[1][1] - A[0][1] * r1) / det, be = (A[0][0] * r1 - A[1][0] * r0) / det;
            for (int i = 0; i < 3; i++) X[i] = al * e0[i] + be * e1[i];
        }
        double P[3], C[3];
        for (int i = 0; i < 3; i++)
            P[i] = O[i] + X[i] - OSIM_HALF_PIECE_M * t[i], C[i] = O[i] + X[i] + OSIM_HALF_PIECE_M * t[i];
        const int parent = proximal ? -1 : s - 1;
        out->seg[out->n] = parent;
        to_local(&p, parent, P, out->pos_m[out->n]);
        out->n++;
        out->seg[out->n] = s;
        to_local(&p, s, C, out->pos_m[out->n]);
        out->n++;
    }
    return 1;
}
