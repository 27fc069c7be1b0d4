/* implicit.h: the stiff forces solved implicitly in joint space, so that ODE steps only the joints.
 *
 * Generalised velocities u = (the 8 joint rates, and for a free object its vx, vy, yaw rate).
 * Every custom force is linearised by the caller as "value now + slope x velocity at t + h":
 *   joints    Q_d = Q0_d - K_d u_d
 *   pads      lambda_n = F0 + k (J_n u),         J_n u = penetration rate at the contact
 *   friction  f_t = -c (J_t u),                  J_t u = tangential velocity, segment relative to object
 * With H the generalised mass matrix (from the segments' masses and inertias through the
 * kinematic Jacobians; the object's m, m, I_zz) and G the gravity moments, backward Euler on the
 * velocities gives one linear system,
 *   (H + h A) u_new = H u + h (b + G),
 *   A = diag(K) + sum k J_n^T J_n + sum c J_t^T J_t,   b = Q0 - sum J_n^T F0,
 * and the forces at u_new are what the step applies, as plain torques and forces, to ODE. ODE's
 * own step then moves the bodies with those forces and the joint constraints, and lands where the
 * solve predicted, up to the terms the prediction leaves out (gyroscopic and Coriolis terms, the
 * table's friction on the object, a joint stop that engages during the step): those are not stiff,
 * so leaving them explicit keeps the scheme stable. A pad whose implicit normal force would pull
 * is dropped and the system solved again (an active set). Locked DoFs (fused, or pressed into a
 * stop) are held at zero velocity in the prediction.
 * Why: as ODE constraint rows the same forces cost ODE's dense solver most of the step (the contact
 * rows join the thumb's and the index's islands); solved here they cost an 11 x 11 system. */
#ifndef HANDSIM_IMPLICIT_H
#define HANDSIM_IMPLICIT_H

#include "env.h"
#include "kin.h"
#include "model.h"

#define IMPLICIT_MAX_CONTACTS 16
#define IMPLICIT_NU (DOF_COUNT + 3)

struct implicit_contact {
    int seg;
    double point_m[3], normal[3];    /* normal: from the object toward the segment */
    double F0_N, k_N_s_per_m;        /* normal force law, linearised */
    double friction_c_N_s_per_m;     /* friction damper (0: none) */
};

struct implicit_out {
    double u_new[IMPLICIT_NU];
    double joint_moment_Nm[DOF_COUNT];           /* Q0 - K u_new */
    double gravity_Nm[DOF_COUNT];                /* G at the start of the step */
    double force_N[IMPLICIT_MAX_CONTACTS][3];    /* on the segment; the object gets the opposite */
    int active[IMPLICIT_MAX_CONTACTS];
};

/* obj: the free object's state (NULL: no free object; fixed objects have no DoFs). */
int implicit_solve(const struct hand_model *m, const struct hand_pose *p, const double qd[DOF_COUNT],
                   const struct object_state *obj, double obj_mass_kg, double obj_radius_m,
                   const double Q0[DOF_COUNT], const double K[DOF_COUNT], const int locked[DOF_COUNT],
                   int nc, const struct implicit_contact *c, double dt, struct implicit_out *out);

#endif
