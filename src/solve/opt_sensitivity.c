/* opt_sensitivity.c: the one-muscle sensitivity sweep (opt_sensitivity.h; docs/experiments.md,
 * "sensitivity"): each muscle alone from 0 to 100 % in nsteps equal steps, the static posture at each
 * step warm-started from the previous one (from the straight posture when that fails); a muscle is in
 * the positive (negative) list of DoF d if its slope exceeds +SENS_MIN_SLOPE_RAD (is below
 * -SENS_MIN_SLOPE_RAD). A step neither the previous posture nor the straight one converges from is
 * approached by continuation from the previous step, then (a fold: the branch ends) by letting the hand settle
 * dynamically from the previous step's posture; where that fails too, the muscle is lost. */
#include "opt_sensitivity.h"
#include "opt_task.h"
#include "sim.h"
#include <math.h>
#include <string.h>

#define SENS_MIN_SLOPE_RAD (0.1 * HS_DEG) /* per unit activation: below it a muscle "does not move" d */
#define CONTINUATION_STEPS 8              /* sub-steps of the last-resort solve between two steps */
#define SETTLE_DT_S 1e-3                  /* s: the shipped scenes' step */
#define SETTLE_MAX_S 120.0                /* s: a snap-through at a fold settles in under 60 s (by_settling) */
#define SETTLE_RATE_RAD_S (0.01 * HS_DEG) /* at rest: every joint slower than 0.01 deg/s */

/* Rank the muscles in list (n of them) by |slope| descending (ties: lower index first). */
static void rank_list(const double slope[MUS_COUNT], const int *list, int n, int rank[MUS_COUNT])
{
    for (int a = 0; a < n; a++) {
        int r = 1;
        for (int b = 0; b < n; b++) {
            double sa = fabs(slope[list[a]]), sb = fabs(slope[list[b]]);
            if (sb > sa || (sb == sa && list[b] < list[a])) r++;
        }
        rank[list[a]] = r;
    }
}

/* The posture at act (unit u at act[u]) by continuation from the converged posture q_prev at u's
 * activation a_prev: CONTINUATION_STEPS equal steps of u's activation, each warm-started from the one
 * before (where a step of a whole 1/nsteps is too far for Newton, e.g. a joint near a kink of its
 * moment arm). 1 when every step converged (sr: the last). */
static int by_continuation(const struct hand_model *m, const struct environment *env, const double act[MUS_COUNT],
                           int u, double a_prev, const double q_prev[DOF_COUNT], struct static_result *sr)
{
    double a[MUS_COUNT], q[DOF_COUNT];
    memcpy(a, act, sizeof a);
    memcpy(q, q_prev, sizeof q);
    for (int j = 1; j <= CONTINUATION_STEPS; j++) {
        a[u] = a_prev + (act[u] - a_prev) * j / CONTINUATION_STEPS;
        if (!opt_statics_from(m, env, a, q, sr)) return 0;
        memcpy(q, sr->q_rad, sizeof q);
    }
    return 1;
}

/* The posture at act where the continuation fails at a fold: the hand let go at act from the previous step's
 * posture q_prev, simulated until every joint is at rest, then the static solve from where it settled. DI1t is
 * the case in point: its MCP ab/adduction arm reverses sign near 80 deg of MCP flexion, the branch the steps
 * follow ends between two steps, and the finger snaps to another (a registry draw at 70 %: from MCP_add -17 to
 * +25 deg in about 20 s, at rest after 40). Quasi-static loading up to the fold, then the jump a finger makes:
 * the settled posture the sweep reports. 1 when it came to rest and the static solve converged there. */
static int by_settling(const struct hand_model *m, const struct environment *env, const double act[MUS_COUNT],
                       const double q_prev[DOF_COUNT], struct static_result *sr)
{
    struct sim sim;
    struct hs_error e = {0};
    if (sim_init(&sim, m, env, q_prev, act, &e)) return 0;
    int rest = 0;
    const long n = lround(SETTLE_MAX_S / SETTLE_DT_S);
    for (long i = 1; i <= n && !rest; i++) {
        if (sim_step(&sim, SETTLE_DT_S, &e)) break;
        if (i % 100) continue;
        rest = 1;
        for (int d = 0; d < DOF_COUNT; d++) rest = rest && fabs(sim.s.qd_rad_s[d]) < SETTLE_RATE_RAD_S;
    }
    double q[DOF_COUNT];
    memcpy(q, sim.s.q_rad, sizeof q);
    sim_free(&sim);
    return rest && opt_statics_from(m, env, act, q, sr);
}

int opt_sensitivity(const struct hand_model *m, const struct environment *env, const double base_act[MUS_COUNT],
                    int nsteps, struct sensitivity *out, struct hs_error *err)
{
    if (!m || !out) return hs_fail(err, HS_EINPUT, "", 0, "sensitivity", "sensitivity: no model or no output");
    if (nsteps < 1 || nsteps > 10)
        return hs_fail(err, HS_EINPUT, "", 0, "nsteps", "sensitivity: nsteps = %d, need 1..10", nsteps);
    double base[MUS_COUNT] = {0};
    if (base_act) memcpy(base, base_act, sizeof base);
    for (int u = 0; u < MUS_COUNT; u++)
        if (!(base[u] >= 0 && base[u] <= 1))
            return hs_fail(err, HS_EINPUT, "", 0, hs_muscle_abbr[u], "sensitivity: base activation %g not in [0, 1]",
                           base[u]);
    memset(out, 0, sizeof *out);
    out->nsteps = nsteps;
    double q0[DOF_COUNT] = {0};
    for (int u = 0; u < MUS_COUNT; u++) {
        double act[MUS_COUNT], qw[DOF_COUNT];
        memcpy(act, base, sizeof act);
        memcpy(qw, q0, sizeof qw);
        for (int k = 0; k <= nsteps && !out->lost[u]; k++) {
            const double prev = act[u];
            act[u] = (double)k / nsteps;
            struct static_result sr;
            int ok = opt_statics_from(m, env, act, qw, &sr);
            if (!ok) ok = opt_statics_from(m, env, act, q0, &sr);
            if (!ok && k > 0) ok = by_continuation(m, env, act, u, prev, qw, &sr);
            if (!ok && k > 0) ok = by_settling(m, env, act, qw, &sr);
            if (!ok) {
                out->lost[u] = 1, out->nlost++;
                out->lost_act[u] = act[u], out->lost_residual_Nm[u] = sr.residual_Nm;
                break;
            }
            memcpy(out->q_rad[u][k], sr.q_rad, sizeof qw);
            memcpy(qw, sr.q_rad, sizeof qw);
        }
        for (int d = 0; d < DOF_COUNT && !out->lost[u]; d++)
            out->slope_rad[u][d] = (out->q_rad[u][nsteps][d] - out->q_rad[u][0][d]) / 1.0;
    }
    (void)err;
    if (out->nlost) return HS_OK; /* ranks among every muscle: none without all of them */
    for (int d = 0; d < DOF_COUNT; d++) {
        double s[MUS_COUNT];
        int pos[MUS_COUNT], neg[MUS_COUNT], np = 0, nn = 0;
        for (int u = 0; u < MUS_COUNT; u++) {
            s[u] = out->slope_rad[u][d];
            if (s[u] > SENS_MIN_SLOPE_RAD) pos[np++] = u;
            else if (s[u] < -SENS_MIN_SLOPE_RAD) neg[nn++] = u;
        }
        rank_list(s, pos, np, out->rank_pos[d]);
        rank_list(s, neg, nn, out->rank_neg[d]);
    }
    return HS_OK;
}
