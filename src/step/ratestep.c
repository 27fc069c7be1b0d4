/* ratestep.c: the rate terms at the end of the step (see ratestep.h for the laws). */
#include "ratestep.h"
#include "pad.h"
#include <math.h>
#include <string.h>

/* The iteration's limits: Newton solves per step, halvings of one Newton step. Tolerances: 1e-5
 * of a pad's force is 500 times below the 0.5% step-to-step change a held grasp is allowed
 * (tests/test_hold.c); 1e-7 N m is 1e-5 of the smallest passive moments that matter (~0.01 N m). */
#define RATE_MAX_SOLVES 300
/* A step that has not converged within RATE_MAX_SOLVES is cycling (docs/model.md, "Steps that ended
 * at the cap"): from there friction's normal force is held while Newton converges and relaxed between
 * those convergences (hold_update), and the Newton steps take no kink stops (an iterate on a kink
 * stalls there, each stop moving it by round-off; the line search alone guards the held merit), for
 * at most RATE_HOLD_SOLVES more solves. 1/16: the smallest relaxation of the normal force's update. */
#define RATE_HOLD_SOLVES 600
#define RATE_HOLD_MIN_BETA (1.0 / 16)
#define RATE_MAX_HALVINGS 12
#define RATE_TOL 1e-5
#define RATE_TOL_FLOOR_N 0.01
#define RATE_TOL_NM 1e-7
/* The chord step's bound on how far the laws' tangents may have moved from the factored matrix's
 * (chord_close): its error is then at most 0.11 of its own length, itself within the test. */
#define CHORD_THETA 0.1

/* Secant coefficient of g at rate v (per unit of v): g(v)/v, or the core's slope (core_slope,
 * visco_core_slope) at and below v_lin, where g(v_lin)/v_lin is that slope. */
static double secant(const struct visco_rate *r, double core_slope, double v)
{
    const double a = fabs(v);
    return a > r->v_lin ? visco_g_core(r, core_slope, a, NULL) / a : core_slope;
}

static struct visco_val pad_g(const struct rate_terms *rt, int k, double v)
{
    return visco_eval(rt->pad_rate[k], rt->pad_slope[k], v);
}

/* The speed at which the table's friction on the free object's velocity a (0, 1: vx, vy; 2: yaw
 * rate) reaches its bound: the kink of F = -clamp(c v, +-F_max) (env.h, made there); 0 when there is
 * no law. */
static double table_width(const struct table_friction *t, int a)
{
    return a < 2 ? t->width_m_per_s : t->width_yaw_rad_per_s;
}

/* That law at v: F; *slope = -dF/dv, *potential its dissipation potential (the integral of -F from
 * 0 to v). */
static double table_law(const struct table_friction *t, int a, double v, double *slope, double *potential)
{
    const double max = a < 2 ? t->F_max_N : t->T_max_Nm, c = a < 2 ? t->c_N_s_per_m : t->c_yaw_Nm_s_per_rad;
    const double w = table_width(t, a);
    *slope = *potential = 0;
    if (!(w > 0)) return 0;
    if (fabs(v) <= w) {
        *slope = c, *potential = 0.5 * c * v * v;
        return -c * v;
    }
    *potential = max * fabs(v) - 0.5 * max * w;
    return v > 0 ? -max : max;
}

static int object_dofs(const struct rate_terms *rt, const struct implicit_system *sys)
{
    return rt->table ? sys->n - DOF_COUNT : 0;
}

void rate_secant_coefficients(const struct hand_model *m, const struct rate_terms *rt, const double v[DOF_COUNT],
                              const double *rate, const double *slip, const double *Fn, struct linear_coeffs *lc)
{
    for (int d = 0; d < rt->ndof; d++) {
        lc->K_Nm_s_per_rad[d] = rt->joint_K_Nm_s_per_rad[d] +
                                rt->joint_half_Nm[d] * secant(rt->joint_rate[d], rt->joint_slope[d], v[d]);
        lc->Q0_Nm[d] = rt->joint_Q0_Nm[d];
    }
    const double vth = m->friction.v_threshold_m_per_s;
    for (int k = 0; k < rt->ncontacts; k++) {
        lc->k_N_s_per_m[k] = rt->pad_k_el_N_s_per_m[k] +
                             rt->pad_f2_N[k] * secant(rt->pad_rate[k], rt->pad_slope[k], rate[k]);
        lc->F0_N[k] = rt->pad_F0_N[k];
        double df, psi, f = pad_friction(slip[k], vth, &df, &psi);
        lc->friction_c_N_s_per_m[k] = m->friction.mu_pad * (Fn[k] > 0 ? Fn[k] : 0) *
                                      (slip[k] > 0 ? f / slip[k] : 1 / vth);
    }
}

