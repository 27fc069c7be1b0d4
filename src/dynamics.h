/* dynamics.h: the hand as an ODE multibody. The only module that includes <ode/ode.h>.
 *
 * Bodies: the six moving segments (solid cylinders, model.h) and, when the scene has one, a free
 * cylinder standing on a horizontal table. The palm is the static environment. Joints: universal
 * at the thumb CMC and index MCP (flexion axis fixed in the palm, adduction axis fixed in the
 * segment), hinges elsewhere, hard stops at the model's stop angles; a fused DoF is locked
 * (ODE stop with lo = hi).
 *
 * How custom forces enter the step (issue 3, item 7). Muscle and passive moments are stiff: the
 * passive exponentials, the muscles' series stiffness, the force-velocity term and the pad laws'
 * rate terms give time constants far below a millisecond on the distal phalanges, so an explicit
 * torque would need steps of ~10 us. Each DoF's moment is therefore linearised by the caller,
 *     Q(t + h) ~= Q0 - K * omega(t + h),       K = -(dQ/dtheta h + dQ/domega) > 0,
 * and handed to ODE as a velocity-motor row (an AMotor axis) with target c = Q0/K and constraint
 * force mixing cfm = 1/K: ODE's row satisfies omega_new = c - cfm * lambda, i.e. exactly
 * lambda = Q0 - K omega_new, solved together with the joints and contacts (a linearly implicit,
 * i.e. one-Newton-step backward Euler, treatment of the stiff terms). Where K is negligible the
 * moment is applied as a plain torque. Pad contacts use ODE contact joints the same way: the normal
 * row gets cfm = 1/k and a target such that lambda_n = F0 + k * (penetration rate at t + h), with
 * ODE's lambda_n >= 0 giving "no pulling" for free; the two friction rows are bounded by
 * +-mu F_n with a slip (cfm) that makes the friction ramp linearly from 0 to mu F_n over the
 * threshold velocity: the regularised Coulomb law of MODEL.md, solved implicitly.
 *
 * The rate terms of the viscoelastic laws, (M_l - M_u)/2 g(omega) for the joints and f2 g(rate) for
 * the pads, behave like dry friction: g is steep at rest and nearly constant (|v|^0.1) beyond it.
 * Linearised, they overshoot across zero velocity and make the distal joints chatter with period
 * two steps. They get rows of their own, the way ODE treats friction: target velocity 0, bounds
 * +-|f2 g(v)| (magnitude from the last step's speed, at least the value at the edge of g's linear
 * core) and cfm = 1/slope of that core. The solver then picks the direction implicitly: inside the
 * core the row is the core's linear damper, outside it the full hysteretic term opposing motion.
 * For a pad this row lies along the contact normal; ODE has no bilateral normal row, so it is the
 * friction row of a second contact joint whose own normal row is made inert. */
#ifndef HANDSIM_DYNAMICS_H
#define HANDSIM_DYNAMICS_H

#include "error.h"
#include "hand.h"
#include "model.h"

#define DYN_MAX_CONTACTS 16

enum dyn_object_kind { DYN_OBJECT_NONE, DYN_OBJECT_FIXED, DYN_OBJECT_FREE_CYLINDER };

struct dyn_object {                  /* the free cylinder (a fixed object needs no body) */
    enum dyn_object_kind kind;
    double radius_m, length_m, mass_kg;
    double centre_m[3];              /* initial centre of mass; the axis is along Z */
    double table_mu;                 /* table friction coefficient */
    double table_v_threshold_m_per_s;/* friction ramp width, as for the pads */
};

struct dyn_contact {                 /* one pad contact for the coming step */
    int seg;                         /* enum hs_segment: the body that carries the pad */
    int on_object;                   /* 1: against the free object; 0: against the world */
    double point_m[3];               /* where the force acts */
    double normal[3];                /* unit, from the object toward the segment */
    double F0_N;                     /* lambda_n = F0 + k * rate_new (rate = penetration rate) */
    double k_N_s_per_m;              /* > 0 */
    double friction_max_N;           /* mu F_n */
    double friction_slip;            /* m/s per N within the ramp: v_threshold / (mu F_n) */
    double hyst_max_N;               /* the pad's rate term f2 g: bound of its row (0: none) */
    double hyst_slope_N_s_per_m;     /* its slope in the linear core of g */
};

struct dyn_inputs {
    double Q0_Nm[DOF_COUNT];         /* linearised generalised moment at the start of the step */
    double K_Nm_s_per_rad[DOF_COUNT];/* its implicit slope, >= 0 */
    double hyst_max_Nm[DOF_COUNT];   /* the passive rate term (M_l - M_u)/2 g(omega): bound of its row */
    double hyst_slope_Nm_s_per_rad[DOF_COUNT]; /* its slope in the linear core of g */
    int ncontacts;
    struct dyn_contact contact[DYN_MAX_CONTACTS];
};

struct dyn_outputs {                 /* what the solver applied during the step */
    double joint_moment_Nm[DOF_COUNT];   /* the muscle+passive row force lambda (or the torque) */
    double contact_force_N[DYN_MAX_CONTACTS][3]; /* force on the segment, world frame */
};

struct dyn;

/* Build the world for model m (bodies at 0 deg, then joints, so ODE's zero angles are ours).
 * Checks ODE's double-precision configuration. Returns NULL with err filled on failure. */
struct dyn *dyn_create(const struct hand_model *m, const struct dyn_object *object,
                       struct hs_error *err);
void dyn_destroy(struct dyn *d);     /* accepts NULL */

/* Kinematic mode: place every segment at the posture q (rad) moving with qd (rad/s). */
void dyn_set_posture(struct dyn *d, const double q_rad[DOF_COUNT], const double qd_rad_s[DOF_COUNT]);
/* Read the 8 DoF angles and rates from the ODE state, in the model's convention. */
void dyn_get_coords(const struct dyn *d, double q_rad[DOF_COUNT], double qd_rad_s[DOF_COUNT]);
/* World pose of a segment (origin at its proximal joint centre, R row-major, columns = local axes). */
void dyn_segment_pose(const struct dyn *d, enum hs_segment s, double origin_m[3], double R[9]);
/* Free object's state: centre (m), yaw about Z (rad), linear (m/s) and angular (rad/s) velocity. */
void dyn_object_state(const struct dyn *d, double centre_m[3], double *yaw_rad, double vel_m_s[3],
                      double omega_rad_s[3]);

/* Advance by dt seconds with the given inputs. */
void dyn_step(struct dyn *d, const struct dyn_inputs *in, double dt_s, struct dyn_outputs *out);

/* Total mechanical energy of the segments (kinetic + gravitational potential, J), for tests. */
double dyn_energy(const struct dyn *d);

#endif
