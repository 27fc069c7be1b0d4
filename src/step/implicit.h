/* implicit.h: the stiff forces solved implicitly in joint space, so that ODE steps only the joints.
 *
 * Generalised velocities u = (the 8 joint rates, and for a free object its vx, vy, yaw rate).
 * Every custom force is linearised by the caller as "value now + slope x velocity at t + h":
 *   joints    Q_d = Q0_d - K_d u_d                 (d over every velocity: for the object's three,
 *                                                the table's friction; ODE applies that one itself)
 *   pads      lambda_n = F0 + k (J_n u),         J_n u = penetration rate at the contact
 *   friction  f_t = -D (J_t u) - f_off,          J_t u = tangential velocity, segment relative to object,
 *                                                D = c I + c_dir dir dir^T (positive definite)
 * With H the generalised mass matrix (from the segments' masses and inertias through the
 * kinematic Jacobians; the object's m, m, I_zz) and G the gravity moments, backward Euler on the
 * velocities gives one linear system,
 *   (H + h A) u_new = H u + h (b + G),
 *   A = diag(K) + sum k J_n^T J_n + sum J_t^T D J_t,   b = Q0 - sum J_n^T F0 - sum J_t^T f_off,
 * and the forces at u_new are what the step applies, as plain torques and forces, to ODE. ODE's
 * own step then moves the bodies with those forces and the joint constraints, and lands where the
 * solve predicted, up to the terms the prediction leaves out (gyroscopic and Coriolis terms, a
 * joint stop that engages during the step): those are not stiff, so leaving them explicit keeps
 * the scheme stable. A pad whose implicit normal force would pull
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
    int other_seg;                /* -1: against the object (or the world); else the segment of the other
                                        digit, whose point at point_m the velocities are taken relative to
                                        and which takes the opposite force */
    double point_m[3], normal[3]; /* normal: from the object (or other_seg) toward the segment */
    double F0_N, k_N_s_per_m;     /* normal force law, linearised */
    double friction_c_N_s_per_m;  /* friction damper (0: none), isotropic in the tangent plane */
    /* friction linearised about a slip direction dir (unit, tangent; zero vector: none): the force
     * -(c v_t + c_dir (dir . v_t) dir) - f_off dir, i.e. the tangent of a law that is not isotropic
     * about a sliding velocity */
    double friction_dir[3], friction_c_dir_N_s_per_m, friction_off_N;
};

struct implicit_out {
    double u_new[IMPLICIT_NU];
    double joint_moment_Nm[DOF_COUNT];          /* Q0 - K u_new */
    double force_N[IMPLICIT_MAX_CONTACTS][3];   /* on the segment; the object (or other_seg) gets the opposite */
    double normal_N[IMPLICIT_MAX_CONTACTS];     /* lambda_n at u_new (0 when dropped) */
    double rate_m_per_s[IMPLICIT_MAX_CONTACTS]; /* J_n u_new: penetration rate at the end of the step */
    int active[IMPLICIT_MAX_CONTACTS];
    double L[IMPLICIT_NU][IMPLICIT_NU]; /* the solve's matrix, then its Cholesky factor (lower
                                                    triangle, inside sys->first) */
    /* each contact's friction law in its tangent basis as the solve made it (D, offset), for
     * implicit_outputs: made once per solve, not again for its forces */
    double friction_D[IMPLICIT_MAX_CONTACTS][2][2], friction_off_N[IMPLICIT_MAX_CONTACTS][2];
};

/* The parts of the step's linear system that depend only on the state at the start of the step
 * (H, G, the contact Jacobians), so that the caller can solve it for several sets of coefficients
 * (the rate terms linearised afresh at each Newton iterate of the end-of-step velocities: sim.c). */
struct implicit_system {
    int n, nc;
    double H[IMPLICIT_NU][IMPLICIT_NU], u[IMPLICIT_NU], Hu[IMPLICIT_NU], G[DOF_COUNT];
    double Jn[IMPLICIT_MAX_CONTACTS][IMPLICIT_NU], Jt[IMPLICIT_MAX_CONTACTS][2][IMPLICIT_NU]; /* at nz only */
    double normal[IMPLICIT_MAX_CONTACTS][3], t1[IMPLICIT_MAX_CONTACTS][3], t2[IMPLICIT_MAX_CONTACTS][3];
    int nz[IMPLICIT_MAX_CONTACTS][IMPLICIT_NU], nnz[IMPLICIT_MAX_CONTACTS];
    int hfirst[IMPLICIT_NU], hlast[IMPLICIT_NU]; /* each row's first and last non-zero column of H */
    int first[IMPLICIT_NU];                      /* each row's envelope in the step's matrix: its first column that H or
                                        a contact can make non-zero (the thumb's and the index's rows meet
                                        only through the object's) */
};

