/* statics.c: equilibrium posture by damped, bounded Newton (see statics.h). */
#include "statics.h"
#include "kin.h"
#include "linalg.h"
#include "path.h"
#include "sim.h"
#include <math.h>
#include <string.h>

#define FD_STEP_RAD 1e-7
#define TOL_NM 1e-7      /* residual tolerance: 1e-7 N m is ~1e-4 deg on the softest joint */
#define MAX_STEP_RAD 0.2 /* Newton steps are clipped: the exponentials mislead far from home */
#define MAX_ITER 200
#define EDGE_M 1e-6 /* the static pad law's onset ramp (statics_residual) */
/* continuation (statics_solve_continued): the first fraction of the way from the converged
 * activations, and the smallest before it gives up (8 halvings) */
#define CONT_FIRST_STEP 0.125
#define CONT_MIN_STEP (0.125 / 256)
/* continuation in the object's position (statics_solve_object_continued): the first distance tried
 * for a clear start, the farthest, the largest step toward the object's place (1 mm: a tenth of a
 * pad's depth range at its stiffest, so Newton starts within its basin) and the smallest */
#define OBJ_CLEAR_FIRST_M 0.005
#define OBJ_CLEAR_MAX_M 0.32
#define OBJ_STEP_M 0.001
#define OBJ_MIN_STEP_M 1e-6
#define OBJ_NEAR_NM 1e-4

/* The residual of statics_residual, and (e_m not NULL) the muscle-tendon lengths it was computed with. */
static void residual_at(const struct hand_model *m, const struct environment *env, const double act[MUS_COUNT],
                        const double q[DOF_COUNT], double R[DOF_COUNT], double pad_normal[PAD_COUNT],
                        double e_m[MUS_COUNT])
{
    /* a fixed object, or a free one where it starts, at rest */
    struct object_state obj = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    if (env) memcpy(obj.centre_m, env->centre_m, sizeof obj.centre_m);
    struct hand_sources src; /* the same evaluation as the dynamic step's, at rest */
    sim_sources_evaluate(m, env, q, NULL, &obj, &src);
    memcpy(R, src.gravity_Nm, DOF_COUNT * sizeof *R);
    for (int u = 0; u < MUS_COUNT; u++) {
        double a = model_activation(m, u, act[u]);
        if (a <= 0) continue;
        double F = muscle_force_static(&m->muscle[u], a, src.paths.e_m[u], NULL);
        for (int d = 0; d < DOF_COUNT; d++) R[d] += src.paths.r_m[u][d] * F;
    }
    /* at rest the passive law is its mean branch (g(0) = 0, no viscous moment) */
    for (int d = 0; d < DOF_COUNT; d++) R[d] += src.passive_mean_Nm[d];
    if (pad_normal) memset(pad_normal, 0, PAD_COUNT * sizeof *pad_normal);
    for (int c = 0; c < src.ncontacts; c++) {
        const struct pad_contact *pc = &src.contact[c];
        double F[3], Fn = pc->force.force_N;
        /* the pad law starts with a step, f1(0+) = (a_l + a_u)/2 = 0.01-0.05 N (pad.c), against 0 apart;
         * a pad that just touches may carry any force in [0, f1(0+)] at rest, and a balance that needs
         * less has no exact root (Newton stalls astride the edge, residuals 1e-5..1e-3 N m). The static
         * law ramps the step in over the first EDGE_M of depth instead, so such a balance is found
         * with the pad within a micrometre of the edge, carrying what it needs. */
        if (pc->geom.depth_m < EDGE_M) Fn *= pc->geom.depth_m / EDGE_M;
        for (int i = 0; i < 3; i++) F[i] = Fn * pc->geom.normal[i];
        kin_force_to_moments(&src.pose, (enum hs_segment)pc->seg, pc->geom.point, F, R);
        if (pc->other_seg >= 0) {
            /* a contact between the digits: the index takes the thumb's force reversed, at the same
             * point (Newton's third law; env.h: the normal points from the index toward the thumb) */
            double minus[3] = {-F[0], -F[1], -F[2]};
            kin_force_to_moments(&src.pose, (enum hs_segment)pc->other_seg, pc->geom.point, minus, R);
        } else if (pad_normal) {
            pad_normal[pc->pad] = Fn; /* the pads' forces on the object only: a digit contact is not one */
        }
    }
    if (e_m) memcpy(e_m, src.paths.e_m, MUS_COUNT * sizeof *e_m);
}

