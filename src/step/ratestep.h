/* ratestep.h: the step's rate terms (the viscoelastic g(v) of the passive moments and the pads,
 * and the smoothed Coulomb friction) evaluated at the end of the step, not at its start.
 *
 * The laws, in the parts that do not depend on the velocities they are evaluated at:
 *   joint d    Q = Q0 - K u - half g(u)                     (u: the joint rate at t + h)
 *   pad k      lambda_n = max(F0 + k_el s + f2 g(s), 0)       (s: the penetration rate at t + h)
 *   friction   |F_t| = mu lambda_n f(|v_t|), against v_t       (v_t: the tangential velocity at t + h)
 *   table      F_a = -clamp(c_a u_a, +-F_max,a)                (a: the free object's vx, vy, yaw rate)
 * Two linearisations of them: the secant one (each rate term as a damper of its secant at the
 * step's starting rates: the reference integrator's laws, and the start of the iteration), and
 * rate_newton, which solves the step's equations with the rate terms at the end of the step by
 * Newton's method (docs/model.md, "The dynamic integrator"; docs/design.md, "The implicit step"). */
#ifndef HANDSIM_RATESTEP_H
#define HANDSIM_RATESTEP_H

#include "implicit.h"
#include "model.h"
#include "visco.h"

/* env_contacts gives at most one contact per pad against the object, and the digit pairs */
#define RATE_MAX_CONTACTS ENV_MAX_CONTACTS

struct rate_terms {
    int ndof, ncontacts;
    double joint_Q0_Nm[DOF_COUNT];          /* muscle and elastic moments */
    double joint_K_Nm_s_per_rad[DOF_COUNT]; /* elastic and muscle slopes (without the rate term) */
    double joint_half_Nm[DOF_COUNT];        /* |(M_l - M_u)/2| */
    const struct visco_rate *joint_rate[DOF_COUNT];
    double joint_slope[DOF_COUNT];                /* visco_core_slope of joint_rate */
    double pad_F0_N[RATE_MAX_CONTACTS];           /* f1 */
    double pad_k_el_N_s_per_m[RATE_MAX_CONTACTS]; /* dt dF/dd */
    double pad_f2_N[RATE_MAX_CONTACTS];           /* |(f_l - f_u)/2| */
    const struct visco_rate *pad_rate[RATE_MAX_CONTACTS];
    double pad_slope[RATE_MAX_CONTACTS];
    /* the table's friction on the free object (env.h; NULL: no free object), whose velocities are
     * the system's three after the DoFs. ODE applies it to the object in the same step; solved here
     * with the pads, so that their forces are those of the object's motion as ODE will make it */
    const struct table_friction *table;
};

/* One set of linearised laws, "value now + slope x velocity at the end of the step": per DoF
 * Q = Q0 - K omega_new, per contact lambda_n = F0 + k (penetration rate) and friction a damper of
 * coefficient c. */
struct linear_coeffs {
    double Q0_Nm[DOF_COUNT], K_Nm_s_per_rad[DOF_COUNT];
    double F0_N[RATE_MAX_CONTACTS], k_N_s_per_m[RATE_MAX_CONTACTS], friction_c_N_s_per_m[RATE_MAX_CONTACTS];
};

/* The secant coefficients at the step's starting joint rates v, pad penetration rates rate,
 * tangential speeds slip and friction normal forces Fn. */
void rate_secant_coefficients(const struct hand_model *m, const struct rate_terms *rt, const double v[DOF_COUNT],
                              const double *rate, const double *slip, const double *Fn, struct linear_coeffs *lc);

/* What rate_newton's steps needed beyond its ordinary iteration (counts over a run; the residuals
 * of the last step that needed the hold, as rate_residual gives them). held: steps that had not
 * converged within the ordinary limit of solves and converged in the hold that follows it;
 * unconverged: steps that ended at the hold's limit too and kept their last solve. */
struct rate_stats {
    long held_steps, unconverged_steps;
    double residual_at_cap; /* of the solve the ordinary iteration ended with (what it would apply) */
    double residual_held;   /* of the solve the hold converged to */
    /* The check, for tests (0: off, every run's default): with check_tol > 0 every step is iterated a
     * second time to that tolerance of the convergence test (the ordinary one's is 1e-5), and the
     * largest difference of the step's result from it is kept: a pad's normal force relative to the
     * tight one (+ 0.01 N), a velocity (rad/s; the object's m/s). The step applies the ordinary result. */
    double check_tol;
    double iteration_tol; /* the convergence test's tolerance (0: the ordinary 1e-5); the check's own */
    long checked_steps;
    double check_force_rel, check_u;
    double check_force_rel_sum, check_u_sum; /* each checked step's largest, summed (their mean: / checked_steps) */
};

/* The step's velocities with every rate term at the end of the step, for the system sys prepared
 * with the contacts ic (seg, point and normal set; the laws' fields are written here): io gets
 * the last solve, whose forces are what the step applies. st (NULL: not kept) counts the steps
 * that needed the hold or did not converge. Returns -1 when a solve is singular. */
int rate_newton(const struct hand_model *m, const struct rate_terms *rt, const struct implicit_system *sys,
                const int locked[DOF_COUNT], struct implicit_contact *ic, double dt, const struct linear_coeffs *sec,
                struct implicit_out *io, struct rate_stats *st);

/* The largest relative imbalance of the step's equations at velocities u over the velocities not
 * locked, each law evaluated at u (ratestep.c gives the balance): 0 where u solves the step. */
double rate_residual(const struct hand_model *m, const struct rate_terms *rt, const struct implicit_system *sys,
                     const int locked[DOF_COUNT], double dt, const double u[IMPLICIT_NU]);

#endif