/* Every rate term evaluated at one iterate u of the end-of-step velocities, once, for all that
 * reads it there: the linearisation, the convergence test, the merit and the kink test. */
struct rate_point {
    double u[IMPLICIT_NU];
    double rate[RATE_MAX_CONTACTS], vt[RATE_MAX_CONTACTS][3], speed[RATE_MAX_CONTACTS];
    struct visco_val gj[DOF_COUNT], gp[RATE_MAX_CONTACTS];
    double pad_N[RATE_MAX_CONTACTS]; /* the normal law's force at rate (never pulling) */
    double f[RATE_MAX_CONTACTS], df[RATE_MAX_CONTACTS], psi[RATE_MAX_CONTACTS]; /* friction's shape */
    double table_F[3], table_slope[3], table_P[3]; /* the table's friction on the object (N, N, N m), -dF/du
                                                     and its dissipation potential (W) */
    int has_merit;    /* merit_J_s made (point_merit): only the line search reads it, the last iterate never */
    double merit_J_s; /* the merit without friction's term (which needs Fn) */
};

/* The integral of a pad's normal force law from rate 0 to v, the law held at zero where it would
 * pull (below the rate v0 < 0 where it crosses zero: found by bisection, the law being monotone);
 * g: the rate term at v. */
static double pad_potential(const struct rate_terms *rt, int k, double v, struct visco_val g)
{
    const double F0 = rt->pad_F0_N[k], kel = rt->pad_k_el_N_s_per_m[k], f2 = rt->pad_f2_N[k];
    if (F0 + kel * v + f2 * g.g < 0) {
        double lo = v, hi = 0;
        for (int i = 0; i < 60; i++) {
            double mid = 0.5 * (lo + hi);
            if (F0 + kel * mid + f2 * pad_g(rt, k, mid).g < 0) lo = mid;
            else hi = mid;
        }
        v = hi;
        g = pad_g(rt, k, v);
    }
    return F0 * v + 0.5 * kel * v * v + f2 * g.integral;
}

/* The rate terms at u (the potential is made on demand: point_merit). */
static void point_eval(const struct hand_model *m, const struct rate_terms *rt, const struct implicit_system *sys,
                       const double u[IMPLICIT_NU], struct rate_point *p)
{
    memcpy(p->u, u, sizeof p->u);
    for (int d = 0; d < rt->ndof; d++) p->gj[d] = visco_eval(rt->joint_rate[d], rt->joint_slope[d], u[d]);
    for (int a = 0; a < object_dofs(rt, sys); a++)
        p->table_F[a] = table_law(rt->table, a, u[DOF_COUNT + a], &p->table_slope[a], &p->table_P[a]);
    implicit_contact_rates(sys, u, p->rate, p->vt);
    const double vth = m->friction.v_threshold_m_per_s;
    for (int k = 0; k < rt->ncontacts; k++) {
        const double *v = p->vt[k];
        p->speed[k] = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        p->f[k] = pad_friction(p->speed[k], vth, &p->df[k], &p->psi[k]);
        p->gp[k] = pad_g(rt, k, p->rate[k]);
        double F = rt->pad_F0_N[k] + rt->pad_k_el_N_s_per_m[k] * p->rate[k] + rt->pad_f2_N[k] * p->gp[k].g;
        p->pad_N[k] = F > 0 ? F : 0;
    }
    p->has_merit = 0;
}

/* The potential whose minimiser is the backward-Euler velocity with the rate terms at the end of the
 * step (J/s), at the point p evaluated, less friction's part mu Fn psi(|v_t|). */
static double point_merit(const struct rate_terms *rt, const struct implicit_system *sys, double dt,
                          struct rate_point *p)
{
    if (p->has_merit) return p->merit_J_s;
    const double *u = p->u;
    double e = implicit_inertia_potential(sys, u, dt);
    for (int d = 0; d < rt->ndof; d++)
        e += -rt->joint_Q0_Nm[d] * u[d] + 0.5 * rt->joint_K_Nm_s_per_rad[d] * u[d] * u[d] +
             rt->joint_half_Nm[d] * p->gj[d].integral;
    for (int a = 0; a < object_dofs(rt, sys); a++) e += p->table_P[a];
    for (int k = 0; k < rt->ncontacts; k++) e += pad_potential(rt, k, p->rate[k], p->gp[k]);
    p->has_merit = 1;
    return p->merit_J_s = e;
}