void statics_residual(const struct hand_model *m, const struct environment *env, const double act[MUS_COUNT],
                      const double q[DOF_COUNT], double R[DOF_COUNT], double pad_normal[PAD_COUNT])
{
    residual_at(m, env, act, q, R, pad_normal, NULL);
}


/* Which DoFs are free: not fused, and not pressed into a stop by the residual. */
static int free_set(const struct hand_model *m, const double q[DOF_COUNT], const double R[DOF_COUNT],
                    int idx[DOF_COUNT])
{
    int n = 0;
    for (int d = 0; d < DOF_COUNT; d++) {
        if (m->fused[d]) continue;
        if (q[d] <= m->stop_min_rad[d] && R[d] < 0) continue;
        if (q[d] >= m->stop_max_rad[d] && R[d] > 0) continue;
        idx[n++] = d;
    }
    return n;
}

static double norm_free(const double R[DOF_COUNT], const int idx[DOF_COUNT], int n)
{
    double s = 0;
    for (int i = 0; i < n; i++) s = fmax(s, fabs(R[idx[i]]));
    return s;
}

static void clamp(const struct hand_model *m, double q[DOF_COUNT])
{
    for (int d = 0; d < DOF_COUNT; d++) {
        if (m->fused[d]) q[d] = m->fused_rad[d];
        q[d] = fmin(fmax(q[d], m->stop_min_rad[d]), m->stop_max_rad[d]);
    }
}

/* The digit whose residual rows a DoF's or a segment's motion can reach: the thumb's DoFs come first. */
static int dof_digit(int d) { return d / DOFS_PER_DIGIT; }

int statics_digits_coupled(const struct hand_model *m, const struct environment *env, const double act[MUS_COUNT])
{
    if (env && env->digit_contact) return 1;
    for (int u = 0; u < MUS_COUNT; u++) {
        if (!(model_activation(m, u, act[u]) > 0)) continue; /* an idle unit adds nothing (statics_residual) */
        unsigned digits = 0;
        if (m->geometric[u]) {
            /* a line's length and arms move with its two segments (the palm, -1, does not move) */
            const int seg[2] = {m->line[u].origin_seg, m->line[u].insertion_seg};
            for (int k = 0; k < 2; k++)
                if (seg[k] >= 0) digits |= 1u << dof_digit(kin_dof_first((enum hs_segment)seg[k]));
        } else {
            for (int d = 0; d < DOF_COUNT; d++)
                if (m->moment_arm_m[u][d] != 0) digits |= 1u << dof_digit(d);
        }
        if (digits == 3u) return 1;
    }
    return 0;
}

/* The Jacobian dR/dq on the free DoFs idx[0..n) by forward differences into J (n x n, stride DOF_COUNT).
 * Where the digits are not coupled (statics_digits_coupled) the thumb's rows do not see the index's DoFs nor
 * the other way round, bit for bit: every source of a thumb row (its segments' gravity and pads, its own
 * passive moment, the muscles that cross it, whose lengths are its DoFs') is computed from the thumb's DoFs
 * alone, and a unit that does not cross it adds r F = 0 x F. A forward difference across the digits is then
 * (R - R) / h = +0 exactly, so one residual evaluation moves a DoF of each digit at once and gives both
 * columns: max(n_thumb, n_index) evaluations where there were n, the same J (Curtis, Powell and Reid's
 * column grouping, for the structure's two blocks). */
static void fd_jacobian(const struct hand_model *m, const struct environment *env, const double act[MUS_COUNT],
                        const double q[DOF_COUNT], const double R[DOF_COUNT], const int idx[DOF_COUNT], int n,
                        int coupled, double J[DOF_COUNT][DOF_COUNT])
{
    int col[DIGIT_COUNT][DOF_COUNT], ncol[DIGIT_COUNT] = {0, 0}, groups = 0;
    for (int j = 0; j < n; j++) {
        const int g = coupled ? 0 : dof_digit(idx[j]);
        col[g][ncol[g]++] = j;
    }
    for (int g = 0; g < DIGIT_COUNT; g++) groups = ncol[g] > groups ? ncol[g] : groups;
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) J[i][j] = 0;
    for (int k = 0; k < groups; k++) {
        double qp[DOF_COUNT], Rp[DOF_COUNT];
        memcpy(qp, q, sizeof qp);
        for (int g = 0; g < DIGIT_COUNT; g++)
            if (k < ncol[g]) qp[idx[col[g][k]]] += FD_STEP_RAD;
        residual_at(m, env, act, qp, Rp, NULL, NULL);
        for (int g = 0; g < DIGIT_COUNT; g++) {
            if (k >= ncol[g]) continue;
            const int j = col[g][k];
            /* coupled: every row of column j; else the rows of column j's digit */
            for (int i = 0; i < n; i++)
                if (coupled || dof_digit(idx[i]) == g) J[i][j] = (Rp[idx[i]] - R[idx[i]]) / FD_STEP_RAD;
        }
    }
}

