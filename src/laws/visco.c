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

double visco_g_integral(const struct visco_rate *p, double v) { return visco_eval(p, visco_core_slope(p), v).integral; }
