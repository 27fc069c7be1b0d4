/* pad.c: finger-pad normal force and smoothed Coulomb friction (see pad.h).
 *
 * Normal force, seed paper Table 4 and docs/model.md "Finger pads":
 *   F_n = f1(d) + f2(d) g(dd/dt),  f1 = (f_l + f_u)/2,  f2 = (f_l - f_u)/2,
 *   f_l = a_l exp(b_l d),  f_u = a_u exp(b_u d).
 * The paper fits in cm and cm/s. The parameters arrive in SI (pad_load converts them once:
 * b per m = 100 x b per cm, v_unit = 0.01 m/s), so d and dd/dt are used here in m and m/s as
 * they come, and a_l exp(b_l d) is the same number in either unit system.
 *
 * As printed, the law does not vanish at first contact: at d = 0+ it gives about
 * (a_l + a_u)/2, 0.03-0.05 N, against 0 for d <= 0. We keep the paper's law (docs/model.md: "no
 * force without penetration"); the jump is small next to grasp forces of several N, but it
 * is a step in force that an integrator sees once per contact onset.
 *
 * Friction, docs/model.md "Friction": |F_t| = mu F_n f(|v_t|) against v_t, f the line |v_t|/v_th
 * below half the threshold and the ADAMS STEP cubic above it (pad_friction), the law the step runs
 * (src/step/ratestep.c evaluates it and its tangent here, at the end of the step). */
#include "pad.h"
#include <math.h>

struct pad_split pad_split(const struct pad_params *p, double depth_m)
{
    struct pad_split sp = {0.0, 0.0, 0.0, 0.0};
    /* "<=" rather than "!(>)": a NaN depth must propagate as NaN so the run's finiteness
     * check catches it, instead of being silently read as "no contact". */
    if (depth_m <= 0.0) return sp;
    double f_l = p->a_l_N * exp(p->b_l_per_m * depth_m);
    double f_u = p->a_u_N * exp(p->b_u_per_m * depth_m);
    sp.f1_N = 0.5 * (f_l + f_u), sp.f2_N = 0.5 * (f_l - f_u);
    sp.df1_dd_N_per_m = 0.5 * (p->b_l_per_m * f_l + p->b_u_per_m * f_u);
    sp.df2_dd_N_per_m = 0.5 * (p->b_l_per_m * f_l - p->b_u_per_m * f_u);
    /* Where the unloading branch has the steeper exponent (b_u > b_l) the fitted branches cross, at
     * d = ln(a_l/a_u)/(b_u - b_l) (the web: 1.10 cm, past its 1.05 cm fit). Deeper, the printed loop
     * would turn over and the rate term would push harder on withdrawal than on loading: a pad that
     * creates energy, whose implicit damping turns negative (the step's system is then not positive
     * definite). The loop is an extrapolation there; its half-width is held at zero. */
    if (sp.f2_N < 0) sp.f2_N = sp.df2_dd_N_per_m = 0;
    return sp;
}

/* F = f1 + f2 g(rate) and its slopes from g and dg/drate */
static struct pad_eval force_of_g(const struct pad_split *sp, double g, double dg_drate)
{
    struct pad_eval e = {0.0, 0.0, 0.0};
    double force = sp->f1_N + sp->f2_N * g;
    /* Fast withdrawal (g < -f1/f2) would make the printed law pull: a pad cannot stick to the
     * object, so the force is clipped at zero, with zero slopes there. Without penetration f1 =
     * f2 = 0 and so is the force. */
    if (force <= 0.0) return e;
    e.force_N = force;
    e.dF_dd_N_per_m = sp->df1_dd_N_per_m + sp->df2_dd_N_per_m * g;
    e.dF_drate_N_s_per_m = sp->f2_N * dg_drate;
    return e;
}

struct pad_eval pad_force_split(const struct pad_params *p, const struct pad_split *sp, double rate_m_per_s)
{
    double dg_drate;
    double g = visco_g(&p->rate, rate_m_per_s, &dg_drate);
    return force_of_g(sp, g, dg_drate);
}

struct pad_eval pad_force_split_core(const struct pad_params *p, const struct pad_split *sp, double rate_m_per_s,
                                     double core_slope)
{
    double dg_drate;
    double g = visco_g_core(&p->rate, core_slope, rate_m_per_s, &dg_drate);
    return force_of_g(sp, g, dg_drate);
}

struct pad_eval pad_force(const struct pad_params *p, double depth_m, double rate_m_per_s)
{
    struct pad_eval e = {0.0, 0.0, 0.0};
    if (depth_m <= 0.0) return e;
    struct pad_split sp = pad_split(p, depth_m);
    return pad_force_split(p, &sp, rate_m_per_s);
}

double pad_step(double v, double v0, double h0, double v1, double h1)
{
    /* A zero-width interval is the hard step it approximates: h0 below v0, h1 from v0 on. */
    if (!(v1 > v0)) return v < v0 ? h0 : h1;
    double x = (v - v0) / (v1 - v0);
    if (x <= 0.0) return h0;
    if (x >= 1.0) return h1;
    return h0 + (h1 - h0) * x * x * (3.0 - 2.0 * x);
}

/* Friction's shape (docs/model.md, "Friction"): |F_t| = mu F_n f(|v_t|), x = |v_t| / v_th,
 *   f = x                 for x <= 1/2   (the straight line that meets STEP at 1/2, both values 1/2)
 *   f = x^2 (3 - 2x)      for 1/2 < x < 1 (the ADAMS STEP cubic, pad_step)
 *   f = 1                 for x >= 1.
 * Why the line: STEP's slope is 0 at rest, so alone it resists a slow creep with no force and a held
 * object creeps. f's slope steps from 1/v_th to 1.5/v_th at x = 1/2.
 * psi = v_th integral_0^x f: v_th x^2/2 below 1/2; above, v_th/8 plus v_th times the integral of
 * 3x^2 - 2x^3 from 1/2 to min(x, 1), i.e. (xs^3 - xs^4/2) - (1/8 - 1/32); beyond 1, + v_th (x - 1). */
double pad_friction_above_core(double speed_m_per_s, double v_threshold_m_per_s, double *df_s_per_m,
                               double *psi_m_per_s)
{
    const double v = speed_m_per_s, vth = v_threshold_m_per_s, x = v / vth;
    double xs = x < 1 ? x : 1;
    *psi_m_per_s = 0.125 * vth + vth * ((xs * xs * xs - 0.5 * xs * xs * xs * xs) - (0.125 - 0.03125)) +
                   (x > 1 ? vth * (x - 1) : 0);
    *df_s_per_m = x < 1 ? 6 * x * (1 - x) / vth : 0;
    return pad_step(v, 0, 0, vth, 1);
}