/* Newton on the free DoFs. Each posture's residual is evaluated once: the residual at the step the line
 * search accepts is the next iteration's, and the last one is the answer's (with its pad forces and muscle
 * lengths), where evaluating it again at the top of each iteration and once more at the end gave the same
 * numbers for (k + 1) of the k (n + 2) + 2 evaluations of a k-iteration solve. */
int statics_solve(const struct hand_model *m, const struct environment *env, const double act[MUS_COUNT],
                  const double q0[DOF_COUNT], struct static_result *out, struct hs_error *err)
{
    double q[DOF_COUNT], R[DOF_COUNT], pad[PAD_COUNT], e_m[MUS_COUNT];
    memcpy(q, q0, sizeof q);
    clamp(m, q);
    memset(out, 0, sizeof *out);
    int idx[DOF_COUNT], n = 0;
    const int coupled = statics_digits_coupled(m, env, act);
    residual_at(m, env, act, q, R, pad, e_m);
    for (int it = 0; it < MAX_ITER; it++) {
        for (int d = 0; d < DOF_COUNT; d++)
            if (!isfinite(R[d]))
                return hs_fail(err, HS_ENUMERIC, "", 0, hs_dof_name[d],
                               "static solve: the moment is not finite at iteration %d", it);
        n = free_set(m, q, R, idx);
        double rn = norm_free(R, idx, n);
        out->iterations = it;
        if (rn < TOL_NM) {
            out->converged = 1;
            break;
        }
        double J[DOF_COUNT][DOF_COUNT], b[DOF_COUNT], dx[DOF_COUNT];
        fd_jacobian(m, env, act, q, R, idx, n, coupled, J);
        for (int i = 0; i < n; i++) b[i] = -R[idx[i]];
        if (linalg_solve(n, DOF_COUNT, &J[0][0], b, dx) != 0) break;
        double big = 0;
        for (int i = 0; i < n; i++) big = fmax(big, fabs(dx[i]));
        double scale = big > MAX_STEP_RAD ? MAX_STEP_RAD / big : 1;
        /* backtracking: accept the first step that lowers the residual norm */
        double lam = scale, best = rn;
        double qn[DOF_COUNT], Rn[DOF_COUNT], padn[PAD_COUNT], e_mn[MUS_COUNT];
        int accepted = 0;
        for (int ls = 0; ls < 30; ls++, lam *= 0.5) {
            memcpy(qn, q, sizeof qn);
            for (int i = 0; i < n; i++) qn[idx[i]] += lam * dx[i];
            clamp(m, qn);
            residual_at(m, env, act, qn, Rn, padn, e_mn);
            int idn[DOF_COUNT];
            int nn = free_set(m, qn, Rn, idn);
            double r2 = norm_free(Rn, idn, nn);
            if (isfinite(r2) && r2 < best) {
                accepted = 1;
                break;
            }
        }
        if (!accepted) break;
        double moved = 0;
        for (int d = 0; d < DOF_COUNT; d++) moved = fmax(moved, fabs(qn[d] - q[d]));
        memcpy(q, qn, sizeof q);
        memcpy(R, Rn, sizeof R);
        memcpy(pad, padn, sizeof pad);
        memcpy(e_m, e_mn, sizeof e_m);
        if (moved < 1e-13) break;
    }
    memcpy(out->pad_normal_N, pad, sizeof pad);
    n = free_set(m, q, R, idx);
    out->residual_Nm = norm_free(R, idx, n);
    out->converged = out->residual_Nm < 10 * TOL_NM;
    memcpy(out->q_rad, q, sizeof q);
    for (int u = 0; u < MUS_COUNT; u++) {
        double a = model_activation(m, u, act[u]);
        out->muscle_force_N[u] = a > 0 ? muscle_force_static(&m->muscle[u], a, e_m[u], NULL) : 0;
    }
    out->grip_N = out->pad_normal_N[PAD_IPP] + out->pad_normal_N[PAD_IMP] + out->pad_normal_N[PAD_IDP];
    if (env && env->kind == ENV_METER) {
        /* the meter's faces: the thumb's pads (web, TPP, TDP) press on one, the index's on the other (env.h) */
        for (int k = 0; k <= PAD_TDP; k++) out->meter_thumb_N += out->pad_normal_N[k];
        out->meter_index_N = out->grip_N;
    }
    return HS_OK;
}