/* G: the gravity moments at pose p (kin_gravity_moments). obj: the free object's state (NULL: no
 * free object; fixed objects have no DoFs). obj_axis NULL: the free cylinder's three velocities (vx, vy,
 * yaw rate); a unit vector: the pinch meter's one, its velocity along that axis (mass obj_mass_kg, no
 * gravity: the examiner holds its weight). Only seg, point_m and normal of c[] are read. Returns
 * -1 when nc > IMPLICIT_MAX_CONTACTS. Everything lives in sys and out, owned by the caller: no
 * state is kept here, so simulations can run in several threads. */
int implicit_prepare(const struct hand_model *m, const struct hand_pose *p, const double qd[DOF_COUNT],
                     const double G_Nm[DOF_COUNT], const struct object_state *obj, const double *obj_axis,
                     double obj_mass_kg, double obj_radius_m, int nc, const struct implicit_contact *c,
                     struct implicit_system *sys);

/* Solve the prepared system with these coefficients (the same contacts, in the same order, as
 * implicit_prepare saw; Q0 and K for each of the system's n velocities, the joint moments of
 * out for the DoFs). active_set: drop a pad whose linearised force would pull and solve again
 * (0: the caller's linearisation already holds the law at zero where it pulls). Returns -1 when
 * singular. */
int implicit_solve(const struct implicit_system *sys, const double Q0[IMPLICIT_NU], const double K[IMPLICIT_NU],
                   const int locked[DOF_COUNT], const struct implicit_contact *c, double dt, int active_set,
                   struct implicit_out *out);

/* implicit_solve in two halves: u_new, active, L and the friction laws only (the Newton iteration's
 * solves, whose forces only its last is asked for), and what u_new makes with these coefficients (joint
 * moments, contact rates, normal forces and force vectors, dropped contacts' zero), as implicit_solve
 * fills them. implicit_outputs takes the coefficients of the solve that filled out (its friction laws
 * are read from out). */
int implicit_solve_velocity(const struct implicit_system *sys, const double Q0[IMPLICIT_NU],
                            const double K[IMPLICIT_NU], const int locked[DOF_COUNT], const struct implicit_contact *c,
                            double dt, int active_set, struct implicit_out *out);
void implicit_outputs(const struct implicit_system *sys, const double Q0[IMPLICIT_NU], const double K[IMPLICIT_NU],
                      const struct implicit_contact *c, struct implicit_out *out);

/* The chord step of a modified Newton iteration, in place of implicit_solve_velocity: the system with
 * these coefficients (linearised at the iterate u_p; every contact active) has the residual
 * r = b - A u_p, and u_new = u_p + M^-1 r with M the matrix of the last implicit_solve_velocity on the
 * same sys and locked DoFs, whose factor out->L still holds: no matrix is assembled or factored. At the
 * iteration's fixed point r = 0 and u_new = u_p. rate_m_per_s and v_t_m_per_s: each contact's
 * penetration rate and world tangential velocity at u_p with its locked DoFs at zero, as the iteration
 * holds them (implicit_contact_rates, which the caller has made there already). Fills u_new, active and
 * the friction laws, as implicit_solve_velocity does (implicit_outputs then makes the forces at u_new
 * with these coefficients). */
void implicit_solve_chord(const struct implicit_system *sys, const double Q0[IMPLICIT_NU], const double K[IMPLICIT_NU],
                          const int locked[DOF_COUNT], const struct implicit_contact *c, double dt,
                          const double u_p[IMPLICIT_NU], const double *rate_m_per_s, const double (*v_t_m_per_s)[3],
                          struct implicit_out *out);

/* The step's inertial and gravity part of the potential whose minimiser is the backward-Euler
 * velocity, per unit time: (u - u0)^T H (u - u0) / (2 dt) - G . u (J/s). The caller adds its laws'
 * dissipation potentials to make a merit function for its iteration. */
double implicit_inertia_potential(const struct implicit_system *sys, const double u[IMPLICIT_NU], double dt);

/* Penetration rate J_n u and tangential velocity (world frame) J_t u of each prepared contact at
 * velocities u. */
void implicit_contact_rates(const struct implicit_system *sys, const double u[IMPLICIT_NU], double *rate_m_per_s,
                            double (*v_t_m_per_s)[3]);

#endif
