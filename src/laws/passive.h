/* passive.h: passive joint moments with hysteresis (docs/model.md, "Passive joint moments").
 * Pure functions: no ODE, no globals, no I/O. SI units (N m, rad, rad/s).
 *
 *   M(theta, omega) = (M_l + M_u)/2 + (M_l - M_u)/2 * g(omega) - B omega      g: visco.h
 *
 * M_l is the branch while the joint flexes (omega > 0), M_u while it extends. Each branch is a
 * difference of two exponentials about the rest angle, one for each end of the range:
 *   M_b(theta) = k_ext [exp(q_ext (theta_r - theta)) - 1] - k_flex [exp(q_flex (theta - theta_r)) - 1]
 * so that the mean moment is zero at the rest angle theta_r, negative (extending) above it and
 * positive below it. Dissipation requires M_l <= M_u at every angle.
 *
 * The loop term vanishes at the rest angle (both branches are zero there), so near rest the only
 * dissipation is the linear viscous term B omega: a Kelvin-Voigt damper in parallel with the elastic
 * curve. It replaces an earlier angle-independent loop half-width, which acted as Coulomb friction
 * (a moment of fixed size whatever the speed) and, on the light distal segments, damped away the
 * interaction-torque transients a fast flexion shows; Esteki & Mansour (J Biomech 29:443, 1996) found
 * no significant frictional effect in the index MCP's passive moment. */
#ifndef HANDSIM_PASSIVE_H
#define HANDSIM_PASSIVE_H

#include "error.h"
#include "hand.h"
#include "visco.h"

struct passive_branch {
    double k_flex_Nm;      /* scale of the exponential that resists flexion (>= 0) */
    double q_flex_per_rad; /* its rate (> 0) */
    double k_ext_Nm;       /* scale of the exponential that resists extension (>= 0) */
    double q_ext_per_rad;  /* its rate (> 0) */
};

struct passive_params {
    double rest_rad;              /* theta_r: mean moment is zero here */
    struct passive_branch load;   /* M_l, while flexing */
    struct passive_branch unload; /* M_u, while extending */
    struct visco_rate rate;       /* g(omega): r, v_unit (rad/s), v_lin (rad/s) */
    double viscous_Nm_s_per_rad;  /* B >= 0: linear viscous damping, at every angle */
};

struct passive_eval {
    double moment_Nm;            /* M(theta, omega) */
    double dM_dtheta_Nm_per_rad; /* partial derivatives, for the implicit step */
    double dM_domega_Nm_s_per_rad;
};

struct passive_eval passive_moment(const struct passive_params *p, double theta_rad, double omega_rad_per_s);

/* The angle-dependent parts of the law at angle theta: the mean branch and its slope, and the
 * half-width (M_l - M_u)/2 (<= 0) that multiplies g(omega).
 * passive_moment = mean + half g(omega) - viscous_Nm_s_per_rad omega. */
void passive_split(const struct passive_params *p, double theta_rad, double *mean_Nm, double *dmean_Nm_per_rad,
                   double *half_Nm);

/* ---- Added: data loading and the physical checks on a parameter set. ----------------------- */

/* The range of motion a row of scenes/hand/passive.tsv states for its level and DoF, in rad. */
struct passive_range {
    double min_rad;
    double max_rad;
};

/* Load scenes/hand/passive.tsv (format and sources in that file; table.h for the syntax):
 * one row per level (normal, intermediate, high) and DoF (hs_dof_name or hs_dof_short), angles
 * in degrees, converted here to rad. Every level x DoF must appear exactly once. Each row must be
 * finite, have k >= 0, q > 0, 0 <= r < 1, v_unit > 0, v_lin > 0, B >= 0, rom_min < rest < rom_max, and
 * dissipate (M_l <= M_u over its range, passive_dissipation_violation); the three levels must be
 * ordered (passive_order_violation). Errors name file, line and column. out[level][dof]. */
int passive_load(const char *path, struct passive_params out[PASSIVE_LEVEL_COUNT][DOF_COUNT], struct hs_error *err);
/* Same, from a table already read (its path names the messages). */
struct table;
int passive_load_table(const struct table *t, struct passive_params out[PASSIVE_LEVEL_COUNT][DOF_COUNT],
                       struct hs_error *err);
/* Same, and also returns each row's range of motion. */
int passive_load_ranges(const char *path, struct passive_params out[PASSIVE_LEVEL_COUNT][DOF_COUNT],
                        struct passive_range rom[PASSIVE_LEVEL_COUNT][DOF_COUNT], struct hs_error *err);

/* Rows of a file in passive.tsv's format that replace some DoFs of one hand (a scene's hand.passive_rows,
 * e.g. rows written by handsim fit-passive): any subset of the DoFs, each at most once; every row is
 * checked as passive_load checks a row (its level must be a known name, kept only as a record). The
 * ordering of levels is not checked: the rows describe one person, not a level. have[d] = 1 for each
 * DoF given; out[d] untouched for the others. */
int passive_load_rows(const char *path, struct passive_params out[DOF_COUNT], int have[DOF_COUNT],
                      struct hs_error *err);

/* Grid used by the checks below: every PASSIVE_CHECK_STEP_RAD from the start of a range, and its end.
 * 0.25 deg: the branches are sums of exponentials whose steepest scale (1/q, q < 10 per rad in the
 * shipped tables) is about 6 deg, so two of them cannot cross and cross back between grid points
 * unless they merely touch; a finer grid would cost more at every model load, where the check runs. */
#define PASSIVE_CHECK_STEP_RAD (0.25 * HS_DEG)

/* Dissipation: 1 and *theta_rad = the first grid angle in [min_rad, max_rad] where the loading
 * branch exceeds the unloading one (M_l > M_u beyond decimal round-off of the file), else 0. */
int passive_dissipation_violation(const struct passive_params *p, double min_rad, double max_rad, double *theta_rad);

/* Ordering of the levels ("high resists more than intermediate, which resists more than normal,
 * over the whole range"). For each DoF d, on the grid over range[d] (the normal level's range of
 * motion: the physiological one, the widest), with M0 the mean branch (omega = 0):
 *   STIFFNESS: k(theta) = -dM0/dtheta at the same angle satisfies k_normal <= k_inter <= k_high;
 *   MOMENT:    |M0(theta_r + delta)| about each level's own rest angle satisfies the same order for
 *              every offset delta that keeps all three angles inside range[d].
 * Returns 0 when ordered, else 1 and *v describing the first violation found. */
enum passive_order_kind { PASSIVE_ORDER_STIFFNESS, PASSIVE_ORDER_MOMENT };
struct passive_violation {
    int dof;   /* enum hs_dof */
    int level; /* the level that resists more than the next level up */
    enum passive_order_kind kind;
    double at_rad; /* the angle (STIFFNESS) or the offset delta (MOMENT) */
};
int passive_order_violation(const struct passive_params p[PASSIVE_LEVEL_COUNT][DOF_COUNT],
                            const struct passive_range range[DOF_COUNT], struct passive_violation *v);

#endif
