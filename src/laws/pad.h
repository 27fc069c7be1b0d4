/* pad.h: finger-pad normal force and smoothed Coulomb friction (docs/model.md, "Finger pads,
 * contact and friction"; seed paper Table 4). Pure functions: no ODE, no globals, no I/O.
 *
 *   F_n = f1(d) + f2(d) g(dd/dt),  f1 = (f_l + f_u)/2,  f2 = (f_l - f_u)/2,
 *   f_l = a_l exp(b_l d),  f_u = a_u exp(b_u d),  g: visco.h with r = 0.1, v_unit = 1 cm/s,
 * F_n >= 0, and F_n = 0 without penetration (d <= 0). d is the penetration of the object into
 * the pad (m, positive = overlap), dd/dt its rate (m/s, positive = pressing in).
 *
 * Friction: |F_t| = mu F_n f(|v_t|), f = x = |v_t|/v_th for x <= 1/2, x^2 (3 - 2x) (the STEP function of
 * ADAMS) for 1/2 < x < 1, 1 above; direction opposite the tangential velocity (pad_friction). */
#ifndef HANDSIM_PAD_H
#define HANDSIM_PAD_H

#include "error.h"
#include "hand.h"
#include "visco.h"

struct pad_params {
    double a_l_N, b_l_per_m; /* loading branch f_l = a_l exp(b_l d) */
    double a_u_N, b_u_per_m; /* unloading branch */
    struct visco_rate rate;  /* r = 0.1, v_unit = 0.01 m/s */
};

struct pad_eval {
    double force_N;       /* F_n >= 0 */
    double dF_dd_N_per_m; /* partial derivatives, for the implicit step (0 when F_n = 0) */
    double dF_drate_N_s_per_m;
};

struct pad_eval pad_force(const struct pad_params *p, double depth_m, double rate_m_per_s);

/* The depth-dependent parts of the law at depth d, the pad's counterpart of passive_split: the
 * mean branch f1 and the half-width f2 = (f_l - f_u)/2 that multiplies g(rate) (held at 0 beyond the
 * depth where the fitted branches cross: pad.c), and their
 * slopes. Evaluated once per contact and step (the exponentials are the cost), then the force at
 * any rate is pad_force_split. All zero for d <= 0; NaN propagates from a NaN depth. */
struct pad_split {
    double f1_N, df1_dd_N_per_m;
    double f2_N, df2_dd_N_per_m;
};
struct pad_split pad_split(const struct pad_params *p, double depth_m);

/* The law at a rate from its split parts: pad_force(p, d, rate) == pad_force_split(p, &pad_split(p, d),
 * rate) bit for bit (the same operations in the same order). */
struct pad_eval pad_force_split(const struct pad_params *p, const struct pad_split *sp, double rate_m_per_s);
/* pad_force_split with the rate law's core slope given, core_slope = visco_core_slope(&p->rate) (made once
 * per run by the step): the same values, without visco_g's pow for the slope in its linear core. */
struct pad_eval pad_force_split_core(const struct pad_params *p, const struct pad_split *sp, double rate_m_per_s,
                                     double core_slope);

/* The smooth step h0 + (h1 - h0) x^2 (3 - 2x), x = (v - v0)/(v1 - v0) clamped to [0, 1]. */
double pad_step(double v, double v0, double h0, double v1, double h1);

/* Friction's shape f(|v_t|) in [0, 1], |F_t| = mu F_n f against the pad's tangential velocity v_t
 * relative to the object: the line |v_t|/v_th up to v_th/2, the STEP cubic x^2 (3 - 2x) (x = |v_t|/v_th)
 * from there to v_th, 1 beyond (pad.c says why). *df_s_per_m: df/d|v_t|; *psi_m_per_s: the integral of f
 * from 0 to |v_t| (the dissipation potential per unit mu F_n). This is the law the step runs. */
double pad_friction_above_core(double speed_m_per_s, double v_threshold_m_per_s, double *df_s_per_m,
                               double *psi_m_per_s); /* pad_friction for |v_t| > v_th/2 (pad.c) */
/* Inline (as pad_friction_tangent), its linear core here: the Newton iterations evaluate friction at
 * every pressing pad and iterate, ~14 times a step, most of them below v_th/2. */
