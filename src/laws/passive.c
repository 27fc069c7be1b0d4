/* passive.c: passive joint moments with hysteresis, and the checks a parameter set must pass.
 *
 * Equations (docs/model.md, "Passive joint moments"; passive.h):
 *   M_b(theta)     = k_ext [exp(q_ext (theta_r - theta)) - 1] - k_flex [exp(q_flex (theta - theta_r)) - 1]
 *   M(theta, w)    = (M_l + M_u)/2 + (M_l - M_u)/2 * g(w) - B w,  g = visco_g (sgn(w)|w/w_unit|^r, linear core)
 * The double exponential about a rest angle is the standard passive-moment form (Winters & Stark;
 * Anderson & Pandy); the rate term with a power r < 1 is Esteki & Mansour's finding for the index MCP
 * (J Biomech 29:443, 1996: the dissipative moment grows with joint speed raised to a power below one),
 * the same structure the pads use. B w is a linear (Kelvin-Voigt) damper in parallel: the loop term is
 * zero at the rest angle, and without B a joint near rest would have no dissipation at all.
 * Pure functions: no globals, no I/O, SI units. */
#include "passive.h"
#include <math.h>

struct branch_eval {
    double m;  /* M_b, N m */
    double dm; /* dM_b/dtheta, N m/rad */
};

/* expm1 keeps the moment exactly 0 at the rest angle and accurate just beside it, where the
 * static solver looks for the equilibrium. */
static struct branch_eval branch_of(const struct passive_branch *b, double e_ext, double e_flex)
{
    struct branch_eval r;
    r.m = b->k_ext_Nm * e_ext - b->k_flex_Nm * e_flex;
    r.dm = -b->k_ext_Nm * b->q_ext_per_rad * (e_ext + 1.0) - b->k_flex_Nm * b->q_flex_per_rad * (e_flex + 1.0);
    return r;
}

/* Both branches at delta. Their exponents are the same in every shipped fit (the loop is a change
 * of the amplitudes k): each exponential is then taken once for both, the same values. */
static void branches(const struct passive_params *p, double delta_rad, struct branch_eval *l, struct branch_eval *u)
{
    const double le = expm1(-p->load.q_ext_per_rad * delta_rad), lf = expm1(p->load.q_flex_per_rad * delta_rad);
    const struct passive_branch *ld = &p->load, *ul = &p->unload;
    const double ue = ul->q_ext_per_rad == ld->q_ext_per_rad ? le : expm1(-ul->q_ext_per_rad * delta_rad);
    const double uf = ul->q_flex_per_rad == ld->q_flex_per_rad ? lf : expm1(ul->q_flex_per_rad * delta_rad);
    *l = branch_of(&p->load, le, lf);
    *u = branch_of(&p->unload, ue, uf);
}

void passive_split(const struct passive_params *p, double theta_rad, double *mean_Nm, double *dmean_Nm_per_rad,
                   double *half_Nm)
{
    struct branch_eval l, u;
    branches(p, theta_rad - p->rest_rad, &l, &u);
    *mean_Nm = 0.5 * (l.m + u.m);
    *dmean_Nm_per_rad = 0.5 * (l.dm + u.dm);
    *half_Nm = 0.5 * (l.m - u.m);
}

struct passive_eval passive_moment(const struct passive_params *p, double theta_rad, double omega_rad_per_s)
{
    struct branch_eval l, u;
    branches(p, theta_rad - p->rest_rad, &l, &u);
    double dg = 0.0;
    double g = visco_g(&p->rate, omega_rad_per_s, &dg);
    double mean = 0.5 * (l.m + u.m), half = 0.5 * (l.m - u.m);
    struct passive_eval e;
    e.moment_Nm = mean + half * g - p->viscous_Nm_s_per_rad * omega_rad_per_s;
    e.dM_dtheta_Nm_per_rad = 0.5 * (l.dm + u.dm) + 0.5 * (l.dm - u.dm) * g;
    e.dM_domega_Nm_s_per_rad = half * dg - p->viscous_Nm_s_per_rad;
    return e;
}

