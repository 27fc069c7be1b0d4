/* opt_sensitivity.c: the one-muscle sensitivity sweep (opt_sensitivity.h; docs/experiments.md,
 * "sensitivity"): each muscle alone from 0 to 100 % in nsteps equal steps, the static posture at each
 * step warm-started from the previous one (from the straight posture when that fails); a muscle is in
 * the positive (negative) list of DoF d if its slope exceeds +SENS_MIN_SLOPE_RAD (is below
 * -SENS_MIN_SLOPE_RAD). */
#include "opt_sensitivity.h"
#include "opt_task.h"
#include <math.h>
#include <string.h>

#define SENS_MIN_SLOPE_RAD (0.1 * HS_DEG) /* per unit activation: below it a muscle "does not move" d */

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
        for (int k = 0; k <= nsteps; k++) {
            act[u] = (double)k / nsteps;
            struct static_result sr;
            int ok = opt_statics_from(m, env, act, qw, &sr);
            if (!ok) ok = opt_statics_from(m, env, act, q0, &sr);
            if (!ok)
                return hs_fail(err, HS_ENUMERIC, "", 0, hs_muscle_abbr[u],
                               "sensitivity: the static posture did not converge at %.0f %% activation "
                               "(residual %.3g N m)", 100.0 * act[u], sr.residual_Nm);
            memcpy(out->q_rad[u][k], sr.q_rad, sizeof qw);
            memcpy(qw, sr.q_rad, sizeof qw);
        }
        for (int d = 0; d < DOF_COUNT; d++) out->slope_rad[u][d] = (out->q_rad[u][nsteps][d] - out->q_rad[u][0][d]) / 1.0;
    }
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
