/* export.h: the loaded hand written as a model for other engines (docs/export.md).
 *
 *   MuJoCo (MJCF): the same rigid bodies (mass, centre of mass, inertia of the solid cylinder each
 *   segment is in dynamics.c), joint frames and hard stops, the palm and the web space as geoms,
 *   capsules of the pads' radius, the passive law as joint stiffness, springref, damping and
 *   frictionloss, muscles as tendons (fixed tendons for the constant-moment-arm units, spatial tendons
 *   through two sites for the geometric ones) driven by actuators, a scene's object; with a run of the
 *   case (struct export_run), keyframes start and hold and the schedule as a CSV.
 *   OpenSim 4 (.osim): the same bodies and joints, Y up, with coordinates named as the angle columns of
 *   the trajectory.mot a run writes, the 15 units as Thelen2003Muscle on path points, the palm and the
 *   object; with a run, its neural inputs as a controls .sto.
 *
 * Neither writer needs the other engine: the files are plain text. Nothing here changes the model or
 * simulates: the run is taken by the caller (src/app/export_capture.c, through the study layer). */
#ifndef HANDSIM_EXPORT_H
#define HANDSIM_EXPORT_H

#include "env.h"
#include "error.h"
#include "model.h"
#include <stdio.h>

/* First line of every exported file: `handsim export` replaces a file that starts with it (an
 * earlier export) and refuses to overwrite anything else. */
#define EXPORT_SIGNATURE "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<!-- handsim export"
/* First line of the schedule CSV beside an MJCF. */
#define EXPORT_CSV_SIGNATURE "# handsim export"

/* One instant of a handsim run, as the exporters need it (the state struct of sim.h, reduced to what a
 * keyframe or a controls file holds). */
struct export_state {
    double t_s;
    double q_rad[DOF_COUNT], qd_rad_s[DOF_COUNT];
    double act[MUS_COUNT];   /* activation A */
    double alpha[MUS_COUNT]; /* the neural input applied from t_s on */
    double obj_centre_m[3];  /* the free object's centre (palm frame) */
    double obj_yaw_rad;
    double obj_vel_m_s[2], obj_omega_rad_s; /* its velocity in the table's plane and its spin */
    double pad_depth_m[PAD_COUNT], pad_normal_N[PAD_COUNT];
    double grip_N; /* sim_index_grip_N: the index segments' normal force on the object */
};

/* What a real handsim run of the exported case gives the exporters (cmd_export.c runs it through the
 * study layer; the exporters only write it). Every field is optional: have_* says which are set. */
#define EXPORT_SCHEDULE_MAX 4096
struct export_run {
    int have_start; /* the case's initial state (t = 0) */
    struct export_state start;
    int have_hold; /* the state at the start of the hold phase: the first step after
                                            which the free object stays below the rest speed */
    struct export_state hold;
    int have_range; /* the angles the run visits, per DoF (the passive fit's range) */
    double q_min_rad[DOF_COUNT], q_max_rad[DOF_COUNT];
    double act_max[MUS_COUNT];                     /* the largest activation each unit reaches in the run */
    double q_at_act_max_rad[MUS_COUNT][DOF_COUNT]; /* the posture where it does (first time) */
    int nsched;                                    /* the activation schedule: alpha from t on, piecewise linear */
    double sched_t_s[EXPORT_SCHEDULE_MAX];
    double sched_alpha[EXPORT_SCHEDULE_MAX][MUS_COUNT];
    double duration_s;
    char schedule_file[256]; /* MJCF: the CSV's name beside the XML ("" none) */
};

/* The passive law of one DoF as MuJoCo's linear spring-damper, M = -k (q - q_ref) - b qd: k and q_ref
 * the least-squares line through handsim's mean branch (the law at omega = 0) on a 0.25 deg grid over
 * [lo, hi], b the law's viscous B. The loop term H g(omega), H = (M_l - M_u)/2, becomes MuJoCo's joint
 * frictionloss |H| (a dry friction: a stiff damper near rest, bounded by |H| beyond, as g is linear below
 * v_lin and near +-1 above it); its largest |H| over the range is given with it. */
