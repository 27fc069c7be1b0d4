/* path.c: muscle-tendon excess lengths and moment arms (equations in path.h). */
#include "path.h"
#include <math.h>
#include <string.h>

static void line_points(const struct hand_model *m, const struct hand_pose *p, enum hs_muscle u, double org[3],
                        double ins[3])
{
    const struct muscle_line *l = &m->line[u];
    kin_point(p, l->origin_seg, l->origin_m, org);
    kin_point(p, l->insertion_seg, l->insertion_m, ins);
}

double path_line_length(const struct hand_model *m, const struct hand_pose *p, enum hs_muscle u)
{
    double a[3], b[3];
    line_points(m, p, u, a, b);
    return sqrt((b[0] - a[0]) * (b[0] - a[0]) + (b[1] - a[1]) * (b[1] - a[1]) + (b[2] - a[2]) * (b[2] - a[2]));
}

/* dx/dtheta_d = axis_d x (x - c_d) for a point x on a segment DoF d moves */
static void point_jacobian(const struct hand_pose *p, const double x[3], int d, double out[3])
{
    const double *a = p->axis[d], *c = p->centre_m[d];
    double r[3] = {x[0] - c[0], x[1] - c[1], x[2] - c[2]};
    out[0] = a[1] * r[2] - a[2] * r[1];
    out[1] = a[2] * r[0] - a[0] * r[2];
    out[2] = a[0] * r[1] - a[1] * r[0];
}

/* the DoFs that move segment seg, *lo <= d < *hi (the palm, seg = -1: none) */
static void moving_dofs(int seg, int *lo, int *hi)
{
    *lo = seg < 0 ? 0 : kin_dof_first((enum hs_segment)seg);
    *hi = seg < 0 ? 0 : kin_dof_end((enum hs_segment)seg);
}

void path_evaluate(const struct hand_model *m, const struct hand_pose *p, const double q[DOF_COUNT],
                   struct path_eval *out)
{
    for (int u = 0; u < MUS_COUNT; u++) {
        const struct muscle_params *mp = &m->muscle[u];
        if (!m->geometric[u]) {
            double e = mp->e0_m;
            memcpy(out->r_m[u], m->moment_arm_m[u], sizeof out->r_m[u]);
            for (int d = 0; d < DOF_COUNT; d++) e -= m->moment_arm_m[u][d] * q[d];
            out->e_m[u] = e;
            continue;
        }
        double a[3], b[3];
        line_points(m, p, (enum hs_muscle)u, a, b);
        memcpy(out->ends_m[u][0], a, sizeof a);
        memcpy(out->ends_m[u][1], b, sizeof b);
        double v[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        double L = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        out->e_m[u] = mp->e0_m + L - m->line_length0_m[u];
        for (int i = 0; i < 3; i++) v[i] /= L;
        int i0, i1, o0, o1;
        moving_dofs(m->line[u].insertion_seg, &i0, &i1);
        moving_dofs(m->line[u].origin_seg, &o0, &o1);
        /* r_d is 0 for a DoF that moves neither end: only those that move one are visited */
        memset(out->r_m[u], 0, sizeof out->r_m[u]);
        const int lo = i0 < i1 && (o0 >= o1 || i0 < o0) ? i0 : o0, hi = i1 > o1 ? i1 : o1;
        for (int d = lo; d < hi; d++) {
            double ji[3] = {0, 0, 0}, jo[3] = {0, 0, 0}; /* a point on a segment d does not move: 0 */
            if (d >= i0 && d < i1) point_jacobian(p, b, d, ji);
            if (d >= o0 && d < o1) point_jacobian(p, a, d, jo);
            out->r_m[u][d] = -(v[0] * (ji[0] - jo[0]) + v[1] * (ji[1] - jo[1]) + v[2] * (ji[2] - jo[2]));
        }
    }
}
