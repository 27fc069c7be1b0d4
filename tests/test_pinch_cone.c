/* test_pinch_cone.c: can any thumb pattern hold the pinch meter on its distal pad? (docs/experiments.md,
 * "key_pinch and tip_pinch", "The thumb's cone, measured".) At the placing posture of key and tip pinch
 * (pinch_place, the scenes' meter groups) the thumb is in static balance against the meter face when
 *     R0 + sum_u B_u s_u + G F = 0      on the thumb's free DoFs (3 with the IP fused, 4 free),
 * with R0 the gravity and passive (mean branch) moments (statics_residual at zero activation), B_u = r_u(q)
 * F_u(1) the moment of muscle u at full activation (path.c arms, muscle_force_static), s_u in [0, 1] its
 * force as a fraction of that (the static force K(A) e is monotone in A from 0 to F_u(1), so every s_u is one
 * activation), G F the moments of the face's force F on the distal phalanx at the pad's contact point
 * (kin_force_to_moments). F = Fn n + Ft, n the face's normal; the pad holds when |Ft| <= mu_pad Fn.
 *   model      the columns B_u and R0 are the model's: statics_residual with one muscle at 100 % minus at 0 %
 *              gives B_u to 1e-9 N m (so the question is linear in s, as used);
 *   cone       NLopt (SLSQP; the problem is convex: a linear objective, linear balances, a second-order cone)
 *              over s and F with the experiment's thumb muscles (FPL FPB APB AdPo AdPt DI1t): at every placing
 *              posture of both pinches (IP fused 0 or 20 deg, or free) a balance exists with F in the cone and
 *              Fn > 15 N, checked again by the model's own residual at the activations that give those forces
 *              (|R| < 1e-6 N m on the thumb's free DoFs), and the smallest angle to n of a balance with
 *              Fn >= 1 N (bisection on the cone's half-angle) is below atan(mu_pad) = 26.6 deg;
 *   named      the experiment's named patterns push outside the cone at the fused key postures (least squares);
 *   index      the same question on the index's side (its pad pushed along -n, every index muscle): key pinch
 *              holds at most a few newtons, limited by the MCP's adduction (the hand bound from that joint's
 *              row alone, and the bound without that row far larger); tip pinch more;
 *   tip hold   a dynamic hold of the experiment (pinch_hold_quiet, 1.5 s) with the thumb's cone pattern and the
 *              index at FDP, EI, DI1p, DI1t 100 % keeps the meter on both distal pads, faces within 2 %, still,
 *              the index within its range. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "hand_fixture.h"
#include "exp_lateral.h"
#include "exp_pinch.h"
#include "kin.h"
#include "linalg.h"
#include "muscle.h"
#include <math.h>
#include <nlopt.h>
#include <stdio.h>
#include <stdlib.h>

#define NT 4 /* the thumb's DoFs: CMC_flex, CMC_add, MP_flex, IP_flex */
#define ALL_MUSCLES ((1u << MUS_COUNT) - 1)
/* the thumb muscles of the experiment's optimized case (optimize_muscles of both scenes) */
#define OPT_SET (1u << MUS_FPL | 1u << MUS_FPB | 1u << MUS_APB | 1u << MUS_ADPO | 1u << MUS_ADPT | 1u << MUS_DI1T)
#define FMIN_N 1.0 /* a reading worth the name: the closest-angle balances press at least 1 N */

struct cone {
    const char *name;
    int nd, dof[NT];                           /* the thumb's free DoFs */
    int nm, mus[MUS_COUNT];                    /* the muscles with an arm at one of them */
    double R0[NT], B[NT][MUS_COUNT], G[NT][3]; /* G columns: F along n, t1, t2 */
    double n[3], t1[3], t2[3], mu;
    double tan_cone; /* the cone used by the constraint (mu, or the bisection's trial) */
    double q[DOF_COUNT];
    double point[3]; /* the thumb pad's contact point on the face (m) */
};

static void cross(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1], c[1] = a[2] * b[0] - a[0] * b[2], c[2] = a[0] * b[1] - a[1] * b[0];
}