int statics_continue(const struct hand_model *m, const struct environment *env, const double act[MUS_COUNT],
                     const double from_act[MUS_COUNT], const double from_q[DOF_COUNT], struct static_result *out,
                     struct hs_error *err)
{
    /* the activations moved from the converged solution toward act, each solve from the last
     * converged posture; a step that does not converge is halved, down to CONT_MIN_STEP */
    double s = 0, ds = CONT_FIRST_STEP, q[DOF_COUNT], a[MUS_COUNT];
    struct static_result sr;
    int r;
    memcpy(q, from_q, sizeof q);
    while (s < 1) {
        double t = fmin(1, s + ds);
        for (int u = 0; u < MUS_COUNT; u++) a[u] = from_act[u] + t * (act[u] - from_act[u]);
        if ((r = statics_solve(m, env, a, q, &sr, err))) return r;
        if (sr.converged) {
            s = t;
            memcpy(q, sr.q_rad, sizeof q);
            if (s >= 1) {
                *out = sr;
                return HS_OK;
            }
            ds = fmin(2 * ds, CONT_FIRST_STEP);
        } else if ((ds *= 0.5) < CONT_MIN_STEP) {
            break;
        }
    }
    /* not reached: the solve at act itself from the last converged posture */
    return statics_solve(m, env, act, q, out, err);
}

int statics_solve_continued(const struct hand_model *m, const struct environment *env, const double act[MUS_COUNT],
                            const double q0[DOF_COUNT], const double from_act[MUS_COUNT],
                            const double from_q[DOF_COUNT], struct static_result *out, struct hs_error *err)
{
    int r = statics_solve(m, env, act, q0, out, err);
    if (r || out->converged || !from_act) return r;
    struct static_result c;
    if ((r = statics_continue(m, env, act, from_act, from_q, &c, err))) return r;
    /* keep whichever posture is closer to balance at act */
    if (c.converged || c.residual_Nm < out->residual_Nm) *out = c;
    return HS_OK;
}

/* Does any pad touch the object at posture q? (the static residual's pad forces) */
static int touches(const struct hand_model *m, const struct environment *env, const double act[MUS_COUNT],
                   const double q[DOF_COUNT])
{
    double R[DOF_COUNT], Fn[PAD_COUNT];
    statics_residual(m, env, act, q, R, Fn);
    for (int p = 0; p < PAD_COUNT; p++)
        if (Fn[p] > 0) return 1;
    return 0;
}

int statics_solve_object_continued(const struct hand_model *m, const struct environment *env,
                                   const double act[MUS_COUNT], const double q_free[DOF_COUNT], const double away[3],
                                   struct static_result *out, double *short_m, struct hs_error *err)
{
    /* the clear start: the object moved along `away` by doubling distances until no pad touches
     * it at the hand's posture without it (at most OBJ_CLEAR_MAX_M) */
    struct environment e = *env;
    double d = OBJ_CLEAR_FIRST_M, q[DOF_COUNT];
    memcpy(q, q_free, sizeof q);
    *short_m = 0;
    for (;; d *= 2) {
        for (int i = 0; i < 3; i++) e.centre_m[i] = env->centre_m[i] + d * away[i];
        if (!touches(m, &e, act, q)) break;
        if (d >= OBJ_CLEAR_MAX_M) return statics_solve(m, env, act, q_free, out, err); /* no clear start */
    }
    /* then toward its place in steps of at most OBJ_STEP_M, each solved from the last balance; a
     * step that does not balance is halved down to OBJ_MIN_STEP_M */
    double s = d, ds = fmin(OBJ_STEP_M, d);
    struct static_result sr;
    int r;
    memset(out, 0, sizeof *out);
    while (s > 0) {
        double t = fmax(0, s - ds);
        for (int i = 0; i < 3; i++) e.centre_m[i] = env->centre_m[i] + t * away[i];
        if ((r = statics_solve(m, &e, act, q, &sr, err))) return r;
        if (sr.converged) {
            s = t;
            memcpy(q, sr.q_rad, sizeof q);
            ds = fmin(2 * ds, OBJ_STEP_M);
        } else if ((ds *= 0.5) < OBJ_MIN_STEP_M) {
            /* a pad's force starts with a step at zero depth (f1(0) > 0), so a balance with a
             * pad at the edge of contact may have no exact root: near enough, it is a start for
             * the next step (only the balance at the object's place must converge) */
            if (!(sr.residual_Nm < OBJ_NEAR_NM)) break;
            s = t;
            memcpy(q, sr.q_rad, sizeof q);
            ds = OBJ_STEP_M;
        }
    }
    *short_m = s;
    if (s <= 0) {
        *out = sr;
        return HS_OK;
    }
    /* not reached: the solve at the object's place from the last balance */
    return statics_solve(m, env, act, q, out, err);
}

