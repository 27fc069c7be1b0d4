/* statics.h: the equilibrium posture under constant activations, found directly (docs/model.md,
 * "Simulation modes": static). At rest (omega = 0, muscle velocity 0) every source takes its
 * static form: muscles F = K e (muscle.h), passive moments the mean branch M(theta, 0), pads the
 * mean branch f1(d) along the normal, friction none (it is indeterminate at rest: any tangential
 * force within mu F_n holds, and we take the one that a frictionless contact needs, zero).
 * The residual
 *     R(q) = sum_u r_u(q) F_u(q) + M_pas(q) + Q_grav(q) + Q_pad(q)
 * is driven to zero over the DoFs that are not fused, by damped Newton on a finite-difference
 * Jacobian with a backtracking line search, with the hard stops as bounds (a DoF pressed into a
 * stop stays there). A dynamic run held at the same activations settles to the same posture.
 * The residual starts from the same per-source evaluation as the dynamic step (sim_sources_evaluate:
 * pose, paths, gravity moments, the passive law's mean branch, the pad contacts), at rest. */
#ifndef HANDSIM_STATICS_H
#define HANDSIM_STATICS_H

#include "env.h"
#include "model.h"

struct static_result {
    double q_rad[DOF_COUNT];
    double residual_Nm; /* max |R| over the free DoFs not held by a stop */
    int iterations;
    int converged;
    double muscle_force_N[MUS_COUNT];
    double pad_normal_N[PAD_COUNT];
    double grip_N;        /* index pads' total normal force */
    double meter_thumb_N; /* ENV_METER: the normal forces on the meter's thumb and index faces (N); */
    double meter_index_N; /* they agree at the meter's balance along its slide, which a static solve
                                    with the meter held where it is does not impose (0 for other objects) */
};

/* Residual at posture q for activations A (pure; exposed for tests). pad_normal_N (may be NULL): each
 * pad's normal force on the object; a contact between the digits (env->digit_contact) acts on both
 * digits, +F on the thumb's segment and -F on the index's at the same point, and is not in it. */
void statics_residual(const struct hand_model *m, const struct environment *env, const double act[MUS_COUNT],
                      const double q_rad[DOF_COUNT], double R_Nm[DOF_COUNT], double pad_normal_N[PAD_COUNT]);

/* 1 when a thumb DoF's motion can change an index DoF's residual or the other way round: a contact between
 * the digits, or an active unit that crosses both (a line from one digit to the other, DI1t; or constant arms
 * on both). Otherwise each digit's rows of the residual depend on its own DoFs alone, bit for bit, and the
 * solve's finite-difference Jacobian moves a DoF of each digit in one evaluation (statics.c, fd_jacobian). */
int statics_digits_coupled(const struct hand_model *m, const struct environment *env, const double act[MUS_COUNT]);

/* Solve from the initial guess q0. Returns HS_OK (check ->converged) or HS_ENUMERIC when the
 * residual is not finite. */
int statics_solve(const struct hand_model *m, const struct environment *env, const double act[MUS_COUNT],
                  const double q0_rad[DOF_COUNT], struct static_result *out, struct hs_error *err);

/* As statics_solve, and when that does not converge and a converged solution (from_act,
 * from_q: its activations and posture; from_act NULL: none) is at hand, by continuation from it:
 * the activations moved from from_act to act in steps, each solve from the last converged
 * posture, a step that fails halved. Why: far from its answer Newton on the exponential pad and
 * passive laws can stall (residuals of 1e-3 N m and more in palmar_fixed variants); near a
 * converged neighbour it converges. When neither reaches the tolerance, out holds whichever
 * posture is closer to balance at act, with converged = 0. Returns as statics_solve. */
int statics_solve_continued(const struct hand_model *m, const struct environment *env, const double act[MUS_COUNT],
                            const double q0[DOF_COUNT], const double from_act[MUS_COUNT],
                            const double from_q[DOF_COUNT], struct static_result *out, struct hs_error *err);

/* The continuation alone: from the converged solution (from_act, from_q) to act as above; when a
 * step cannot be made (8 halvings of 1/8 of the way), the solve at act from the last converged
 * posture. */
int statics_continue(const struct hand_model *m, const struct environment *env, const double act[MUS_COUNT],
                     const double from_act[MUS_COUNT], const double from_q[DOF_COUNT], struct static_result *out,
                     struct hs_error *err);

/* The balance with the object at its place, reached by continuation in the object's position: the
 * object is first moved along the unit vector `away` until no pad touches it at the posture q_free
 * (the hand's balance without it), then brought back in steps of at most 1 mm, each balance solved
 * from the last. Why: an object placed where the free hand already is starts the pads centimetres
 * deep, where the exponential pad law gives moments of 1e12 N m and Newton has no basin; brought
 * in step by step, it pushes the segments aside as a real object would. *short_m: how far from its
 * place the last balance was (0: it balanced there); short of it, out is the solve at the place
 * from the last balance (converged or not). Returns as statics_solve. */
int statics_solve_object_continued(const struct hand_model *m, const struct environment *env,
                                   const double act[MUS_COUNT], const double q_free[DOF_COUNT], const double away[3],
                                   struct static_result *out, double *short_m, struct hs_error *err);

/* The meter's balance: a meter (ENV_METER) is free along its axis, so at rest its two faces carry the same
 * force. From the meter at env's centre, the meter is moved along its axis (bracketed by doubling moves up
 * to 3 cm, then bisected) to where the hand's balance (statics_solve, each from the last converged posture)
 * gives faces within 0.1 % of each other. *offset_m: the meter's move along its axis (toward the thumb);
 * out is the hand's balance there, converged = 0 when no such place was found within 3 cm (a digit gives
 * way entirely) or a balance failed. Returns as statics_solve. */
int statics_solve_meter(const struct hand_model *m, const struct environment *env, const double act[MUS_COUNT],
                        const double q0[DOF_COUNT], struct static_result *out, double *offset_m, struct hs_error *err);

#endif