/* The placing of the scenes' meter groups (scenes/key_pinch.cfg, tip_pinch.cfg) for hand F. */
static void place(int tip, struct hand_model *F, struct environment *env, double q[DOF_COUNT])
{
    struct hs_error err = {0};
    static const double key_deg[DOF_COUNT] = {-5, 12, 20, 10, 60, 0, 20, 10};
    static const double tip_deg[DOF_COUNT] = {25, 8, -10, -10, 40, 0, 30, 10};
    struct exp_pinch_spec sp;
    memset(&sp, 0, sizeof sp);
    sp.m = F, sp.tip = tip, sp.preload_m = 5e-4;
    sp.index_pad = tip ? PAD_IDP : PAD_IMP, sp.index_rest = !tip;
    for (int d = 0; d < DOF_COUNT; d++) sp.posture_rad[d] = (tip ? tip_deg : key_deg)[d] * HS_DEG;
    sp.hold_act[MUS_DI1P] = sp.hold_act[MUS_DI1T] = 0.1;
    if (tip) sp.hold_act[MUS_FDP] = sp.hold_act[MUS_FDS] = 0.1;
    assert_int_equal(meter_load("scenes/hand/meter.tsv", &sp.meter, &err), HS_OK);
    assert_int_equal(pinch_place(&sp, F, env, q), 0);
}

/* The placing posture and the balance's linear parts. tip: tip pinch; fuse_deg: the IP fused there (NAN: free). */
static void cone_build_side(struct cone *c, int tip, double fuse_deg, struct hand_model *F, unsigned allowed,
                            int index_side)
{
    *F = M;
    struct hs_error err = {0};
    if (!isnan(fuse_deg)) {
        struct surgery s = {.kind = SURGERY_FUSION, .dof = DOF_IP_FLEX, .angle_rad = fuse_deg * HS_DEG};
        assert_int_equal(surgery_apply(F, &s, &err), HS_OK);
    }
    struct environment env;
    place(tip, F, &env, c->q);
    const int ipad = tip ? PAD_IDP : PAD_IMP;
    /* the thumb's distal pad on its face */
    const struct object_state obj = {{env.centre_m[0], env.centre_m[1], env.centre_m[2]}, {0, 0, 0}, {0, 0, 0}};
    struct hand_sources src;
    sim_sources_evaluate(F, &env, c->q, NULL, &obj, &src);
    const struct pad_contact *pc = NULL;
    for (int k = 0; k < src.ncontacts; k++)
        if (src.contact[k].pad == (index_side ? ipad : PAD_TDP) && src.contact[k].other_seg < 0) pc = &src.contact[k];
    assert_non_null(pc);
    memcpy(c->n, pc->geom.normal, sizeof c->n);
    memcpy(c->point, pc->geom.point, sizeof c->point);
    const double e[3] = {fabs(c->n[0]) < 0.9 ? 1 : 0, fabs(c->n[0]) < 0.9 ? 0 : 1, 0};
    cross(c->n, e, c->t1);
    const double l = sqrt(c->t1[0] * c->t1[0] + c->t1[1] * c->t1[1] + c->t1[2] * c->t1[2]);
    for (int i = 0; i < 3; i++) c->t1[i] /= l;
    cross(c->n, c->t1, c->t2);
    /* R0 and the muscles, the hand alone (no contact) at rest */
    const struct environment none = environment_default();
    const double zero[MUS_COUNT] = {0};
    double R0[DOF_COUNT], Gk[3][DOF_COUNT];
    statics_residual(F, &none, zero, c->q, R0, NULL);
    sim_sources_evaluate(F, &none, c->q, NULL, &obj, &src);
    const double *basis[3] = {c->n, c->t1, c->t2};
    for (int k = 0; k < 3; k++) {
        memset(Gk[k], 0, sizeof Gk[k]);
        kin_force_to_moments(&src.pose, index_side ? env_pad_segment(ipad) : SEG_THUMB_DP, pc->geom.point, basis[k],
                             Gk[k]);
    }
    c->nd = 0;
    for (int d = index_side ? NT : 0; d < (index_side ? DOF_COUNT : NT); d++)
        if (!F->fused[d]) c->dof[c->nd++] = d;
    c->nm = 0;
    for (int u = 0; u < MUS_COUNT; u++) {
        const double Fu = muscle_force_static(&F->muscle[u], model_activation(F, u, 1), src.paths.e_m[u], NULL);
        int crosses = 0;
        for (int i = 0; i < c->nd; i++) crosses |= src.paths.r_m[u][c->dof[i]] != 0;
        if (!crosses || !(allowed >> u & 1u)) continue;
        for (int i = 0; i < c->nd; i++) c->B[i][c->nm] = src.paths.r_m[u][c->dof[i]] * Fu;
        c->mus[c->nm++] = u;
    }
    for (int i = 0; i < c->nd; i++) {
        c->R0[i] = R0[c->dof[i]];
        for (int k = 0; k < 3; k++) c->G[i][k] = Gk[k][c->dof[i]];
    }
    c->mu = F->friction.mu_pad;
}