static double merit(const struct hand_model *m, const struct rate_terms *rt, const struct implicit_system *sys,
                    double dt, struct rate_point *p, const double *Fn)
{
    double e = point_merit(rt, sys, dt, p);
    for (int k = 0; k < rt->ncontacts; k++) e += m->friction.mu_pad * (Fn[k] > 0 ? Fn[k] : 0) * p->psi[k];
    return e;
}

/* Newton's coefficients: every rate term by its tangent at the iterate p, the offset of each
 * tangent moved into Q0, F0 and the friction offset; friction's normal force Fn. */
static void newton_coefficients(const struct hand_model *m, const struct rate_terms *rt,
                                const struct implicit_system *sys, const struct rate_point *p, const double *Fn,
                                double Q0[IMPLICIT_NU], double K[IMPLICIT_NU], struct implicit_contact *ic)
{
    for (int d = 0; d < rt->ndof; d++) {
        const struct visco_val *g = &p->gj[d];
        K[d] = rt->joint_K_Nm_s_per_rad[d] + rt->joint_half_Nm[d] * g->dg_dv;
        Q0[d] = rt->joint_Q0_Nm[d] - rt->joint_half_Nm[d] * (g->g - g->dg_dv * p->u[d]);
    }
    for (int a = 0; a < object_dofs(rt, sys); a++) { /* the table: F ~ F(u_p) - slope (u - u_p) */
        K[DOF_COUNT + a] = p->table_slope[a];
        Q0[DOF_COUNT + a] = p->table_F[a] + p->table_slope[a] * p->u[DOF_COUNT + a];
    }
    const double vth = m->friction.v_threshold_m_per_s;
    for (int k = 0; k < rt->ncontacts; k++) {
        struct implicit_contact *c = &ic[k];
        const struct visco_val *g = &p->gp[k];
        c->k_N_s_per_m = rt->pad_k_el_N_s_per_m[k] + rt->pad_f2_N[k] * g->dg_dv;
        c->F0_N = rt->pad_F0_N[k] + rt->pad_f2_N[k] * (g->g - g->dg_dv * p->rate[k]);
        /* the law never pulls: where it is zero at the iterate, so is its tangent */
        if (p->pad_N[k] <= 0) c->k_N_s_per_m = c->F0_N = 0;
        /* F_t = -mu F_n f(|v|) v/|v| by its tangent at the iterate (pad.h) */
        struct pad_friction_lin fl;
        pad_friction_tangent(m->friction.mu_pad * (Fn[k] > 0 ? Fn[k] : 0), vth, p->vt[k], p->speed[k], p->f[k],
                             p->df[k], &fl);
        c->friction_c_N_s_per_m = fl.c_N_s_per_m;
        memcpy(c->friction_dir, fl.dir, sizeof c->friction_dir);
        c->friction_c_dir_N_s_per_m = fl.c_dir_N_s_per_m;
        c->friction_off_N = fl.off_N;
    }
}

/* Newton has converged when its full step from p to q changes no pad's normal force, nor its
 * friction (at the normal forces Fn), by more than tol of itself (+ RATE_TOL_FLOOR_N), and no
 * joint's rate-term and elastic moment by more than RATE_TOL_NM (scaled as tol is from RATE_TOL). */
static int step_converged(const struct hand_model *m, const struct rate_terms *rt, const struct implicit_system *sys,
                          const struct rate_point *p, const struct rate_point *q, const double *Fn, double tol)
{
    const double tol_nm = RATE_TOL_NM * (tol / RATE_TOL);
    for (int a = 0; a < object_dofs(rt, sys); a++)
        if (fabs(q->table_F[a] - p->table_F[a]) > tol * fabs(p->table_F[a]) + tol_nm) return 0;
    for (int k = 0; k < rt->ncontacts; k++) {
        double f0 = p->pad_N[k];
        if (fabs(q->pad_N[k] - f0) > tol * (f0 + RATE_TOL_FLOOR_N)) return 0;
        double mu_n = m->friction.mu_pad * (Fn[k] > 0 ? Fn[k] : 0);
        if (mu_n * fabs(q->f[k] - p->f[k]) > tol * (mu_n * p->f[k] + RATE_TOL_FLOOR_N)) return 0;
    }
    for (int d = 0; d < rt->ndof; d++)
        if (fabs(rt->joint_half_Nm[d] * (q->gj[d].g - p->gj[d].g)) +
                fabs(rt->joint_K_Nm_s_per_rad[d] * (q->u[d] - p->u[d])) >
            tol_nm)
            return 0;
    return 1;
}

