/* kin.h: forward kinematics of the two chains, pure (no ODE). Used by statics, geometric
 * muscles, contact geometry, rendering and to place the ODE bodies in kinematic mode.
 *
 * Each digit: proximal segment R_0 = B Rz(q_flex) Ry(q_add) (universal joint: flexion about the
 * palm-fixed axis B e_z, then adduction about the segment's own y axis); each further segment
 * R_k = R_{k-1} Rz(q_k) (hinge about the local flexion axis z). Segment k's origin is its
 * proximal joint centre, o_k = o_{k-1} + L_{k-1} R_{k-1} e_x; the distal tip is o_2 + L_2 R_2 e_x.
 * Rz(q) carries x toward y (flexion toward the pad); Ry(q) carries x toward -z (adduction). */
#ifndef HANDSIM_KIN_H
#define HANDSIM_KIN_H

#include "hand.h"
#include "model.h"

struct seg_pose {
    double origin_m[3]; /* proximal joint centre, palm frame */
    double R[9];        /* row-major; column j = local axis j (x long, y pad, z flexion) */
};

struct hand_pose {
    struct seg_pose seg[SEG_COUNT];
    double tip_m[DIGIT_COUNT][3];  /* distal end of each distal phalanx's axis */
    double axis[DOF_COUNT][3];     /* unit rotation axis of each DoF (positive = +angle) */
    double centre_m[DOF_COUNT][3]; /* a point on that axis (the joint centre) */
};

void kin_forward(const struct hand_model *m, const double q_rad[DOF_COUNT], struct hand_pose *out);

/* Point given in segment-local coordinates -> palm frame: x = o + R local. seg = -1 means the palm frame
 * itself. Inline (as kin_com), being called some 35 times a step from the paths, contacts and gravity. */
static inline void kin_point(const struct hand_pose *p, int seg, const double local_m[3], double world_m[3])
{
    const double x = local_m[0], y = local_m[1], z = local_m[2]; /* world_m is never local_m */
    if (seg < 0) {
        world_m[0] = x, world_m[1] = y, world_m[2] = z;
        return;
    }
    const double *o = p->seg[seg].origin_m, *R = p->seg[seg].R;
    world_m[0] = o[0] + R[0] * x + R[1] * y + R[2] * z;
    world_m[1] = o[1] + R[3] * x + R[4] * y + R[5] * z;
    world_m[2] = o[2] + R[6] * x + R[7] * y + R[8] * z;
}

/* Centre of mass of a segment (the middle of its axis). */
static inline void kin_com(const struct hand_model *m, const struct hand_pose *p, enum hs_segment s, double out_m[3])
{
    const double local[3] = {0.5 * m->seg[s].length_m, 0, 0};
    kin_point(p, (int)s, local, out_m);
}

/* The DoFs that move segment s are kin_dof_first(s) <= d < kin_dof_end(s): its digit's (DOFS_PER_DIGIT
 * each, three segments each), the proximal segment's two (flexion, adduction), then one per segment
 * distal to it. A range, not a table, so that the loops over a segment's DoFs run over those only: they
 * are in every Jacobian, velocity and moment of the step (inline here, as they are called ~100 times a
 * step from four files). */
static inline int kin_dof_first(enum hs_segment s) { return (int)s / 3 * DOFS_PER_DIGIT; }
static inline int kin_dof_end(enum hs_segment s) { return (int)s / 3 * DOFS_PER_DIGIT + (int)s % 3 + 2; }

/* Does DoF d move segment s? (same digit, and d's joint is proximal to or at s) */
static inline int kin_dof_moves(enum hs_dof d, enum hs_segment s)
{
    return (int)d >= kin_dof_first(s) && (int)d < kin_dof_end(s);
}

/* Generalised force of a force F (N) applied at world point x (m) on segment s:
 * Q[d] += axis_d . ((x - c_d) x F) for every DoF that moves s. */
void kin_force_to_moments(const struct hand_pose *p, enum hs_segment s, const double x_m[3], const double F_N[3],
                          double Q_Nm[DOF_COUNT]);

/* Generalised gravity moments at pose p (N m): sum over segments of the weight m_s g, applied at
 * the segment's centre of mass, through kin_force_to_moments. Computed here, once per pose, for
 * the dynamic step, the joint-space solve and the static residual alike. Overwrites Q. */
void kin_gravity_moments(const struct hand_model *m, const struct hand_pose *p, double Q_Nm[DOF_COUNT]);

/* Velocity of a world point x on segment s for joint velocities qd: sum over DoFs that move s of
 * qd_d axis_d x (x - c_d). */
void kin_point_velocity(const struct hand_pose *p, enum hs_segment s, const double x_m[3], const double qd[DOF_COUNT],
                        double v_out[3]);

#endif