static void cone_build(struct cone *c, int tip, double fuse_deg, struct hand_model *F, unsigned allowed)
{
    cone_build_side(c, tip, fuse_deg, F, allowed, 0);
}

/* x = (s_1..s_nm, Fn, Ft1, Ft2): the thumb's unbalanced moment at DoF row i */
static double imbalance(const struct cone *c, int i, const double *x, double *grad)
{
    double h = c->R0[i];
    for (int j = 0; j < c->nm; j++) h += c->B[i][j] * x[j];
    for (int k = 0; k < 3; k++) h += c->G[i][k] * x[c->nm + k];
    if (grad) {
        for (int j = 0; j < c->nm; j++) grad[j] = c->B[i][j];
        for (int k = 0; k < 3; k++) grad[c->nm + k] = c->G[i][k];
    }
    return h;
}

static void eq_balance(unsigned m, double *h, unsigned n, const double *x, double *grad, void *data)
{
    for (unsigned i = 0; i < m; i++) h[i] = imbalance(data, (int)i, x, grad ? grad + i * n : NULL);
}

/* |Ft| - tan_cone Fn <= 0 (smoothed by 1e-9 N at Ft = 0) */
static double in_cone(unsigned n, const double *x, double *grad, void *data)
{
    const struct cone *c = data;
    const double a = x[c->nm + 1], b = x[c->nm + 2], t = sqrt(a * a + b * b + 1e-18);
    if (grad) {
        memset(grad, 0, n * sizeof *grad);
        grad[c->nm] = -c->tan_cone, grad[c->nm + 1] = a / t, grad[c->nm + 2] = b / t;
    }
    return t - c->tan_cone * x[c->nm];
}

static double neg_fn(unsigned n, const double *x, double *grad, void *data)
{
    const struct cone *c = data;
    if (grad) memset(grad, 0, n * sizeof *grad), grad[c->nm] = -1;
    return -x[c->nm];
}

static double sq_imbalance(unsigned n, const double *x, double *grad, void *data)
{
    const struct cone *c = data;
    double s = 0, g[MUS_COUNT + 3];
    if (grad) memset(grad, 0, n * sizeof *grad);
    for (int i = 0; i < c->nd; i++) {
        const double h = imbalance(c, i, x, g);
        s += h * h;
        for (unsigned j = 0; j < n && grad; j++) grad[j] += 2 * h * g[j];
    }
    return s;
}

static nlopt_opt cone_opt(struct cone *c, double fn_min, double x[])
{
    const unsigned n = (unsigned)c->nm + 3;
    nlopt_opt o = nlopt_create(NLOPT_LD_SLSQP, n);
    double lo[MUS_COUNT + 3], hi[MUS_COUNT + 3];
    for (int j = 0; j < c->nm; j++) lo[j] = 0, hi[j] = 1, x[j] = 0.5;
    lo[c->nm] = fn_min, hi[c->nm] = 500, x[c->nm] = fmax(fn_min, 1);
    for (int k = 1; k < 3; k++) lo[c->nm + k] = -500, hi[c->nm + k] = 500, x[c->nm + k] = 0;
    nlopt_set_lower_bounds(o, lo), nlopt_set_upper_bounds(o, hi);
    nlopt_add_inequality_constraint(o, in_cone, c, 1e-10);
    nlopt_set_xtol_rel(o, 1e-12), nlopt_set_ftol_abs(o, 1e-16), nlopt_set_maxeval(o, 5000);
    return o;
}

/* The largest Fn of a balance with F within the friction cone: -1 when no balance lies in the cone. */
static double max_normal_in_cone(struct cone *c, double x[])
{
    double f, tol[NT] = {1e-9, 1e-9, 1e-9, 1e-9};
    c->tan_cone = c->mu;
    nlopt_opt o = cone_opt(c, 0, x);
    nlopt_add_equality_mconstraint(o, (unsigned)c->nd, eq_balance, c, tol);
    nlopt_set_min_objective(o, neg_fn, c);
    nlopt_optimize(o, x, &f);
    nlopt_destroy(o);
    double worst = fmax(0, in_cone((unsigned)c->nm + 3, x, NULL, c));
    for (int i = 0; i < c->nd; i++) worst = fmax(worst, fabs(imbalance(c, i, x, NULL)));
    return worst < 1e-6 ? x[c->nm] : -1;
}

