/* visco.h: the rate term shared by the viscoelastic pad law and the passive joint moment.
 *
 * Both laws (docs/model.md, "Passive joint moments" and "Finger pads") have the form
 *     F(x, v) = (F_l(x) + F_u(x))/2 + (F_l(x) - F_u(x))/2 * g(v),   g(v) = sgn(v) |v / v_unit|^r
 * where v_unit is the rate unit of the source's fit (1 cm/s for the pads, whose fits use cm and s).
 *
 * g has an infinite slope at v = 0. Integrated as printed it chatters: the force jumps by
 * F_l - F_u each time the rate changes sign. We keep g exactly as printed for |v| >= v_lin
 * and replace it below v_lin by the straight line through the origin that meets it there,
 *     g(v) = (v / v_lin) * (v_lin / v_unit)^r        for |v| < v_lin,
 * so that g is continuous, odd, monotone, and has the finite slope (v_lin/v_unit)^r / v_lin at
 * rest. At rest the law gives the mean of its two branches, which is what the static solver
 * uses. v_lin is a numerical choice documented in the data file of each law. */
#ifndef HANDSIM_VISCO_H
#define HANDSIM_VISCO_H

#include <math.h>

struct visco_rate {
    double r;      /* exponent, dimensionless (0.1 for the pads) */
    double v_unit; /* rate unit of the fit, in the caller's SI unit (m/s or rad/s) */
    double v_lin;  /* below this |rate| g is linear, same unit as v_unit; > 0 */
};

/* g(v) as above; *dg_dv (may be NULL) receives its slope, per unit of v. */
double visco_g(const struct visco_rate *p, double v, double *dg_dv);

/* The integral of g from 0 to v (even, convex, in the unit of v): the dissipation potential
 * of the rate term per unit of its amplitude, for an integrator's merit function. */
double visco_g_integral(const struct visco_rate *p, double v);

/* g, its slope and its integral at v in one evaluation (one pow), for an integrator that needs
 * them many times per step; core_slope = visco_core_slope(p), g's slope below v_lin. The values
 * are those of visco_g and visco_g_integral. */
struct visco_val {
    double g, dg_dv, integral;
};
double visco_core_slope(const struct visco_rate *p);
/* Inline, with visco_g_core: the step's Newton iterations evaluate it ~45 times a step (every joint and
 * pad at every iterate), most of them in the linear core, where a call costs as much as the law. */
static inline struct visco_val visco_eval(const struct visco_rate *p, double core_slope, double v)
{
    struct visco_val o;
    double a = fabs(v);
    if (a < p->v_lin) {
        o.g = core_slope * v, o.dg_dv = core_slope, o.integral = 0.5 * core_slope * a * a;
        return o;
    }
    /* the core's 1/2 slope v_lin^2, then v_unit/(1+r) (|v/v_unit|^(1+r) - |v_lin/v_unit|^(1+r));
     * slope v_lin = (v_lin/v_unit)^r */
    double x = a / p->v_unit, g = pow(x, p->r), g_lin = core_slope * p->v_lin;
    o.g = v > 0 ? g : -g;
    o.dg_dv = p->r * g / a;
    o.integral = 0.5 * g_lin * p->v_lin + p->v_unit / (1 + p->r) * (x * g - p->v_lin / p->v_unit * g_lin);
    return o;
}

/* visco_g with core_slope = visco_core_slope(p) given (computed once by a caller that evaluates the
 * same law every step): the same g and slope, without the core's pow. */
static inline double visco_g_core(const struct visco_rate *p, double core_slope, double v, double *dg_dv)
{
    double a = fabs(v);
    if (a < p->v_lin) {
        if (dg_dv) *dg_dv = core_slope;
        return core_slope * v;
    }
    double g = pow(a / p->v_unit, p->r);
    if (dg_dv) *dg_dv = p->r * g / a;
    return v > 0 ? g : -g;
}

#endif