/* The first kink of a rate term (|v| = v_lin, where g's slope jumps tenfold) that the segment
 * from a to b crosses, as the fraction of the way, if below frac. */
static double kink_fraction(double a, double b, double v_lin, double frac)
{
    const double kink[2] = {v_lin, -v_lin};
    for (int i = 0; i < 2; i++) {
        if ((a - kink[i]) * (b - kink[i]) >= 0) continue;
        double f = (kink[i] - a) / (b - a);
        if (f < frac) frac = f;
    }
    return frac;
}

/* How far along the Newton step from p to q to go: to just past the first kink of a joint's or a
 * pad's rate term that it crosses (1: none), so that the next linearisation is that of the branch
 * the iterate entered. Linearised on one side of a kink, Newton overshoots across it and back. */
static double kink_step(const struct rate_terms *rt, const struct implicit_system *sys, const struct rate_point *p,
                        const struct rate_point *q)
{
    double frac = 1;
    for (int a = 0; a < object_dofs(rt, sys); a++) {
        const double w = table_width(rt->table, a);
        if (w > 0) frac = kink_fraction(p->u[DOF_COUNT + a], q->u[DOF_COUNT + a], w, frac);
    }
    for (int d = 0; d < rt->ndof; d++)
        if (rt->joint_half_Nm[d] > 0) frac = kink_fraction(p->u[d], q->u[d], rt->joint_rate[d]->v_lin, frac);
    for (int k = 0; k < rt->ncontacts; k++) frac = kink_fraction(p->rate[k], q->rate[k], rt->pad_rate[k]->v_lin, frac);
    return frac < 1 ? frac * (1 + 1e-6) : 1;
}

/* The step's equations at u, each law at u itself (friction's normal force the normal law's there):
 * per free velocity i the balance
 *   r_i = [H (u - u0)]_i / dt - G_i - Q_i(u) + sum_k Jn_ki N_k(u) - sum_k (Jt_k^T f_t,k(u))_i
 * with Q_d = Q0_d - K_d u_d - half_d g_d(u_d) (the object's: the table's law), N_k = max(F0 + k_el s +
 * f2 g(s), 0) at s = Jn_k u and f_t,k = -mu N_k f(|v_t|) v_t / |v_t| (the signs of implicit.h's system),
 * relative to the sum of its terms' magnitudes. Made from the laws, not from newton_coefficients. */
double rate_residual(const struct hand_model *m, const struct rate_terms *rt, const struct implicit_system *sys,
                     const int locked[DOF_COUNT], double dt, const double u[IMPLICIT_NU])
{
    struct rate_point p;
    point_eval(m, rt, sys, u, &p);
    double r[IMPLICIT_NU] = {0}, scale[IMPLICIT_NU] = {0};
    for (int i = 0; i < sys->n; i++)
        for (int j = 0; j < sys->n; j++) {
            const double hij = j <= i ? sys->H[i][j]
                                      : sys->H[j][i]; /* H symmetric: its lower triangle, as the factor reads it */
            r[i] += hij * (u[j] - sys->u[j]) / dt;
        }
    for (int i = 0; i < sys->n; i++) {
        scale[i] = fabs(r[i]);
        double Q = i < DOF_COUNT ? rt->joint_Q0_Nm[i] - rt->joint_K_Nm_s_per_rad[i] * u[i] -
                                       rt->joint_half_Nm[i] * p.gj[i].g + sys->G[i]
                                 : (rt->table ? p.table_F[i - DOF_COUNT] : 0);
        r[i] -= Q;
        scale[i] += fabs(Q);
    }
    for (int k = 0; k < rt->ncontacts; k++) {
        const double fmag = m->friction.mu_pad * p.pad_N[k] * (p.speed[k] > 0 ? p.f[k] / p.speed[k] : 0);
        double ft[2] = {0, 0};
        for (int c = 0; c < 3; c++) {
            ft[0] -= fmag * p.vt[k][c] * sys->t1[k][c];
            ft[1] -= fmag * p.vt[k][c] * sys->t2[k][c];
        }
        for (int a = 0; a < sys->nnz[k]; a++) {
            const int j = sys->nz[k][a];
            const double fn = sys->Jn[k][j] * p.pad_N[k], fj = sys->Jt[k][0][j] * ft[0] + sys->Jt[k][1][j] * ft[1];
            r[j] += fn - fj;
            scale[j] += fabs(fn) + fabs(fj);
        }
    }
    double worst = 0;
    for (int i = 0; i < sys->n; i++) {
        if (i < DOF_COUNT && locked[i]) continue; /* held at zero: the stop's force closes its balance */
        const double e = scale[i] > 0 ? fabs(r[i]) / scale[i] : 0;
        if (e > worst) worst = e;
    }
    return worst;
}