/* The least unbalanced moment (sum of squares, N^2 m^2) with F in the cone of half-angle atan(t), Fn >= FMIN_N;
 * convex, so SLSQP's answer is the global one. x: the pattern and force found. */
static double least_imbalance(struct cone *c, double t, double x[])
{
    double f;
    c->tan_cone = t;
    nlopt_opt o = cone_opt(c, FMIN_N, x);
    nlopt_set_min_objective(o, sq_imbalance, c);
    nlopt_optimize(o, x, &f);
    nlopt_destroy(o);
    return sq_imbalance((unsigned)c->nm + 3, x, NULL, c);
}

/* The smallest angle (deg) to n of any balance with Fn >= FMIN_N: bisection on the cone's half-angle. */
static double min_angle_deg(struct cone *c, double x[])
{
    double lo = 0, hi = 89.9;
    if (least_imbalance(c, tan(hi * HS_DEG), x) > 1e-12) return 90; /* not even a push within 89.9 deg */
    while (hi - lo > 0.01) {
        const double mid = 0.5 * (lo + hi);
        if (least_imbalance(c, tan(mid * HS_DEG), x) > 1e-12) lo = mid;
        else hi = mid;
    }
    least_imbalance(c, tan(lo * HS_DEG), x); /* just inside the infeasible side: what is left unbalanced */
    return hi;
}

/* The angle (deg) to n of the least-squares push of a pattern (activations act) over the free DoFs. */
static double pattern_angle_deg(const struct cone *c, const struct hand_model *F, const double act[MUS_COUNT])
{
    double R[DOF_COUNT], A[9] = {0}, b[3] = {0}, f[3];
    const struct environment none = environment_default();
    statics_residual(F, &none, act, c->q, R, NULL);
    for (int i = 0; i < c->nd; i++)
        for (int k = 0; k < 3; k++) {
            b[k] -= c->G[i][k] * R[c->dof[i]];
            for (int l = 0; l < 3; l++) A[3 * k + l] += c->G[i][k] * c->G[i][l];
        }
    assert_int_equal(linalg_solve_spd(3, 3, A, b, f), 0);
    return atan2(hypot(f[1], f[2]), f[0]) / HS_DEG;
}

static const char *case_name(int tip, double fuse_deg, char *buf, size_t len)
{
    if (isnan(fuse_deg)) snprintf(buf, len, "%s IP free", tip ? "tip" : "key");
    else snprintf(buf, len, "%s IP fused %g", tip ? "tip" : "key", fuse_deg);
    return buf;
}

static void test_model_columns(void **state)
{
    (void)state;
    static struct hand_model F;
    struct cone c;
    for (int tip = 0; tip < 2; tip++) {
        cone_build(&c, tip, NAN, &F, ALL_MUSCLES);
        const struct environment none = environment_default();
        double act[MUS_COUNT] = {0}, R[DOF_COUNT];
        for (int j = 0; j < c.nm; j++) {
            act[c.mus[j]] = 1;
            statics_residual(&F, &none, act, c.q, R, NULL);
            act[c.mus[j]] = 0;
            for (int i = 0; i < c.nd; i++) assert_true(fabs(R[c.dof[i]] - c.R0[i] - c.B[i][j]) < 1e-9);
        }
    }
}


/* The activation that gives muscle u the fraction s of its full static force at excess length e_m:
 * K(A) e = s K(1) e with K(A) = A Km Kt / (A Km + Kt) (muscle.h), so A = f Kt / (Km (Kt e - f)), f = s K(1) e. */
static double activation_for(const struct muscle_params *p, double s, double e_m)
{
    const double f = s * muscle_force_static(p, 1, e_m, NULL);
    return f > 0 ? fmin(1, f * p->Kt_N_per_m / (p->Km_N_per_m * (p->Kt_N_per_m * e_m - f))) : 0;
}

