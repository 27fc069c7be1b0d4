/* sim.h: the state of one simulation and the step that advances it (docs/model.md, "The static
 * solver" and "The dynamic integrator"). A run owns a struct sim; the model is shared and const.
 *
 * Each step, from the state at time t, in sim.c along these seams:
 *   sources:         pose, paths, gravity moments (kin.h), passive and pad laws split into their
 *                    position-dependent parts, contacts: sim_sources_evaluate, which the static
 *                    residual (statics.h) shares
 *   muscles:         A <- exact step of dA/dt = (alpha - A)/tau; F, dF/de by backward Euler on
 *                    the muscle length (muscle.h)
 *   forces_linearise: per source and DoF a moment and its implicit slope (muscle Q = r F,
 *                    K = dt r^2 dF/de; passive mean branch, its slope, viscous B and the rate
 *                    term's half-width), per contact the normal law's force, stiffness and damping
 *                    and friction's normal force
 *   advance:         advance_joint_space (the default: the linearised laws solved implicitly in
 *                    joint space, implicit.h, their rate terms and friction evaluated at the end of
 *                    the step by Newton iterations, rate_newton, then applied to ODE as plain torques
 *                    and forces) or advance_ode_rows (the reference: the same laws handed to ODE as
 *                    constraint rows, sim.integrator). ODE steps the joints, stops and gravity; the
 *                    translation into ODE's terms is dynamics.c's. SIM_SECOND_ORDER composes three
 *                    of these first-order steps into a second-order one (scheme2.c).
 *   record_pads:     what was applied at the pads and its moments
 *   check_state:     a non-finite or runaway state ends the run with time, body and quantity.
 * Moments are kept per source (muscle, passive, contact, gravity) per DoF for the trajectory.
 * Nothing is kept outside struct sim: two simulations can run in two threads. */
#ifndef HANDSIM_SIM_H
#define HANDSIM_SIM_H

#include "env.h"
#include "kin.h"
#include "model.h"
#include "path.h"
#include "ratestep.h"

/* In dependency order: the state the next step starts from, the inputs the protocol sets between
 * steps, and the outputs the last step derived from them (never read by the step itself). */
struct hand_state {
    /* state */
    double t_s;
    double q_rad[DOF_COUNT], qd_rad_s[DOF_COUNT];
    double act[MUS_COUNT];  /* activation A */
    double xm_m[MUS_COUNT]; /* muscle stretch beyond slack, the muscle's own state */
    struct object_state obj;
    double object_yaw_rad;
    /* inputs */
    double alpha[MUS_COUNT]; /* neural input, 0..1 (set by the protocol) */
    /* derived outputs of the last step */
    double muscle_force_N[MUS_COUNT];
    double moment_muscle_Nm[DOF_COUNT]; /* per source, at the start of the last step */
    double moment_passive_Nm[DOF_COUNT];
    double moment_contact_Nm[DOF_COUNT]; /* from the contact forces the solver applied */
    double moment_gravity_Nm[DOF_COUNT];
    double pad_normal_N[PAD_COUNT]; /* normal and tangential force on each pad, last step */
    double pad_friction_N[PAD_COUNT];
    double pad_force_N[PAD_COUNT][3]; /* the force vector on the segment, world frame */
    double pad_point_m[PAD_COUNT][3];
    double pad_depth_m[PAD_COUNT];
    double digit_force_N[3];             /* the index's force on the thumb (the index takes its opposite) */
    double meter_thumb_N, meter_index_N; /* the pinch meter: normal forces on its thumb's and index's faces */
    double meter_pad_N[PAD_COUNT];       /* the pinch meter: each pad's normal force on it (which pads press) */
};

enum sim_integrator {
    SIM_JOINT_SPACE, /* the stiff forces solved implicitly in joint space (implicit.h): the default */
    SIM_ODE_ROWS,    /* the same forces as ODE constraint rows (dynamics.h): a reference, slower */
    SIM_SECOND_ORDER /* SIM_JOINT_SPACE's step composed into a second-order one (scheme2.c) */
};

struct dyn; /* the ODE world (dynamics.h), owned by the run */