/* Friction's normal force in the hold (after RATE_MAX_SOLVES): once a Newton iteration with Fn
 * held has converged, Fn moves toward the normal law's force N at the iterate p by
 *   Fn += beta (N - Fn),   beta = 1 / (1 - s)  when s < 0, else 1,   s = <dN, dF> / <dF, dF>,
 * s the secant slope of the map Fn -> N between two such updates (dF, dN: their changes). Where the
 * plain update (beta = 1, the iteration's) cycles, that map overshoots, s < -1 (about -6 in the
 * case that motivated it), and 1 / (1 - s) is the relaxation that cancels its slope; at least
 * RATE_HOLD_MIN_BETA, and halved (for good) whenever max |N - Fn| did not fall from the last update.
 * Returns whether N was within tol of Fn before the update (the iteration's "same"). */
struct hold {
    double beta_scale, last_res, F[RATE_MAX_CONTACTS], N[RATE_MAX_CONTACTS];
};

static int hold_update(const struct rate_terms *rt, const struct rate_point *p, double *Fn, double tol, struct hold *h)
{
    double res = 0, dFF = 0, dNF = 0;
    int same = 1;
    for (int k = 0; k < rt->ncontacts; k++) {
        const double r = fabs(p->pad_N[k] - Fn[k]) / (tol * (Fn[k] + RATE_TOL_FLOOR_N));
        if (r > 1) same = 0;
        if (r > res) res = r;
        const double dF = Fn[k] - h->F[k], dN = p->pad_N[k] - h->N[k];
        dFF += dF * dF, dNF += dN * dF;
    }
    if (res >= h->last_res) h->beta_scale *= 0.5;
    h->last_res = res;
    memcpy(h->F, Fn, sizeof h->F);
    memcpy(h->N, p->pad_N, sizeof h->N);
    const double slope = dFF > 0 ? dNF / dFF : 0;
    double beta = slope < 0 ? 1 / (1 - slope) : 1;
    if (beta < RATE_HOLD_MIN_BETA) beta = RATE_HOLD_MIN_BETA;
    beta *= h->beta_scale;
    for (int k = 0; k < rt->ncontacts; k++) Fn[k] += beta * (p->pad_N[k] - Fn[k]);
    return same;
}

/* What one Newton iteration reads and writes besides its iterates: the step's system and laws, the
 * solve (io) and the coefficients it was made with (Q0, K, ic). */
struct newton_ctx {
    const struct hand_model *m;
    const struct rate_terms *rt;
    const struct implicit_system *sys;
    const int *locked;
    struct implicit_contact *ic;
    double dt, tol; /* tol: the convergence test's (RATE_TOL; rate_stats.check_tol for the check) */
    struct implicit_out *io;
    double *Q0, *K;
};

/* The full Newton step from p with friction's normal forces Fn: the laws by their tangents at p,
 * the system solved (c->io), q the rate terms at its velocities. Returns -1 when singular. */
static int newton_solve(const struct newton_ctx *c, const struct rate_point *p, const double *Fn, struct rate_point *q,
                        int coefficients_at_p)
{
    if (!coefficients_at_p) newton_coefficients(c->m, c->rt, c->sys, p, Fn, c->Q0, c->K, c->ic);
    if (implicit_solve_velocity(c->sys, c->Q0, c->K, c->locked, c->ic, c->dt, 0, c->io) != 0) return -1;
    point_eval(c->m, c->rt, c->sys, c->io->u_new, q);
    return 0;
}

/* The laws' tangent coefficients that enter the step's matrix (implicit.h: dt K, dt k J_n^T J_n,
 * dt J_t^T D J_t, D = c I + c_dir dir dir^T), as a solve was made with them. */
struct chord_coeffs {
    double K[IMPLICIT_NU], k[RATE_MAX_CONTACTS], c[RATE_MAX_CONTACTS], c_dir[RATE_MAX_CONTACTS];
    double dir[RATE_MAX_CONTACTS][3];
};

