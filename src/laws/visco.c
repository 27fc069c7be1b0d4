/* visco.c: g(v) = sgn(v)|v/v_unit|^r with a linear core below v_lin (see visco.h). */
#include "visco.h"
#include <math.h>

double visco_g(const struct visco_rate *p, double v, double *dg_dv)
{
    double a = fabs(v);
    if (a < p->v_lin) {
        double slope = pow(p->v_lin / p->v_unit, p->r) / p->v_lin;
        if (dg_dv) *dg_dv = slope;
        return slope * v;
    }
    double g = pow(a / p->v_unit, p->r);
    if (dg_dv) *dg_dv = p->r * g / a;
    return v > 0 ? g : -g;
}

double visco_core_slope(const struct visco_rate *p) { return pow(p->v_lin / p->v_unit, p->r) / p->v_lin; }

double visco_g_core(const struct visco_rate *p, double core_slope, double v, double *dg_dv)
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

struct visco_val visco_eval(const struct visco_rate *p, double core_slope, double v)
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

double visco_g_integral(const struct visco_rate *p, double v) { return visco_eval(p, visco_core_slope(p), v).integral; }