struct sim {
    enum sim_integrator integrator;
    const struct hand_model *m;
    struct environment env;
    struct table_friction table; /* the free object's table friction (sim_init; constant) */
    /* g's slope in its linear core (visco_core_slope) per DoF and per pad, made by sim_init from the
     * model, which does not change during a run: one pow each per run, not per step */
    double joint_core_slope[DOF_COUNT], pad_core_slope[PAD_COUNT];
    /* the DoFs muscle u can have a moment arm about, muscle_dof_first[u] <= d < muscle_dof_end[u] (sim_init:
     * a constant arm's non-zero ones, a line's the DoFs that move its two ends): the step's sums over the
     * arms run over those only */
    signed char muscle_dof_first[MUS_COUNT], muscle_dof_end[MUS_COUNT];
    struct dyn *dyn;
    struct hand_state s;
    struct rate_stats rate_stats; /* the run's steps that needed rate_newton's hold (not state) */
};

/* The ODE object the run's environment asks for (the free cylinder with its table's friction, the
 * meter, or none), as sim_init builds it. */
struct dyn_object sim_dyn_object(const struct hand_model *m, const struct environment *env);

/* Start a run at posture q0 (rad, at rest) with all activations at alpha0 (NULL: 0) already in
 * steady state (A = alpha, muscles at their static length). */
int sim_init(struct sim *sim, const struct hand_model *m, const struct environment *env, const double q0_rad[DOF_COUNT],
             const double alpha0[MUS_COUNT], struct hs_error *err);
void sim_free(struct sim *sim);

/* Advance by dt. Returns HS_OK or HS_ENUMERIC with err naming time, body or DoF, quantity. */
int sim_step(struct sim *sim, double dt_s, struct hs_error *err);
/* The first-order step of SIM_JOINT_SPACE (or SIM_ODE_ROWS), whatever sim->integrator says of the
 * order: the stage the second-order scheme is built from. */
int sim_step_first_order(struct sim *sim, double dt_s, struct hs_error *err);
/* SIM_SECOND_ORDER's step (scheme2.c). */
int sim_step_second_order(struct sim *sim, double dt_s, struct hs_error *err);

/* A run's complete state: the hand's and the rigid bodies' (positions, orientations, velocities).
 * Restored into the same run (or one made by sim_init with the same model, environment and
 * integrator), the steps that follow are those the saved run takes after the save, bit for bit.
 * Saving is not quite read-only: ODE renormalises the orientations it is given, so the save sets
 * the run's bodies as a restore would (a change in the last bit of a quaternion at most, far below
 * anything physical), and the run and its restored copies go on from the same numbers. */
#define SIM_BODY_STATE_COUNT ((SEG_COUNT + 1) * 13)
struct sim_saved {
    struct hand_state s;
    double bodies[SIM_BODY_STATE_COUNT]; /* per segment, then the free object: position (m),
                                            quaternion, linear (m/s) and angular (rad/s) velocity */
};
void sim_get_state(struct sim *sim, struct sim_saved *out);
void sim_set_state(struct sim *sim, const struct sim_saved *in);
/* Back to the start, as sim_init with the run's model, environment and integrator. */
int sim_reset(struct sim *sim, const double q0_rad[DOF_COUNT], const double alpha0[MUS_COUNT], struct hs_error *err);

/* Every source's position-dependent evaluation at posture q (rates qd, NULL: at rest), once: the
 * pose, the muscle paths, the gravity moments, the passive law split into its mean branch, slope
 * and half-width, and the pad contacts against env (NULL or ENV_NONE: none) with the pad laws
 * split (env.h). The dynamic step and the static residual both start from it. */
struct hand_sources {
    struct hand_pose pose;
    struct path_eval paths;
    double gravity_Nm[DOF_COUNT];
    double passive_mean_Nm[DOF_COUNT], passive_dmean_Nm_per_rad[DOF_COUNT], passive_half_Nm[DOF_COUNT];
    int ncontacts;
    struct pad_contact contact[ENV_MAX_CONTACTS];
};
void sim_sources_evaluate(const struct hand_model *m, const struct environment *env, const double q_rad[DOF_COUNT],
                          const double qd_rad_s[DOF_COUNT], const struct object_state *obj, struct hand_sources *out);

/* The generalised gravity moment at pose q (N m), for reporting and statics (kin_gravity_moments). */
void sim_gravity_moments(const struct hand_model *m, const double q_rad[DOF_COUNT], double Q_Nm[DOF_COUNT]);

/* Grip force: the total normal force of the index finger's segments on the object (N). */
double sim_index_grip_N(const struct hand_state *s);

#endif