static void chord_keep(const struct newton_ctx *c, struct chord_coeffs *cc)
{
    memcpy(cc->K, c->K, sizeof(double) * (size_t)c->sys->n);
    for (int k = 0; k < c->sys->nc; k++) {
        const struct implicit_contact *ic = &c->ic[k];
        cc->k[k] = ic->k_N_s_per_m, cc->c[k] = ic->friction_c_N_s_per_m, cc->c_dir[k] = ic->friction_c_dir_N_s_per_m;
        memcpy(cc->dir[k], ic->friction_dir, sizeof cc->dir[k]);
    }
}

/* Whether the matrix of the coefficients now (c) is within CHORD_THETA of the one factored (old, A0):
 * each law's term changed by at most CHORD_THETA of itself, so that A1 - A0 lies between
 * -CHORD_THETA A0 and CHORD_THETA A0 (every term is semi-definite and H adds to A0 only) and the chord
 * step's error is at most CHORD_THETA / (1 - CHORD_THETA) of its length. For friction: both of D's
 * eigenvalues (c; c + c_dir along dir) and the turn of dir, each against D0's smaller eigenvalue. */
static int chord_close(const struct newton_ctx *c, const struct chord_coeffs *old)
{
    for (int i = 0; i < c->sys->n; i++)
        if (fabs(c->K[i] - old->K[i]) > CHORD_THETA * old->K[i]) return 0;
    for (int k = 0; k < c->sys->nc; k++) {
        const struct implicit_contact *ic = &c->ic[k];
        if (fabs(ic->k_N_s_per_m - old->k[k]) > CHORD_THETA * old->k[k]) return 0;
        const double a0 = old->c[k], b0 = a0 + old->c_dir[k], a1 = ic->friction_c_N_s_per_m,
                     b1 = a1 + ic->friction_c_dir_N_s_per_m, lmin = a0 < b0 ? a0 : b0;
        if (fabs(a1 - a0) > CHORD_THETA * lmin || fabs(b1 - b0) > CHORD_THETA * lmin) return 0;
        /* dir dir^T turned: |d1 d1^T - d0 d0^T| <= 2 |d1 - d0| for unit (or zero) vectors */
        const double *d0 = old->dir[k], *d1 = ic->friction_dir;
        const double x = d1[0] - d0[0], y = d1[1] - d0[1], z = d1[2] - d0[2];
        const double turn = 2 * sqrt(x * x + y * y + z * z) *
                            (fabs(old->c_dir[k]) + fabs(ic->friction_c_dir_N_s_per_m));
        if (turn > CHORD_THETA * lmin) return 0;
    }
    return 1;
}

/* The chord step from p (modified Newton): the laws by their tangents at p (c->Q0, c->K, c->ic), the
 * step on the last solve's factor (implicit_solve_chord), q its point. Taken only where the matrix it
 * stands for is close to p's own (chord_close): a factor made on the other side of a kink, or where
 * g = |v|^0.1 has bent, is up to ten times stiffer than p's tangent, and its step would be that much
 * shorter than Newton's, passing the test without having converged. Returns 1 when the step passes
 * step_converged (c->io holds it, as a solve would), 0 when not (the coefficients are p's), -1 when
 * the factor is not close (the coefficients are p's too). */
static int chord_converged(const struct newton_ctx *c, const struct rate_point *p, const double *Fn,
                           struct rate_point *q)
{
    struct chord_coeffs old;
    chord_keep(c, &old);
    newton_coefficients(c->m, c->rt, c->sys, p, Fn, c->Q0, c->K, c->ic);
    if (!chord_close(c, &old)) return -1;
    implicit_solve_chord(c->sys, c->Q0, c->K, c->locked, c->ic, c->dt, p->u, p->rate, (const double(*)[3])p->vt, c->io);
    point_eval(c->m, c->rt, c->sys, c->io->u_new, q);
    return step_converged(c->m, c->rt, c->sys, p, q, Fn, c->tol) ? 1 : 0;
}

/* Along that step from p, q the full step's point: stopped past the first kink it crosses (when
 * kinks, else the full step), then halved until the merit at Fn is no higher than at p (at most
 * RATE_MAX_HALVINGS times); q becomes the point moved to. */
