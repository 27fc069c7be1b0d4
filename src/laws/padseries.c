/* padseries.c: two pads in series (see padseries.h for the composition and why it is exact on the
 * branches). */
#include "padseries.h"
#include <math.h>

struct series_branch pad_series_branch(double a_A_N, double b_A_per_m, double a_B_N, double b_B_per_m, double depth_m)
{
    struct series_branch s = {0, 0, 0};
    /* "<=" so that a NaN depth propagates (as pad_split) */
    if (depth_m <= 0) return s;
    /* the pad with the smaller a is compressed first; the other joins at d* = ln(a_max/a_min)/b_min */
    const int a_first = a_A_N <= a_B_N;
    const double a_min = a_first ? a_A_N : a_B_N, b_min = a_first ? b_A_per_m : b_B_per_m;
    const double a_max = a_first ? a_B_N : a_A_N;
    const double d_star = log(a_max / a_min) / b_min;
    if (depth_m <= d_star) {
        s.force_N = a_min * exp(b_min * depth_m);
        s.dF_dd_N_per_m = b_min * s.force_N;
        s.depth_a_m = a_first ? depth_m : 0;
        return s;
    }
    /* ln F = (d + ln(a_A)/b_A + ln(a_B)/b_B) / (1/b_A + 1/b_B), dF/dd = b_c F */
    const double b_c = 1 / (1 / b_A_per_m + 1 / b_B_per_m);
    const double lnF = b_c * (depth_m + log(a_A_N) / b_A_per_m + log(a_B_N) / b_B_per_m);
    s.force_N = exp(lnF);
    s.dF_dd_N_per_m = b_c * s.force_N;
    s.depth_a_m = (lnF - log(a_A_N)) / b_A_per_m; /* d_A = ln(F/a_A)/b_A */
    return s;
}

struct pad_split pad_series_split(const struct pad_params *a, const struct pad_params *b, double depth_m,
                                  double *depth_a_m)
{
    struct pad_split sp = {0, 0, 0, 0};
    struct series_branch l = pad_series_branch(a->a_l_N, a->b_l_per_m, b->a_l_N, b->b_l_per_m, depth_m);
    struct series_branch u = pad_series_branch(a->a_u_N, a->b_u_per_m, b->a_u_N, b->b_u_per_m, depth_m);
    if (depth_a_m) *depth_a_m = l.depth_a_m;
    if (depth_m <= 0) return sp;
    sp.f1_N = 0.5 * (l.force_N + u.force_N), sp.f2_N = 0.5 * (l.force_N - u.force_N);
    sp.df1_dd_N_per_m = 0.5 * (l.dF_dd_N_per_m + u.dF_dd_N_per_m);
    sp.df2_dd_N_per_m = 0.5 * (l.dF_dd_N_per_m - u.dF_dd_N_per_m);
    /* a loop that would turn over (unloading above loading) is held at zero width, as pad_split does */
    if (sp.f2_N < 0) sp.f2_N = sp.df2_dd_N_per_m = 0;
    return sp;
}