static void test_cone_holds(void **state)
{
    (void)state;
    static struct hand_model F;
    struct cone c;
    const double fuse[3] = {0, 20, NAN};
    for (int tip = 0; tip < 2; tip++)
        for (int k = 0; k < 3; k++) {
            char nm[64];
            cone_build(&c, tip, fuse[k], &F, OPT_SET);
            double x[MUS_COUNT + 3], y[MUS_COUNT + 3];
            const double fn = max_normal_in_cone(&c, x), amin = min_angle_deg(&c, y);
            print_message("%s: largest Fn in the cone %.2f N (|Ft| %.2f N); smallest angle to n %.1f deg\n",
                          case_name(tip, fuse[k], nm, sizeof nm), fn, hypot(x[c.nm + 1], x[c.nm + 2]), amin);
            assert_true(fn > 15);
            assert_true(amin < atan(c.mu) / HS_DEG);
            /* by the model's own residual, not the columns: the pattern as activations, the face's force at the pad */
            const struct environment none = environment_default();
            const struct object_state obj = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
            struct hand_sources src;
            sim_sources_evaluate(&F, &none, c.q, NULL, &obj, &src);
            double act[MUS_COUNT] = {0}, R[DOF_COUNT], Fw[3];
            for (int j = 0; j < c.nm; j++) {
                const int u = c.mus[j];
                act[u] = activation_for(&F.muscle[u], x[j], src.paths.e_m[u]);
                assert_true(act[u] >= 0 && act[u] <= 1 && model_activation(&F, u, act[u]) == act[u]);
                print_message("  %s %.0f %%", hs_muscle_abbr[u], 100 * act[u]);
            }
            print_message("\n");
            statics_residual(&F, &none, act, c.q, R, NULL);
            for (int i = 0; i < 3; i++) Fw[i] = x[c.nm] * c.n[i] + x[c.nm + 1] * c.t1[i] + x[c.nm + 2] * c.t2[i];
            kin_force_to_moments(&src.pose, SEG_THUMB_DP, c.point, Fw, R);
            for (int i = 0; i < c.nd; i++) assert_true(fabs(R[c.dof[i]]) < 1e-6);
            const double fn_w = Fw[0] * c.n[0] + Fw[1] * c.n[1] + Fw[2] * c.n[2];
            const double ft2 = Fw[0] * Fw[0] + Fw[1] * Fw[1] + Fw[2] * Fw[2] - fn_w * fn_w;
            assert_true(fn_w > 15 && sqrt(fmax(0, ft2)) <= c.mu * fn_w * (1 + 1e-6));
        }
}

/* The named patterns of the experiment (with the index hold, whose DI1t crosses the thumb's CMC) push outside the
 * cone at the fused key postures, as docs/experiments.md says; tip pinch's are printed (the alternative's, IP free,
 * lies inside the cone). */
static void test_named_outside(void **state)
{
    (void)state;
    static struct hand_model F;
    struct cone c;
    double named[LP_NAMED][MUS_COUNT];
    lateral_named_patterns(named);
    for (int tip = 0; tip < 2; tip++)
        for (int k = 0; k < 3; k++) {
            char nm[64];
            const double fuse = k == 2 ? NAN : 20 * k;
            cone_build(&c, tip, fuse, &F, ALL_MUSCLES);
            for (int p = k == 2 ? 2 : 0; p < (k == 2 ? 3 : 2); p++) {
                double act[MUS_COUNT];
                memcpy(act, named[p], sizeof act);
                act[MUS_DI1P] += 0.1, act[MUS_DI1T] += 0.1;
                if (tip) act[MUS_FDP] += 0.1, act[MUS_FDS] += 0.1;
                const double a = pattern_angle_deg(&c, &F, act);
                print_message("%s, %s: push %.1f deg from n\n", case_name(tip, fuse, nm, sizeof nm),
                              p == 2 ? "alternative"
                              : p    ? "FPL"
                                     : "AdP",
                              a);
                if (!tip && k < 2) assert_true(a > atan(c.mu) / HS_DEG);
            }
        }
}

/* Drop the balance of DoF row r: what the other joints alone would allow. */
static void drop_row(struct cone *c, int r)
{
    for (int i = r; i + 1 < c->nd; i++) {
        c->dof[i] = c->dof[i + 1], c->R0[i] = c->R0[i + 1];
        memcpy(c->B[i], c->B[i + 1], sizeof c->B[i]), memcpy(c->G[i], c->G[i + 1], sizeof c->G[i]);
    }
    c->nd--;
}

/* The index's side: its pad pushed along -n by the face, every index muscle in [0, 1]. Key pinch: the MCP's
 * adduction limits it; by hand at that row, with the abductors' full moments (the negative B entries) and the
 * face's force in the cone, Fn (G_n - mu |G_t|) <= -R0 - sum_u min(0, B_u). */