static inline double pad_friction(double speed_m_per_s, double v_threshold_m_per_s, double *df_s_per_m,
                                  double *psi_m_per_s)
{
    const double vth = v_threshold_m_per_s, x = speed_m_per_s / vth;
    if (x <= 0.5) {
        *df_s_per_m = 1 / vth, *psi_m_per_s = 0.5 * vth * x * x;
        return x;
    }
    return pad_friction_above_core(speed_m_per_s, v_threshold_m_per_s, df_s_per_m, psi_m_per_s);
}

/* The friction force linearised about a slip v_t (its speed and shape f, f' from pad_friction), for the
 * implicit step: F_t(u) ~ -(c u + c_dir e (e.u) + off e), e = dir = v_t/|v_t|; in the linear core
 * (|v_t| <= v_th/2) the plain damper c = mu_n/v_th, dir the zero vector. mu_n_N = mu F_n. */
struct pad_friction_lin {
    double c_N_s_per_m;     /* isotropic damper in the contact plane */
    double dir[3];          /* slip direction e (unit; zero vector: none) */
    double c_dir_N_s_per_m; /* extra damper along e */
    double off_N;           /* offset along e */
};
/* F_t(u) = -mu_n f(|u|) u/|u| about u = v_t, e = v_t/|v_t|: its tangent is
 * mu_n (f/|v| (I - e e^T) + f' e e^T), written c I + c_dir e e^T with c = mu_n f/|v| and
 * c_dir = mu_n (f' - f/|v|), and the offset off = mu_n (f - f' |v|) along e, so that
 * F_t(u) ~ -(c u + c_dir e (e.u) + off e), which at u = v_t is -mu_n f e. In the linear core
 * (|v| <= v_th/2, f = |v|/v_th) the law is the damper c = mu_n / v_th itself, with no direction. */
static inline void pad_friction_tangent(double mu_n_N, double v_threshold_m_per_s, const double v_t[3],
                                        double speed_m_per_s, double f, double df_s_per_m, struct pad_friction_lin *out)
{
    const double speed = speed_m_per_s, vth = v_threshold_m_per_s;
    out->dir[0] = out->dir[1] = out->dir[2] = 0;
    out->c_dir_N_s_per_m = out->off_N = 0;
    if (speed <= 0.5 * vth) {
        out->c_N_s_per_m = mu_n_N / vth;
        return;
    }
    for (int i = 0; i < 3; i++) out->dir[i] = v_t[i] / speed;
    out->c_N_s_per_m = mu_n_N * f / speed;
    out->c_dir_N_s_per_m = mu_n_N * (df_s_per_m - f / speed);
    out->off_N = mu_n_N * (f - df_s_per_m * speed);
}

/* ---- Loaders (src/model/pad_load.c): data files -> SI parameters, converted here and only here. ---- */

/* Read a pad table (scenes/hand/pads.tsv: pad, a_l_N, b_l_per_cm, a_u_N, b_u_per_cm, r,
 * v_lin_cm_s, d_max_cm) into out[] in the order of enum hs_pad. Every pad exactly once;
 * positive finite coefficients; 0 < r <= 1; f_l >= f_u over 0..d_max (dissipation). Returns
 * HS_OK, or an input error naming file:line and column. */
int pad_load(const char *path, struct pad_params out[6], struct hs_error *err);

/* Same, and also the depth range d_max of each pad's fit (m) when d_max_m is not NULL: a
 * penetration beyond it is outside the data the fit came from. */
int pad_load_range(const char *path, struct pad_params out[PAD_COUNT], double d_max_m[PAD_COUNT], struct hs_error *err);

/* Friction constants (scenes/hand/friction.tsv), SI. */
struct friction_params {
    double mu_pad;              /* pad on object, dimensionless */
    double mu_table;            /* free object on the table, dimensionless */
    double v_threshold_m_per_s; /* STEP ramp width of the smoothed Coulomb law */
};

/* Read the one-row friction table (mu_pad, v_th_cm_s, mu_table). Errors as pad_load. */
int friction_load(const char *path, struct friction_params *out, struct hs_error *err);

#endif
