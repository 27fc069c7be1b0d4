/* dynamics.h: the hand as an ODE multibody. The only module that includes <ode/ode.h>.
 *
 * Bodies: the six moving segments (solid cylinders, model.h) and, when the scene has one, a free
 * cylinder standing on a horizontal table. The palm is the static environment. Joints: universal
 * at the thumb CMC and index MCP (flexion axis fixed in the palm, adduction axis fixed in the
 * segment), hinges elsewhere, hard stops at the model's stop angles; a fused DoF is locked
 * (ODE stop with lo = hi).
 *
 * Custom forces enter the step in one of two ways. The default (sim.c with implicit.h) solves them
 * implicitly in joint space and passes them here as plain torques and point forces (dyn_step_forces).
 * The reference, described below, hands them to ODE as constraint rows (dyn_step_rows); the
 * translation of the linearised laws into ODE's terms (motor rows, contact joints, cfm, erp, slip)
 * is made here and nowhere else.
 * How the reference works. Muscle and passive moments are stiff: the
 * passive exponentials, the muscles' series stiffness seen through the force-velocity term, the pad
 * laws and the regularised friction give time constants far below a millisecond on the distal
 * phalanges, so explicit torques would need steps of ~10 us. Each force is therefore linearised by
 * the caller about the current state into "value now + slope x velocity at the end of the step",
 * and handed to ODE as a constraint row whose constraint force mixing (cfm) is 1/slope: ODE's row
 * satisfies v_new = c - cfm lambda, i.e. lambda = c/cfm - v_new/cfm, solved together with the
 * joints and the other rows. This is a linearly implicit (one Newton step of backward Euler)
 * treatment, unconditionally stable for the dissipative and restoring terms.
 *  - Per DoF, the muscle and passive moments: an AMotor axis, lambda = Q0 - K omega_new.
 *    K = dt x (stiffness) + (damping). Unbounded (fmax = infinity), so ODE factorises these rows
 *    directly with the joints instead of pivoting them one by one in its LCP.
 *  - Per pad contact, the normal force: an ODE contact joint's normal row with cfm = 1/k and a
 *    target such that lambda_n = F0 + k (penetration rate at t + h); ODE's lambda_n >= 0 gives
 *    "no pulling" for free.
 *  - Friction: the contact joint's two friction rows as dampers (slip = cfm), unbounded.
 * The rate terms of the viscoelastic laws, (M_l - M_u)/2 g(omega) and f2 g(rate), and Coulomb
 * friction are nearly sign functions of velocity. Linearised about the current velocity they
 * overshoot across zero and chatter. The caller therefore writes each as a damper whose coefficient
 * is the law's secant at the last step's speed, c = |F(v_prev)| / |v_prev| (capped by the slope at
 * the edge of the law's linear core): the direction is implicit (a backward-Euler damper cannot
 * overshoot through zero), the magnitude lags one step, and the static limit is unchanged. This is
 * the reference integrator's treatment only: the lag sustains a three-step cycle of the pad forces
 * in a held grasp, which the default integrator avoids by iterating the laws to the end of the step
 * (sim.c, rate_newton). */
#ifndef HANDSIM_DYNAMICS_H
#define HANDSIM_DYNAMICS_H

#include "env.h"
#include "error.h"
#include "hand.h"
#include "model.h"

#define DYN_MAX_CONTACTS 16

enum dyn_object_kind { DYN_OBJECT_NONE, DYN_OBJECT_FIXED, DYN_OBJECT_FREE_CYLINDER, DYN_OBJECT_METER };

struct dyn_object { /* the free cylinder or the meter (a fixed object needs no body) */
    enum dyn_object_kind kind;
    double radius_m, length_m, mass_kg; /* the meter: length_m its thickness */
    double axis[3];                     /* the meter: its slide (a slider joint to the world; no gravity) */
    double centre_m[3];                 /* initial centre of mass; the axis is along Z */
    struct table_friction table;        /* the table's friction on its base (env_table_friction) */
};

struct dyn_contact {             /* one pad contact for the coming step */
    int seg;                     /* enum hs_segment: the body that carries the pad */
    int on_object;               /* 1: against the free object; 0: against the world */
    int other_seg;               /* >= 0: against that segment (the other digit) instead */
    double point_m[3];           /* where the force acts */
    double normal[3];            /* unit, from the object toward the segment */
    double F0_N;                 /* lambda_n = F0 + k * rate_new (rate = penetration rate) */
    double k_N_s_per_m;          /* > 0 */
    double friction_c_N_s_per_m; /* friction damper coefficient; 0: no friction (ODE's slip is 1/c) */
};

struct dyn_force { /* a plain force applied at a point for the coming step */
    int seg;       /* enum hs_segment */
    int on_object; /* 1: the opposite force acts on the free object */
    int other_seg; /* >= 0: the opposite force acts on that segment instead */
    double point_m[3];
    double force_N[3]; /* on the segment */
};