static void newton_move(const struct newton_ctx *c, struct rate_point *p, const double *Fn, int kinks,
                        struct rate_point *q)
{
    double alpha = kinks ? kink_step(c->rt, c->sys, p, q) : 1, ut[IMPLICIT_NU];
    const double phi0 = merit(c->m, c->rt, c->sys, c->dt, p, Fn);
    for (int ls = 0;; ls++) {
        if (alpha < 1) {
            for (int i = 0; i < c->sys->n; i++) ut[i] = p->u[i] + alpha * (c->io->u_new[i] - p->u[i]);
            point_eval(c->m, c->rt, c->sys, ut, q);
        }
        if (merit(c->m, c->rt, c->sys, c->dt, q, Fn) <= phi0 || ls == RATE_MAX_HALVINGS) break;
        alpha *= 0.5;
    }
}

/* The hold, from the iterate p (q: the other point's storage) of a step not converged within
 * RATE_MAX_SOLVES: Fn held while Newton converges on its merit, then updated (hold_update), until a
 * full Newton step passes step_converged with Fn unchanged by the update within c->tol. Returns
 * 1 converged (c->io its solve), 0 not within RATE_HOLD_SOLVES (c->io the last), -1 singular. */
static int rate_hold(const struct newton_ctx *c, struct rate_point *p, struct rate_point *q, double *Fn)
{
    struct hold h = {.beta_scale = 1, .last_res = INFINITY};
    int update = 1;
    for (int it = 0; it < RATE_HOLD_SOLVES; it++) {
        const int same = update ? hold_update(c->rt, p, Fn, c->tol, &h) : 0;
        if (newton_solve(c, p, Fn, q, 0) != 0) return -1;
        const int small = step_converged(c->m, c->rt, c->sys, p, q, Fn, c->tol);
        if (small && same) return 1;
        update = small;
        newton_move(c, p, Fn, 0, q);
        struct rate_point *t = p;
        p = q, q = t;
    }
    return 0;
}

/* Newton's method on the step's equations (newton_coefficients), from the secant step (each rate
 * term as a damper of its secant at the current rates, the earlier scheme's step). Each Newton
 * step stops past the first kink it crosses (kink_step) and is shortened by halving until it
 * lowers the merit (the equations are its gradient while friction's normal forces are held, and
 * every linearisation is positive definite, so a Newton step is a descent direction), until
 * step_converged. Friction's normal force is a fixed point carried along: at each iterate it is
 * set to the normal law's value there, and the iteration ends when it no longer changes either.
 * Why (docs/model.md, "The dynamic integrator"; docs/design.md, "The implicit step"): g = |v|^0.1
 * is nearly a sign function; its secant at the last step's rate, applied to the new rate, is a damper
 * up to ten times stiffer or weaker than the law there, and in a held grasp that lag sustained a
 * three-step cycle of the pad forces (+-5%, at 1 ms and at 0.2 ms). Iterated secants converge like
 * v^0.9 (slowly); Newton alone
 * oscillates across v = 0 and across the kinks at v_lin. A step not converged within
 * RATE_MAX_SOLVES is cycling: friction's normal force, reset at every iterate, overshoots its fixed
 * point (each reset changes the merit, so the line search no longer forces a descent), or an
 * iterate sits on a kink. From there the hold: Fn is held while Newton converges on the one merit,
 * then relaxed toward the normal law's force (hold_update), without kink stops; it ends on the same
 * test. One that has not converged in the hold either keeps its last solve (a stable
 * linearly implicit step) and is counted in st. */
static void rate_check(const struct hand_model *m, const struct rate_terms *rt, const struct implicit_system *sys,
                       const int locked[DOF_COUNT], const struct implicit_contact *ic, double dt,
                       const struct linear_coeffs *sec, const struct implicit_out *io, struct rate_stats *st);

