/* passive.h: passive joint moments with hysteresis (MODEL.md, "Passive joint moments").
 * Pure functions: no ODE, no globals, no I/O. SI units (N m, rad, rad/s).
 *
 *   M(theta, omega) = (M_l + M_u)/2 + (M_l - M_u)/2 * g(omega)         g: visco.h
 *
 * M_l is the branch while the joint flexes (omega > 0), M_u while it extends. Each branch is a
 * difference of two exponentials about the rest angle, one for each end of the range:
 *   M_b(theta) = k_ext [exp(q_ext (theta_r - theta)) - 1] - k_flex [exp(q_flex (theta - theta_r)) - 1]
 * so that the mean moment is zero at the rest angle theta_r, negative (extending) above it and
 * positive below it. Dissipation requires M_l <= M_u at every angle. */
#ifndef HANDSIM_PASSIVE_H
#define HANDSIM_PASSIVE_H

#include "visco.h"

struct passive_branch {
    double k_flex_Nm;            /* scale of the exponential that resists flexion (>= 0) */
    double q_flex_per_rad;       /* its rate (> 0) */
    double k_ext_Nm;             /* scale of the exponential that resists extension (>= 0) */
    double q_ext_per_rad;        /* its rate (> 0) */
};

struct passive_params {
    double rest_rad;             /* theta_r: mean moment is zero here */
    struct passive_branch load;  /* M_l, while flexing */
    struct passive_branch unload;/* M_u, while extending */
    struct visco_rate rate;      /* g(omega): r, v_unit (rad/s), v_lin (rad/s) */
};

struct passive_eval {
    double moment_Nm;            /* M(theta, omega) */
    double dM_dtheta_Nm_per_rad; /* partial derivatives, for the implicit step */
    double dM_domega_Nm_s_per_rad;
};

struct passive_eval passive_moment(const struct passive_params *p, double theta_rad,
                                   double omega_rad_per_s);

#endif