struct dyn_inputs {
    double Q0_Nm[DOF_COUNT];          /* linearised generalised moment at the start of the step */
    double K_Nm_s_per_rad[DOF_COUNT]; /* its implicit slope, >= 0 (0: a plain torque) */
    int ncontacts;                    /* constraint-row contacts (dyn_step_rows) */
    struct dyn_contact contact[DYN_MAX_CONTACTS];
    int nforces; /* plain point forces */
    struct dyn_force force[DYN_MAX_CONTACTS];
};

struct dyn_outputs {                             /* what the solver applied during the step */
    double contact_force_N[DYN_MAX_CONTACTS][3]; /* force on the segment, world frame */
};

struct dyn;

/* Build the world for model m (bodies at 0 deg, then joints, so ODE's zero angles are ours).
 * Checks ODE's double-precision configuration. Returns NULL with err filled on failure. */
struct dyn *dyn_create(const struct hand_model *m, const struct dyn_object *object, struct hs_error *err);
void dyn_destroy(struct dyn *d); /* accepts NULL */

/* Kinematic mode: place every segment at the posture q (rad) moving with qd (rad/s). */
void dyn_set_posture(struct dyn *d, const double q_rad[DOF_COUNT], const double qd_rad_s[DOF_COUNT]);
/* Read the 8 DoF angles and rates from the ODE state, in the model's convention. */
void dyn_get_coords(const struct dyn *d, double q_rad[DOF_COUNT], double qd_rad_s[DOF_COUNT]);
/* World pose of a segment (origin at its proximal joint centre, R row-major, columns = local axes). */
void dyn_segment_pose(const struct dyn *d, enum hs_segment s, double origin_m[3], double R[9]);
/* Free object's state: centre (m), yaw about Z (rad), linear (m/s) and angular (rad/s) velocity. */
void dyn_object_state(const struct dyn *d, double centre_m[3], double *yaw_rad, double vel_m_s[3],
                      double omega_rad_s[3]);

/* Advance by dt seconds with the given inputs (rows, torques and forces, all as given). */
void dyn_step(struct dyn *d, const struct dyn_inputs *in, double dt_s, struct dyn_outputs *out);

/* The default integrator's step: the solved joint moments as plain torques and the solved pad
 * forces at their points (on the segment; the opposite on the free object when on_object). */
void dyn_step_forces(struct dyn *d, const double joint_moment_Nm[DOF_COUNT], int nforces, const struct dyn_force *force,
                     double dt_s);

/* The bodies' velocities made consistent with the joints at their present positions, as the
 * impulse through the joints that changes the kinetic energy least (one ODE step of 1e-8 s with no
 * force, no gravity and no error reduction; a stop holds a velocity into it at zero). After a
 * posture is set with velocities it does not fit (sim's second-order step: the velocities of ODE's
 * step, tangent where that step began), this is the centripetal impulse ODE's next step would
 * apply, whose reaction through the chain is the interaction torque. Positions move by 1e-8 s x
 * velocity: the caller places them again. */
void dyn_project_velocities(struct dyn *d);

/* The reference integrator's step: per DoF the moment Q0 - K omega_new as a motor row, per contact
 * the normal force F0 + k (penetration rate) as a contact joint's normal row and friction as its
 * damper rows. contact_force_N: what the solver applied, on the segment, world frame. */
void dyn_step_rows(struct dyn *d, const double Q0_Nm[DOF_COUNT], const double K_Nm_s_per_rad[DOF_COUNT], int ncontacts,
                   const struct dyn_contact *contact, double dt_s, double contact_force_N[][3]);

/* The bodies' full state (position, orientation quaternion, linear and angular velocity of every
 * segment and of the free object, 13 numbers each), so that a run can be saved and resumed. ODE
 * keeps its rotation matrix as a function of the quaternion, and renormalises a quaternion it is
 * given (which can move its last bit): saving therefore also sets the world to the saved state, as
 * restoring it does, and from then on the run and any restored copy step from the same numbers. */
#define DYN_BODY_STATE_COUNT ((SEG_COUNT + 1) * 13)
void dyn_save_bodies(struct dyn *d, double state[DYN_BODY_STATE_COUNT]);
void dyn_set_bodies(struct dyn *d, const double state[DYN_BODY_STATE_COUNT]);

/* Run fn(ctx) so that a failed check inside ODE (whose handlers would otherwise end the process)
 * returns HS_EINTERNAL with ODE's message in err instead: the library's entry points call the
 * dynamics through this. fn's own status otherwise. A world ODE failed inside must not be used again
 * except to destroy it. Nested calls unwind to the innermost. */
int dyn_guarded(int (*fn)(void *ctx), void *ctx, struct hs_error *err);

/* Total mechanical energy of the segments (kinetic + gravitational potential, J), for tests. */
double dyn_energy(const struct dyn *d);

#endif