/* Number of grid intervals over [lo, hi]; the grid is lo + i*step, with hi itself as the last point. */
static int grid_n(double lo, double hi) { return hi > lo ? (int)ceil((hi - lo) / PASSIVE_CHECK_STEP_RAD) : 0; }

static double grid_at(double lo, double hi, int i, int n) { return i >= n ? hi : lo + i * PASSIVE_CHECK_STEP_RAD; }

int passive_dissipation_violation(const struct passive_params *p, double min_rad, double max_rad, double *theta_rad)
{
    /* The file holds 7 significant digits; the loop vanishes at the rest angle, where rounding
     * of k can tip M_l above M_u by ~1e-7 of the moment. That is no physical energy source. */
    const double rel_tol = 1e-5, abs_tol = 1e-12;
    int n = grid_n(min_rad, max_rad);
    for (int i = 0; i <= n; i++) {
        double th = grid_at(min_rad, max_rad, i, n);
        struct branch_eval l, u;
        branches(p, th - p->rest_rad, &l, &u);
        if (l.m - u.m > rel_tol * (fabs(l.m) + fabs(u.m)) + abs_tol) {
            if (theta_rad) *theta_rad = th;
            return 1;
        }
    }
    return 0;
}

/* Mean branch (omega = 0): g(0) = 0, so passive_moment gives exactly the mean. */
static struct passive_eval mean_at(const struct passive_params *p, double theta_rad)
{
    return passive_moment(p, theta_rad, 0.0);
}

static int fail_order(struct passive_violation *v, int dof, int level, enum passive_order_kind kind, double at)
{
    if (v) {
        v->dof = dof;
        v->level = level;
        v->kind = kind;
        v->at_rad = at;
    }
    return 1;
}

int passive_order_violation(const struct passive_params p[PASSIVE_LEVEL_COUNT][DOF_COUNT],
                            const struct passive_range range[DOF_COUNT], struct passive_violation *v)
{
    for (int d = 0; d < DOF_COUNT; d++) {
        double lo = range[d].min_rad, hi = range[d].max_rad;
        int n = grid_n(lo, hi);
        for (int i = 0; i <= n; i++) {
            double th = grid_at(lo, hi, i, n), k[PASSIVE_LEVEL_COUNT]; /* each level's stiffness once */
            for (int l = 0; l < PASSIVE_LEVEL_COUNT; l++) k[l] = -mean_at(&p[l][d], th).dM_dtheta_Nm_per_rad;
            for (int l = 0; l + 1 < PASSIVE_LEVEL_COUNT; l++)
                if (k[l] > k[l + 1]) return fail_order(v, d, l, PASSIVE_ORDER_STIFFNESS, th);
        }
        /* Offsets delta that keep theta_r + delta inside the range for every level. */
        double dlo = -INFINITY, dhi = INFINITY;
        for (int l = 0; l < PASSIVE_LEVEL_COUNT; l++) {
            dlo = fmax(dlo, lo - p[l][d].rest_rad);
            dhi = fmin(dhi, hi - p[l][d].rest_rad);
        }
        n = grid_n(dlo, dhi);
        for (int i = 0; i <= n; i++) {
            double off = grid_at(dlo, dhi, i, n), m[PASSIVE_LEVEL_COUNT];
            for (int l = 0; l < PASSIVE_LEVEL_COUNT; l++)
                m[l] = fabs(mean_at(&p[l][d], p[l][d].rest_rad + off).moment_Nm);
            /* 1e-12 N m: theta_r + delta - theta_r is not exactly delta in floating point,
             * which matters only where both moments are ~0, next to the rest angle. */
            for (int l = 0; l + 1 < PASSIVE_LEVEL_COUNT; l++)
                if (m[l] > m[l + 1] + 1e-12) return fail_order(v, d, l, PASSIVE_ORDER_MOMENT, off);
        }
    }
    return 0;
}