/* The meter's balance (statics_solve_meter): the face imbalance g(s) = F_thumb - F_index with the
 * meter moved s along its axis (toward the thumb), the hand's balance solved from q. */
static int meter_imbalance(const struct hand_model *m, const struct environment *env, const double act[MUS_COUNT],
                           double s_m, double q[DOF_COUNT], struct static_result *sr, double *g_N, struct hs_error *err)
{
    struct environment e = *env;
    for (int i = 0; i < 3; i++) e.centre_m[i] = env->centre_m[i] + s_m * env->meter_axis[i];
    int r = statics_solve(m, &e, act, q, sr, err);
    if (r) return r;
    if (sr->converged) memcpy(q, sr->q_rad, DOF_COUNT * sizeof *q);
    *g_N = sr->meter_thumb_N - sr->meter_index_N;
    return HS_OK;
}

#define METER_FIRST_M 5e-4 /* the first move of the bracket search (half a pad's depth at pinch forces) */
#define METER_MAX_M 0.03   /* farthest: 3 cm, beyond which one digit has given way entirely */
#define METER_REL_TOL 1e-3 /* faces within 0.1 % of each other */

int statics_solve_meter(const struct hand_model *m, const struct environment *env, const double act[MUS_COUNT],
                        const double q0[DOF_COUNT], struct static_result *out, double *offset_m, struct hs_error *err)
{
    /* g(s) rises with s: moving the meter toward the thumb presses it into the thumb's pads and away from
     * the index's. Bracket the root by doubling moves from s = 0 in the direction g asks for, then
     * bisect, each balance solved from the last converged posture. */
    double q[DOF_COUNT], g0;
    memcpy(q, q0, sizeof q);
    struct static_result sr;
    int r = meter_imbalance(m, env, act, 0, q, &sr, &g0, err);
    *offset_m = 0;
    *out = sr;
    if (r || !sr.converged) return r;
    const double dir = g0 > 0 ? -1 : 1;
    double lo = 0, hi = 0, step = METER_FIRST_M, g = g0;
    while (fabs(g) > METER_REL_TOL * fmax(sr.meter_thumb_N, 1e-3)) {
        hi = dir * fmin(fabs(lo) + step, METER_MAX_M);
        if ((r = meter_imbalance(m, env, act, hi, q, &sr, &g, err))) return r;
        if (!sr.converged) {
            *out = sr, *offset_m = hi;
            return HS_OK;
        }
        if (g * g0 <= 0) break; /* bracketed: g(lo) has g0's sign, g(hi) not */
        if (fabs(hi) >= METER_MAX_M) {
            *out = sr, *offset_m = hi, out->converged = 0;
            return HS_OK;
        }
        lo = hi, step *= 2;
    }
    double s = hi;
    for (int it = 0; it < 60 && fabs(g) > METER_REL_TOL * fmax(sr.meter_thumb_N, 1e-3); it++) {
        s = 0.5 * (lo + hi);
        if ((r = meter_imbalance(m, env, act, s, q, &sr, &g, err))) return r;
        if (!sr.converged) break;
        if (g * g0 > 0) lo = s;
        else hi = s;
    }
    *out = sr;
    *offset_m = s;
    if (fabs(g) > 0.01 * fmax(sr.meter_thumb_N, 1e-3)) out->converged = 0;
    return HS_OK;
}