int rate_newton(const struct hand_model *m, const struct rate_terms *rt, const struct implicit_system *sys,
                const int locked[DOF_COUNT], struct implicit_contact *ic, double dt, const struct linear_coeffs *sec,
                struct implicit_out *io, struct rate_stats *st)
{
    const double tol = st && st->iteration_tol > 0 ? st->iteration_tol : RATE_TOL;
    for (int k = 0; k < rt->ncontacts; k++) {
        ic[k].F0_N = sec->F0_N[k];
        ic[k].k_N_s_per_m = sec->k_N_s_per_m[k];
        ic[k].friction_c_N_s_per_m = sec->friction_c_N_s_per_m[k];
        memset(ic[k].friction_dir, 0, sizeof ic[k].friction_dir);
        ic[k].friction_c_dir_N_s_per_m = ic[k].friction_off_N = 0;
    }
    /* the secant start: the DoFs' secants, and the table's (|F(v)| / |v|) at the object's velocities now */
    double Q0[IMPLICIT_NU] = {0}, K[IMPLICIT_NU] = {0};
    memcpy(Q0, sec->Q0_Nm, sizeof sec->Q0_Nm);
    memcpy(K, sec->K_Nm_s_per_rad, sizeof sec->K_Nm_s_per_rad);
    for (int a = 0; a < object_dofs(rt, sys); a++) {
        const double v = sys->u[DOF_COUNT + a];
        double slope, P, F = table_law(rt->table, a, v, &slope, &P);
        K[DOF_COUNT + a] = fabs(v) > table_width(rt->table, a) ? fabs(F) / fabs(v) : slope;
    }
    if (implicit_solve_velocity(sys, Q0, K, locked, ic, dt, 1, io) != 0) return -1;
    struct rate_point pt[2], *p = &pt[0], *q = &pt[1];
    point_eval(m, rt, sys, io->u_new, p);
    double Fn[RATE_MAX_CONTACTS];
    memcpy(Fn, p->pad_N, sizeof Fn); /* friction's normal force to start with: the secant step's */
    struct newton_ctx c = {m, rt, sys, locked, ic, dt, tol, io, Q0, K};
    int converged = 0;
    for (int it = 0; it < RATE_MAX_SOLVES; it++) {
        int same = 1;
        if (it > 0)
            for (int k = 0; k < rt->ncontacts; k++) {
                if (fabs(p->pad_N[k] - Fn[k]) > tol * (Fn[k] + RATE_TOL_FLOOR_N)) same = 0;
                Fn[k] = p->pad_N[k];
            }
        int coefficients_at_p = 0;
        if (it > 0 && same) {
            const int r = chord_converged(&c, p, Fn, q);
            if (r > 0) {
                converged = 1;
                break;
            }
            coefficients_at_p = 1; /* either way chord_converged made them at p */
        }
        if (newton_solve(&c, p, Fn, q, coefficients_at_p) != 0) return -1;
        if (it > 0 && same && step_converged(m, rt, sys, p, q, Fn, tol)) {
            converged = 1;
            break;
        }
        newton_move(&c, p, Fn, 1, q);
        struct rate_point *t = p;
        p = q, q = t;
    }
    if (!converged) {
        if (st) st->residual_at_cap = rate_residual(m, rt, sys, locked, dt, io->u_new);
        const int held = rate_hold(&c, p, q, Fn);
        if (held < 0) return -1;
        if (st && held) st->held_steps++, st->residual_held = rate_residual(m, rt, sys, locked, dt, io->u_new);
        if (st && !held) st->unconverged_steps++;
    }
    /* the forces of the last solve (the converged one, or the last of the limit), with its coefficients */
    implicit_outputs(sys, Q0, K, ic, io);
    if (st && st->check_tol > 0) rate_check(m, rt, sys, locked, ic, dt, sec, io, st);
    return 0;
}

/* The check (rate_stats.check_tol > 0): the same step iterated again, on copies, to that tolerance,
 * and how far the step's result io lies from it: each pad's normal force relative to the tight one's
 * (+ RATE_TOL_FLOOR_N), each velocity in rad/s (m/s for the object's). */
static void rate_check(const struct hand_model *m, const struct rate_terms *rt, const struct implicit_system *sys,
                       const int locked[DOF_COUNT], const struct implicit_contact *ic, double dt,
                       const struct linear_coeffs *sec, const struct implicit_out *io, struct rate_stats *st)
{
    struct implicit_contact ic_t[RATE_MAX_CONTACTS];
    struct implicit_out io_t;
    struct rate_stats st_t = {.iteration_tol = st->check_tol};
    memcpy(ic_t, ic, sizeof ic[0] * (size_t)sys->nc);
    if (rate_newton(m, rt, sys, locked, ic_t, dt, sec, &io_t, &st_t) != 0) return;
    st->checked_steps++;
    double force = 0, u = 0;
    for (int k = 0; k < sys->nc; k++) {
        const double e = fabs(io->normal_N[k] - io_t.normal_N[k]) / (fabs(io_t.normal_N[k]) + RATE_TOL_FLOOR_N);
        if (e > force) force = e;
    }
    for (int i = 0; i < sys->n; i++) {
        const double e = fabs(io->u_new[i] - io_t.u_new[i]);
        if (e > u) u = e;
    }
    if (force > st->check_force_rel) st->check_force_rel = force;
    if (u > st->check_u) st->check_u = u;
    st->check_force_rel_sum += force, st->check_u_sum += u;
}
