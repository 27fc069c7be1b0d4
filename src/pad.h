/* pad.h: finger-pad normal force and smoothed Coulomb friction (docs/model.md, "Finger pads,
 * contact and friction"; seed paper Table 4). Pure functions: no ODE, no globals, no I/O.
 *
 *   F_n = f1(d) + f2(d) g(dd/dt),  f1 = (f_l + f_u)/2,  f2 = (f_l - f_u)/2,
 *   f_l = a_l exp(b_l d),  f_u = a_u exp(b_u d),  g: visco.h with r = 0.1, v_unit = 1 cm/s,
 * F_n >= 0, and F_n = 0 without penetration (d <= 0). d is the penetration of the object into
 * the pad (m, positive = overlap), dd/dt its rate (m/s, positive = pressing in).
 *
 * Friction: |F_t| = mu F_n STEP(|v_t|; 0, v_th), STEP(x) = x^2 (3 - 2x) on x = |v_t|/v_th in
 * [0, 1] (the STEP function of ADAMS), 1 above; direction opposite the tangential velocity. */
#ifndef HANDSIM_PAD_H
#define HANDSIM_PAD_H

#include "error.h"
#include "hand.h"
#include "visco.h"

struct pad_params {
    double a_l_N, b_l_per_m;     /* loading branch f_l = a_l exp(b_l d) */
    double a_u_N, b_u_per_m;     /* unloading branch */
    struct visco_rate rate;      /* r = 0.1, v_unit = 0.01 m/s */
};

struct pad_eval {
    double force_N;              /* F_n >= 0 */
    double dF_dd_N_per_m;        /* partial derivatives, for the implicit step (0 when F_n = 0) */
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

/* The smooth step h0 + (h1 - h0) x^2 (3 - 2x), x = (v - v0)/(v1 - v0) clamped to [0, 1]. */
double pad_step(double v, double v0, double h0, double v1, double h1);

/* Friction force on the pad, opposing the tangential relative velocity v_t (3-vector, m/s,
 * of the pad relative to the object, already projected on the contact plane). */
void pad_friction(double mu, double normal_N, double v_threshold_m_per_s, const double v_t[3],
                  double force_out[3]);

/* ---- Loaders (src/pad_load.c): data files -> SI parameters, converted here and only here. ---- */

/* Read a pad table (scenes/hand/pads.tsv: pad, a_l_N, b_l_per_cm, a_u_N, b_u_per_cm, r,
 * v_lin_cm_s, d_max_cm) into out[] in the order of enum hs_pad. Every pad exactly once;
 * positive finite coefficients; 0 < r <= 1; f_l >= f_u over 0..d_max (dissipation). Returns
 * HS_OK, or an input error naming file:line and column. */
int pad_load(const char *path, struct pad_params out[6], struct hs_error *err);

/* Same, and also the depth range d_max of each pad's fit (m) when d_max_m is not NULL: a
 * penetration beyond it is outside the data the fit came from. */
int pad_load_range(const char *path, struct pad_params out[PAD_COUNT], double d_max_m[PAD_COUNT],
                   struct hs_error *err);

/* Friction constants (scenes/hand/friction.tsv), SI. */
struct friction_params {
    double mu_pad;               /* pad on object, dimensionless */
    double mu_table;             /* free object on the table, dimensionless */
    double v_threshold_m_per_s;  /* STEP ramp width of the smoothed Coulomb law */
};

/* Read the one-row friction table (mu_pad, v_th_cm_s, mu_table). Errors as pad_load. */
int friction_load(const char *path, struct friction_params *out, struct hs_error *err);

#endif