static void test_index_limits(void **state)
{
    (void)state;
    static struct hand_model F;
    struct cone c;
    for (int tip = 0; tip < 2; tip++) {
        cone_build_side(&c, tip, 20, &F, ALL_MUSCLES, 1);
        double x[MUS_COUNT + 3];
        const double fn = max_normal_in_cone(&c, x);
        int ra = 0;
        while (c.dof[ra] != DOF_MCP_ADD) ra++;
        double need = -c.R0[ra];
        for (int j = 0; j < c.nm; j++) need -= fmin(0, c.B[ra][j]);
        const double bound = need / (c.G[ra][0] - c.mu * hypot(c.G[ra][1], c.G[ra][2]));
        drop_row(&c, ra);
        const double fn_free = max_normal_in_cone(&c, x);
        print_message("%s pinch, index side: largest Fn in the cone %.2f N; MCP_add bound by hand %.2f N; without "
                      "the MCP_add balance %.2f N\n",
                      tip ? "tip" : "key", fn, bound, fn_free);
        assert_true(fn > 0 && fn <= bound + 1e-6);
        if (!tip) assert_true(fn >= 0.8 * bound && fn_free > 2 * fn); /* key: MCP_add is the limit */
    }
}

/* Tip pinch is held, dynamically, on the pads with the index free: the thumb's pattern of largest Fn in the cone
 * at IP fused 20 (FPL about 33 %, AdPo and AdPt 100 %), the index at FDP, EI, DI1p and DI1t 100 % (found by a
 * grid over the index's seven muscles at 0, 50 and 100 %; EI or EDC is needed, neither is in the scenes'
 * optimize_muscles). The hold is the experiment's (pinch_hold_quiet, 1 ms, 1.5 s = settle_s). */
static void test_tip_hold_exists(void **state)
{
    (void)state;
    static struct hand_model F;
    struct cone c;
    cone_build(&c, 1, 20, &F, OPT_SET);
    double x[MUS_COUNT + 3];
    assert_true(max_normal_in_cone(&c, x) > 15);
    const struct environment none = environment_default();
    const struct object_state obj0 = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    struct hand_sources src;
    sim_sources_evaluate(&F, &none, c.q, NULL, &obj0, &src);
    double act[MUS_COUNT] = {0};
    for (int j = 0; j < c.nm; j++) act[c.mus[j]] = activation_for(&F.muscle[c.mus[j]], x[j], src.paths.e_m[c.mus[j]]);
    act[MUS_FDP] = act[MUS_EI] = act[MUS_DI1P] = act[MUS_DI1T] = 1;
    struct environment env;
    double q[DOF_COUNT];
    place(1, &F, &env, q);
    struct pinch_hold h;
    struct hs_error err = {0};
    assert_int_equal(pinch_hold_quiet(&F, &env, PAD_IDP, q, act, 1.5, 1e-3, &h, &err), HS_OK);
    const double reading = meter_reading_N(h.thumb_N, h.index_N);
    print_message("tip pinch held: thumb FPL %.0f %%, AdPo %.0f %%, AdPt %.0f %%; reading %.2f N (faces %.3f, %.3f N), "
                  "slide %.3f mm/s, pad shares %.2f %.2f\n",
                  100 * act[MUS_FPL], 100 * act[MUS_ADPO], 100 * act[MUS_ADPT], reading, h.thumb_N, h.index_N,
                  1e3 * h.slide_m_s, h.thumb_share, h.index_share);
    assert_false(h.lost);
    assert_true(reading > 5 && fabs(h.thumb_N - h.index_N) <= 0.02 * reading && fabs(h.slide_m_s) < 5e-4);
    assert_true(h.thumb_share > PN_ON_PADS && h.index_share > PN_ON_PADS);
    for (int d = DOF_MCP_FLEX; d <= DOF_DIP_FLEX; d++)
        assert_true(h.q_rad[d] >= F.rom_min_rad[d] && h.q_rad[d] <= F.rom_max_rad[d]);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_model_columns),   cmocka_unit_test(test_cone_holds),
        cmocka_unit_test(test_named_outside),   cmocka_unit_test(test_index_limits),
        cmocka_unit_test(test_tip_hold_exists),
    };
    return cmocka_run_group_tests(tests, setup_model, NULL);
}