struct export_passive_fit {
    double lo_rad, hi_rad; /* the range fitted */
    double k_Nm_per_rad, ref_rad, b_Nm_s_per_rad;
    double max_err_Nm, rms_err_Nm; /* |fit - mean branch| over the range */
    double max_moment_Nm;          /* largest |mean branch| over the range, for scale */
    double max_loop_Nm;            /* largest |(M_l - M_u)/2| over the range */
    double frictionloss_Nm;        /* the loop term as MuJoCo's dry joint friction: |H| at the anchor
                                            (the hold), else the mean |H| over the range */
};
/* The range fitted for DoF d: the angles run visits and the rest angle (run NULL or without a range:
 * the rest angle +- EXPORT_PASSIVE_HALF_RANGE_RAD within the physiological range). */
#define EXPORT_PASSIVE_HALF_RANGE_RAD (20 * HS_DEG)
void export_passive_range(const struct hand_model *m, const struct export_run *run, int d, double *lo_rad,
                          double *hi_rad);
/* anchor_rad: NAN for the plain least-squares line; else the line through the law at that angle (the
 * hold's), with the least-squares slope. */
void export_passive_fit(const struct passive_params *p, double lo_rad, double hi_rad, double anchor_rad,
                        struct export_passive_fit *out);

/* The MJCF text of model m, with object env (NULL or ENV_NONE: none) and time step dt_s; run (NULL:
 * none) adds what a real run of the case gives: keyframes start and hold, the passive fit over the
 * angles it visits, the pads' depths at the hold, the schedule's CSV name. Returns HS_OK, or
 * HS_EINTERNAL when the stream fails. */
int export_mjcf(FILE *f, const struct hand_model *m, const struct environment *env, double dt_s,
                const struct export_run *run, const char *source, struct hs_error *err);

/* The schedule of run as CSV: a header "time_s,<unit>,...", then one row per knot (alpha from t on,
 * linear between knots). */
int export_schedule_csv(FILE *f, const struct export_run *run, const char *source, struct hs_error *err);

/* The OpenSim 4 model of m (with env's object when it is a cylinder, and Y up). */
int export_osim(FILE *f, const struct hand_model *m, const struct environment *env, const char *source,
                struct hs_error *err);
/* OpenSim's controls (.sto, the forward tool's format) of a run's neural inputs, one column per
 * muscle of export_osim, every knot of the schedule. */
#define EXPORT_STO_SIGNATURE "handsim export controls"
int export_osim_controls(FILE *f, const struct export_run *run, const char *source, struct hs_error *err);

/* The force law of unit u as exported to MuJoCo, F = A (g0 + g1 L) with the tendon length L (m), for A
 * the activation: g1 = -K1 (K1 the unit's series stiffness at full activation, Km Kt/(Km + Kt)) and
 * g0 = -K1 (e0 - L(0)), so that -F = A K1 e, handsim's static force at A = 1 (muscle.h). Negative:
 * MuJoCo's tendon force pulls when negative. */
void export_muscle_gain(const struct hand_model *m, int u, double *g0_N, double *g1_N_per_m);
/* The same, with the stiffness handsim has at activation A_op (0 < A_op <= 1) instead of at 1, and its
 * force-velocity term linearised at excess length e_op (m): F = A (K(A_op)/A_op) (e + C e_op de/dt), so
 * g2 = -(K(A_op)/A_op) C e_op multiplies the tendon's velocity. handsim's muscle gives A Km x_m (1 + C
 * dx_m/dt) with x_m -> e for a stiff tendon (muscle.h): exact in K at A = A_op, in the velocity term at
 * e = e_op and in the limit of a rigid tendon. g2_N_s_per_m may be NULL. */
void export_muscle_gain_at(const struct hand_model *m, int u, double A_op, double e_op_m, double *g0_N,
                           double *g1_N_per_m, double *g2_N_s_per_m);

/* v as the shortest decimal that reads back as exactly v (%.17g would write 0.025 as
 * 0.025000000000000001): the exported numbers are handsim's bit for bit and still readable. The text
 * lives in one of EXPORT_NUM_SLOTS buffers of the calling thread, reused in turn: enough for every
 * number of one printf call. */
#define EXPORT_NUM_SLOTS 32
const char *export_num(double v);

/* The command: handsim export --mjcf FILE | --osim FILE [SCENE [--case NAME]]. */
int export_main(int argc, char **argv, struct hs_error *err);

#endif
